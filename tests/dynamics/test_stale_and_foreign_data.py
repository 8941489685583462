"""No stale or foreign data (issue 16, item 2): the sweep's resume key holds the vehicle's parameter
hash, fits and Table 1 refuse a database that mixes sets of runs unless one is chosen and say which
runs they use, a foreign SQLite file is refused unchanged, and a damaged database is one line for
every command that opens it."""

from __future__ import annotations

import dataclasses
import json
import shutil
import sqlite3
from contextlib import closing
from pathlib import Path

import fakes
import pytest
import yaml

from agents.cli import main
from dynamics import load_vehicle
from dynamics.sweep import database
from dynamics.sweep import runner as sweep
from dynamics.vehicle.params import parameters_sha256

FAKE_REAL_VEHICLE = ["--simulate", "fakes:simulate_vehicle", "--allow-import", "--workers", "1", "--no-progress"]
FAKE = ["--simulate", "fakes:simulate_speed_up", "--loader", "fakes:load_vehicle", "--allow-import",
        "--workers", "1", "--no-progress"]


def test_parameter_hash_sees_every_value_but_not_the_sources():
    v1 = load_vehicle("V1")
    assert parameters_sha256(v1) == parameters_sha256(load_vehicle("v1_pc_si"))
    heavier = dataclasses.replace(v1, body=dataclasses.replace(v1.body, sprung_mass_kg=v1.body.sprung_mass_kg + 1e-9))
    assert parameters_sha256(heavier) != parameters_sha256(v1)
    assert parameters_sha256(dataclasses.replace(v1, sources={"x": "y"})) == parameters_sha256(v1)


def _grid(tmp_path: Path) -> Path:
    path = tmp_path / "g.yaml"
    path.write_text("name: g\ncategory: V1\nvehicle: v1_pc_si\nblocks:\n"
                    "  - {name: fit, surface: [dry_asphalt], slope_deg: [0, 2, 4], load_kg: [0, payload]}\n")
    return path


