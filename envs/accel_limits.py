"""Per-category loading and checking of the fitted a_max(v, slope, load), and a fast scalar evaluator.

:class:`LimitsRegistry` reads ``limits_files`` (keys V1, V2, V3 only) at once and the packaged files
on first use, and accepts a file only if it is filed under its own category, uses the power basis
and passes :func:`check_plausible`: a_max is finite everywhere on the domain by construction and
plausible on a grid over it. A step can therefore never meet a NaN or infinite bound.

The environment asks for a_max once per vehicle per simulation frame, with Python floats. The
vectorized :meth:`dynamics.limits.AccelerationLimits.a_max` costs ~30 µs per scalar call (array
set-up dominates), so each vehicle gets a :class:`ScalarAmax`: the load axis is summed out once
(the load of a vehicle is fixed), the slope axis once per distinct grade, and what remains is a
pure-Python Horner scheme in the speed (7 multiply-adds for n1 = 6). It is exact: it clamps to
the fitted domain like the library does, and the tests check it against the library to 1e-9.

Grade convention: the environments speak ``grade_pct`` (rise/run x 100); the fitted limits take
``slope_deg``. :func:`grade_pct_to_slope_deg` is the one place where that conversion happens.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.limits import AccelerationLimits, check_a_max_range, load_limits
from envs.categories import CATEGORIES
from envs.checks import mapping, show

_CANONICAL = ("v_mps", "slope_deg", "load_kg")


def grade_pct_to_slope_deg(grade_pct: float) -> float:
    """Road grade [%] (100 x rise / run) to slope angle [deg]: degrees(atan(grade_pct / 100))."""
    return math.degrees(math.atan(grade_pct / 100.0))


def slope_deg_to_grade_pct(slope_deg: float) -> float:
    """Inverse of :func:`grade_pct_to_slope_deg`."""
    return 100.0 * math.tan(math.radians(slope_deg))


#: (domain low, domain high, center, scale) of one axis of a fitted limit
Axis = tuple[float, float, float, float]


def _canonical(limits: AccelerationLimits) -> tuple[NDArray[np.float64], dict[str, Axis]]:
    """The coefficient tensor in canonical axis order (v, slope, load), a missing axis with degree 0,
    and every canonical axis (a missing one: unbounded domain, center 0, scale 1)."""
    coef: NDArray[np.float64] = np.asarray(limits.coefficients, dtype=np.float64)
    names = [var.name for var in limits.variables]
    for name in _CANONICAL:
        if name not in names:
            coef = coef[..., np.newaxis]
            names.append(name)
    coef = np.transpose(coef, [names.index(n) for n in _CANONICAL])
    dom = {var.name: var for var in limits.variables}
    axes: dict[str, Axis] = {name: (-math.inf, math.inf, 0.0, 1.0) for name in _CANONICAL}
    for name, var in dom.items():
        axes[name] = (var.domain[0], var.domain[1], var.center, var.scale)
    return coef, axes


class ScalarAmax:
    """a_max(v, slope) [m/s²] of one vehicle with a fixed load, evaluated on Python floats."""

    __slots__ = ("_c2", "_v_lo", "_v_hi", "_v_c", "_v_s", "_s_lo", "_s_hi", "_s_c", "_s_s", "_cache")

    def __init__(self, limits: AccelerationLimits, load_kg: float) -> None:
        coef, axes = _canonical(limits)
        l_lo, l_hi, l_c, l_s = axes["load_kg"]
        u_load = (min(max(load_kg, l_lo), l_hi) - l_c) / l_s
        powers = u_load ** np.arange(coef.shape[2])
        c2 = coef @ powers  # shape (n1 + 1, n2 + 1): coefficient of u_v^i u_s^j
        self._c2 = c2
        self._v_lo, self._v_hi, self._v_c, self._v_s = axes["v_mps"]
        self._s_lo, self._s_hi, self._s_c, self._s_s = axes["slope_deg"]
        self._cache: dict[float, tuple[float, ...]] = {}

    def _speed_poly(self, slope_deg: float) -> tuple[float, ...]:
        """Coefficients over u_v (highest power first) for one slope, cached."""
        poly = self._cache.get(slope_deg)
        if poly is None:
            u_s = (min(max(slope_deg, self._s_lo), self._s_hi) - self._s_c) / self._s_s
            coeffs = self._c2 @ (u_s ** np.arange(self._c2.shape[1]))
            poly = tuple(float(c) for c in coeffs[::-1])
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[slope_deg] = poly
        return poly

    def __call__(self, v_mps: float, slope_deg: float) -> float:
        """a_max [m/s²] at speed ``v_mps`` [m/s] (clamped to the fitted domain) on ``slope_deg``."""
        poly = self._speed_poly(slope_deg)
        v = self._v_hi if v_mps > self._v_hi else (self._v_lo if v_mps < self._v_lo else v_mps)
        u = (v - self._v_c) / self._v_s
        acc = 0.0
        for c in poly:
            acc = acc * u + c
        return acc


#: the largest sum of |coefficient| x |u|^power over a file's domain [m/s²]. The sum bounds |a_max|
#: everywhere on the domain, so an evaluation can neither overflow nor lose all its digits; the
#: packaged fits have 4-21 m/s². Engineering bound (10^6: far above any usable fit).
MAX_COEFFICIENT_SUM_MPS2 = 1e6
#: the keys of config ``limits_files``: the categories' coefficient-file keys
LIMITS_KEYS = tuple(sorted({cat.limits_key for cat in CATEGORIES.values()}))


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _widest_u(axis: Axis) -> float:
    """The largest |u| (scaled coordinate) on one axis' domain (0 for an axis the file does not have)."""
    lo, hi, center, scale = axis
    if not math.isfinite(lo):
        return 0.0
    return max(abs(lo - center), abs(hi - center)) / scale


