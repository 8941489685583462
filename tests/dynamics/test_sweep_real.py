"""A tiny sweep with the REAL simulator (slow: compiles the integrator): samples are physical and
the database records the simulator's model version per category."""

from __future__ import annotations

import numpy as np
import pytest

from dynamics.sweep import database
from dynamics.sweep import runner as sweep

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("preset,category", [("v1_pc_si", "V1"), ("v3_tractor_semitrailer", "V3")])
def test_real_sweep_samples_are_physical(tmp_path, preset, category):
    dynamics = pytest.importorskip("dynamics")
    if not hasattr(dynamics, "simulate_speed_up"):
        pytest.skip("simulator not available")
    grid = tmp_path / "g.yaml"
    grid.write_text(
        f"category: {category}\nvehicle: {preset}\nblocks:\n"
        "  - {name: fit, surface: [dry_asphalt], slope_deg: [0, 4], load_kg: [0]}\n"
    )
    db = tmp_path / "real.db"
    rep = sweep.run_sweep(sweep.load_grid(str(grid)), db, workers=1, progress=False)
    assert rep.n_written == 2 and rep.n_failed == 0, rep.failures
    conn = database.connect(db, create=False)
    cols = database.query_samples(conn)
    flat, up = cols["slope_deg"] == 0, cols["slope_deg"] == 4
    assert flat.sum() > 10 and up.sum() > 5
    assert (cols["a_mps2"] > 0).all() and (cols["a_mps2"] < 1.2 * 9.81).all()
    assert cols["v_mps"][up].max() < cols["v_mps"][flat].max()  # uphill tops out earlier
    both = np.intersect1d(cols["v_mps"][flat], cols["v_mps"][up])
    a_flat = dict(zip(cols["v_mps"][flat], cols["a_mps2"][flat], strict=True))
    a_up = dict(zip(cols["v_mps"][up], cols["a_mps2"][up], strict=True))
    assert np.mean([a_up[v] < a_flat[v] for v in both]) > 0.9  # uphill lowers the acceleration
    versions = {r["model_version"] for r in database.query_runs(conn)}
    assert versions == {sweep.model_version_of(dynamics.load_vehicle(preset))}
