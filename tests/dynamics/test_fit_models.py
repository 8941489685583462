"""The beyond-the-paper gear_spline model: shift detection, jumps at shifts, the physics terms,
the sanity scores, and its coefficient files through dynamics.limits."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.fit import eq3 as fit
from dynamics.fit import gear_spline as fit_models
from dynamics.limits import FileProvenance, limits_from_dict

SHIFTS_MPS = (12.0, 22.0, 33.0)
M0_KG = 1300.0


def _gear_of(v):
    return 1 + np.searchsorted(np.array(SHIFTS_MPS), v)


def _truth(v, slope_deg, load_kg):
    """A traction characteristic with downward jumps at the shifts, over the mass, minus grade."""
    gear = _gear_of(v)
    force_n = np.choose(gear - 1, [6000 - 40 * v, 4200 - 30 * v, 3000 - 20 * v, 2300 - 15 * v])
    mass = M0_KG + load_kg
    return force_n / mass - 9.81 * np.sin(np.radians(slope_deg)) / (1.0 + 0.02 * gear) - 0.3 * v**2 / mass


def _data():
    cols = {"v_mps": [], "slope_deg": [], "load_kg": [], "run_id": [], "gear": []}
    run = 0
    for slope in np.arange(-6, 11, 2.0):
        for load in (0.0, 200.0, 400.0):
            v = np.arange(3.0, 45.0 if slope < 5 else 30.0, 1.0)  # uphill runs top out earlier
            v = v[np.abs(v[:, None] - np.array(SHIFTS_MPS)).min(axis=1) > 0.6]  # no samples during shifts
            n = v.size
            for key, val in (
                ("v_mps", v),
                ("slope_deg", np.full(n, slope)),
                ("load_kg", np.full(n, load)),
                ("run_id", np.full(n, run)),
                ("gear", _gear_of(v)),
            ):
                cols[key].append(val)
            run += 1
    out = {k: np.concatenate(v) for k, v in cols.items()}
    out["a_mps2"] = _truth(out["v_mps"], out["slope_deg"], out["load_kg"])
    return out


def test_shift_speeds_are_found_from_the_gear_column():
    d = _data()
    np.testing.assert_allclose(fit_models.shift_speeds(d["v_mps"], d["gear"], d["run_id"]), SHIFTS_MPS, atol=0.6)


def test_knot_vector_jumps_at_shifts_and_is_clamped():
    t = fit_models.knot_vector(3.0, 44.0, [12.0, 22.0], 5.0)
    assert (np.diff(t) >= 0).all()
    assert np.sum(t == 12.0) == 4 and np.sum(t == 3.0) == 4 and np.sum(t == 44.0) == 4


def test_gear_spline_beats_eq3_on_a_characteristic_with_shift_jumps():
    d = _data()
    gs = fit_models.fit_gear_spline(d, d["a_mps2"])
    pf = fit.fit_power(d, d["a_mps2"], (6, 1, 1), groups=d["run_id"])
    assert gs.errors.E_pct < 0.5 < 2.0 < pf.errors.E_pct
    assert gs.errors.cv_E_pct < 1.0
    assert gs.m0_kg == pytest.approx(M0_KG, rel=0.35)  # the fitted reference mass is physical


def test_sanity_scores_detect_violations():
    d = _data()
    good = fit_models.physical_sanity(
        lambda x: _truth(np.asarray(x["v_mps"]), np.asarray(x["slope_deg"]), np.asarray(x["load_kg"])), d
    )
    assert good.slope_monotone == 0.0 and good.load_monotone == 0.0 and good.friction_bound == 0.0
    bad = fit_models.physical_sanity(lambda x: 20.0 + 0.1 * np.asarray(x["slope_deg"]) + 0 * np.asarray(x["v_mps"]), d)
    assert bad.slope_monotone == 1.0 and bad.friction_bound == 1.0 and bad.beyond_top_speed == 1.0


def test_gear_spline_file_roundtrip_and_validation():
    d = _data()
    gs = fit_models.fit_gear_spline(d, d["a_mps2"], k_folds=0)
    doc = gs.to_limits_dict(FileProvenance(category="V1", vehicle="toy", model_version="m", source_db_sha256=""))
    lim = limits_from_dict(json.loads(json.dumps(doc)))
    np.testing.assert_allclose(lim.a_max(d["v_mps"], d["slope_deg"], d["load_kg"]), gs.predict(d), atol=1e-12)
    out, flagged = lim.a_max_flagged(np.array([100.0, 20.0]), 0.0, 0.0)
    assert flagged.tolist() == [True, False] and np.isfinite(out).all()
    broken = dict(doc, coefficients=np.asarray(doc["coefficients"])[:, :-1].tolist())
    with pytest.raises(ConfigError):
        limits_from_dict(broken)
    with pytest.raises(ConfigError):
        limits_from_dict({k: v for k, v in doc.items() if k != "spline"})


def test_gear_spline_without_load_axis():
    d = _data()
    keep = d["load_kg"] == 0
    sub = {k: v[keep] for k, v in d.items()}
    gs = fit_models.fit_gear_spline(sub, sub["a_mps2"], use_load=False)
    assert gs.coefficients.shape[0] == 2 and gs.load_domain is None and gs.errors.E_pct < 0.5


def test_thin_gear_segment_without_data_is_merged_and_the_model_stays_bounded():
    d = _data()
    # a spurious extra upshift right after the first: the gear-2 piece holds only v = 13 m/s
    d["gear"] = d["gear"] + (d["v_mps"] >= 14.0).astype(int)
    shifts = fit_models.shift_speeds(d["v_mps"], d["gear"], d["run_id"])
    assert shifts.size == len(SHIFTS_MPS) + 1
    pruned = fit_models.prune_shifts(shifts, d["v_mps"], (float(d["v_mps"].min()), float(d["v_mps"].max())))
    assert pruned.size == len(SHIFTS_MPS)
    gs = fit_models.fit_gear_spline(d, d["a_mps2"], k_folds=0)
    v = np.linspace(*gs.v_domain, 2001)
    dense = gs.predict({"v_mps": v, "slope_deg": np.zeros_like(v), "load_kg": np.zeros_like(v)})
    assert np.abs(dense).max() < 10.0
    assert gs.errors.E_pct < 1.0


def test_prune_shifts_keeps_well_supported_segments():
    v = np.arange(3.0, 45.0, 1.0)
    assert fit_models.prune_shifts(np.array([12.5, 22.5]), v, (3.0, 44.0)).tolist() == [12.5, 22.5]
    assert fit_models.prune_shifts(np.array([12.5, 13.2, 22.5]), v, (3.0, 44.0)).tolist() == [12.5, 22.5]
