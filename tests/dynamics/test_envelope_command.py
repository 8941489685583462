"""``maxaccel envelope``: a grid file -> a valid tabulated envelope coefficient file, equal to the
simulator's envelope at the nodes; bad grids and flags are one line and exit 2; the file is
replaced only once it is complete."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

import dynamics
from agents.cli import main
from dynamics.fit import envelope_table
from dynamics.fit.envelope_table import SHIFT_GUARD_MPS, EnvelopeTable
from dynamics.limits import load_limits
from dynamics.sim.envelope import envelope, envelope_run

REPO = Path(__file__).resolve().parents[2]
#: the tiny grid: 2 slopes × 2 loads × 2 surfaces of V1, up to 8 m/s (8 runs)
TINY = {"vehicle": "v1_pc_si", "category": "V1", "slopes_deg": [0, 4], "loads_kg": {"start": 0, "stop": "payload",
        "num": 2}, "surfaces": ["snow", "dry_asphalt"], "v_max_mps": 8}


def _grid(tmp_path: Path, **changes: object) -> Path:
    data = {**TINY, **changes}
    path = tmp_path / "tiny_envelope.yaml"
    path.write_text("\n".join(f"{k}: {json.dumps(v)}" for k, v in data.items() if v is not None) + "\n")
    return path


def _envelope(grid: Path, out: Path, vehicle: str = "V1") -> int:
    return main(["envelope", "--vehicle", vehicle, "--grid", str(grid), "--out", str(out), "--workers", "1",
                 "--no-progress"])


def _one_line(capsys: pytest.CaptureFixture[str], needle: str) -> None:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_a_tiny_grid_gives_a_file_equal_to_the_simulators_envelope_at_the_nodes(tmp_path, capsys):
    grid, out = _grid(tmp_path), tmp_path / "deep" / "limits_tiny.json"
    assert _envelope(grid, out) == 0
    printed = capsys.readouterr().out
    assert "V1 envelope: 8 runs" in printed and "v_max_mps 8 m/s is below the top speed" in printed
    text = out.read_text()
    assert text.count("\n") == 1 and ": " not in text and ", " not in text  # compact
    assert sorted(p.name for p in out.parent.iterdir()) == ["limits_tiny.json"]  # no temporary file left
    lim = load_limits(out)
    assert lim.table is not None and lim.category == "V1" and lim.meta["vehicle"] == "v1_pc_si"
    assert lim.meta["source_db_sha256"] == hashlib.sha256(grid.read_bytes()).hexdigest()
    assert lim.meta["model_version"] == dynamics.model_version(dynamics.load_vehicle("v1_pc_si"))
    assert lim.domain("slope_deg") == (0.0, 4.0) and lim.domain("load_kg") == (0.0, 440.0)
    assert lim.domain("v_mps") == (0.0, 8.0) and lim.table.surface_mu == (0.3, 1.0)
    car = dynamics.load_vehicle("v1_pc_si")
    v = np.asarray(lim.table.v_mps)
    for slope, load, surface, mu in ((4.0, 440.0, "snow", 0.3), (0.0, 0.0, "dry_asphalt", 1.0)):
        run = envelope_run(car, slope, load, surface)
        env = envelope(run.series, v, str(run.summary["stop_reason"]))
        assert not (env.past_top.any() or env.unknown.any())  # every node is a speed the run reached
        a = lim.a_max(v, slope, load, mu)
        # nodes just below the start of a shift take the new gear's value where it is lower (envelope_table)
        shift = np.asarray(run.series["shift_in_progress"], dtype=bool)
        v_shift = run.series["v_mps"][np.flatnonzero(shift[1:] & ~shift[:-1]) + 1]
        guarded = np.any((v[:, None] < v_shift) & (v[:, None] > v_shift - SHIFT_GUARD_MPS - 1e-9), axis=1)
        assert guarded.sum() < 3 and np.all(a[guarded] <= np.round(env.a_mps2[guarded], 5) + 1e-9)
        np.testing.assert_allclose(a[~guarded], np.round(env.a_mps2[~guarded], 5), atol=1e-9)


@pytest.mark.parametrize(
    ("changes", "vehicle", "needle"),
    [
        ({"slope_deg": [0, 1]}, "V1", "slope_deg: unknown key; did you mean 'slopes_deg'?"),
        ({"surfaces": None}, "V1", "surfaces: missing"),
        ({"v_max_mps": "fast"}, "V1", "v_max_mps: must be a speed"),
        ({"v_max_mps": True}, "V1", "v_max_mps: must be a speed"),
        ({"slopes_deg": 3}, "V1", "slopes_deg: must be a list or a range"),
        ({"slopes_deg": [4, 0]}, "V1", "slopes_deg: needs at least two strictly increasing"),
        ({"slopes_deg": [0, "payload"]}, "V1", "slopes_deg: 'payload' stands for a load"),
        ({"slopes_deg": [0, 40]}, "V1", "slopes_deg: must lie within ±30°"),
        ({"loads_kg": [0, 1000]}, "V1", "loads_kg: must lie within 0…payload (440 kg"),
        ({"loads_kg": {"start": 0, "stop": "payload", "count": 2}}, "V1", "loads_kg.count: unknown key"),
        ({"surfaces": ["snowy"]}, "V1", "surfaces[0]: unknown surface 'snowy'; did you mean 'snow'?"),
        ({"surfaces": ["snow", "snow"]}, "V1", "surfaces: names a surface twice"),
        ({"category": "V 1"}, "V1", "category: must be letters, digits"),
        ({}, "no_such_car", "vehicle: 'no_such_car' is neither a file nor a preset"),
        ({}, "V3", "--vehicle: 'V3' is not the category of tiny_envelope.yaml (V1)"),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_any_run(tmp_path, capsys, monkeypatch, changes, vehicle, needle):
    monkeypatch.setattr(envelope_table, "build_table", _no_build)
    assert _envelope(_grid(tmp_path, **changes), tmp_path / "out.json", vehicle) == 2
    _one_line(capsys, needle)
    assert not (tmp_path / "out.json").exists()


def _no_build(*args: object, **kwargs: object) -> EnvelopeTable:
    raise AssertionError("bad input must be refused before any run")


@pytest.mark.parametrize(
    ("args", "needle"),
    [(["--out", "{tmp}/regular/out.json"], "--out: "), (["--out", "{tmp}"], "--out: "),
     (["--workers", "0"], "workers: must be within"), (["--grid", "{tmp}/none.yaml"], "--grid: cannot read")],
)
def test_bad_flags_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch, args, needle):
    monkeypatch.setattr(envelope_table, "build_table", _no_build)
    (tmp_path / "regular").write_text("x")
    flags = {"--vehicle": "V1", "--grid": str(_grid(tmp_path)), "--out": str(tmp_path / "o.json")}
    flags.update(zip(args[::2], (a.format(tmp=tmp_path) for a in args[1::2]), strict=True))
    assert main(["envelope", *(x for kv in flags.items() for x in kv), "--no-progress"]) == 2
    _one_line(capsys, needle)


def _fake_table(value: float) -> EnvelopeTable:
    """A 2 × 2 × 2 × 2 table of ``value`` m/s² on the tiny grid's axes (no simulation)."""
    return EnvelopeTable(np.array([0.0, 8.0]), np.array([0.0, 4.0]), np.array([0.0, 440.0]), np.array([0.3, 1.0]),
                         np.full((2, 2, 2, 2), value), 1140.0, ("snow", "dry_asphalt"))


