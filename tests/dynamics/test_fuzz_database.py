"""Fuzzing database damage (issue 16, item 7): a copy of a small real database with random byte
flips, a truncation, a dropped table or values no run of ours writes, given to every command that
opens a database. Each command either succeeds or exits with code 2 and one line; on refusal the
file is byte for byte what it was and nothing else was written.

The fast property runs in ``make test`` (the "fast" hypothesis profile); its ``slow`` twin runs the
"full" profile in ``make test-all``; ``MAXACCEL_FUZZ_EXAMPLES`` sets how many examples that is
(tests/conftest.py)."""

from __future__ import annotations

import io
import shutil
import sqlite3
import tempfile
from contextlib import closing, redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

import fakes
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.cli import main
from dynamics.sweep import runner as sweep

GRID = ("name: g\ncategory: V1\nvehicle: fake_car\nblocks:\n"
        "  - {name: fit, surface: [dry_asphalt], slope_deg: [-2, 0, 2, 4, 6], load_kg: [0, payload]}\n"
        "  - {name: surfaces, surface: [wet_asphalt, snow, ice], slope_deg: [0], load_kg: [0]}\n")
FAKE = ["--simulate", "fakes:simulate_speed_up", "--loader", "fakes:load_vehicle", "--allow-import",
        "--workers", "1", "--no-progress"]


@pytest.fixture(scope="module")
def small_db(tmp_path_factory) -> tuple[Path, Path]:
    """(a small real database of 13 fake runs, its grid file)."""
    root = tmp_path_factory.mktemp("fuzzdb")
    grid = root / "g.yaml"
    grid.write_text(GRID)
    db = root / "small.db"
    sweep.run_sweep(sweep.load_grid(str(grid)), db, simulate=fakes.simulate_speed_up, loader=fakes.load_vehicle,
                    progress=False, workers=1)
    return db, grid


SQL_DAMAGE = [
    "DROP TABLE samples", "DROP TABLE runs", "DROP TABLE meta", "DELETE FROM meta",
    "UPDATE meta SET value = '7'", "UPDATE samples SET a_mps2 = 'x' WHERE k = 2",
    "UPDATE samples SET v_mps = -1 WHERE k = 0", "UPDATE samples SET t_s = 9e999 WHERE k = 3",
    "UPDATE runs SET params_json = '{' WHERE run_id = 2", "UPDATE runs SET vehicle = x'0001' WHERE run_id = 1",
    "DELETE FROM samples WHERE run_id = 3", "INSERT INTO samples VALUES (999, 0, 1.0, 1.0, 1.0, 1, 0)",
    "UPDATE runs SET vehicle = CAST(x'ff' AS TEXT) WHERE run_id = 1", "ALTER TABLE samples DROP COLUMN t_s",
]


@st.composite
def damages(draw: st.DrawFn) -> tuple[str, Any]:
    kind = draw(st.sampled_from(["flip", "flip", "truncate", "sql"]))
    if kind == "flip":
        return kind, draw(st.lists(st.tuples(st.floats(0.0, 1.0, exclude_max=True), st.integers(1, 255)),
                                   min_size=1, max_size=24))
    if kind == "truncate":
        return kind, draw(st.floats(0.0, 1.0, exclude_max=True))
    return kind, draw(st.sampled_from(SQL_DAMAGE))


def _damage(path: Path, damage: tuple[str, Any]) -> None:
    kind, what = damage
    if kind == "sql":
        with closing(sqlite3.connect(path, isolation_level=None)) as conn:
            conn.execute(what)
        return
    data = bytearray(path.read_bytes())
    if kind == "truncate":
        path.write_bytes(bytes(data[: int(what * len(data))]))
        return
    for where, xor in what:
        data[int(where * len(data))] ^= xor
    path.write_bytes(bytes(data))


COMMANDS = {
    "sweep": lambda d, grid: ["sweep", "--vehicle", "fake_car", "--grid", str(grid), *FAKE],
    "fit": lambda d, grid: ["fit", "--vehicle", "V1", "--degrees", "2,1,1", "--folds", "2", "--out",
                            str(d / "out" / "f.json")],
    "table1": lambda d, grid: ["table1", "--no-bounds", "--json"],
    "export": lambda d, grid: ["export", "--out", str(d / "out")],
    "plot": lambda d, grid: ["plot", "--figure", "3", "--out-dir", str(d / "out"), "--no-progress"],
}


def _check(small_db: tuple[Path, Path], damage: tuple[str, Any], command: str) -> None:
    source, grid = small_db
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        db = d / "d.db"
        shutil.copy(source, db)
        _damage(db, damage)
        before = db.read_bytes()
        err, out = io.StringIO(), io.StringIO()
        with redirect_stderr(err), redirect_stdout(out):
            code = main([*COMMANDS[command](d, grid), "--db", str(db)])
        assert code in (0, 2), (code, err.getvalue())
        if code == 2:
            lines = err.getvalue().strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"maxaccel {command}: error: "), err.getvalue()
            assert db.read_bytes() == before
            assert sorted(p.name for p in d.iterdir()) == ["d.db"]


@given(damages(), st.sampled_from(sorted(COMMANDS)))
def test_damaged_databases_give_one_line_or_a_result(small_db, damage, command):
    _check(small_db, damage, command)


@pytest.mark.slow
@settings(parent=settings.get_profile("full"))
@given(damages(), st.sampled_from(sorted(COMMANDS)))
def test_damaged_databases_give_one_line_or_a_result_full(small_db, damage, command):
    _check(small_db, damage, command)


@pytest.mark.parametrize("statement", SQL_DAMAGE)
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_listed_damage_is_refused_by_every_command(small_db, statement, command):
    """Each listed damage breaks the schema or the values, so every command refuses it."""
    source, grid = small_db
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        db = d / "d.db"
        shutil.copy(source, db)
        _damage(db, ("sql", statement))
        before = db.read_bytes()
        err = io.StringIO()
        with redirect_stderr(err), redirect_stdout(io.StringIO()):
            assert main([*COMMANDS[command](d, grid), "--db", str(db)]) == 2
        assert len(err.getvalue().strip().splitlines()) == 1
        assert db.read_bytes() == before and sorted(p.name for p in d.iterdir()) == ["d.db"]
