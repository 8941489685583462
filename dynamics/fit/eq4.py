"""How low can Eq. 4 go? Exact minimization of the paper's error measure E, and lower bounds on it.

Eq. 4 is a mean of absolute relative residuals, E = (1/N) Σ |(a(x_k) − a_k) / a_k| · 100 %, and
Eq. 3 is linear in its coefficients c. With rows scaled by 1/|a_k|, minimizing E is the least
absolute deviations problem  min_c ‖X c − y‖₁  (X_k = design row / |a_k|, y_k = sign a_k),
a linear programme. Its dual is small (one equality per coefficient, one bounded variable per
sample)::

    max_λ  yᵀλ   subject to   Xᵀλ = 0,  −1 ≤ λ_k ≤ 1

and is solved with scipy's HiGHS (``scipy.optimize.linprog``). The primal coefficients are the
dual's equality marginals (with sign flipped), so one solve gives the optimum and the optimal
polynomial. Strong duality makes the result a **certificate**: every λ with |λ_k| ≤ 1 and
Xᵀλ = 0 bounds ‖X c − y‖₁ ≥ yᵀλ from below for *every* c, so no fitting method whatever can give
a lower E with the same degrees on the same samples.

Two quantities are built on it:

* :func:`solve_eq4` — the coefficients that minimize E itself (``weighting="eq4"`` in
  :func:`dynamics.fit.eq3.fit_power`). Least squares, weighted or not, can only be as good.
* :func:`speed_degree_floor` — a lower bound that no Eq. 3 polynomial of speed degree n1 can beat,
  **whatever its slope and load degrees**: at a fixed (slope, load), Eq. 3 is a polynomial of
  degree n1 in v, so the best polynomial fitted to each fixed-(slope, load) group on its own is at
  least as good as any tensor product.

As in :func:`dynamics.fit.eq3.approximation_error_pct`, samples with |a_k| < ``a_eps_mps2`` are not part
of E and are left out of these problems.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from dynamics.errors import ConfigError

FloatArray = NDArray[np.float64]

#: samples with |a_k| below this [m/s²] are not part of Eq. 4's E (docs/fitting.md); re-exported
#: as ``dynamics.fit.eq3.A_EPS_MPS2``
A_EPS_MPS2 = 0.05
#: the Eq. 4 optimum is re-evaluated from the primal coefficients; primal and dual must agree to
#: this relative tolerance, else the solve is reported as failed
DUALITY_GAP_RTOL = 1e-4
#: singular values below this fraction of the largest are dropped (a rank-deficient design)
RCOND = 1e-12
_HIGHS_OPTIONS = {"primal_feasibility_tolerance": 1e-9, "dual_feasibility_tolerance": 1e-9}


def counted(a_mps2: FloatArray, a_eps_mps2: float = A_EPS_MPS2) -> NDArray[np.bool_]:
    """Mask of the samples that Eq. 4's E counts: |a_k| >= ``a_eps_mps2``, or a_k != 0 for 0."""
    return np.abs(a_mps2) >= a_eps_mps2 if a_eps_mps2 > 0 else a_mps2 != 0


def solve_eq4(design: ArrayLike, a_mps2: ArrayLike) -> tuple[FloatArray, float]:
    """Coefficients c minimizing Σ |(design @ c − a_k) / a_k| over the given rows (every a_k must be
    non-zero), and that minimum divided by the number of rows, in percent (E of Eq. 4).

    The linear programme is solved on the column-equilibrated design; if HiGHS fails or its optimum
    is not certified (primal value of the returned coefficients ≠ dual value), once more on an
    orthonormal basis of the design's column space (thin SVD), which an ill-conditioned power basis
    cannot upset. A second failure is a one-line ConfigError."""
    d = np.asarray(design, dtype=np.float64)
    a = np.asarray(a_mps2, dtype=np.float64).ravel()
    if d.ndim != 2 or d.shape[0] != a.size:
        raise ConfigError("data", f"design {d.shape} does not match {a.size} accelerations")
    if a.size == 0:
        raise ConfigError("data", "no samples to fit")
    if not np.all(a != 0):
        raise ConfigError("a_mps2", "Eq. 4 divides by a_k: every acceleration must be non-zero")
    x = d / np.abs(a)[:, None]
    y = np.sign(a)
    norms = np.linalg.norm(x, axis=0)
    if not np.any(norms > 0):
        return np.zeros(d.shape[1]), 100.0
    message = ""
    for basis in (_equilibrated, _orthonormal):
        q, back = basis(x, norms)
        res = linprog(-y, A_eq=q.T, b_eq=np.zeros(q.shape[1]), bounds=(-1.0, 1.0), method="highs",
                      options=_HIGHS_OPTIONS)
        if res.status != 0 or res.eqlin is None:
            message = f"the linear programme of Eq. 4 failed: {res.message}"
            continue
        coef = back(-np.asarray(res.eqlin.marginals, dtype=np.float64))
        primal = float(np.abs(x @ coef - y).sum())
        dual = float(-res.fun)
        if abs(primal - dual) <= DUALITY_GAP_RTOL * max(1.0, dual):
            return coef, primal / a.size * 100.0
        message = f"the Eq. 4 optimum is not certified: primal {primal:.9g}, dual {dual:.9g}"
    raise ConfigError("eq4", message)