def check_plausible(limits: AccelerationLimits, field: str, origin: str) -> None:
    """ConfigError naming ``field`` unless a_max of ``limits`` (power basis) is finite and plausible.

    Finite by construction: the sum of |c_ijk| |u_v|^i |u_s|^j |u_l|^k at the domain's widest point
    bounds |a_max| (and every partial sum of the step-time Horner scheme) on the whole domain, and
    the step-time evaluator clamps every input to the domain; the sum must stay below
    :data:`MAX_COEFFICIENT_SUM_MPS2`. Plausible: a_max inside :data:`PLAUSIBLE_A_MAX_MPS2` on a grid of
    the whole domain (:func:`dynamics.limits.check_a_max_range`, the check every coefficient file passes)."""
    coef, axes = _canonical(limits)
    widest = [_widest_u(axes[name]) for name in _CANONICAL]
    with np.errstate(all="ignore"):
        weights = [w ** np.arange(d) for w, d in zip(widest, coef.shape, strict=True)]
        bound = float(np.einsum("ijk,i,j,k->", np.abs(coef), *weights))
    if not bound <= MAX_COEFFICIENT_SUM_MPS2:
        raise ConfigError(field, f"{origin}: its coefficients sum to {bound:.3g} m/s² over the domain "
                                 f"(at most {MAX_COEFFICIENT_SUM_MPS2:g}): a_max could overflow")
    try:  # the range check every coefficient file passes (dynamics.limits), under the env's field
        check_a_max_range(limits, origin)
    except ConfigError as err:
        raise ConfigError(field, f"{origin}: {err.problem}") from None


class LimitsRegistry:
    """Each category's fitted limits; ``limits_files`` overrides the packaged files.

    A file given in ``limits_files`` is loaded and checked at once; a packaged file on first use.
    Every file must be filed under its own category (a V3 file given as V1 is refused), use the
    power basis (the step-time evaluator :class:`ScalarAmax`) and pass :func:`check_plausible`."""

    def __init__(self, limits_files: Mapping[str, str | os.PathLike[str]] | None = None) -> None:
        files = mapping("limits_files", {} if limits_files is None else limits_files, LIMITS_KEYS)
        self._files: dict[str, str] = {key: _existing_file(f"limits_files.{key}", path)
                                       for key, path in files.items()}
        self._limits: dict[str, AccelerationLimits] = {}
        self._evaluators: dict[tuple[str, float], ScalarAmax] = {}
        for key in self._files:
            self.limits(key)

    def limits(self, key: str) -> AccelerationLimits:
        """The fitted limits for category key ``key`` (ConfigError if neither packaged nor given)."""
        lim = self._limits.get(key)
        if lim is None:
            lim = self._load(key)
            self._limits[key] = lim
        return lim

    def _load(self, key: str) -> AccelerationLimits:
        """Load and check the file of ``key``: the given one, or the packaged one."""
        field = f"limits_files.{key}"
        given = self._files.get(key)
        try:
            lim = load_limits(key if given is None else given)
        except ConfigError as err:
            if given is not None:
                raise ConfigError(field, _one_line(str(err))) from None
            raise ConfigError(
                field,
                f"{_one_line(err.problem)}. Pass config 'limits_files': "
                f"{{'{key}': '/path/limits_{key.lower()}.json'}} "
                "or install the packaged coefficient files (dynamics/data/)",
            ) from None
        origin = f"packaged limits {key}" if given is None else given
        if lim.category != key:
            raise ConfigError(field, f"{origin} is a coefficient file of category {show(lim.category)}, not {key}")
        basis = lim.meta.get("basis", "power")
        if basis != "power":
            raise ConfigError(field, f"{origin}: the envs evaluate the power basis (Eq. 3) only, not {show(basis)}")
        check_plausible(lim, field, origin)
        return lim

    def evaluator(self, key: str, load_kg: float) -> ScalarAmax:
        """A cached :class:`ScalarAmax` for (category key, load)."""
        ev = self._evaluators.get((key, load_kg))
        if ev is None:
            ev = ScalarAmax(self.limits(key), load_kg)
            if len(self._evaluators) > 4096:
                self._evaluators.clear()
            self._evaluators[(key, load_kg)] = ev
        return ev


def _existing_file(field: str, path: object) -> str:
    """``path`` (a string or path object) as an absolute path to an existing file; ConfigError otherwise.

    Absolute, so that a file named like a packaged category (``V1``) is never read as that category."""
    if not isinstance(path, str | os.PathLike):
        raise ConfigError(field, f"must be the path of a coefficient file, got {show(path)}")
    text = os.fspath(path)
    if not isinstance(text, str) or not os.path.isfile(text):
        raise ConfigError(field, f"no such coefficient file: {show(text)}")
    return os.path.abspath(text)
