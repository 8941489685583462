"""Sweep grids, the local backend with an injected fake simulator, resumption, failures, and the
sweep/export/fit/table1 commands end to end on a fake database."""

from __future__ import annotations

import json

import fakes
import numpy as np
import pytest

from agents.cli import main
from dynamics.errors import ConfigError
from dynamics.limits import load_limits
from dynamics.sweep import database
from dynamics.sweep import runner as sweep


def test_packaged_grids_parse_and_cover_the_paper_ranges():
    for name in ("v1", "v2", "v3"):
        grid = sweep.load_grid(name)
        specs = sweep.expand_grid(grid, payload_max_kg=500.0)
        slopes = {s.slope_deg for s in specs}
        loads = {s.load_kg for s in specs}
        assert {"dry_asphalt", "wet_asphalt", "snow", "ice"} <= {s.surface for s in specs}
        assert min(loads) == 0.0 and max(loads) == 500.0
        assert min(slopes) < 0 < max(slopes)
    v1 = sweep.expand_grid(sweep.load_grid("v1"), 500.0)
    assert {s.slope_deg for s in v1} >= {-6.0, 10.0}


def test_grid_expansion_resolves_payload_and_dedupes(small_grid):
    specs = sweep.expand_grid(sweep.load_grid(str(small_grid)), payload_max_kg=400.0)
    assert len(specs) == 9 + 1  # the dry (0°, 0 kg) point of the wet block is the same run
    assert sorted({s.load_kg for s in specs}) == [0.0, 200.0, 400.0]
    assert len({s.key for s in specs}) == len(specs)


@pytest.mark.parametrize(
    "text",
    [
        "category: V1\nvehicle: x\nblocks: []\n",
        "category: V1\nvehicle: x\nblocks:\n  - {slope_deg: [0]}\n",
        "category: V1\nvehicle: x\nblocks:\n  - {slope_deg: {start: 0, stop: 5}, load_kg: [0]}\n",
        "category: V1\nvehicle: x\nblocks:\n  - {slope_deg: [a], load_kg: [0]}\n",
        "category: V1\nvehicle: x\nsampling: {v_step_mps: -1}\nblocks:\n  - {slope_deg: [0], load_kg: [0]}\n",
        "vehicle: x\nblocks:\n  - {slope_deg: [0], load_kg: [0]}\n",
    ],
)
def test_bad_grid_files_are_config_errors(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError):
        sweep.load_grid(str(path))


def test_load_above_payload_is_rejected(tmp_path):
    path = tmp_path / "g.yaml"
    path.write_text("category: V1\nvehicle: x\nblocks:\n  - {slope_deg: [0], load_kg: [0, 900]}\n")
    with pytest.raises(ConfigError):
        sweep.expand_grid(sweep.load_grid(str(path)), payload_max_kg=500.0)


@pytest.mark.parametrize("workers", [1, 2])
def test_local_sweep_writes_every_point_and_resumes(tmp_path, small_grid, workers):
    grid = sweep.load_grid(str(small_grid))
    db = tmp_path / "s.db"
    kw = dict(simulate=fakes.simulate_speed_up, loader=fakes.load_vehicle, progress=False, workers=workers)
    first = sweep.run_sweep(grid, db, limit=4, **kw)
    assert (first.n_written, first.n_existing, first.n_total) == (4, 0, 10)
    second = sweep.run_sweep(grid, db, **kw)
    assert (second.n_written, second.n_existing) == (6, 4)
    third = sweep.run_sweep(grid, db, **kw)
    assert third.n_written == 0 and third.n_existing == 10
    conn = database.connect(db, create=False)
    assert database.count_duplicates(conn) == 0
    runs = database.query_runs(conn)
    assert len(runs) == 10 and {r["model_version"] for r in runs} == {"fake-1"}
    assert all(r["n_samples"] > 10 for r in runs)
    params = json.loads(runs[0]["params_json"])
    assert params["sampling"]["v_step_mps"] == 1.0 and "integrator" in params


def _failing(vehicle, slope_deg=0.0, **kw):
    if slope_deg > 5:
        raise RuntimeError("diverged")
    return fakes.simulate_speed_up(vehicle, slope_deg=slope_deg, **kw)


def test_failed_runs_are_reported_not_written_and_retried_later(tmp_path, small_grid):
    grid = sweep.load_grid(str(small_grid))
    db = tmp_path / "f.db"
    rep = sweep.run_sweep(grid, db, simulate=_failing, loader=fakes.load_vehicle, progress=False, workers=1)
    assert rep.n_failed == 3 and rep.n_written == 7 and "diverged" in rep.failures[0]
    rep2 = sweep.run_sweep(
        grid, db, simulate=fakes.simulate_speed_up, loader=fakes.load_vehicle, progress=False, workers=1
    )
    assert rep2.n_written == 3 and rep2.n_failed == 0


FAKE = ["--simulate", "fakes:simulate_speed_up", "--loader", "fakes:load_vehicle", "--allow-import"]


