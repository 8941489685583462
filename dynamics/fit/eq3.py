"""The paper's Eq. 3 fit and its error measure Eq. 4.

Eq. 3 is a tensor-product power polynomial in the variables x_1 … x_r (here v [m/s],
slope [deg], load [kg])::

    a = sum_{i1=0..n1} … sum_{ir=0..nr} alpha_{i1…ir} x_1^{i1} … x_r^{ir}

It is fitted by linear least squares in *scaled* variables u_j = (x_j - c_j) / s_j with
c_j, s_j the centre and half-width of the fitted domain (so u_j ∈ [-1, 1]); the polynomial in
u is the same function as Eq. 3 in x, only better conditioned. The solve uses
``numpy.linalg.lstsq`` (SVD, rank-revealing) on the column-equilibrated design matrix.

Eq. 4 is the mean relative error in percent::

    E = 1/N sum_k |(a(x^(k)) - a_k) / a_k| * 100 %

**Near-zero accelerations.** Eq. 4 divides by a_k. Near a run's top speed a_k → 0, and a single
sample with a_k = 0.001 m/s² would dominate E. :func:`approximation_error_pct` therefore
evaluates Eq. 4 exactly, but over the samples with |a_k| >= ``a_eps_mps2`` (default
0.05 m/s²), and reports how many samples were left out (``n_near_zero``). Those samples still
enter the least-squares fit, RMSE and max|err|. ``E_all_pct`` is Eq. 4 over every sample,
unfiltered, for reference.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dynamics.errors import ConfigError
from dynamics.fit import eq4 as fit_eq4
from dynamics.fit.blas_threads import single_blas_thread
from dynamics.limits import KNOWN_VARIABLES, FileProvenance, coefficient_file

#: samples with |a_k| below this [m/s²] are left out of Eq. 4 (see module docstring); defined
#: beside the Eq. 4 solver so that E, the Eq. 4 objective and its floor share one threshold
A_EPS_MPS2 = fit_eq4.A_EPS_MPS2
UNITS = {"v_mps": "m/s", "slope_deg": "deg", "load_kg": "kg"}

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Scaling:
    """Affine map of one variable to u = (x - center) / scale; ``domain`` is the fitted range."""

    name: str
    domain: tuple[float, float]
    center: float
    scale: float

    @classmethod
    def from_data(cls, name: str, x: ArrayLike) -> Scaling:
        """Domain = [min, max] of the data; center/scale map it onto [-1, 1]."""
        arr = np.asarray(x, dtype=np.float64)
        lo, hi = float(arr.min()), float(arr.max())
        half = (hi - lo) / 2.0
        return cls(name, (lo, hi), (lo + hi) / 2.0, half if half > 0 else 1.0)

    def apply(self, x: ArrayLike) -> FloatArray:
        return (np.asarray(x, dtype=np.float64) - self.center) / self.scale


@dataclass(frozen=True)
class FitErrors:
    """Error measures of a fit. Accelerations in m/s², E in percent."""

    N: int
    E_pct: float
    n_near_zero: int
    a_eps_mps2: float
    E_all_pct: float
    rmse_mps2: float
    max_abs_mps2: float
    cv_E_pct: float | None = None
    cv_folds: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in self.__dict__.items()}


def approximation_error_pct(a_fit: ArrayLike, a_true: ArrayLike, a_eps_mps2: float = A_EPS_MPS2) -> tuple[float, int]:
    """Eq. 4 in percent over the samples with |a_k| >= ``a_eps_mps2``, and the number of samples
    left out. ``a_eps_mps2 = 0`` gives Eq. 4 over every sample with a_k != 0."""
    fit = np.asarray(a_fit, dtype=np.float64)
    true = np.asarray(a_true, dtype=np.float64)
    keep = fit_eq4.counted(true, a_eps_mps2)
    n_out = int(true.size - keep.sum())
    if not keep.any():
        return float("nan"), n_out
    return float(np.mean(np.abs((fit[keep] - true[keep]) / true[keep])) * 100.0), n_out


def power_design(scaled: Sequence[FloatArray], degrees: Sequence[int]) -> FloatArray:
    """Design matrix of the tensor-product power basis: column index is the C-order flat index of
    (i1, …, ir), i.e. ``coefficients.reshape(n1+1, …, nr+1)[i1, …, ir]`` multiplies
    u1^i1 … ur^ir — the layout of the coefficient file."""
    if len(scaled) != len(degrees):
        raise ConfigError("degrees", f"{len(degrees)} degrees for {len(scaled)} variables")
    n = scaled[0].size
    design = np.ones((n, 1))
    for u, deg in zip(scaled, degrees, strict=True):
        powers = np.vander(np.asarray(u, dtype=np.float64), int(deg) + 1, increasing=True)
        design = (design[:, :, None] * powers[:, None, :]).reshape(n, -1)
    return design


def solve_least_squares(design: FloatArray, y: FloatArray, weights: FloatArray | None = None) -> FloatArray:
    """Least-squares solution of design @ c ≈ y, column-equilibrated, via SVD (lstsq).

    With ``weights`` w the solve minimizes sum_k (w_k (design @ c - y)_k)², still a linear
    least-squares problem (rows scaled by w)."""
    if weights is not None:
        design = design * weights[:, None]
        y = y * weights
    norms = np.linalg.norm(design, axis=0)
    norms[norms == 0] = 1.0
    coef, *_ = np.linalg.lstsq(design / norms, y, rcond=None)
    return np.asarray(coef / norms, dtype=np.float64)


#: objectives of the Eq. 3 solve. Least squares: "uniform" minimizes sum (a_fit - a_k)² (absolute,
#: m/s²); "relative" minimizes sum ((a_fit - a_k) / max(|a_k|, a_eps))², the squared counterpart of
#: Eq. 4. Not least squares: "eq4" minimizes Eq. 4 itself, by linear programming (dynamics.fit.eq4)
WEIGHTINGS = ("uniform", "relative", "eq4")
LEAST_SQUARES_WEIGHTINGS = ("uniform", "relative")


def residual_weights(a_mps2: FloatArray, weighting: str, a_eps_mps2: float = A_EPS_MPS2) -> FloatArray | None:
    """Row weights for :func:`solve_least_squares`: None for "uniform", 1/max(|a_k|, a_eps) for
    "relative" (the floor keeps near-zero samples from dominating; unlike Eq. 4's E they are kept,
    with the floor's weight)."""
    if weighting == "uniform":
        return None
    if weighting == "relative":
        return 1.0 / np.maximum(np.abs(a_mps2), max(a_eps_mps2, 1e-9))
    raise ConfigError("weighting", f"{weighting!r} is not one of {LEAST_SQUARES_WEIGHTINGS}")


def solve_coefficients(design: FloatArray, a_mps2: FloatArray, weighting: str, a_eps_mps2: float) -> FloatArray:
    """Coefficients of ``design @ c ≈ a`` under ``weighting`` (:data:`WEIGHTINGS`). "eq4" uses only
    the samples that Eq. 4 counts (|a_k| >= ``a_eps_mps2``) and minimizes E over them exactly."""
    if weighting == "eq4":
        keep = fit_eq4.counted(a_mps2, a_eps_mps2)
        if int(keep.sum()) < design.shape[1]:
            raise ConfigError(
                "data",
                f"{int(keep.sum())} samples with |a| >= {a_eps_mps2} m/s² cannot determine"
                f" {design.shape[1]} coefficients",
            )
        return fit_eq4.solve_eq4(design[keep], a_mps2[keep])[0]
    if weighting not in WEIGHTINGS:
        raise ConfigError("weighting", f"{weighting!r} is not one of {WEIGHTINGS}")
    return solve_least_squares(design, a_mps2, residual_weights(a_mps2, weighting, a_eps_mps2))


def fold_ids(n: int, k: int, groups: ArrayLike | None = None, seed: int = 0) -> NDArray[np.int64]:
    """Fold index per sample. With ``groups`` (e.g. run ids) whole groups are held out together,
    so correlated samples of one run never sit on both sides; else a seeded random split."""
    rng = np.random.default_rng(seed)
    if groups is not None:
        g = np.asarray(groups)
        uniq, inverse = np.unique(g, return_inverse=True)
        if uniq.size >= k:
            perm = rng.permutation(uniq.size)
            fold_of_group = np.empty(uniq.size, dtype=np.int64)
            fold_of_group[perm] = np.arange(uniq.size) % k
            return fold_of_group[inverse]
    ids = np.arange(n) % k
    rng.shuffle(ids)
    return ids.astype(np.int64)


@dataclass(frozen=True)
class PowerFit:
    """A fitted Eq. 3 polynomial: variable scalings, degrees, coefficients in scaled variables
    (shape (n1+1, …, nr+1)) and its errors."""

    scalings: tuple[Scaling, ...]
    degrees: tuple[int, ...]
    coefficients: FloatArray
    errors: FitErrors
    weighting: str = "relative"

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.scalings)

    @property
    def n_coefficients(self) -> int:
        return int(self.coefficients.size)

    def predict(self, data: Mapping[str, ArrayLike]) -> FloatArray:
        """a [m/s²] at the given variables (no domain clamping; see dynamics.limits for that)."""
        scaled = [s.apply(np.asarray(data[s.name], dtype=np.float64).ravel()) for s in self.scalings]
        return power_design(scaled, self.degrees) @ self.coefficients.ravel()

    def to_limits_dict(self, provenance: FileProvenance) -> dict[str, Any]:
        """The coefficient file (schema of :mod:`dynamics.limits`)."""
        body = {
            "variables": [
                {
                    "name": s.name,
                    "unit": UNITS[s.name],
                    "domain": list(s.domain),
                    "center": s.center,
                    "scale": s.scale,
                }
                for s in self.scalings
            ],
            "degrees": list(self.degrees),
            "coefficients": self.coefficients.tolist(),
            "weighting": self.weighting,
        }
        return coefficient_file(
            "power",
            body,
            self.errors.to_dict(),
            provenance,
        )


