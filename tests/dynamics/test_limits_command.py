"""``maxaccel limits``: a spec sheet into one coefficient file (envelope + Eq. 3 + gear_spline),
resumable through the database, with its end-to-end audit; bad input is one line and exit 2."""

from __future__ import annotations

import copy
import json
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from agents.cli import main
from dynamics import ConfigError
from dynamics.commands import limits as limits_command
from dynamics.limits import MODELS, load_limits, load_model_limits

REPO = Path(__file__).resolve().parents[2]

CAR: dict[str, Any] = {
    "name": "my_hatch",
    "category": "passenger_car",
    "engine": {"fuel": "petrol", "max_power_kw": 81, "max_power_rpm": 5500, "max_torque_nm": 205,
               "max_torque_rpm": 1750, "displacement_cc": 1197},
    "transmission": {"gear_ratios": [3.46, 1.87, 1.29, 0.95, 0.75], "final_drive": 4.93, "type": "manual"},
    "wheels": {"dynamic_radius_m": 0.308, "driven_axle": "front"},
    "body": {"curb_mass_kg": 1175, "payload_max_kg": 450},
}
#: the smallest useful grid: 2 slopes × 2 loads × 2 surfaces envelope runs, 2 × 2 dry sweep runs
TINY_GRID: dict[str, Any] = {
    "envelope": {"slopes_deg": [0, 4], "loads_kg": [0, "payload"], "surfaces": ["dry_asphalt", "snow"],
                 "v_max_mps": "auto"},
    "sweep": {"blocks": [{"name": "fit", "surface": ["dry_asphalt"], "slope_deg": [0, 4],
                          "load_kg": [0, "payload"]}]},
}


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    return {"vehicle": _write(tmp_path / "my_hatch.yaml", CAR), "grid": _write(tmp_path / "tiny.yaml", TINY_GRID),
            "out": tmp_path / "out" / "my_hatch_limits.json"}


def _limits(files: dict[str, Path], *extra: str) -> int:
    return main(["limits", "--vehicle", str(files["vehicle"]), "--out", str(files["out"]), "--grid",
                 str(files["grid"]), "--workers", "1", "--no-progress", *extra])


def test_one_command_writes_one_file_with_every_model_and_its_audit(files, capsys):
    assert _limits(files, "--audit-n", "12") == 0
    printed = capsys.readouterr().out
    assert "MY_HATCH: envelope 8 runs (0 already in" in printed and "MY_HATCH: sweep 4 runs (0 already" in printed
    assert "End-to-end audit of" in printed and "| MY_HATCH | dry_asphalt | envelope |" in printed
    out = files["out"]
    doc = json.loads(out.read_text())
    # the file is an envelope file (what the environments load by default) carrying the other models
    envelope = load_limits(out)
    assert envelope.category == "MY_HATCH" and envelope.table is not None and doc["basis"] == "table"
    assert sorted(doc["models"]) == ["eq3", "gear_spline"]
    for model, (basis, _) in MODELS.items():
        lim = load_model_limits(out, model)
        assert lim.category == "MY_HATCH" and lim.meta.get("basis", "power") == basis
        assert lim.meta["vehicle"] == "my_hatch"
    assert doc["models"]["eq3"]["degrees"] == [6, 1, 1]
    assert doc["table"]["load_kg"] == [0.0, 450.0] and doc["table"]["surfaces"] == ["snow", "dry_asphalt"]
    assert doc["limits"]["spec_sheet"] == "my_hatch.yaml" and doc["limits"]["db"] == "my_hatch_limits.db"
    # the audit: every model scored on the same simulated conditions of this vehicle
    audit = doc["audit"]
    assert audit["models"] == list(MODELS) and audit["categories"] == ["MY_HATCH"] and audit["n"] == 12
    n_scored = {model: audit["results"][model]["MY_HATCH"]["all"]["N"] for model in MODELS}
    assert len(set(n_scored.values())) == 1 and 0 < n_scored["envelope"] <= 12
    # the table's speed axis ends past the top speed on the steepest downgrade (v_max_mps: auto)
    assert doc["table"]["v_mps"][-1] >= max(doc["table"]["end_v_mps"][0][0]) + 1.0