def test_commands_sweep_export_fit_table1_on_a_fake_database(tmp_path, small_grid, capsys):
    db = str(tmp_path / "c.db")
    assert (
        main(
            [
                "sweep",
                "--vehicle",
                "fake_car",
                "--grid",
                str(small_grid),
                "--db",
                db,
                "--workers",
                "1",
                "--no-progress",
                *FAKE,
            ]
        )
        == 0
    )
    assert "10 written" in capsys.readouterr().out
    for fmt in ("csv", "parquet"):
        assert main(["export", "--db", db, "--format", fmt, "--out", str(tmp_path / "exp")]) == 0
    samples_csv = (tmp_path / "exp" / "c_samples.csv").read_text().splitlines()
    assert samples_csv[0].startswith("run_id,vehicle,category") and len(samples_csv) > 100
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "exp" / "c_samples.parquet")
    assert table.num_rows == len(samples_csv) - 1 and "a_mps2" in table.column_names
    out = tmp_path / "limits.json"
    assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "4,1,1", "--out", str(out)]) == 0
    lim = load_limits(str(out))
    assert lim.degrees == (4, 1, 1) and lim.meta["model_version"] == "fake-1"
    assert len(lim.meta["source_db_sha256"]) == 64 and lim.meta["errors"]["N"] > 100
    assert np.isfinite(lim.a_max(np.linspace(0, 60, 7), 2.0, 100.0)).all()
    capsys.readouterr()
    assert main(["table1", "--db", db, "--json"]) == 0
    table1 = json.loads(capsys.readouterr().out)
    assert len(table1["rows"]) == 6 and table1["rows"][0]["V1"]["N"] > 100 and table1["rows"][0]["V3"] is None
    assert {"n1", "n2", "V1", "V2", "V3"} <= set(table1["rows"][0])
    assert table1["weighting"] == "relative"
    # the bounds: floor (any n2, n3) <= minimum for the cell's degrees <= the least-squares E
    for row in table1["rows"]:
        cell = row["V1"]
        assert cell["E_floor_pct"] <= cell["E_min_pct"] + 1e-9 <= cell["E_pct"] + 2e-9
    assert "5pct_attainable_at_6_1" in table1["targets"]["V1"]
    # the Eq. 4 objective reaches the file, and its E is the table's minimum
    out_e = tmp_path / "limits_eq4.json"
    # (degree 4: at degree 6 the Eq. 4 optimum on these 10 fake runs leaves the plausible a_max range
    # in the domain corners the runs never reach, and the file is refused)
    assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "4,1,1", "--weighting", "eq4",
                 "--out", str(out_e)]) == 0
    doc_e = json.loads(out_e.read_text())
    four = [r for r in table1["rows"] if (r["n1"], r["n2"]) == (4, 1)][0]["V1"]
    assert doc_e["weighting"] == "eq4" and doc_e["errors"]["E_pct"] == pytest.approx(four["E_min_pct"])
    assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "6,1,1", "--weighting", "eq4",
                 "--out", str(tmp_path / "refused.json")]) == 2
    assert "outside the plausible" in capsys.readouterr().err and not (tmp_path / "refused.json").exists()
    capsys.readouterr()
    assert main(["table1", "--db", db, "--no-bounds"]) == 0
    assert "min " not in capsys.readouterr().out
    png = tmp_path / "bounds.png"
    assert main(["table1", "--db", db, "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert main(["table1", "--db", db, "--plot", str(png), "--no-bounds"]) == 2
    assert "--plot" in capsys.readouterr().err
    # the weighting reaches the file, the table and the comparison
    out_u, out_r = tmp_path / "limits_uniform.json", tmp_path / "limits_relative.json"
    for weighting, path in (("uniform", out_u), ("relative", out_r)):  # degree 3: plausible on these 10 runs
        assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "3,1,1", "--weighting", weighting,
                     "--out", str(path)]) == 0
    doc_u, doc_r = json.loads(out_u.read_text()), json.loads(out_r.read_text())
    assert doc_u["weighting"] == "uniform" and doc_r["weighting"] == "relative"
    assert doc_u["coefficients"] != doc_r["coefficients"]
    capsys.readouterr()
    assert main(["table1", "--db", db, "--json", "--weighting", "uniform", "--compare"]) == 0
    uni = json.loads(capsys.readouterr().out)
    assert uni["weighting"] == "uniform"
    assert uni["rows"][0]["V1"]["E_pct"] != table1["rows"][0]["V1"]["E_pct"]
    eq3 = [r for r in uni["comparison"] if r["vehicle"] == "V1" and r["model"].startswith("Eq. 3")][0]
    uniform_611 = [r for r in uni["rows"] if (r["n1"], r["n2"]) == (6, 1)][0]["V1"]
    assert eq3["E_pct"] == pytest.approx(uniform_611["E_pct"])
    # --weighting does not apply to the gear_spline model: one clear error
    assert main(["fit", "--db", db, "--vehicle", "V1", "--model", "gear_spline", "--weighting", "uniform",
                 "--out", str(tmp_path / "gs.json")]) == 2
    assert "--weighting" in capsys.readouterr().err


def test_command_user_errors_exit_2(tmp_path, capsys):
    assert main(["fit", "--db", str(tmp_path / "none.db"), "--vehicle", "V1", "--out", str(tmp_path / "x")]) == 2
    assert main(["sweep", "--vehicle", "V1", "--grid", "nope", "--db", str(tmp_path / "d.db")]) == 2
    assert (
        main(
            [
                "fit",
                "--db",
                str(tmp_path / "none.db"),
                "--vehicle",
                "V1",
                "--degrees",
                "6,a",
                "--out",
                str(tmp_path / "x"),
            ]
        )
        == 2
    )
    assert "error" in capsys.readouterr().err


def test_grid_is_found_by_category_or_vehicle_preset():
    assert sweep.grid_for("V1").name == "v1"
    assert sweep.grid_for(sweep.load_grid("v2").vehicle).name == "v2"
    with pytest.raises(ConfigError):
        sweep.grid_for("no_such_vehicle")
