"""Exact minimization of Eq. 4 (dynamics.fit.eq4) and the speed-degree floor: an analytic optimum,
optimality against least squares and against perturbations, exact recovery, and the floor bounding
every tensor degree."""

from __future__ import annotations

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.fit import eq3 as fit
from dynamics.fit import eq4 as fit_eq4


def _grid_data(seed: int = 1) -> dict[str, np.ndarray]:
    """Runs at fixed (slope, load) with a speed grid each, like the sweep database."""
    rng = np.random.default_rng(seed)
    v, s, m = np.meshgrid(np.arange(4.0, 45.0, 1.0), np.arange(-6.0, 11.0, 2.0), np.array([0.0, 200.0, 400.0]))
    x = {"v_mps": v.ravel(), "slope_deg": s.ravel(), "load_kg": m.ravel()}
    x["noise"] = rng.normal(0.0, 0.02, v.size)
    return x


def _sawtooth(x: dict[str, np.ndarray]) -> np.ndarray:
    """Gear-wise a(v) with downward jumps every 11 m/s, falling with slope and load, >= 0.1 m/s²."""
    v = x["v_mps"]
    a = 4.8 * np.exp(-v / 16.0) * (1.0 - 0.3 * ((v % 11.0) / 11.0)) - 0.1 * x["slope_deg"] - 6e-4 * x["load_kg"]
    return np.maximum(a + x["noise"], 0.1)


def test_constant_fit_is_the_weighted_median_with_its_analytic_error():
    # min_c sum |c - a_k| / a_k over a = 1, 2, 4: weights 1, 1/2, 1/4, weighted median c = 1,
    # E = (0 + 1/2 + 3/4) / 3 = 41.67 %
    coef, e_pct = fit_eq4.solve_eq4(np.ones((3, 1)), np.array([1.0, 2.0, 4.0]))
    assert coef[0] == pytest.approx(1.0, abs=1e-9)
    assert e_pct == pytest.approx(125.0 / 3.0, rel=1e-9)


def test_eq4_fit_recovers_an_exact_eq3_polynomial():
    x = _grid_data()
    a = 3.0 - 0.05 * x["v_mps"] + 1e-3 * x["v_mps"] ** 2 - 0.08 * x["slope_deg"] - 1e-3 * x["load_kg"]
    assert np.all(np.abs(a) > 0.05)
    f = fit.fit_power(x, a, (2, 1, 1), weighting="eq4", k_folds=0)
    assert f.errors.E_pct < 1e-6
    assert f.weighting == "eq4"


def test_eq4_fit_is_never_beaten_by_least_squares_or_by_perturbing_its_coefficients():
    x = _grid_data()
    a = _sawtooth(x)
    best = fit.fit_power(x, a, (6, 1, 1), weighting="eq4", k_folds=0)
    for weighting in fit.LEAST_SQUARES_WEIGHTINGS:
        ls = fit.fit_power(x, a, (6, 1, 1), weighting=weighting, k_folds=0)
        assert best.errors.E_pct < ls.errors.E_pct, weighting
    # Eq. 4 is convex in the coefficients: a local check around the optimum is a global one
    scaled = [s.apply(x[s.name]) for s in best.scalings]
    design = fit.power_design(scaled, best.degrees)
    coef = best.coefficients.ravel()
    rng = np.random.default_rng(7)
    for _ in range(200):
        trial = coef + rng.normal(0.0, 1e-3, coef.size) * (1.0 + np.abs(coef))
        assert fit.approximation_error_pct(design @ trial, a)[0] >= best.errors.E_pct - 1e-9


def test_eq4_cross_validation_and_near_zero_samples():
    x = _grid_data()
    a = _sawtooth(x)
    a[:5] = 0.01  # below a_eps: not part of E, and not part of the Eq. 4 solve either
    f = fit.fit_power(x, a, (4, 1, 1), weighting="eq4", groups=x["slope_deg"], k_folds=4)
    assert f.errors.n_near_zero == 5
    assert f.errors.cv_E_pct is not None and np.isfinite(f.errors.cv_E_pct) and f.errors.cv_E_pct > 0
    with pytest.raises(ConfigError, match="data"):
        fit.fit_power(x, np.full_like(a, 0.01), (1, 1, 1), weighting="eq4", k_folds=0)
    with pytest.raises(ConfigError, match="a_mps2"):
        fit_eq4.solve_eq4(np.ones((2, 1)), np.array([1.0, 0.0]))


def test_floor_is_zero_when_every_run_is_its_own_polynomial_of_degree_n1():
    x = _grid_data()
    # each (slope, load) run is an exact cubic in v, with coefficients no low-degree tensor product follows
    s, m, v = x["slope_deg"], x["load_kg"], x["v_mps"] / 45.0
    a = 2.0 + np.sin(s) * v - np.cos(3.0 * s + m / 97.0) * v**2 + 0.5 * np.abs(s) * v**3
    assert np.all(np.abs(a) > 0.05)
    floor = fit_eq4.speed_degree_floor(x, a, 3, ("slope_deg", "load_kg"))
    assert floor < 1e-6
    assert fit.fit_power(x, a, (3, 2, 2), weighting="eq4", k_folds=0).errors.E_pct > 1.0


