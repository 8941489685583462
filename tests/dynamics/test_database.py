"""The SQLite database: schema, one transaction per run, idempotent reruns, and a REAL kill -9 of a
running sweep followed by a resume without duplicates."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.sim.sampling import SampleSet
from dynamics.sweep import database

REPO = Path(__file__).resolve().parents[2]


def _samples(n: int) -> SampleSet:
    v = np.arange(1.0, n + 1.0)
    return SampleSet(v, 3.0 / v, v / 2, np.ones(n, dtype=np.int64), np.zeros(n, dtype=bool))


def _record(slope: float, **kw) -> database.RunRecord:
    params = {"slope_deg": slope, "load_kg": 0.0, "surface": "dry_asphalt", "integrator": "rk4"}
    base = dict(
        vehicle="car",
        category="V1",
        params=params,
        integrator="rk4",
        model_version="m1",
        code_version="c1",
        wall_s=0.5,
        summary={"v_max_kmh": np.float64(200.0)},
    )
    base.update(kw)
    return database.RunRecord(**base)


def test_schema_wal_mode_and_roundtrip(tmp_path):
    conn = database.connect(tmp_path / "a.db")
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    run_id = database.write_run(conn, _record(2.0), _samples(5))
    assert run_id is not None
    cols = database.query_samples(conn, category="V1")
    assert cols["a_mps2"].size == 5 and np.allclose(cols["slope_deg"], 2.0)
    runs = database.query_runs(conn)
    assert runs[0]["code_version"] == "c1" and runs[0]["n_samples"] == 5 and runs[0]["wall_s"] == 0.5


def test_rerun_with_same_key_is_ignored_but_new_model_version_is_a_new_run(tmp_path):
    conn = database.connect(tmp_path / "a.db")
    assert database.write_run(conn, _record(2.0), _samples(5)) is not None
    assert database.write_run(conn, _record(2.0), _samples(7)) is None
    assert database.write_run(conn, _record(2.0, model_version="m2"), _samples(7)) is not None
    assert conn.execute("SELECT COUNT(*) FROM samples").fetchone()[0] == 12
    assert database.count_duplicates(conn) == 0
    assert database.finished_keys(conn, "car", "m1") == {_record(2.0).params_sha256}


def test_a_failing_write_leaves_nothing_behind(tmp_path):
    conn = database.connect(tmp_path / "a.db")
    bad = SampleSet(
        np.array([1.0, np.nan]), np.array([1.0, 1.0]), np.zeros(2), np.zeros(2, dtype=np.int64), np.zeros(2, dtype=bool)
    )
    with pytest.raises(sqlite3.IntegrityError):  # NOT NULL v_mps: NaN is stored as NULL
        database.write_run(conn, _record(1.0), bad)
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 0
    assert conn.execute("SELECT COUNT(*) FROM samples").fetchone()[0] == 0


def test_content_hash_is_stable_and_sensitive(tmp_path):
    c1, c2 = database.connect(tmp_path / "a.db"), database.connect(tmp_path / "b.db")
    for slope in (1.0, 2.0):
        database.write_run(c1, _record(slope), _samples(3))
    for slope in (2.0, 1.0):  # other insertion order, same content
        database.write_run(c2, _record(slope), _samples(3))
    assert database.content_sha256(c1) == database.content_sha256(c2)
    database.write_run(c2, _record(3.0), _samples(3))
    assert database.content_sha256(c1) != database.content_sha256(c2)


def test_missing_or_foreign_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError):
        database.connect(tmp_path / "none.db", create=False)
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not sqlite at all" * 100)
    with pytest.raises(ConfigError):
        database.connect(junk)


def _sweep_cmd(db: Path, grid: Path, workers: int) -> list[str]:
    return [
        sys.executable,
        "-m",
        "agents.cli",
        "sweep",
        "--vehicle",
        "fake_car",
        "--grid",
        str(grid),
        "--db",
        str(db),
        "--workers",
        str(workers),
        "--no-progress",
        "--simulate",
        "fakes:simulate_speed_up",
        "--loader",
        "fakes:load_vehicle",
        "--allow-import",
    ]


def _env(sleep_s: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(Path(__file__).parent), env.get("PYTHONPATH", "")])
    env["FAKE_SIM_SLEEP_S"] = sleep_s
    return env


def _n_runs(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db, timeout=5) as conn:
            return int(conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
    except sqlite3.OperationalError:
        return 0


@pytest.mark.parametrize("workers", [1, 2])
def test_kill_9_mid_sweep_then_resume_loses_no_finished_run_and_adds_no_duplicate(tmp_path, workers):
    grid = tmp_path / "kill.yaml"
    grid.write_text(
        "name: kill\ncategory: V1\nvehicle: fake_car\nblocks:\n"
        "  - {name: fit, surface: [dry_asphalt], slope_deg: {start: -6, stop: 8, step: 1}, load_kg: [0, 250]}\n"
    )  # 30 grid points
    db = tmp_path / "kill.db"
    proc = subprocess.Popen(
        _sweep_cmd(db, grid, workers),
        cwd=REPO,
        env=_env("0.15"),
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while _n_runs(db) < 4 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, "sweep finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its pool workers, no cleanup
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    n_before = _n_runs(db)
    assert 4 <= n_before < 30
    with sqlite3.connect(db) as conn:  # every committed run is complete
        for run_id, n_samples in conn.execute("SELECT run_id, n_samples FROM runs"):
            assert conn.execute("SELECT COUNT(*) FROM samples WHERE run_id=?", (run_id,)).fetchone()[0] == n_samples
        keys_before = {r[0] for r in conn.execute("SELECT params_sha256 FROM runs")}

    out = subprocess.run(
        _sweep_cmd(db, grid, workers), cwd=REPO, env=_env("0"), capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert f"{n_before} already in" in out.stdout
    conn = database.connect(db, create=False)
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 30
    assert database.count_duplicates(conn) == 0
    assert keys_before <= {r[0] for r in conn.execute("SELECT params_sha256 FROM runs")}
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def test_three_concurrent_sweeps_creating_one_database_lose_nothing_and_duplicate_nothing(tmp_path):
    grid = tmp_path / "c.yaml"
    grid.write_text(
        "name: c\ncategory: V1\nvehicle: fake_car\nblocks:\n"
        "  - {name: fit, surface: [dry_asphalt], slope_deg: {start: -6, stop: 8, step: 1}, load_kg: [0, 250]}\n"
    )
    db = tmp_path / "new" / "c.db"  # none of them finds a database: all three race to create it
    procs = [subprocess.Popen(_sweep_cmd(db, grid, 1), cwd=REPO, env=_env("0.02"), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], [o[1] for o in outs]
    conn = database.connect(db, create=False)
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 30
    assert database.count_duplicates(conn) == 0
