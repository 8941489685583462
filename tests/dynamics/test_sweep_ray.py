"""The Ray backend against a real local Ray instance on loopback: workers simulate, the driver
writes the database. Skips cleanly where ray is not installed."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

import fakes  # noqa: E402

from dynamics.sweep import database  # noqa: E402
from dynamics.sweep import runner as sweep  # noqa: E402

pytestmark = pytest.mark.ray
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def local_ray():
    pythonpath = os.pathsep.join([str(REPO), str(Path(__file__).parent)])
    ray.init(
        num_cpus=1,
        include_dashboard=False,
        log_to_driver=False,
        _node_ip_address="127.0.0.1",
        runtime_env={"env_vars": {"PYTHONPATH": pythonpath}},
    )
    yield
    ray.shutdown()


def test_ray_sweep_matches_local_sweep_and_resumes(tmp_path, small_grid, local_ray):
    grid = sweep.load_grid(str(small_grid))
    kw = dict(simulate=fakes.simulate_speed_up, loader=fakes.load_vehicle, progress=False)
    ray_db, local_db = tmp_path / "ray.db", tmp_path / "local.db"
    first = sweep.run_sweep(grid, ray_db, backend="ray", limit=3, **kw)
    assert first.n_written == 3
    rest = sweep.run_sweep(grid, ray_db, backend="ray", **kw)
    assert rest.n_written == 7 and rest.n_existing == 3 and rest.n_failed == 0
    sweep.run_sweep(grid, local_db, workers=1, **kw)
    c_ray, c_local = database.connect(ray_db, create=False), database.connect(local_db, create=False)
    assert database.count_duplicates(c_ray) == 0
    assert database.content_sha256(c_ray) == database.content_sha256(c_local)  # same samples either way