@pytest.mark.parametrize(
    ("failure", "code"),
    [("build", None), ("invalid", 2), ("interrupt", 130)],
)
def test_a_failed_build_leaves_the_existing_file_as_it_was(tmp_path, capsys, monkeypatch, failure, code):
    out = tmp_path / "limits.json"
    out.write_text("the previous file\n")

    def build(*args: object, **kwargs: object) -> EnvelopeTable:
        if failure == "build":
            raise RuntimeError("injected failure")
        return _fake_table(float("nan") if failure == "invalid" else 1.0)

    def interrupted(path: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(envelope_table, "build_table", build)
    if failure == "interrupt":  # after the temporary file is complete, before it replaces --out
        monkeypatch.setattr("dynamics.limits.load_limits", interrupted)
    if code is None:
        with pytest.raises(RuntimeError, match="injected"):
            _envelope(_grid(tmp_path), out)
    else:
        assert _envelope(_grid(tmp_path), out) == code
    assert out.read_text() == "the previous file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["limits.json", "tiny_envelope.yaml"]
    if failure == "invalid":
        _one_line(capsys, "--out: the built table does not load")


def test_a_finished_build_replaces_the_existing_file(tmp_path, monkeypatch):
    out = tmp_path / "limits.json"
    out.write_text("the previous file\n")
    monkeypatch.setattr(envelope_table, "build_table", lambda *a, **k: _fake_table(1.0))
    assert _envelope(_grid(tmp_path), out) == 0
    assert load_limits(out).a_max(3.0, 2.0, 100.0, 0.5) == pytest.approx(1.0)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask  # readable as any file written the ordinary way


@pytest.mark.parametrize("category", ["V1", "V2", "V3"])
def test_the_shipped_grids_parse_and_span_the_eq3_files_domains(category):
    from dynamics.commands.envelope import expand_grid, read_grid, vehicle_ref_for

    path = REPO / "configs" / "envelope" / f"{category.lower()}.yaml"
    data, sha = read_grid(str(path))
    ref = vehicle_ref_for(category, data, path.name)
    vehicle = dynamics.load_vehicle(ref)
    grid = expand_grid(data, path.name, sha, vehicle)
    eq3 = load_limits(category)  # the domains the environments check configs against today
    assert (grid.slopes_deg[0], grid.slopes_deg[-1]) == eq3.domain("slope_deg")
    assert (grid.loads_kg[0], grid.loads_kg[-1]) == eq3.domain("load_kg") == (0.0, vehicle.payload_max_kg)
    assert grid.v_max_mps > dynamics.steady_top_speed_mps(vehicle, grid.slopes_deg[0], grid.loads_kg[-1])
    assert grid.surfaces == ("dry_asphalt", "wet_asphalt", "snow", "ice")
