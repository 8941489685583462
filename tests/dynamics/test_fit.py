"""Eq. 3 fit and Eq. 4 error: known polynomials are recovered, E is exactly the paper's formula,
near-zero samples are counted, CV detects overfitting, and the coefficient file round-trips
through dynamics.limits."""

from __future__ import annotations

import itertools
import json
import time

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.fit import eq3 as fit
from dynamics.limits import FileProvenance, limits_from_dict


def _data(n=3000, seed=0):
    rng = np.random.default_rng(seed)
    return {"v_mps": rng.uniform(2, 50, n), "slope_deg": rng.uniform(-6, 10, n), "load_kg": rng.uniform(0, 500, n)}


def _poly(alpha, x):
    """Eq. 3 in *unscaled* variables: sum alpha[i,j,k] v^i s^j m^k."""
    out = np.zeros_like(x["v_mps"])
    for i, j, k in itertools.product(*(range(d) for d in alpha.shape)):
        out += alpha[i, j, k] * x["v_mps"] ** i * x["slope_deg"] ** j * x["load_kg"] ** k
    return out


def test_recovers_a_known_eq3_polynomial_exactly():
    rng = np.random.default_rng(3)
    alpha = rng.normal(size=(7, 2, 2)) / np.array([1, 50, 50**2, 50**3, 50**4, 50**5, 50**6])[:, None, None]
    alpha[:, 1, :] /= 10
    alpha[:, :, 1] /= 500
    x = _data()
    a = _poly(alpha, x) + 5.0
    f = fit.fit_power(x, a, (6, 1, 1))
    assert f.coefficients.shape == (7, 2, 2)
    assert f.errors.rmse_mps2 < 1e-9 and f.errors.max_abs_mps2 < 1e-8
    x_new = _data(500, seed=9)
    assert np.allclose(f.predict(x_new), _poly(alpha, x_new) + 5.0, atol=1e-8)


def test_lower_degree_cannot_fit_a_higher_degree_polynomial():
    x = _data()
    a = 2.0 + (x["v_mps"] / 25.0) ** 6
    assert fit.fit_power(x, a, (6, 1, 1)).errors.rmse_mps2 < 1e-9
    assert fit.fit_power(x, a, (4, 1, 1)).errors.rmse_mps2 > 1e-3


def test_E_is_eq4_mean_relative_error_in_percent():
    a_true = np.array([1.0, 2.0, 4.0, 0.5])
    a_fit = np.array([1.1, 1.8, 4.0, 0.5])
    e, n_out = fit.approximation_error_pct(a_fit, a_true, a_eps_mps2=0.0)
    assert e == pytest.approx((0.1 + 0.1 + 0 + 0) / 4 * 100)
    assert n_out == 0


def test_near_zero_samples_are_excluded_from_E_and_counted():
    a_true = np.array([1.0, 2.0, 0.01, -0.02])
    a_fit = np.array([1.1, 2.0, 0.5, 0.5])
    e, n_out = fit.approximation_error_pct(a_fit, a_true, a_eps_mps2=0.05)
    assert n_out == 2
    assert e == pytest.approx(5.0)
    e_all, _ = fit.approximation_error_pct(a_fit, a_true, a_eps_mps2=0.0)
    assert e_all > 1000  # why the treatment exists


def test_fit_reports_near_zero_count_rmse_and_max_error():
    x = _data(1000)
    a = 1.0 - x["v_mps"] / 50.0  # crosses zero near v = 50
    f = fit.fit_power(x, a, (1, 0, 0))
    n_small = int(np.sum(np.abs(a) < fit.A_EPS_MPS2))
    assert n_small > 0 and f.errors.n_near_zero == n_small
    assert f.errors.N == 1000 and f.errors.E_pct < 1e-6 and f.errors.rmse_mps2 < 1e-12


def test_cross_validated_E_exposes_overfitting_and_matches_for_a_true_model():
    rng = np.random.default_rng(5)
    x = {"v_mps": np.repeat(np.linspace(2, 40, 12), 2), "slope_deg": np.zeros(24), "load_kg": np.zeros(24)}
    a = 3.0 - 0.05 * x["v_mps"] + rng.normal(0, 0.05, 24)
    groups = np.arange(24) // 2
    simple = fit.fit_power(x, a, (1,), ("v_mps",), groups=groups, k_folds=6)
    wiggly = fit.fit_power(x, a, (10,), ("v_mps",), groups=groups, k_folds=6)
    assert wiggly.errors.E_pct < simple.errors.E_pct  # more freedom always fits the training data better
    assert wiggly.errors.cv_E_pct > simple.errors.cv_E_pct  # ...but generalizes worse
    assert simple.errors.cv_E_pct < 2 * simple.errors.E_pct + 1.0