Basis = tuple[FloatArray, Callable[[FloatArray], FloatArray]]


def _equilibrated(x: FloatArray, norms: FloatArray) -> Basis:
    """The design with unit columns (fast; first try)."""
    n = np.where(norms > 0, norms, 1.0)
    return x / n, lambda c: c / n


def _orthonormal(x: FloatArray, norms: FloatArray) -> Basis:
    """An orthonormal basis of the design's column space (thin SVD, rank-revealing): slower in
    HiGHS, but immune to an ill-conditioned power basis (e.g. high slope degrees)."""
    u, sv, vt = np.linalg.svd(x, full_matrices=False)
    rank = max(1, int(np.sum(sv > RCOND * sv[0])))
    return u[:, :rank], lambda c: vt[:rank].T @ (c / sv[:rank])


@dataclass(frozen=True)
class GroupOptimum:
    """The Eq. 4 optimum of one fixed-(slope, load) group: its key (the ``group_by`` values), the
    indices of its counted samples in the input arrays, their best degree-n1 fit a [m/s²] and its
    E [%] over them."""

    key: tuple[float, ...]
    index: NDArray[np.int64]
    a_fit_mps2: FloatArray
    E_pct: float


def per_group_optima(
    data: Mapping[str, ArrayLike],
    a_mps2: ArrayLike,
    n1: int,
    group_by: Sequence[str],
    *,
    speed: str = "v_mps",
    a_eps_mps2: float = A_EPS_MPS2,
) -> list[GroupOptimum]:
    """The best degree-``n1`` polynomial in ``speed`` for each group of equal ``group_by`` values,
    fitted to minimize Eq. 4 over the group's samples with |a_k| >= ``a_eps_mps2``."""
    if n1 < 0:
        raise ConfigError("n1", "must be >= 0")
    a = np.asarray(a_mps2, dtype=np.float64).ravel()
    v = np.asarray(data[speed], dtype=np.float64).ravel()
    index = np.flatnonzero(counted(a, a_eps_mps2))
    if index.size == 0:
        return []
    columns = [np.asarray(data[g], dtype=np.float64).ravel()[index] for g in group_by]
    keys = np.column_stack(columns) if columns else np.zeros((index.size, 1))
    uniq, group = np.unique(keys, axis=0, return_inverse=True)
    group = np.asarray(group).ravel()
    out = []
    for g in range(uniq.shape[0]):
        idx = index[group == g]
        vs, a_g = v[idx], a[idx]
        lo, hi = float(vs.min()), float(vs.max())
        half = (hi - lo) / 2.0 if hi > lo else 1.0
        design = np.vander((vs - (lo + hi) / 2.0) / half, n1 + 1, increasing=True)
        coef, e_pct = solve_eq4(design, a_g)  # rank-deficient (few speeds) is fine: E is then 0
        fitted = design @ coef
        key = tuple(float(k) for k in uniq[g]) if columns else ()
        out.append(GroupOptimum(key, idx.astype(np.int64), fitted, e_pct))
    return out


def speed_degree_floor(data: Mapping[str, ArrayLike], a_mps2: ArrayLike, n1: int, group_by: Sequence[str]) -> float:
    """Lower bound [%] on Eq. 4 for every Eq. 3 polynomial of degree ``n1`` in speed (``v_mps``).

    The samples are grouped by the values of the ``group_by`` variables (e.g. slope and load);
    within each group Eq. 3 is a degree-``n1`` polynomial in speed, so the Eq. 4 optimum of each
    group on its own, pooled over the groups, cannot be beaten by any tensor product with any
    degrees in the ``group_by`` variables. Samples with |a_k| < :data:`A_EPS_MPS2` are not counted,
    as in E (:func:`per_group_optima` takes other thresholds and speed variables)."""
    return pooled_E_pct(per_group_optima(data, a_mps2, n1, group_by))


def pooled_E_pct(optima: Sequence[GroupOptimum]) -> float:
    """Eq. 4 [%] over the union of the groups' samples (NaN if there are none)."""
    n = sum(o.index.size for o in optima)
    if n == 0:
        return float("nan")
    return sum(o.E_pct * o.index.size for o in optima) / n