def test_a_rerun_resumes_from_the_database_and_a_larger_grid_runs_only_the_new_points(files, capsys):
    assert _limits(files, "--audit-n", "0") == 0
    first = json.loads(files["out"].read_text())
    capsys.readouterr()
    assert _limits(files, "--audit-n", "0") == 0
    printed = capsys.readouterr().out
    assert "sweep 4 runs (4 already in" in printed and "envelope 8 runs (8 already in" in printed
    again = json.loads(files["out"].read_text())
    for key in ("coefficients", "table"):
        assert again[key] == first[key]
    assert again["models"]["eq3"]["coefficients"] == first["models"]["eq3"]["coefficients"]
    bigger = copy.deepcopy(TINY_GRID)
    bigger["envelope"]["slopes_deg"] = [0, 2, 4]
    _write(files["grid"], bigger)
    assert _limits(files, "--audit-n", "0") == 0
    assert "envelope 12 runs (8 already in" in capsys.readouterr().out
    with sqlite3.connect(files["out"].with_suffix(".db")) as conn:
        assert conn.execute("SELECT COUNT(*) FROM envelope_columns").fetchone()[0] == 12


def test_a_changed_spec_sheet_does_not_reuse_the_old_runs(files, capsys):
    assert _limits(files, "--audit-n", "0") == 0
    heavier = copy.deepcopy(CAR)
    heavier["body"]["curb_mass_kg"] = 1300
    _write(files["vehicle"], heavier)
    capsys.readouterr()
    assert _limits(files, "--audit-n", "0") == 0
    printed = capsys.readouterr().out
    assert "sweep 4 runs (0 already in" in printed and "envelope 8 runs (0 already in" in printed


def test_the_default_grid_is_valid_for_a_car():
    from dynamics.vehicle.specsheet import vehicle_from_spec

    vehicle = vehicle_from_spec(CAR)
    grid = limits_command.read_limits_grid(str(limits_command.DEFAULT_GRID), vehicle, "MY_HATCH")
    assert grid.envelope.n_runs == 33 * 5 * 4
    assert grid.envelope.slopes_deg[0] == -6 and grid.envelope.slopes_deg[-1] == 10
    assert grid.envelope.loads_kg == (0.0, 112.5, 225.0, 337.5, 450.0)
    assert 45 <= grid.envelope.v_max_mps <= 70


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (lambda g: g.pop("sweep"), "tiny.yaml: sweep: missing"),
        (lambda g: g.update(extra=1), "tiny.yaml: extra: unknown key; known: envelope, sweep"),
        (lambda g: g["envelope"].pop("surfaces"), "tiny.yaml: envelope.surfaces: missing"),
        (lambda g: g["envelope"].update(vehicle="x"), "envelope.vehicle: unknown key (the command sets it"),
        (lambda g: g["sweep"].update(category="X"), "sweep.category: unknown key (the command sets it"),
        (lambda g: g["envelope"].update(loads_kg=[0, 5000]), "loads_kg: must lie within 0…payload"),
        (lambda g: g["envelope"].update(v_max_mps=500), "v_max_mps: must be a speed"),
        (lambda g: g["envelope"].update(surfaces=["lava"]), "unknown surface 'lava'"),
        (lambda g: g["sweep"]["blocks"][0].update(load_kg=[0]), "needs runs at two or more loads"),
    ],
)
def test_a_bad_grid_is_one_line_and_exit_2_before_any_run(files, capsys, change, needle):
    grid = copy.deepcopy(TINY_GRID)
    change(grid)
    _write(files["grid"], grid)
    assert _limits(files) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not files["out"].exists() and not files["out"].with_suffix(".db").exists()