def test_a_changed_spec_sheet_of_the_same_name_never_reuses_runs(tmp_path, capsys):
    """The issue's example: a v1_pc_si of 1900 kg swept first, then the real V1."""
    spec = yaml.safe_load((Path(__file__).parents[2] / "configs" / "vehicles" / "v1_pc_si.yaml").read_text())
    spec["body"]["curb_mass_kg"] = 1900
    spec["body"]["payload_max_kg"] = 400
    heavy = tmp_path / "heavy.yaml"
    heavy.write_text(yaml.safe_dump(spec))
    grid, db = _grid(tmp_path), str(tmp_path / "s.db")
    assert main(["sweep", "--vehicle", str(heavy), "--grid", str(grid), "--db", db, *FAKE_REAL_VEHICLE]) == 0
    assert "0 already in" in capsys.readouterr().out
    assert main(["sweep", "--vehicle", "V1", "--grid", str(grid), "--db", db, *FAKE_REAL_VEHICLE]) == 0
    out = capsys.readouterr().out
    assert "0 already in" in out and "6 written" in out
    assert main(["sweep", "--vehicle", "V1", "--grid", str(grid), "--db", db, *FAKE_REAL_VEHICLE]) == 0
    assert "6 already in" in capsys.readouterr().out  # the real V1 still resumes

    fit_out = tmp_path / "v1.json"
    assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "2,1,1", "--folds", "0",
                 "--out", str(fit_out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "mixes 2 sets of runs" in err and "--vehicle-sha256" in err
    assert not fit_out.exists()

    real = parameters_sha256(load_vehicle("V1"))
    assert main(["fit", "--db", db, "--vehicle", "V1", "--degrees", "2,1,1", "--folds", "0",
                 "--vehicle-sha256", real[:12], "--out", str(fit_out)]) == 0
    assert "6 runs" in capsys.readouterr().out
    doc = json.loads(fit_out.read_text())
    assert doc["fit"]["vehicle_sha256"] == real and doc["fit"]["runs"] == 6
    with sqlite3.connect(db) as conn:  # N is the real V1's samples, not the heavy car's
        n_real = conn.execute("SELECT SUM(n_samples) FROM runs WHERE json_extract(params_json, '$.vehicle_sha256')"
                              " = ?", (real,)).fetchone()[0]
    assert doc["errors"]["N"] == n_real

    assert main(["table1", "--db", db, "--no-bounds"]) == 2
    assert "mixes 2 sets of runs" in capsys.readouterr().err
    assert main(["table1", "--db", db, "--no-bounds", "--json", "--vehicle-sha256", real[:8]]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["runs"]["V1"].startswith("V1: 6 runs") and table["rows"][0]["V1"]["N"] == n_real


def test_fit_and_table1_refuse_mixed_model_versions_unless_one_is_chosen(tmp_path, small_grid, capsys):
    db = tmp_path / "m.db"
    grid = sweep.load_grid(str(small_grid))
    kw = dict(simulate=fakes.simulate_speed_up, progress=False, workers=1)
    sweep.run_sweep(grid, db, loader=fakes.load_vehicle, **kw)
    newer = sweep.run_sweep(grid, db, loader=lambda _: fakes.FakeVehicle(model_version="fake-2"), limit=5, **kw)
    assert newer.n_existing == 0 and newer.n_written == 5  # a new model version is new runs
    out = str(tmp_path / "f.json")
    assert main(["fit", "--db", str(db), "--vehicle", "V1", "--degrees", "2,1,1", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "model version fake-1" in err and "model version fake-2" in err and "--model-version" in err
    assert main(["fit", "--db", str(db), "--vehicle", "V1", "--degrees", "2,1,1", "--folds", "2",
                 "--model-version", "fake-1", "--out", out]) == 0
    assert "9 runs" in capsys.readouterr().out  # the dry ones (the fit is of one surface)
    assert main(["fit", "--db", str(db), "--vehicle", "V1", "--degrees", "2,1,1", "--model-version", "fake-9",
                 "--out", out]) == 2
    assert "match the choice" in capsys.readouterr().err
    assert main(["table1", "--db", str(db), "--no-bounds"]) == 2
    capsys.readouterr()
    assert main(["table1", "--db", str(db), "--no-bounds", "--model-version", "fake-2"]) == 0
    assert "V1 uses V1: 5 runs" in capsys.readouterr().out


def _foreign(path: Path) -> Path:
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE contacts (name TEXT, phone TEXT)")
    conn.execute("INSERT INTO contacts VALUES ('a', '1')")
    conn.commit()
    conn.close()
    return path


def _journal_mode(path: Path) -> str:
    with sqlite3.connect(path) as conn:
        return str(conn.execute("PRAGMA journal_mode").fetchone()[0])


@pytest.mark.parametrize("command", ["sweep", "fit", "table1", "export", "plot"])
def test_a_foreign_sqlite_file_is_refused_before_anything_changes(tmp_path, small_grid, capsys, command):
    db = _foreign(tmp_path / "theirs.db")
    before, mode = db.read_bytes(), _journal_mode(db)
    args = {
        "sweep": ["sweep", "--vehicle", "fake_car", "--grid", str(small_grid), *FAKE],
        "fit": ["fit", "--vehicle", "V1", "--out", str(tmp_path / "f.json")],
        "table1": ["table1"],
        "export": ["export", "--out", str(tmp_path / "exp")],
        "plot": ["plot", "--figure", "3", "--out-dir", str(tmp_path / "fig")],
    }[command]
    assert main([*args, "--db", str(db)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a maxaccel database" in err[0]
    assert db.read_bytes() == before and _journal_mode(db) == mode == "delete"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["theirs.db", "small.yaml"])


def test_a_non_sqlite_or_empty_file_is_refused_and_an_empty_one_becomes_a_database(tmp_path, small_grid, capsys):
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not sqlite" * 100)
    assert main(["fit", "--db", str(junk), "--vehicle", "V1", "--out", str(tmp_path / "f.json")]) == 2
    assert "not a SQLite database" in capsys.readouterr().err
    assert junk.read_bytes() == b"not sqlite" * 100
    empty = tmp_path / "empty.db"
    empty.touch()
    assert main(["export", "--db", str(empty), "--out", str(tmp_path)]) == 2
    assert "empty file" in capsys.readouterr().err
    assert main(["sweep", "--vehicle", "fake_car", "--grid", str(small_grid), "--db", str(empty), *FAKE]) == 0
    assert "10 written" in capsys.readouterr().out


@pytest.fixture(scope="module")
def healthy_db(tmp_path_factory) -> Path:
    """A small real database (the fake simulator: 10 runs)."""
    root = tmp_path_factory.mktemp("healthy")
    grid = root / "g.yaml"
    grid.write_text("name: g\ncategory: V1\nvehicle: fake_car\nblocks:\n"
                    "  - {name: fit, surface: [dry_asphalt], slope_deg: [-2, 0, 2, 4, 6], load_kg: [0, payload]}\n")
    db = root / "ok.db"
    sweep.run_sweep(sweep.load_grid(str(grid)), db, simulate=fakes.simulate_speed_up, loader=fakes.load_vehicle,
                    progress=False, workers=1)
    return db


def _sql(statement: str):
    """Damage written through SQLite and checkpointed (the connection closed), as a crash would leave it."""
    def damage(path: Path) -> None:
        with closing(sqlite3.connect(path, isolation_level=None)) as conn:
            conn.execute(statement)
    return damage


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _flip_pages(path: Path) -> None:
    data = bytearray(path.read_bytes())
    for i in range(4096, len(data), 997):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


DAMAGE = {
    "drop samples": _sql("DROP TABLE samples"),
    "drop runs": _sql("DROP TABLE runs"),
    "truncated": _truncate,
    "damaged pages": _flip_pages,
    # valid pages, but values no run of ours writes
    "text acceleration": _sql("UPDATE samples SET a_mps2 = 'x' WHERE k = 0 AND run_id = 1"),
    "infinite speed": _sql("UPDATE samples SET v_mps = 9e999 WHERE k = 1 AND run_id = 1"),
    "lost samples": _sql("DELETE FROM samples WHERE run_id = 2"),
    "broken summary": _sql("UPDATE runs SET summary_json = '{' WHERE run_id = 3"),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_database_is_one_line_for_every_command(tmp_path, healthy_db, damage, capsys):
    db = tmp_path / "d.db"
    shutil.copy(healthy_db, db)
    DAMAGE[damage](db)
    before = db.read_bytes()
    grid = tmp_path / "g.yaml"
    grid.write_text("name: g\ncategory: V1\nvehicle: fake_car\nblocks:\n"
                    "  - {name: fit, surface: [dry_asphalt], slope_deg: [-2, 0, 2, 4, 6], load_kg: [0, payload]}\n")
    commands = [
        ["sweep", "--vehicle", "fake_car", "--grid", str(grid), *FAKE],
        ["fit", "--vehicle", "V1", "--degrees", "2,1,1", "--out", str(tmp_path / "f.json")],
        ["table1", "--no-bounds"],
        ["export", "--out", str(tmp_path / "exp")],
        ["plot", "--figure", "3", "--out-dir", str(tmp_path / "fig")],
    ]
    for args in commands:
        assert main([*args, "--db", str(db)]) == 2, args
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and "damaged" in lines[0], (args, captured.err)
        assert "already in" not in captured.out
        assert db.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.db", "g.yaml"]


def test_the_healthy_database_passes_the_same_checks(tmp_path, healthy_db, capsys):
    db = tmp_path / "ok.db"
    shutil.copy(healthy_db, db)
    assert main(["export", "--db", str(db), "--out", str(tmp_path / "exp")]) == 0
    assert main(["fit", "--db", str(db), "--vehicle", "V1", "--degrees", "2,1,1", "--out",
                 str(tmp_path / "f.json")]) == 0
    conn = database.connect(db, create=False)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    conn.close()
