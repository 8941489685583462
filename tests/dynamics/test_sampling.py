"""The sampling rule of dynamics.sim.sampling: grid speeds, launch and shift exclusion, interpolation."""

from __future__ import annotations

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.sim.sampling import SamplingRule, sample_series


def _ramp(a_of_v, t_end=20.0, dt=0.01, shift=None):
    t = np.arange(0.0, t_end, dt)
    v = 0.5 * t * 2.0  # v = t m/s (a = 1 m/s² kinematics; the 'a' column is set independently)
    a = a_of_v(v)
    s = np.zeros(t.size, dtype=bool) if shift is None else shift(t)
    return {
        "t_s": t,
        "v_mps": v,
        "a_mps2": a,
        "gear": (1 + (v > 10)).astype(int),
        "shift_in_progress": s,
        "traction_limited": v < 5,
    }


def test_samples_on_fixed_speed_grid_with_linear_interpolation():
    series = _ramp(lambda v: 3.0 - 0.1 * v)
    s = sample_series(series, SamplingRule(v_step_mps=2.0, v_launch_mps=0.0, shift_settle_s=0.0))
    assert np.allclose(s.v_mps, np.arange(2.0, 20.0, 2.0))
    assert np.allclose(s.a_mps2, 3.0 - 0.1 * s.v_mps)
    assert np.allclose(s.t_s, s.v_mps)  # v = t
    assert s.traction_limited[0] and not s.traction_limited[-1]


def test_launch_transient_is_excluded():
    s = sample_series(_ramp(lambda v: np.ones_like(v)), SamplingRule(v_launch_mps=5.5, shift_settle_s=0.0))
    assert s.v_mps.min() >= 5.5
    assert s.v_mps[0] == 6.0


def test_no_sample_during_a_shift_or_its_settling_time():
    # shift from t = 10.0 to 10.5 s, i.e. v in [10, 10.5]; settle 0.8 s => invalid up to v = 11.3
    series = _ramp(lambda v: np.where(v < 10, 2.0, 1.0), shift=lambda t: (t >= 10.0) & (t < 10.5))
    s = sample_series(series, SamplingRule(v_step_mps=1.0, v_launch_mps=0.0, shift_settle_s=0.8))
    assert 10.0 not in s.v_mps and 11.0 not in s.v_mps
    assert 9.0 in s.v_mps and 12.0 in s.v_mps
    assert s.n_skipped_shift == 2
    # the sample after the shift carries the new gear's acceleration, never a blend across it
    assert s.a_mps2[s.v_mps == 12.0][0] == pytest.approx(1.0)
    assert s.gear[s.v_mps == 12.0][0] == 2


def test_only_first_upward_crossing_counts_and_top_speed_stops_sampling():
    t = np.linspace(0, 10, 1001)
    v = np.concatenate([np.linspace(0, 8, 500), np.linspace(8, 6, 100), np.linspace(6, 9, 401)])
    a = np.concatenate([np.full(500, 2.0), np.full(100, -1.0), np.full(401, 0.5)])
    s = sample_series({"t_s": t, "v_mps": v, "a_mps2": a}, SamplingRule(v_launch_mps=0.0, shift_settle_s=0.0))
    assert np.allclose(s.v_mps, np.arange(1.0, 10.0))
    assert np.allclose(s.a_mps2[:8], 2.0)  # 6, 7, 8 m/s from the first pass, not the second
    assert s.v_mps.max() <= v.max()


def test_non_positive_accelerations_are_dropped():
    s = sample_series(_ramp(lambda v: 1.0 - 0.1 * v), SamplingRule(v_launch_mps=0.0, shift_settle_s=0.0))
    assert (s.a_mps2 > 0).all() and s.v_mps.max() == 9.0


def test_bad_rule_and_bad_series_raise_config_error():
    with pytest.raises(ConfigError):
        SamplingRule(v_step_mps=0.0)
    with pytest.raises(ConfigError):
        SamplingRule.from_dict({"v_stepp_mps": 1.0})
    with pytest.raises(ConfigError):
        sample_series({"t_s": np.zeros(3), "v_mps": np.zeros(3)})
