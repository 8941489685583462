"""The fast scalar a_max evaluator equals dynamics.limits; lazy loading and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dynamics.limits as dl
from dynamics.errors import ConfigError
from envs.accel_limits import LimitsRegistry, ScalarAmax, grade_pct_to_slope_deg, slope_deg_to_grade_pct


def test_grade_pct_to_slope_deg_is_atan():
    assert grade_pct_to_slope_deg(0.0) == 0.0
    assert grade_pct_to_slope_deg(100.0) == pytest.approx(45.0)
    assert grade_pct_to_slope_deg(4.0) == pytest.approx(math.degrees(math.atan(0.04)))
    assert slope_deg_to_grade_pct(grade_pct_to_slope_deg(-7.5)) == pytest.approx(-7.5)


@pytest.mark.parametrize("category", ["V1", "V2", "V3"])
def test_scalar_amax_equals_vectorized_library_including_clamping(limits_files, category):
    lim = dl.load_limits(limits_files[category])
    rng = np.random.default_rng(1)
    l_hi = lim.domain("load_kg")[1]
    for load in (0.0, 0.37 * l_hi, l_hi):
        ev = ScalarAmax(lim, load)
        v = rng.uniform(-5, 50, 200)  # also outside the fitted speed domain: clamped
        s = rng.uniform(-8, 12, 200)  # also outside the slope domain: clamped
        expected = lim.a_max(v, s, load)
        got = np.array([ev(float(a), float(b)) for a, b in zip(v, s, strict=True)])
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_scalar_amax_handles_permuted_and_missing_axes(limits_files):
    data = dl.load_limits(limits_files["V1"])
    # a 2-axis file (slope, v) without load axis, in permuted order
    coef = data.coefficients[:, :, 0].T.copy()
    perm = dl.AccelerationLimits("X", (data.variables[1], data.variables[0]), (1, 6), coef, {})
    ev = ScalarAmax(perm, 123.0)
    for v, s in ((0.0, 0.0), (12.3, 4.5), (39.0, -6.0)):
        assert ev(v, s) == pytest.approx(float(perm.a_max(v, s, 123.0)), abs=1e-12)


def test_registry_loads_given_files_at_once_packaged_ones_lazily_and_caches(limits_files):
    reg = LimitsRegistry({"V3": limits_files["V3"]})
    assert list(reg._limits) == ["V3"]
    a = reg.limits("V3")
    assert reg.limits("V3") is a
    assert reg.evaluator("V3", 100.0) is reg.evaluator("V3", 100.0)
    packaged = LimitsRegistry({})
    assert packaged._limits == {}
    packaged.limits("V2")
    assert list(packaged._limits) == ["V2"]


def test_registry_missing_packaged_file_gives_config_error(monkeypatch):
    monkeypatch.setitem(dl.PACKAGED_FILES, "V1", "definitely_missing_limits_v1.json")
    with pytest.raises(ConfigError, match="limits_files"):
        LimitsRegistry({}).limits("V1")


def test_registry_rejects_missing_override_file(tmp_path):
    with pytest.raises(ConfigError, match="no such coefficient file"):
        LimitsRegistry({"V1": str(tmp_path / "nope.json")})
