"""envs.audit: the load bands of the summary and the launch curves of the audit figure."""

from __future__ import annotations

import numpy as np
import pytest

from envs.accel_limits import LimitsRegistry
from envs.audit import (
    LAUNCH_CASES,
    LOAD_BAND_FRACTIONS,
    AuditPoint,
    Condition,
    launch_curves,
    load_band_key,
    summarize,
)
from envs.categories import CATEGORIES

PAYLOAD_KG = CATEGORIES["V3"].max_load_kg


def _point(load_share: float, rel_error: float, surface: str = "dry_asphalt", v_mps: float = 10.0) -> AuditPoint:
    """A V3 point at ``load_share`` of payload whose bound is off by ``rel_error`` (truth 1 m/s²)."""
    return AuditPoint(Condition("V3", v_mps, 0.0, load_share * PAYLOAD_KG, surface), 1.0, False, 1.0 + rel_error)


def test_load_bands_hold_the_points_within_an_eighth_of_payload_of_their_centre():
    points = [_point(0.10, 0.50), _point(0.125, 0.02), _point(0.30, -0.04), _point(0.375, 0.06),
              _point(0.5, 0.01), _point(0.62, -0.03), _point(0.875, 0.90), _point(1.0, 0.90)]
    bands = summarize(points)["all"]["load_bands"]
    assert set(bands) == {load_band_key(f) for f in LOAD_BAND_FRACTIONS} == {
        "25_pct_payload", "50_pct_payload", "75_pct_payload"}
    quarter, half, three_quarters = (bands[load_band_key(f)] for f in LOAD_BAND_FRACTIONS)
    assert quarter["N"] == 2 and quarter["mean_abs_rel_pct"] == pytest.approx(3.0)  # 0.125 and 0.30
    assert quarter["worst_over"]["over_pct"] == pytest.approx(2.0)
    assert half["N"] == 3 and half["mean_abs_rel_pct"] == pytest.approx(100 * (0.06 + 0.01 + 0.03) / 3)
    assert half["worst_over"]["over_pct"] == pytest.approx(6.0)
    assert three_quarters == {"N": 0}  # 0.875 is the upper edge: half open, in no band


def test_load_bands_are_reported_per_surface_and_for_the_launch_apart():
    points = [_point(0.25, 0.10, "snow"), _point(0.25, 0.02, "dry_asphalt"), _point(0.5, 0.40, "ice", v_mps=1.0)]
    summary = summarize(points)
    assert summary["snow"]["load_bands"]["25_pct_payload"]["mean_abs_rel_pct"] == pytest.approx(10.0)
    assert summary["dry_asphalt"]["load_bands"]["25_pct_payload"]["mean_abs_rel_pct"] == pytest.approx(2.0)
    assert summary["all"]["load_bands"]["25_pct_payload"]["N"] == 2
    assert summary["ice"]["launch"]["mean_abs_rel_pct"] == pytest.approx(40.0)
    assert summary["wet_asphalt"]["load_bands"]["50_pct_payload"] == {"N": 0}


def test_launch_curves_follow_the_physics_of_their_conditions():
    models = ("eq3", "envelope")
    curves = launch_curves("V2", {m: LimitsRegistry(model=m) for m in models})
    assert [c.case for c in curves] == list(LAUNCH_CASES)
    flat_dry, uphill_full, snow = curves
    for c in curves:
        assert c.v_mps[0] == 0.0 and c.v_mps[-1] == pytest.approx(8.0)
        assert set(c.bounds_mps2) == set(models)
        assert all(b.shape == c.v_mps.shape and np.all(np.isfinite(b)) for b in c.bounds_mps2.values())
        assert np.all(np.isfinite(c.truth_mps2)) and np.all(c.truth_mps2 > 0.0)  # V2 reaches 8 m/s in each
    # the same car: a full load uphill accelerates less, and snow's friction caps the launch
    assert np.all(uphill_full.truth_mps2 < flat_dry.truth_mps2)
    assert np.all(snow.truth_mps2 < 0.5 * flat_dry.truth_mps2)