def test_floor_bounds_every_slope_and_load_degree_and_every_solve():
    x = _grid_data()
    a = _sawtooth(x)
    for n1 in (2, 4, 6):
        floor = fit_eq4.speed_degree_floor(x, a, n1, ("slope_deg", "load_kg"))
        assert floor > 0.5  # the jumps are not a polynomial in v
        for n23 in (0, 1, 2, 3):
            for weighting in fit.WEIGHTINGS:
                e = fit.fit_power(x, a, (n1, n23, n23), weighting=weighting, k_folds=0).errors.E_pct
                assert floor <= e + 1e-9, (n1, n23, weighting)
    # and it is tight: degrees that interpolate the slope and load grid (9 slopes, 3 loads) reach it
    for n1 in (2, 4):
        tight = fit.fit_power(x, a, (n1, 8, 2), weighting="eq4", k_folds=0).errors.E_pct
        assert tight == pytest.approx(fit_eq4.speed_degree_floor(x, a, n1, ("slope_deg", "load_kg")), rel=1e-6)
    # and the floor falls as the speed degree grows
    floors = [fit_eq4.speed_degree_floor(x, a, n1, ("slope_deg", "load_kg")) for n1 in (2, 4, 6, 8)]
    assert floors == sorted(floors, reverse=True)


def test_example_run_and_slope_floors_agree_with_the_floor(tmp_path):
    """table1_bounds splits the floor by slope: pooled back over the slopes it is the floor."""
    from dynamics.fit import table1_bounds

    x = _grid_data()
    a = _sawtooth(x)
    conn = _database_with(tmp_path, x, a)
    (floors,) = table1_bounds.slope_floors(conn, "V1", n1=4)
    c = {k: v for k, v in x.items()}
    total = fit_eq4.speed_degree_floor(c, a, 4, ("slope_deg", "load_kg"))
    counts = np.array([np.sum(np.isclose(x["slope_deg"], s)) for s in floors.slope_deg])
    assert float(np.sum(floors.floor_pct * counts) / counts.sum()) == pytest.approx(total, rel=1e-9)
    run = table1_bounds.example_run(conn, "V1", 0.0, 0.0, n1=4)
    assert run.E_best_pct <= run.E_eq3_pct + 1e-9
    assert np.all(np.diff(run.v_mps) > 0)
    with pytest.raises(ConfigError, match="example"):
        table1_bounds.example_run(conn, "V1", 33.0)
    conn.close()


def _one_d_sawtooth() -> tuple[np.ndarray, np.ndarray]:
    v = np.linspace(4.0, 45.0, 120)
    return (v - 24.5) / 20.5, np.maximum(4.8 * np.exp(-v / 16.0) * (1.0 - 0.3 * ((v % 11.0) / 11.0)), 0.1)


def test_an_ill_conditioned_power_basis_gives_the_same_optimum_as_a_well_conditioned_one():
    u, a = _one_d_sawtooth()  # u scaled to [-1, 1], as fit_power does
    for degree in (12, 25):
        raw = np.vander(u, degree + 1, increasing=True)  # the power basis: cond ~1e5 (12), ~1e10 (25)
        cheb = np.polynomial.chebyshev.chebvander(u, degree)  # the same polynomial space, well conditioned
        assert fit_eq4.solve_eq4(raw, a)[1] == pytest.approx(fit_eq4.solve_eq4(cheb, a)[1], rel=1e-5), degree


def test_an_uncertified_optimum_falls_back_to_the_svd_basis_then_fails_in_one_line(monkeypatch):
    u, a = _one_d_sawtooth()
    design = np.polynomial.chebyshev.chebvander(u, 8)
    _, expected = fit_eq4.solve_eq4(design, a)

    def off_by_two(basis):
        return lambda x, n: (lambda q, back: (q, lambda c: 2.0 * back(c)))(*basis(x, n))

    monkeypatch.setattr(fit_eq4, "_equilibrated", off_by_two(fit_eq4._equilibrated))
    assert fit_eq4.solve_eq4(design, a)[1] == pytest.approx(expected, rel=1e-6)  # rescued by the SVD basis
    monkeypatch.setattr(fit_eq4, "_orthonormal", off_by_two(fit_eq4._orthonormal))
    with pytest.raises(ConfigError, match="not certified") as err:
        fit_eq4.solve_eq4(design, a)
    assert "\n" not in str(err.value)


def test_table1_cells_carry_the_bounds_for_the_two_v3_load_states(tmp_path):
    from dynamics.fit import table1

    x = _grid_data()
    a = _sawtooth(x)
    conn = _database_with(tmp_path, x, a, category="V3")
    cell = table1.fit_cell(conn, "V3", 4, 1)
    assert cell is not None and set(cell["parts"]) == {"unloaded", "loaded"}
    assert cell["E_floor_pct"] <= cell["E_min_pct"] + 1e-9 <= cell["E_pct"] + 2e-9
    conn.close()


def _database_with(tmp_path, x: dict[str, np.ndarray], a: np.ndarray, category: str = "V1"):
    """A sweep database holding the synthetic samples, one run per (slope, load)."""
    from dynamics.sim.sampling import SampleSet
    from dynamics.sweep import database

    conn = database.connect(tmp_path / "syn.db")
    keys = sorted({(float(s), float(m)) for s, m in zip(x["slope_deg"], x["load_kg"], strict=True)})
    for slope, load in keys:
        sel = (x["slope_deg"] == slope) & (x["load_kg"] == load)
        v = x["v_mps"][sel]
        record = database.RunRecord(
            vehicle="synthetic",
            category=category,
            params={"slope_deg": slope, "load_kg": load, "surface": "dry_asphalt"},
            integrator="none", model_version="syn-1", code_version="test", wall_s=0.0,
        )
        samples = SampleSet(v, a[sel], v / 10.0, (1 + v // 11.0).astype(np.int64), np.zeros(v.size, dtype=bool))
        database.write_run(conn, record, samples)
    return conn