def _check_inputs(
    data: Mapping[str, ArrayLike], a_mps2: ArrayLike, variables: Sequence[str], degrees: Sequence[int]
) -> tuple[dict[str, FloatArray], FloatArray]:
    if len(variables) != len(degrees):
        raise ConfigError("degrees", f"{len(degrees)} degrees given for variables {list(variables)}")
    for name in variables:
        if name not in KNOWN_VARIABLES:
            raise ConfigError("variables", f"{name!r} is not one of {KNOWN_VARIABLES}")
    if any(int(d) < 0 for d in degrees):
        raise ConfigError("degrees", "must be >= 0")
    a = np.asarray(a_mps2, dtype=np.float64).ravel()
    cols = {name: np.asarray(data[name], dtype=np.float64).ravel() for name in variables}
    if any(c.size != a.size for c in cols.values()):
        raise ConfigError("data", "variables and accelerations have different lengths")
    n_coef = int(np.prod([int(d) + 1 for d in degrees]))
    if a.size < n_coef:
        raise ConfigError("data", f"{a.size} samples cannot determine {n_coef} coefficients")
    return cols, a


@single_blas_thread
def fit_power(
    data: Mapping[str, ArrayLike],
    a_mps2: ArrayLike,
    degrees: Sequence[int],
    variables: Sequence[str] = KNOWN_VARIABLES,
    *,
    groups: ArrayLike | None = None,
    k_folds: int = 5,
    a_eps_mps2: float = A_EPS_MPS2,
    seed: int = 0,
    weighting: str = "relative",
) -> PowerFit:
    """Fit Eq. 3 with degrees (n1, …, nr) in ``variables`` (order = tensor axes) to samples
    ``a_mps2``. Reports Eq. 4 E, RMSE, max|err| and ``k_folds``-fold cross-validated E (folds by
    ``groups``, e.g. run ids, when given; ``k_folds < 2`` disables CV).

    ``weighting`` (:data:`WEIGHTINGS`): "uniform" is ordinary least squares on the accelerations;
    "relative" weights each residual by 1/max(|a_k|, ``a_eps_mps2``), so the solve minimizes the
    squared relative error that Eq. 4 averages in absolute value (see docs/fitting.md); "eq4" is not
    least squares: it minimizes E of Eq. 4 itself (:mod:`dynamics.fit.eq4`), the lowest E any
    coefficients can give with these degrees on these samples."""
    cols, a = _check_inputs(data, a_mps2, variables, degrees)
    degs = tuple(int(d) for d in degrees)
    scalings = tuple(Scaling.from_data(name, cols[name]) for name in variables)
    scaled = [s.apply(cols[s.name]) for s in scalings]
    design = power_design(scaled, degs)
    coef = solve_coefficients(design, a, weighting, a_eps_mps2)
    pred = design @ coef
    err = pred - a
    e_pct, n_zero = approximation_error_pct(pred, a, a_eps_mps2)
    e_all, _ = approximation_error_pct(pred, a, 0.0)
    cv_e: float | None = None
    if k_folds >= 2:
        folds = fold_ids(a.size, k_folds, groups, seed)
        cv_pred = np.empty_like(a)
        for f in range(k_folds):
            test = folds == f
            if not test.any() or test.all():
                continue
            cv_pred[test] = design[test] @ solve_coefficients(design[~test], a[~test], weighting, a_eps_mps2)
        cv_e = approximation_error_pct(cv_pred, a, a_eps_mps2)[0]
    errors = FitErrors(
        N=int(a.size),
        E_pct=e_pct,
        n_near_zero=n_zero,
        a_eps_mps2=float(a_eps_mps2),
        E_all_pct=e_all,
        rmse_mps2=float(np.sqrt(np.mean(err**2))),
        max_abs_mps2=float(np.max(np.abs(err))),
        cv_E_pct=cv_e,
        cv_folds=k_folds if k_folds >= 2 else None,
    )
    return PowerFit(scalings, degs, coef.reshape(tuple(d + 1 for d in degs)), errors, weighting)


def parse_degrees(text: str) -> tuple[int, ...]:
    """``"6,1,1"`` -> (6, 1, 1). Raises ConfigError."""
    try:
        degrees = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise ConfigError("degrees", f"{text!r} is not a comma-separated list of integers") from None
    if not degrees or any(d < 0 or d > 20 for d in degrees):
        raise ConfigError("degrees", f"{text!r}: each degree must be in 0…20")
    return degrees
