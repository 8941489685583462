"""Bounded time and memory, and one line for every user error, on the physics side (issue 16, items
5-6): every resource knob is range-checked, output paths are checked before any run, the hidden
``--simulate/--loader`` flags import only the allow-list without an opt-in, an unreachable Ray
address fails fast, pool workers die with their driver, and a run that breaks the energy balance is
flagged and never stored."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import fakes
import pytest

from agents.cli import main
from dynamics import ConfigError, load_vehicle, simulate_speed_up
from dynamics.sim.integrate import IntegratorOptions
from dynamics.sweep import database
from dynamics.sweep import runner as sweep

REPO = Path(__file__).resolve().parents[2]
FAKE = ["--simulate", "fakes:simulate_speed_up", "--loader", "fakes:load_vehicle", "--allow-import",
        "--no-progress"]


def _one_line_error(capsys, needle: str) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], captured.err
    return captured.out


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["sweep", "--vehicle", "V1", "--workers", "0"], "workers"),
        (["sweep", "--vehicle", "V1", "--workers", "100000"], "workers"),
        (["sweep", "--vehicle", "V1", "--limit", "-1"], "limit"),
        (["sweep", "--vehicle", "V1", "--address", "127.0.0.1:6379"], "--address"),
        (["fit", "--vehicle", "V1", "--folds", "1"], "--folds"),
        (["fit", "--vehicle", "V1", "--folds", "1000"], "--folds"),
        (["fit", "--vehicle", "V1", "--model", "gear_spline", "--degrees", "3,1"], "--degrees"),
        (["fit", "--vehicle", "V1", "--degrees", "20,20,20"], "--degrees"),
        (["export-sumo", "--category", "V1", "--load-kg", "0", "--sigma", "nan"], "--sigma"),
        (["export-sumo", "--category", "V1", "--load-kg", "0", "--sigma", "1.5"], "--sigma"),
        (["export-sumo", "--category", "V1", "--load-kg", "nan"], "load-kg"),
        (["export-sumo", "--category", "V1", "--load-kg", "0", "--decel-mps2", "inf", "--emergency-decel-mps2",
          "inf"], "decel"),
        (["export-sumo", "--category", "V1", "--load-kg", "0", "--slope-bins",
          *[str(x) for x in range(-100, 101)]], "slope-bins"),
        (["export-vissim", "--category", "V1", "--load-kg", "0", "--step-kmh", "1e-9"], "--step-kmh"),
        (["export-vissim", "--category", "V1", "--load-kg", "0", "--step-kmh", "nan"], "--step-kmh"),
        (["export-vissim", "--category", "V1", "--load-kg", "nan"], "--load-kg"),
    ],
)
def test_every_resource_knob_is_range_checked(tmp_path, capsys, args, needle):
    out = ["--out", str(tmp_path / "o.rou.xml")] if args[0].startswith("export") else []
    db = [] if args[0].startswith("export") else ["--db", str(tmp_path / "none.db")]
    if args[0] == "fit":
        out = ["--out", str(tmp_path / "o.json")]
    assert main([*args, *db, *out]) == 2
    _one_line_error(capsys, needle)
    assert list(tmp_path.iterdir()) == []  # refused before anything was written


def test_simulate_refuses_a_duration_or_step_that_is_not_bounded():
    v1 = load_vehicle("V1")
    for kwargs in ({"t_max_s": float("inf")}, {"t_max_s": float("nan")}, {"t_max_s": -1.0}, {"t_max_s": 1e9},
                   {"accel_stop_mps2": float("nan")}, {"top_speed_fraction": 2.0},
                   {"options": IntegratorOptions(dt_s=1e-12)}, {"options": IntegratorOptions(record_dt_s=1e-9)}):
        with pytest.raises(ConfigError):
            simulate_speed_up(v1, **kwargs)


def _under_a_file(tmp_path: Path) -> Path:
    regular = tmp_path / "regular"
    regular.write_text("x")
    return regular


@pytest.mark.parametrize("where", ["under a file", "under /proc", "a folder"])
@pytest.mark.parametrize(
    ("command", "flag", "name"),
    [
        (["simulate", "--vehicle", "V1"], "--out", "s.csv"),
        (["simulate", "--vehicle", "V1"], "--plot", "s.png"),
        (["sweep", "--vehicle", "V1"], "--db", "s.db"),
        (["fit", "--db", "DB", "--vehicle", "V1"], "--out", "f.json"),
        (["table1", "--db", "DB"], "--plot", "t.png"),
        (["plot", "--figure", "2"], "--out-dir", "figs"),
        (["export", "--db", "DB"], "--out", "exp"),
        (["export-sumo", "--category", "V1", "--load-kg", "0"], "--out", "s.rou.xml"),
        (["export-vissim", "--category", "V1", "--load-kg", "0"], "--out", "v.csv"),
    ],
)
def test_output_paths_are_checked_before_the_run(tmp_path, capsys, command, flag, name, where):
    db = str(REPO / "tests" / "dynamics" / "no.db")
    command = [db if c == "DB" else c for c in command]
    if where == "under a file":
        target = _under_a_file(tmp_path) / name
    elif where == "under /proc":
        target = Path("/proc") / name
    else:
        target = tmp_path / "folder.rou.xml"
        target.mkdir()
        if flag == "--out-dir" or command[0] == "export":  # a folder is right here; a regular file is not
            target = _under_a_file(tmp_path)
    started = time.perf_counter()
    assert main([*command, flag, str(target)]) == 2
    out = _one_line_error(capsys, f"{flag.lstrip('-')}: ")
    assert out == ""  # nothing ran: simulate prints its table only after the runs
    assert time.perf_counter() - started < 10


def test_simulate_writes_one_csv_per_vehicle_of_a_folder_as_before(tmp_path):
    folder = tmp_path / "cars"
    folder.mkdir()
    for preset in ("v1_pc_si", "v2_pc_ci"):
        (folder / f"{preset}.yaml").write_text((REPO / "configs" / "vehicles" / f"{preset}.yaml").read_text())
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "simulate", "--vehicle", str(folder), "--json",
                           "--out", str(tmp_path / "s.csv")], capture_output=True, text=True, cwd=REPO, check=True)
    names = [json.loads(line)["vehicle"] for line in proc.stdout.splitlines()]
    assert names == ["v1_pc_si", "v2_pc_ci"]
    assert {p.name for p in tmp_path.iterdir()} == {"cars", "s_v1_pc_si.csv", "s_v2_pc_ci.csv"}


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (b"name: v\ncategory: passenger_car\n\xff\xfe\n", "not UTF-8"),
        (b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n", "nested deeper"),
        (b"name: a\nname: b\n", "duplicate key"),
        (b"!!python/object/apply:os.system ['true']\n", "invalid YAML"),
    ],
)
@pytest.mark.parametrize("command", ["simulate", "sweep"])
def test_non_utf8_deep_duplicate_or_tagged_input_files_are_one_line(tmp_path, capsys, content, needle, command):
    path = tmp_path / "in.yaml"
    path.write_bytes(content)
    args = (["simulate", "--vehicle", str(path)] if command == "simulate"
            else ["sweep", "--vehicle", "V1", "--grid", str(path), "--db", str(tmp_path / "d.db")])
    assert main(args) == 2
    _one_line_error(capsys, needle)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.yaml"]


@pytest.mark.parametrize(
    "content",
    [b"<net><edge id='a'><lane shape='0,0 1", b"\xff\xfe<net/>", b"<net>" + b"<a>" * 100_000,
     b"<net><edge id='a'><lane shape='0,0 x,1'/></edge></net>",
     b"<net><edge id='a'><lane shape='0,0,0,0'/></edge></net>"],
)
def test_a_broken_sumo_network_is_one_line_and_nothing_is_written(tmp_path, capsys, content):
    net = tmp_path / "bad.net.xml"
    net.write_bytes(content)
    out = tmp_path / "o.rou.xml"
    assert main(["export-sumo", "--category", "V1", "--load-kg", "0", "--net", str(net), "--out", str(out)]) == 2
    _one_line_error(capsys, "net: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.net.xml"]


def test_hidden_flags_import_only_the_allow_list_without_the_opt_in(tmp_path, small_grid, capsys, monkeypatch):
    marker = tmp_path / "imported"
    (tmp_path / "probe_module.py").write_text(
        f"from pathlib import Path\nPath({str(marker)!r}).touch()\nfrom fakes import simulate_speed_up, load_vehicle\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    args = ["sweep", "--vehicle", "fake_car", "--grid", str(small_grid), "--db", str(tmp_path / "d.db"),
            "--workers", "1", "--no-progress", "--simulate", "probe_module:simulate_speed_up",
            "--loader", "probe_module:load_vehicle"]
    assert main(args) == 2
    _one_line_error(capsys, "--allow-import")
    assert not marker.exists() and "probe_module" not in sys.modules
    assert main([*args, "--allow-import"]) == 0
    assert marker.exists() and "10 written" in capsys.readouterr().out
    with pytest.raises(ConfigError, match="not a function"):
        sweep.resolve_callable("fakes:MU", allow_import=True)
    assert sweep.resolve_callable("dynamics:load_vehicle") is load_vehicle


@pytest.mark.ray
def test_an_unreachable_ray_address_fails_within_30_s_with_one_line(tmp_path):
    pytest.importorskip("ray")
    db = tmp_path / "r.db"
    started = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "sweep", "--vehicle", "V1", "--backend", "ray",
                           "--address", "127.0.0.1:1", "--db", str(db)], capture_output=True, text=True, cwd=REPO,
                          timeout=60)
    assert time.perf_counter() - started < 30
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot reach a Ray cluster at '127.0.0.1:1'" in lines[0]
    assert not db.exists()  # refused before the database was created


def test_a_deadline_bounds_a_call_that_never_returns():
    from dynamics.sweep import lifetime

    started = time.perf_counter()
    with pytest.raises(ConfigError, match="did not answer within 0.2 s"):
        lifetime.call_with_deadline(lambda: time.sleep(30), 0.2, "the test cluster")
    assert time.perf_counter() - started < 5
    def fails() -> None:
        raise RuntimeError("boom")

    with pytest.raises(ConfigError, match="the test cluster: boom"):
        lifetime.call_with_deadline(fails, 5, "the test cluster")
    assert lifetime.call_with_deadline(lambda: 42, 5, "x") == 42


def _children(pid: int) -> set[int]:
    kids: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        kids |= {int(k) for k in text}
    return kids


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "\nState:\tZ" not in status  # a zombie has ended; only its parent (gone) would reap it


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc")
def test_pool_workers_end_with_their_driver_after_kill_9(tmp_path, small_grid):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(Path(__file__).parent), env.get("PYTHONPATH", "")])
    env["FAKE_SIM_SLEEP_S"] = "2"
    proc = subprocess.Popen([sys.executable, "-m", "agents.cli", "sweep", "--vehicle", "fake_car", "--grid",
                             str(small_grid), "--db", str(tmp_path / "k.db"), "--workers", "2", *FAKE],
                            cwd=REPO, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        workers: set[int] = set()
        while len(workers) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
            workers = {w for w in _children(proc.pid) if _alive(w)}
        assert len(workers) >= 2, "the pool never started"
        os.kill(proc.pid, signal.SIGKILL)  # the driver only: it cannot stop its workers
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "pool workers outlived their driver"
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc")
def test_the_fallback_watchdog_ends_a_process_whose_parent_is_gone(tmp_path):
    """Where prctl is missing a thread polls the parent: a grandchild watching its parent ends once
    that parent has exited."""
    pid_file = tmp_path / "watcher.pid"
    code = (f"import os, sys, time; sys.path.insert(0, {str(REPO)!r})\n"
            "from dynamics.sweep import lifetime\n"
            "parent = os.getpid()\n"
            "pid = os.fork()\n"
            "if pid == 0:\n"
            "    lifetime.watch_parent(parent, period_s=0.05)\n"
            f"open({str(pid_file)!r}, 'w').write(str(pid))\n"
            "time.sleep(0.5)\n")
    subprocess.run([sys.executable, "-c", code], timeout=60, check=True)
    watcher = int(pid_file.read_text())
    deadline = time.monotonic() + 10
    while _alive(watcher) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(watcher)


def test_a_run_that_breaks_the_energy_balance_is_flagged_and_not_stored(tmp_path, small_grid):
    summary = simulate_speed_up(load_vehicle("V1"), slope_deg=2.0).summary
    assert summary["energy_residual_ok"] is True and abs(summary["energy_residual_rel"]) < 1e-5
    db = tmp_path / "e.db"
    rep = sweep.run_sweep(sweep.load_grid(str(small_grid)), db, simulate=fakes.simulate_unphysical,
                          loader=fakes.load_vehicle, progress=False, workers=1)
    assert rep.n_failed == 3 and rep.n_written == 7  # the three uphill (+6°) points
    assert all("energy residual 0.2" in f for f in rep.failures)
    conn = database.connect(db, create=False)
    assert conn.execute("SELECT COUNT(*) FROM runs WHERE slope_deg > 0").fetchone()[0] == 0