def test_group_folds_never_split_a_group():
    groups = np.repeat(np.arange(20), 7)
    folds = fit.fold_ids(groups.size, 5, groups)
    for g in range(20):
        assert np.unique(folds[groups == g]).size == 1
    assert set(folds.tolist()) == set(range(5))


def test_coefficient_file_roundtrip_equals_predict_and_clamps():
    x = _data(2000)
    a = 3.0 - 0.04 * x["v_mps"] - 0.17 * x["slope_deg"] - 1e-3 * x["load_kg"] + 1e-4 * x["v_mps"] ** 3 / 50
    f = fit.fit_power(x, a, (6, 1, 1))
    doc = f.to_limits_dict(
        FileProvenance(
            category="V1",
            vehicle="car",
            model_version="m1",
            source_db_sha256="0" * 64,
            code_version="c",
            created_utc="2026-01-01T00:00:00+00:00",
        )
    )
    lim = limits_from_dict(json.loads(json.dumps(doc)))
    x_new = _data(300, seed=4)
    assert np.allclose(lim.a_max(x_new["v_mps"], x_new["slope_deg"], x_new["load_kg"]), f.predict(x_new))
    lo, hi = lim.domain("v_mps")
    out, flagged = lim.a_max_flagged(np.array([hi + 10, (lo + hi) / 2]), 2.0, 250.0)
    assert flagged.tolist() == [True, False]
    assert out[0] == pytest.approx(float(lim.a_max(hi, 2.0, 250.0)))
    assert doc["errors"]["N"] == 2000 and doc["variables"][0]["unit"] == "m/s"


def test_one_fit_takes_less_than_a_second():
    x = _data(3300)
    a = 3.0 - 0.04 * x["v_mps"] + np.sin(x["v_mps"] / 5)
    t0 = time.perf_counter()
    fit.fit_power(x, a, (8, 2, 2), groups=np.arange(3300) // 40)
    assert time.perf_counter() - t0 < 1.0


def test_bad_degrees_are_config_errors():
    for text in ("6,x,1", "", "-1", "30"):
        with pytest.raises(ConfigError):
            fit.parse_degrees(text)
    assert fit.parse_degrees("6,1,1") == (6, 1, 1)
    with pytest.raises(ConfigError):
        fit.fit_power(_data(10), np.ones(10), (6, 1, 1))  # fewer samples than coefficients
    with pytest.raises(ConfigError):
        fit.fit_power(_data(100), np.ones(100), (2, 1))  # degrees do not match variables


def _sawtooth_data(n=2000, seed=4):
    """A curve a polynomial cannot follow exactly, spanning 0.1…5 m/s² (like a(v) with shifts)."""
    x = _data(n, seed)
    v = x["v_mps"]
    a = 0.1 + 4.9 * np.exp(-v / 15.0) * (1.0 - 0.25 * ((v % 12.0) / 12.0)) - 0.01 * x["slope_deg"] + 0.0
    return x, np.maximum(a, 0.1)


def test_each_weighting_minimizes_its_own_objective():
    x, a = _sawtooth_data()
    rel = fit.fit_power(x, a, (6, 1, 1), weighting="relative", k_folds=0)
    uni = fit.fit_power(x, a, (6, 1, 1), weighting="uniform", k_folds=0)
    r_rel, r_uni = rel.predict(x) - a, uni.predict(x) - a
    assert np.sum((r_rel / a) ** 2) < np.sum((r_uni / a) ** 2)
    assert np.sum(r_uni**2) < np.sum(r_rel**2)
    # the relative solve targets what Eq. 4 measures
    assert rel.errors.E_pct < uni.errors.E_pct
    assert rel.weighting == "relative" and uni.weighting == "uniform"


def test_weighting_is_written_to_the_coefficient_file_and_checked():
    x, a = _sawtooth_data(500)
    doc = fit.fit_power(x, a, (2, 1, 1), weighting="uniform", k_folds=0).to_limits_dict(
        FileProvenance(category="V1", vehicle="v", model_version="m", source_db_sha256="0")
    )
    assert doc["weighting"] == "uniform"
    with pytest.raises(ConfigError, match="weighting"):
        fit.fit_power(x, a, (2, 1, 1), weighting="absolute")
