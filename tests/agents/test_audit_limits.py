"""``maxaccel audit-limits``: the env's own bound against the simulator, and its one-line errors."""

from __future__ import annotations

import json
import math

import pytest

from agents.cli import main


def test_audit_on_a_few_conditions_reports_every_surface(tmp_path, capsys):
    out = tmp_path / "audit.json"
    assert main(["audit-limits", "--category", "V2", "--n", "12", "--workers", "1", "--no-progress", "--json",
                 "--out", str(out)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report == json.loads(out.read_text())
    v2 = report["categories"]["V2"]
    assert set(v2) == {"dry_asphalt", "wet_asphalt", "snow", "ice", "all"}
    scored = sum(v2[s]["N"] for s in ("dry_asphalt", "wet_asphalt", "snow", "ice"))
    past = sum(v2[s]["past_top_speed_flat_or_uphill"] for s in ("dry_asphalt", "wet_asphalt", "snow", "ice"))
    assert scored == v2["all"]["N"] and 0 < scored <= 12 and past <= 12
    assert math.isfinite(v2["all"]["mean_abs_rel_pct"])


@pytest.mark.parametrize(("argv", "field"), [(["--category", "V9"], "--category"), (["--model", "nope"], "--model"),
                                             (["--n", "0"], "--n"), (["--out", "/proc/x.json"], "--out")])
def test_bad_input_is_one_line_and_exit_2(argv, field, capsys):
    assert main(["audit-limits", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err