@pytest.mark.parametrize(
    ("flags", "needle"),
    [
        (["--category", "V1"], "--category: 'V1' is a packaged category"),
        (["--category", "my van"], "--category: must be 1-32 letters"),
        (["--audit-n", "-1"], "--audit-n: must be 0..100000"),
        (["--backend", "local", "--address", "auto"], "--address: applies to --backend ray only"),
    ],
)
def test_bad_flags_are_one_line_and_exit_2(files, capsys, flags, needle):
    assert _limits(files, *flags) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_a_bad_spec_sheet_is_one_line_and_exit_2(files, capsys):
    bad = copy.deepcopy(CAR)
    bad["engine"]["max_torque_nm"] = 100
    _write(files["vehicle"], bad)
    assert _limits(files) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "engine.max_torque_nm" in err[0]


def test_the_category_defaults_to_the_vehicle_name_in_capitals():
    assert limits_command.category_for(None, "my.van-2") == "MY_VAN-2"
    assert limits_command.category_for("Van", "x") == "Van"
    with pytest.raises(ConfigError):
        limits_command.category_for(None, "v3-loaded")


def test_load_model_limits_names_what_a_file_lacks(tmp_path):
    one = tmp_path / "v1_envelope.json"
    one.write_text((REPO / "dynamics" / "data" / "limits_v1_envelope.json").read_text())
    assert load_model_limits(one, "envelope").table is not None
    with pytest.raises(ConfigError, match="carries no eq3 limits"):
        load_model_limits(one, "eq3")
    assert load_model_limits("V1", "eq3").meta["basis"] == "power"
    assert load_model_limits("V1", "envelope").table is not None


def _same_models(a: dict, b: dict) -> None:
    """The same envelope exactly; the same fits up to rounding (the runs reach the database in another
    order, so the least-squares sums add in another order)."""
    assert a["coefficients"] == b["coefficients"] and a["table"] == b["table"]
    for model in ("eq3", "gear_spline"):
        np.testing.assert_allclose(a["models"][model]["coefficients"], b["models"][model]["coefficients"],
                                   rtol=1e-9, atol=1e-12)


def test_two_local_workers_write_the_same_file(files, tmp_path):
    assert _limits(files, "--audit-n", "0") == 0
    out2 = tmp_path / "two" / "limits.json"
    assert main(["limits", "--vehicle", str(files["vehicle"]), "--out", str(out2), "--grid", str(files["grid"]),
                 "--workers", "2", "--no-progress", "--audit-n", "0"]) == 0
    _same_models(json.loads(files["out"].read_text()), json.loads(out2.read_text()))


@pytest.mark.slow
@pytest.mark.ray
def test_the_ray_backend_writes_the_same_file(files, tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1",
             runtime_env={"env_vars": {"PYTHONPATH": str(REPO)}})
    try:
        out2 = tmp_path / "ray" / "limits.json"
        assert main(["limits", "--vehicle", str(files["vehicle"]), "--out", str(out2), "--grid", str(files["grid"]),
                     "--backend", "ray", "--no-progress", "--audit-n", "0"]) == 0
    finally:
        ray.shutdown()
    assert _limits(files, "--audit-n", "0") == 0
    _same_models(json.loads(files["out"].read_text()), json.loads(out2.read_text()))


def test_a_damaged_envelope_row_is_refused_in_one_line(files, capsys):
    assert _limits(files, "--audit-n", "0") == 0
    with sqlite3.connect(files["out"].with_suffix(".db")) as conn:
        conn.execute("UPDATE envelope_columns SET a_json = '[1.0, \"x\"' WHERE rowid = 1")
    before = files["out"].read_bytes()
    capsys.readouterr()
    assert _limits(files, "--audit-n", "0") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "damaged maxaccel database (envelope_columns row" in err[0]
    assert files["out"].read_bytes() == before


def test_the_default_grid_is_package_data():
    """The default ``--grid`` lies in the dynamics package under a package-data glob: an installed wheel has it."""
    import fnmatch
    import tomllib
    from pathlib import Path

    import dynamics

    package = Path(dynamics.__file__).resolve().parent
    relative = limits_command.DEFAULT_GRID.resolve().relative_to(package).as_posix()
    globs = tomllib.loads((package.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert any(fnmatch.fnmatch(relative, g) for g in globs["dynamics"]) and limits_command.DEFAULT_GRID.is_file()
