"""``maxaccel audit-limits``: the env's own bound against the simulator, its report, figure and one-line errors."""

from __future__ import annotations

import json
import math
from datetime import datetime

import pytest

from agents.cli import main
from agents.commands.audit_limits import parse_models
from dynamics.limits import MODELS
from envs.accel_limits import DEFAULT_MODEL, LimitsRegistry
from envs.audit import Condition, env_bound_mps2

SURFACES = ("dry_asphalt", "wet_asphalt", "snow", "ice")
BANDS = {"25_pct_payload", "50_pct_payload", "75_pct_payload"}


def test_audit_report_records_its_run_and_every_surface(tmp_path, capsys):
    out = tmp_path / "audit.json"
    assert main(["audit-limits", "--category", "V2", "--n", "12", "--seed", "3", "--workers", "1", "--no-progress",
                 "--json", "--out", str(out)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report == json.loads(out.read_text())
    assert (report["models"], report["categories"], report["n"], report["seed"]) == ([DEFAULT_MODEL], ["V2"], 12, 3)
    assert isinstance(report["code_version"], str) and report["code_version"]
    assert datetime.fromisoformat(report["created_utc"]).utcoffset() is not None
    v2 = report["results"][DEFAULT_MODEL]["V2"]
    assert set(v2) == {*SURFACES, "all"}
    assert all(set(v2[s]["load_bands"]) == BANDS for s in v2)
    scored = sum(v2[s]["N"] for s in SURFACES)
    past = sum(v2[s]["past_top_speed_flat_or_uphill"] for s in SURFACES)
    assert scored == v2["all"]["N"] and 0 < scored <= 12 and past <= 12
    assert sum(v2["all"]["load_bands"][b]["N"] for b in BANDS) <= scored
    assert math.isfinite(v2["all"]["mean_abs_rel_pct"])


@pytest.mark.parametrize("model", list(MODELS))
def test_each_model_is_audited_with_the_envs_own_bound_under_it(model, capsys):
    assert main(["audit-limits", "--category", "V1", "--model", model, "--n", "6", "--workers", "1",
                 "--no-progress", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["models"] == [model] and set(report["results"]) == {model}
    figures = report["results"][model]["V1"]["all"]
    assert figures["N"] > 0 and math.isfinite(figures["mean_abs_rel_pct"])
    worst = figures["worst_over"]
    cond = Condition(*(worst[k] for k in ("category", "v_mps", "slope_deg", "load_kg", "surface")))
    assert worst["bound_mps2"] == env_bound_mps2(LimitsRegistry(model=model), cond)


def test_several_models_are_reported_side_by_side_and_plotted(tmp_path, capsys):
    png = tmp_path / "figs" / "audit.png"
    assert main(["audit-limits", "--category", "V3", "--model", "eq3,envelope", "--n", "6", "--workers", "1",
                 "--no-progress", "--plot", str(png)]) == 0
    table = capsys.readouterr().out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    rows = [line for line in table.splitlines() if line.startswith("| V3 | all |")]
    assert [row.split(" | ")[2] for row in rows] == ["eq3", "envelope"] * 2  # the main table, then the load bands
    assert "¼ payload" in table and "¾ payload" in table


def test_model_lists_expand_all_and_drop_repeats():
    assert parse_models(["all"]) == list(MODELS)
    assert parse_models(["envelope,eq3", "eq3"]) == ["envelope", "eq3"]


@pytest.mark.parametrize(("argv", "field"), [
    (["--category", "V9"], "--category"), (["--model", "nope"], "--model"), (["--model", "eq3,nope"], "--model"),
    (["--n", "0"], "--n"), (["--n", "-3"], "--n"), (["--out", "/proc/x.json"], "--out"), (["--out", "/tmp"], "--out"),
    (["--plot", "/proc/x.png"], "--plot"), (["--plot", "/tmp"], "--plot")])
def test_bad_input_is_one_line_and_exit_2(argv, field, capsys):
    assert main(["audit-limits", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err
