"""Beyond the paper: a gear-aware, physics-informed model of a_max, compared with Eq. 3.

**Why.** Under full throttle the achievable acceleration is the traction characteristic
divided by the (gear-dependent) effective mass. At every upshift it *jumps* down, because the
wheel force falls with the gear ratio. A global polynomial in v must smooth over these jumps, and
that is most of the paper's 3–8 % error.

**Model ("gear_spline").**

    a(v, α, m_d) = S_0(v) + S_1(v) · sin α + S_2(v) · (ρ(m_d) − 1),    ρ = m_0 / (m_0 + m_d)

* The S_j are cubic B-splines in v. Their knots are *discontinuous* (multiplicity 4) at the
  shift speeds, which are read from the samples' gear column: the median over runs of the
  midpoint between the last sample in gear g and the first in gear g+1. Inside each gear there
  are uniform C² knots about ``knot_spacing_mps`` apart.
* sin α is the grade force per unit mass, m g sin α / (δ m) = g sin α / δ. The rotating-mass
  factor δ depends on the gear, so S_1 varies with v.
* ρ − 1 expresses that the traction force is shared by the mass: a ∝ F(v) / (m_0 + m_d). The
  reference mass m_0 is not read from the vehicle. It is fitted by a 1-D search that minimises
  the residual.
* Without a load axis (V3 unloaded or loaded) the last term is dropped.

Coefficients are found by linear least squares, as for Eq. 3. :func:`physical_sanity` scores
any model on four physical sanity checks (see its docstring).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline

from dynamics.errors import ConfigError
from dynamics.fit.blas_threads import single_blas_thread
from dynamics.fit.eq3 import A_EPS_MPS2, FitErrors, approximation_error_pct, fold_ids
from dynamics.limits import FileProvenance, coefficient_file

FloatArray = NDArray[np.float64]
G_MPS2 = 9.80665
SPLINE_DEGREE = 3


def shift_speeds(v_mps: ArrayLike, gear: ArrayLike, run_id: ArrayLike) -> FloatArray:
    """Median shift speed [m/s] of each upshift g -> g+1 seen in the samples (sorted)."""
    v = np.asarray(v_mps, dtype=np.float64)
    g = np.asarray(gear, dtype=np.int64)
    r = np.asarray(run_id)
    per_shift: dict[int, list[float]] = {}
    order = np.lexsort((v, r))
    v, g, r = v[order], g[order], r[order]
    same_run = r[1:] == r[:-1]
    up = same_run & (g[1:] > g[:-1])
    for i in np.flatnonzero(up):
        per_shift.setdefault(int(g[i]), []).append(0.5 * (v[i] + v[i + 1]))
    return np.sort(np.array([float(np.median(x)) for x in per_shift.values()], dtype=np.float64))


def prune_shifts(
    shifts: FloatArray, v_mps: FloatArray, v_domain: tuple[float, float], min_speeds: int = SPLINE_DEGREE + 1
) -> FloatArray:
    """Drop shift knots until every gear segment holds at least ``min_speeds`` distinct sampled
    speeds (a cubic piece needs 4). Quick successive upshifts (e.g. skipped gears of a truck at
    low speed) otherwise leave a piece with no data and an undetermined, wild polynomial."""
    cuts = [float(c) for c in shifts if v_domain[0] < c < v_domain[1]]
    speeds = np.unique(v_mps)
    while cuts:
        bounds = [v_domain[0], *cuts, v_domain[1] + 1e-9]
        counts = [int(np.sum((speeds >= lo) & (speeds < hi))) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]
        worst = int(np.argmin(counts))
        if counts[worst] >= min_speeds:
            break
        # merge the thin segment into its neighbour: drop its right cut, or its left one at the end
        del cuts[min(worst, len(cuts) - 1)]
    return np.asarray(cuts, dtype=np.float64)


#: weight of the second-difference penalty on the B-spline coefficients, relative to the data
PENALTY = 1e-4


def _solve_penalized(design: FloatArray, y: FloatArray, n_basis: int, penalty: float = PENALTY) -> FloatArray:
    """Least squares with a small second-difference (P-spline) penalty inside each term's
    coefficients. Where data support the coefficients it changes nothing measurable; where a
    coefficient is barely supported, it is tied to its neighbours instead of drifting to ±1e40."""
    n_terms = design.shape[1] // n_basis
    d2 = np.diff(np.eye(n_basis), n=2, axis=0)
    diff = np.kron(np.eye(n_terms), d2)
    scale = np.sqrt(penalty * design.shape[0] / max(n_basis, 1))
    aug = np.vstack([design, scale * diff])
    rhs = np.concatenate([y, np.zeros(diff.shape[0])])
    coef, *_ = np.linalg.lstsq(aug, rhs, rcond=None)
    return np.asarray(coef, dtype=np.float64)


def knot_vector(v_lo: float, v_hi: float, shifts: Sequence[float], knot_spacing_mps: float) -> FloatArray:
    """Cubic knot vector on [v_lo, v_hi]: clamped ends, multiplicity-4 (discontinuous) knots at
    the shift speeds, single knots about ``knot_spacing_mps`` apart inside each gear."""
    k = SPLINE_DEGREE
    cuts = [s for s in shifts if v_lo + 1e-6 < s < v_hi - 1e-6]
    bounds = [v_lo, *cuts, v_hi]
    knots: list[float] = [v_lo] * (k + 1)
    for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        n_inner = max(int(np.floor((b - a) / knot_spacing_mps)), 0)
        knots += np.linspace(a, b, n_inner + 2)[1:-1].tolist()
        knots += [b] * (k + 1) if i < len(bounds) - 2 else []
    knots += [v_hi] * (k + 1)
    return np.asarray(knots, dtype=np.float64)


@dataclass(frozen=True)
class GearSplineFit:
    """A fitted gear_spline model (module docstring). ``coefficients`` has shape
    (n_terms, n_basis): row 0 multiplies 1, row 1 sin α, row 2 (ρ − 1) when a load axis is used."""

    knots: FloatArray
    coefficients: FloatArray
    v_domain: tuple[float, float]
    slope_domain: tuple[float, float]
    load_domain: tuple[float, float] | None
    m0_kg: float | None
    errors: FitErrors

    @property
    def n_coefficients(self) -> int:
        return int(self.coefficients.size)

    def to_limits_dict(self, provenance: FileProvenance) -> dict[str, Any]:
        """The coefficient file, ``basis == "gear_spline"`` (see dynamics.limits)."""
        doms = [("v_mps", "m/s", self.v_domain), ("slope_deg", "deg", self.slope_domain)]
        if self.load_domain is not None:
            doms.append(("load_kg", "kg", self.load_domain))
        body = {
            "variables": [{"name": n, "unit": u, "domain": list(d), "center": 0.0, "scale": 1.0} for n, u, d in doms],
            "degrees": [SPLINE_DEGREE] + [1] * (len(doms) - 1),
            "spline": {"knots": self.knots.tolist(), "degree": SPLINE_DEGREE, "m0_kg": self.m0_kg},
            "coefficients": self.coefficients.tolist(),
        }
        return coefficient_file(
            "gear_spline",
            body,
            self.errors.to_dict(),
            provenance,
        )

    def _terms(self, slope_deg: FloatArray, load_kg: FloatArray | None) -> list[FloatArray]:
        s = np.sin(np.radians(np.clip(slope_deg, *self.slope_domain)))
        terms = [np.ones_like(s), s]
        if self.load_domain is not None and self.m0_kg is not None:
            m_d = np.clip(load_kg if load_kg is not None else 0.0, *self.load_domain)
            terms.append(self.m0_kg / (self.m0_kg + m_d) - 1.0)
        return terms

    def predict(self, data: Mapping[str, ArrayLike]) -> FloatArray:
        """a [m/s²]; inputs are clamped to the fitted domain."""
        v = np.clip(np.asarray(data["v_mps"], dtype=np.float64), *self.v_domain)
        slope = np.broadcast_to(np.asarray(data.get("slope_deg", 0.0), dtype=np.float64), v.shape)
        load = np.broadcast_to(np.asarray(data.get("load_kg", 0.0), dtype=np.float64), v.shape)
        out = np.zeros(v.shape)
        for row, w in zip(self.coefficients, self._terms(slope, load), strict=True):
            out += BSpline(self.knots, row, SPLINE_DEGREE, extrapolate=True)(v) * w
        return out


def _design(knots: FloatArray, v: FloatArray, terms: Sequence[FloatArray]) -> FloatArray:
    basis = BSpline.design_matrix(v, knots, SPLINE_DEGREE).toarray()
    return np.hstack([basis * w[:, None] for w in terms])


def _search_m0(
    build: Callable[[float | None], FloatArray], a: FloatArray, n_basis: int, m0_grid_kg: ArrayLike | None
) -> float:
    """The reference mass m0 [kg] of the grid whose design gives the smallest residual."""
    grid = np.geomspace(300.0, 100000.0, 36) if m0_grid_kg is None else np.asarray(m0_grid_kg, float)
    best, m0_best = np.inf, float(grid[0])
    for m0 in grid:
        design = build(float(m0))
        resid = float(np.sum((design @ _solve_penalized(design, a, n_basis) - a) ** 2))
        if resid < best:
            best, m0_best = resid, float(m0)
    return m0_best


def _cross_validated_error_pct(
    design: FloatArray, a: FloatArray, n_basis: int, folds: NDArray[np.int64], k_folds: int, a_eps_mps2: float
) -> float:
    """E [%] of Eq. 4 with every sample predicted by the fit without its fold."""
    cv_pred = np.empty_like(a)
    for f in range(k_folds):
        test = folds == f
        if test.any() and not test.all():
            cv_pred[test] = design[test] @ _solve_penalized(design[~test], a[~test], n_basis)
    return approximation_error_pct(cv_pred, a, a_eps_mps2)[0]


@single_blas_thread
def fit_gear_spline(
    data: Mapping[str, ArrayLike],
    a_mps2: ArrayLike,
    *,
    use_load: bool = True,
    knot_spacing_mps: float = 6.0,
    groups: ArrayLike | None = None,
    k_folds: int = 5,
    a_eps_mps2: float = A_EPS_MPS2,
    m0_grid_kg: ArrayLike | None = None,
) -> GearSplineFit:
    """Fit the gear_spline model. ``data`` needs v_mps, slope_deg, gear, run_id and (with
    ``use_load``) load_kg."""
    a = np.asarray(a_mps2, dtype=np.float64)
    v = np.asarray(data["v_mps"], dtype=np.float64)
    slope = np.asarray(data["slope_deg"], dtype=np.float64)
    load = np.asarray(data["load_kg"], dtype=np.float64) if use_load else None
    if knot_spacing_mps <= 0:
        raise ConfigError("knot_spacing_mps", "must be > 0")
    v_dom = (float(v.min()), float(v.max()))
    s_dom = (float(slope.min()), float(slope.max()))
    l_dom = (float(load.min()), float(load.max())) if load is not None else None
    if l_dom is not None and l_dom[1] <= l_dom[0]:
        l_dom, load = None, None
    shifts = prune_shifts(shift_speeds(v, data["gear"], data["run_id"]), v, v_dom)
    knots = knot_vector(v_dom[0], v_dom[1], shifts.tolist(), knot_spacing_mps)
    n_basis = knots.size - SPLINE_DEGREE - 1
    v_c = np.clip(v, *v_dom)
    sin_a = np.sin(np.radians(slope))

    def build(m0: float | None) -> FloatArray:
        terms = [np.ones_like(v), sin_a]
        if load is not None and m0 is not None:
            terms.append(m0 / (m0 + load) - 1.0)
        return _design(knots, v_c, terms)

    m0_best = None if load is None else _search_m0(build, a, n_basis, m0_grid_kg)
    design = build(m0_best)
    coef = _solve_penalized(design, a, n_basis)
    pred = design @ coef
    cv_e: float | None = None
    if k_folds >= 2:
        folds = fold_ids(a.size, k_folds, groups if groups is not None else data["run_id"])
        cv_e = _cross_validated_error_pct(design, a, n_basis, folds, k_folds, a_eps_mps2)
    e_pct, n_zero = approximation_error_pct(pred, a, a_eps_mps2)
    err = pred - a
    errors = FitErrors(
        N=int(a.size),
        E_pct=e_pct,
        n_near_zero=n_zero,
        a_eps_mps2=a_eps_mps2,
        E_all_pct=approximation_error_pct(pred, a, 0.0)[0],
        rmse_mps2=float(np.sqrt(np.mean(err**2))),
        max_abs_mps2=float(np.max(np.abs(err))),
        cv_E_pct=cv_e,
        cv_folds=k_folds if k_folds >= 2 else None,
    )
    n_terms = 3 if (load is not None and m0_best is not None) else 2
    return GearSplineFit(knots, coef.reshape(n_terms, -1), v_dom, s_dom, l_dom, m0_best, errors)


# ---------------------------------------------------------------------------------------------
# Physical sanity and evaluation cost
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Sanity:
    """Fractions of probes violating each physical property (0 is perfect).

    * ``beyond_top_speed``: a > 0.05 m/s² at 2–4 grid steps above a run's highest sampled speed;
    * ``slope_monotone``: a rises when the slope increases by 0.5° at a sample;
    * ``load_monotone``: a rises when the load increases by 5 % of the load range at a sample;
    * ``friction_bound``: a > g (μ_max cos α − sin α) at a sample or on a dense speed grid at every
      sampled (slope, load), with μ_max = 1.2 (the upper end of car-tyre peak adhesion on dry asphalt).
    """

    beyond_top_speed: float | None
    slope_monotone: float
    load_monotone: float | None
    friction_bound: float


def physical_sanity(
    predict: Callable[[Mapping[str, ArrayLike]], FloatArray],
    cols: Mapping[str, NDArray[Any]],
    v_step_mps: float = 1.0,
    mu_max: float = 1.2,
    use_load: bool = True,
) -> Sanity:
    """Score ``predict`` on the samples ``cols`` (v_mps, slope_deg, load_kg, run_id)."""
    v = np.asarray(cols["v_mps"], float)
    slope = np.asarray(cols["slope_deg"], float)
    load = np.asarray(cols["load_kg"], float)
    runs = np.asarray(cols["run_id"])
    v_hi = float(v.max())
    base = {"v_mps": v, "slope_deg": slope, "load_kg": load}
    a0 = predict(base)
    a_up = predict({**base, "slope_deg": slope + 0.5})
    slope_bad = float(np.mean(a_up > a0 + 1e-9))
    load_bad: float | None = None
    if use_load and load.max() > load.min():
        a_heavy = predict({**base, "load_kg": load + 0.05 * (load.max() - load.min())})
        load_bad = float(np.mean(a_heavy > a0 + 1e-9))
    # friction bound at the samples and on a dense grid (200 speeds × every sampled slope and load),
    # which also catches a model that is wild between the samples
    vg = np.linspace(float(v.min()), v_hi, 200)
    combos = np.unique(np.c_[slope, load], axis=0)
    gv = np.repeat(vg[None, :], combos.shape[0], axis=0).ravel()
    gs = np.repeat(combos[:, 0], vg.size)
    gl = np.repeat(combos[:, 1], vg.size)
    a_grid = predict({"v_mps": gv, "slope_deg": gs, "load_kg": gl})
    all_s, all_a = np.concatenate([slope, gs]), np.concatenate([a0, a_grid])
    bound = G_MPS2 * (mu_max * np.cos(np.radians(all_s)) - np.sin(np.radians(all_s)))
    fric_bad = float(np.mean(all_a > bound))
    uniq, first = np.unique(runs, return_index=True)
    vq, sq, lq = [], [], []
    for rid, i in zip(uniq, first, strict=True):
        v_top = float(v[runs == rid].max())
        for k in (2, 3, 4):
            if v_top + k * v_step_mps <= v_hi:
                vq.append(v_top + k * v_step_mps)
                sq.append(slope[i])
                lq.append(load[i])
    top_bad: float | None = None  # no probe inside the domain: nothing to check
    if vq:
        top_bad = float(
            np.mean(predict({"v_mps": np.array(vq), "slope_deg": np.array(sq), "load_kg": np.array(lq)}) > 0.05)
        )
    return Sanity(top_bad, slope_bad, load_bad, fric_bad)


def evaluation_rate(
    predict: Callable[[Mapping[str, ArrayLike]], Any],
    domain: Mapping[str, tuple[float, float]],
    n: int = 1_000_000,
    repeats: int = 3,
    seed: int = 0,
) -> float:
    """Best-of-``repeats`` evaluations per second of ``predict`` on ``n`` random in-domain points."""
    rng = np.random.default_rng(seed)
    data = {name: rng.uniform(lo, hi, n) for name, (lo, hi) in domain.items()}
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        predict(data)
        best = min(best, time.perf_counter() - t0)
    return n / best


def comparison_row(
    name: str, errors: FitErrors, n_coefficients: int, rate_per_s: float, sanity: Sanity
) -> dict[str, Any]:
    """One row of the side-by-side comparison (docs/fitting.md, ``maxaccel table1 --compare``)."""
    return {
        "model": name,
        "E_pct": errors.E_pct,
        "cv_E_pct": errors.cv_E_pct,
        "rmse_mps2": errors.rmse_mps2,
        "max_abs_mps2": errors.max_abs_mps2,
        "n_coefficients": n_coefficients,
        "evals_per_s": rate_per_s,
        **{f"sanity_{k}": v for k, v in sanity.__dict__.items()},
    }
