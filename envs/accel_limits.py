"""Per-category loading and checking of the limits models, and fast scalar evaluators for the env step.

The limits models (config ``acceleration_model``, :data:`dynamics.limits.MODELS`):

* ``"envelope"`` (default): the simulator's full-throttle envelope tabulated from standstill over
  speed, slope, load and surface μ (linear in μ between the ice, snow, wet and dry presets),
  the default because it has the best figures of the end-to-end audit (docs/validation.md);
* ``"gear_spline"``: the gear-aware spline fit of dry-road runs (no μ dependence);
* ``"eq3"``: the paper's Eq. 3 polynomial of dry-road runs (no μ dependence), to reproduce the paper.

:class:`LimitsRegistry` holds one limits model, reads ``limits_files`` (keys
V1, V2, V3 only) and the coefficient files of the user categories (config ``categories``,
:mod:`envs.user_categories`) at once and the packaged files of the model on first use, and accepts a
file only if it is filed under its own category, has the model's basis and passes :func:`check_plausible`
(a user category's file also: its load domain holds the category's payload, and it was fitted for the
category's ``vehicle`` if one is given). A step can therefore never meet a NaN or infinite bound.

The environment asks for a_max once per vehicle per simulation frame, with Python floats. The
vectorized :meth:`dynamics.limits.AccelerationLimits.a_max` costs ~30 µs per scalar call (array
set-up dominates), so each vehicle gets a scalar evaluator of its category, load and surface
(:func:`scalar_evaluator`), exact to the library (the tests check each against it to 1e-9):

* :class:`ScalarAmax` (power basis, Eq. 3): the load axis summed out once, the slope axis once per
  distinct grade, then a pure-Python Horner scheme in the speed;
* :class:`ScalarSpline` (gear_spline basis): for each distinct grade the rows combined into one
  piecewise cubic in the speed; a bisection finds the piece;
* :class:`ScalarTable` (table basis, the envelope): the μ axis interpolated out once per file and
  surface (:class:`TablePlanes`, shared by the registry), then bilinear in speed and slope on the
  vehicle's two load nodes (O(1) cells on evenly spaced grids) and linear in 1 / (m_0 + m_d), the
  end speed likewise, above which a positive bound is 0.

On a fixed slope every evaluator is a function of the speed alone, its ``speed_curve(slope_deg)``,
bitwise equal to the evaluator at that slope: for the table the slope's speed columns of the
vehicle's two load nodes (shared per file, surface and slope), for the others the slope's
polynomial or pieces. An evaluator asked again on the slope of its previous call uses them; the
traffic of a level road and a vehicle on a constant grade use their curves
(:meth:`envs.bounds.VehicleBound.upper_curve`, :class:`envs.bounds.SlopeCache`).

Every evaluator clamps its inputs to the file's domain as the library does. The power and spline
fits are of dry-asphalt runs and do not depend on the surface; the envelope is tabulated per
surface preset and interpolated in μ between them.

Grade convention: the environments speak ``grade_pct`` (rise/run x 100); the fitted limits take
``slope_deg``. :func:`grade_pct_to_slope_deg` is the one place where that conversion happens.
"""

from __future__ import annotations

import bisect
import functools
import math
import os
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.limits import (
    MODELS,
    AccelerationLimits,
    check_a_max_range,
    load_limits,
    load_model_limits,
    packaged_name,
)
from envs.categories import CATEGORIES, SHIPPED_FLEET, Fleet
from envs.checks import choice, mapping, show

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

    __slots__ = ("_c2", "_v_lo", "_v_hi", "_v_c", "_v_s", "_s_lo", "_s_hi", "_s_c", "_s_s", "_cache", "_cs", "_cpoly")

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
        self._cs = math.nan  # the slope of the last call, and its polynomial in the speed
        self._cpoly: tuple[float, ...] = ()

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

    def speed_curve(self, slope_deg: float, nan_speed_mps: float = math.nan) -> Callable[[float], float]:
        """a_max [m/s²] on ``slope_deg`` [deg] as a function of the speed [m/s] alone: the Horner scheme
        of :meth:`__call__` on that slope's polynomial, bitwise equal to it; a NaN speed is evaluated
        at ``nan_speed_mps`` [m/s] (NaN: NaN out, as here)."""
        poly = self._speed_poly(slope_deg)
        v_lo, v_hi, v_c, v_s = self._v_lo, self._v_hi, self._v_c, self._v_s

        def curve(v_mps: float) -> float:
            if v_mps != v_mps:
                v_mps = nan_speed_mps
            u = ((v_hi if v_mps > v_hi else (v_lo if v_mps < v_lo else v_mps)) - v_c) / v_s
            acc = 0.0
            for c in poly:
                acc = acc * u + c
            return acc

        return curve

    def __call__(self, v_mps: float, slope_deg: float) -> float:
        """a_max [m/s²] at speed ``v_mps`` [m/s] (clamped to the fitted domain) on ``slope_deg``."""
        if slope_deg == self._cs:
            poly = self._cpoly
        else:
            poly = self._cpoly = self._speed_poly(slope_deg)
            self._cs = slope_deg
        v = self._v_hi if v_mps > self._v_hi else (self._v_lo if v_mps < self._v_lo else v_mps)
        u = (v - self._v_c) / self._v_s
        acc = 0.0
        for c in poly:
            acc = acc * u + c
        return acc


def _clamp(x: float, lo: float, hi: float) -> float:
    return hi if x > hi else (lo if x < lo else x)


class ScalarSpline:
    """a_max(v, slope) [m/s²] of one vehicle with a fixed load, gear_spline basis, on Python floats."""

    __slots__ = ("_lim", "_load", "_v_lo", "_v_hi", "_s_lo", "_s_hi", "_has_slope", "_cache", "_cs", "_cpieces")

    def __init__(self, limits: AccelerationLimits, load_kg: float) -> None:
        assert limits.spline is not None
        self._lim = limits
        names = [var.name for var in limits.variables]
        self._load = _clamp(load_kg, *limits.domain("load_kg")) if "load_kg" in names else None
        self._v_lo, self._v_hi = limits.domain("v_mps")
        self._s_lo, self._s_hi = limits.domain("slope_deg")
        self._has_slope = math.isfinite(self._s_lo)
        self._cache: dict[float | None, tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]] = {}
        self._cs = math.nan  # the slope of the last call, and its pieces
        self._cpieces: tuple[tuple[float, ...], tuple[tuple[float, ...], ...]] = ((), ())

    def _pieces(self, slope_deg: float | None) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
        """Breakpoints and per-piece cubic coefficients (highest power first, in v - breakpoint)."""
        pieces = self._cache.get(slope_deg)
        if pieces is None:
            from scipy.interpolate import BSpline, PPoly

            spline = self._lim.spline
            assert spline is not None
            weights = spline.term_weights(slope_deg, self._load)
            coef = sum(w * row for w, row in zip(weights, self._lim.coefficients, strict=True))
            pp = PPoly.from_spline(BSpline(np.asarray(spline.knots), coef, spline.degree, extrapolate=True))
            pieces = (tuple(float(x) for x in pp.x), tuple(tuple(float(c) for c in col) for col in pp.c.T))
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[slope_deg] = pieces
        return pieces

    def speed_curve(self, slope_deg: float, nan_speed_mps: float = math.nan) -> Callable[[float], float]:
        """a_max [m/s²] on ``slope_deg`` [deg] as a function of the speed [m/s] alone: :meth:`__call__`
        at that slope; a NaN speed is evaluated at ``nan_speed_mps`` [m/s] (NaN: NaN out, as here)."""
        return functools.partial(self._on_slope, slope_deg, nan_speed_mps)

    def _on_slope(self, slope_deg: float, nan_speed_mps: float, v_mps: float) -> float:
        return self(nan_speed_mps if v_mps != v_mps else v_mps, slope_deg)

    def __call__(self, v_mps: float, slope_deg: float) -> float:
        """a_max [m/s²] at speed ``v_mps`` [m/s] and ``slope_deg`` [deg], both clamped to the domain."""
        if slope_deg == self._cs:
            breaks, coefs = self._cpieces
        else:
            breaks, coefs = self._cpieces = self._pieces(
                _clamp(slope_deg, self._s_lo, self._s_hi) if self._has_slope else None)
            self._cs = slope_deg
        v = _clamp(v_mps, self._v_lo, self._v_hi)
        i = min(max(bisect.bisect_right(breaks, v) - 1, 0), len(coefs) - 1)
        u = v - breaks[i]
        acc = 0.0
        for c in coefs[i]:
            acc = acc * u + c
        return acc


def _uniform(grid: tuple[float, ...]) -> float:
    """The step of an evenly spaced grid (0.0 if it is not evenly spaced or has one node)."""
    if len(grid) < 2:
        return 0.0
    steps = np.diff(np.asarray(grid))
    return float(steps[0]) if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0) else 0.0


class TablePlanes:
    """A table-basis file on one surface: per load node the (speed x slope) plane and the end speeds
    over the slopes as Python lists, and the speed and slope grids; the per-slope speed columns
    (:meth:`columns`) are cached. Built once per (file, μ) and shared by every vehicle's
    :class:`ScalarTable`."""

    __slots__ = ("v", "s", "dv", "ds", "by_load", "end_by_load", "_planes", "_columns", "_inv_load", "_mass_kg",
                 "_load_lo", "_load_hi")

    def __init__(self, limits: AccelerationLimits, surface_mu: float) -> None:
        table = limits.table
        assert table is not None
        planes = table.mu_planes(limits.coefficients, surface_mu)  # (speed, slope, load)
        self.v, self.s = table.v_mps, table.slope_deg
        self.dv, self.ds = _uniform(self.v), _uniform(self.s)
        self.by_load: list[list[list[float]]] = [planes[:, :, k].tolist() for k in range(planes.shape[2])]
        ends = table.end_speed_planes(surface_mu)  # (slope, load); without: the last speed, never exceeded
        self.end_by_load: list[list[float]] = (
            [[float(self.v[-1])] * len(self.s) for _ in range(planes.shape[2])] if ends is None
            else [ends[:, k].tolist() for k in range(planes.shape[2])])
        self._planes = planes
        self._columns: dict[float, tuple[list[list[float]], list[float]]] = {}
        self._mass_kg = table.mass_kg
        self._inv_load = (1.0 / (table.mass_kg + np.asarray(table.load_kg)))[::-1].tolist()  # increasing
        self._load_lo, self._load_hi = limits.domain("load_kg")

    def load_cell(self, load_kg: float) -> tuple[int, int, float]:
        """Lower and upper load node and the upper node's weight for ``load_kg`` [kg] (clamped to the
        domain): :meth:`dynamics.limits.TableBasis.load_cell` on a Python float, the same operations."""
        inv = self._inv_load
        n = len(inv)
        if n == 1:
            return 0, 0, 0.0
        x = _clamp(1.0 / (self._mass_kg + _clamp(load_kg, self._load_lo, self._load_hi)), inv[0], inv[-1])
        i = min(max(bisect.bisect_right(inv, x) - 1, 0), n - 2)
        w_rev = (x - inv[i]) / (inv[i + 1] - inv[i])
        k = n - 2 - i
        return k, k + 1, 1.0 - w_rev

    @staticmethod
    def cell(grid: tuple[float, ...], step: float, x: float) -> tuple[int, int, float]:
        """Lower and upper node of the cell holding ``x`` (clamped to the grid) and the upper node's weight;
        O(1) on an evenly spaced grid (``step`` > 0), a bisection otherwise."""
        n = len(grid)
        if n == 1:
            return 0, 0, 0.0
        if x != x:  # NaN in, NaN out (as the library)
            return 0, 1, math.nan
        x = _clamp(x, grid[0], grid[-1])
        if step > 0.0:
            i = min(int((x - grid[0]) / step), n - 2)
        else:
            i = min(bisect.bisect_right(grid, x) - 1, n - 2)
        return i, i + 1, (x - grid[i]) / (grid[i + 1] - grid[i])

    def columns(self, slope_deg: float) -> tuple[list[list[float]], list[float]]:
        """Per load node: a [m/s²] at every speed node and the end speed [m/s] on ``slope_deg`` [deg]
        (clamped), linear in the slope with the float operations of :meth:`ScalarTable.__call__`, so a
        curve built from them is bitwise that evaluator at this slope. Cached per slope (not NaN)."""
        cols = self._columns.get(slope_deg)
        if cols is None:
            j0, j1, ws = self.cell(self.s, self.ds, slope_deg)
            p = self._planes
            a = p[:, j0, :] + ws * (p[:, j1, :] - p[:, j0, :])  # (speed, load)
            cols = (a.T.tolist(), [e[j0] + ws * (e[j1] - e[j0]) for e in self.end_by_load])
            if len(self._columns) > 256:
                self._columns.clear()
            self._columns[slope_deg] = cols
        return cols


def _cap_speed(end_v_mps: float, grid: tuple[float, ...]) -> float:
    """The speed [m/s] above which an unclamped query is capped: the table caps where the speed clamped
    to ``grid`` exceeds the end speed ``end_v_mps`` [m/s] (:func:`dynamics.limits.cap_past_end`)."""
    if end_v_mps >= grid[-1]:
        return math.inf
    return -math.inf if end_v_mps < grid[0] else end_v_mps


def _table_curve(grid: tuple[float, ...], step: float, lo: list[float], hi: list[float], wl: float,
                 cap_mps: float, nan_speed_mps: float) -> Callable[[float], float]:
    """a [m/s²] as a function of the speed [m/s] alone: linear between the speed nodes ``grid`` (evenly
    spaced by ``step`` > 0, or found by bisection) in the columns ``lo`` and ``hi`` of two load nodes,
    mixed with the upper node's weight ``wl``, and capped at 0 above ``cap_mps`` (:func:`_cap_speed`);
    a NaN speed is evaluated at ``nan_speed_mps`` (NaN: NaN out). The cell and weight are those of
    :meth:`TablePlanes.cell`, the float operations those of :meth:`ScalarTable.__call__` (class docstring)."""
    g0, g_last, n2 = grid[0], grid[-1], len(grid) - 2

    def curve(v_mps: float) -> float:
        if g0 < v_mps < g_last:
            x = v_mps
            i = int((x - g0) / step) if step > 0.0 else bisect.bisect_right(grid, x) - 1
            if i > n2:
                i = n2
        elif v_mps >= g_last:
            x, i = g_last, n2
        elif v_mps <= g0:
            x, i = g0, 0
        else:  # NaN
            return math.nan if nan_speed_mps != nan_speed_mps else curve(nan_speed_mps)
        wv = (x - grid[i]) / (grid[i + 1] - grid[i])
        out = lo[i] + wv * (lo[i + 1] - lo[i])
        if wl != 0.0:
            out = out + wl * (hi[i] + wv * (hi[i + 1] - hi[i]) - out)
        return 0.0 if out > 0.0 and v_mps > cap_mps else out

    return curve


class ScalarTable:
    """a_max(v, slope) [m/s²] of one vehicle with a fixed load on a fixed surface, table basis, on Python floats:
    bilinear in speed and slope on the two load nodes' planes of :class:`TablePlanes`, then linear in
    1 / (m_0 + m_d) between them, as the library interpolates; the end speed likewise, above which a
    positive bound is 0 (:func:`dynamics.limits.cap_past_end`).

    **The speed curve** (:meth:`speed_curve`). On a fixed slope the bound is a function of the speed
    alone, linear between the table's speed nodes: the slope's speed columns of the vehicle's two load
    nodes (:meth:`TablePlanes.columns`, shared by all vehicles), mixed in the load, and the end speed.
    The columns hold exactly the values the bilinear evaluation computes at the speed nodes, with the
    same float operations, so the curve gives bitwise the bound of the full evaluation. A vehicle that
    asks twice in a row on one slope (the level major road, a straight approach) is evaluated on that
    slope's curve from then on; a new slope (a turn's changing grade) is evaluated in full."""

    __slots__ = ("_p", "_k", "_lo", "_hi", "_lo_end", "_hi_end", "_wl", "_cs", "_curve", "_miss")

    def __init__(self, limits: AccelerationLimits, load_kg: float, surface_mu: float,
                 planes: TablePlanes | None = None) -> None:
        self._p = TablePlanes(limits, surface_mu) if planes is None else planes
        k, k1, wl = self._p.load_cell(load_kg)
        self._k = (k, k1)
        self._lo, self._hi = self._p.by_load[k], self._p.by_load[k1]
        self._lo_end, self._hi_end = self._p.end_by_load[k], self._p.end_by_load[k1]
        self._wl = wl
        self._cs = math.nan  # the slope of the current speed curve (NaN: none yet)
        self._curve: Callable[[float], float] = math.fabs
        self._miss = math.nan  # the slope of the last full evaluation

    def speed_curve(self, slope_deg: float, nan_speed_mps: float = math.nan) -> Callable[[float], float]:
        """a_max [m/s²] on ``slope_deg`` [deg] as a function of the speed [m/s] alone, bitwise equal to
        this evaluator at that slope (class docstring); a NaN speed is evaluated at ``nan_speed_mps``
        [m/s] (NaN: NaN out, as here)."""
        if slope_deg != slope_deg:
            return lambda v_mps: math.nan
        p = self._p
        cols, ends = p.columns(slope_deg)
        k, k1 = self._k
        end = ends[k] if self._wl == 0.0 else ends[k] + self._wl * (ends[k1] - ends[k])
        return _table_curve(p.v, p.dv, cols[k], cols[k1], self._wl, _cap_speed(end, p.v), nan_speed_mps)

    def __call__(self, v_mps: float, slope_deg: float) -> float:
        """a_max [m/s²] at speed ``v_mps`` [m/s] and ``slope_deg`` [deg], both clamped to the table."""
        if slope_deg != self._cs:
            if slope_deg != self._miss:
                self._miss = slope_deg
                return self._full(v_mps, slope_deg)
            self._curve = self.speed_curve(slope_deg)
            self._cs = slope_deg
        return self._curve(v_mps)

    def _end_speed(self, j0: int, j1: int, ws: float) -> float:
        """The vehicle's end speed [m/s] in the slope cell (j0, j1, ws), as :meth:`TablePlanes.columns`."""
        lo = self._lo_end[j0] + ws * (self._lo_end[j1] - self._lo_end[j0])
        if self._wl == 0.0:
            return lo
        return lo + self._wl * (self._hi_end[j0] + ws * (self._hi_end[j1] - self._hi_end[j0]) - lo)

    def _full(self, v_mps: float, slope_deg: float) -> float:
        """a_max [m/s²] bilinear in speed and slope on both load nodes, capped past the end speed."""
        p = self._p
        i0, i1, wv = p.cell(p.v, p.dv, v_mps)
        j0, j1, ws = p.cell(p.s, p.ds, slope_deg)
        r0, r1 = self._lo[i0], self._lo[i1]
        lo = r0[j0] + ws * (r0[j1] - r0[j0])
        out = lo + wv * (r1[j0] + ws * (r1[j1] - r1[j0]) - lo)
        if self._wl != 0.0:
            r0, r1 = self._hi[i0], self._hi[i1]
            lo = r0[j0] + ws * (r0[j1] - r0[j0])
            out = out + self._wl * (lo + wv * (r1[j0] + ws * (r1[j1] - r1[j0]) - lo) - out)
        return 0.0 if out > 0.0 and v_mps > _cap_speed(self._end_speed(j0, j1, ws), p.v) else out


#: a scalar evaluator: a_max [m/s²] of one vehicle at (v_mps [m/s], slope_deg [deg])
Evaluator = Callable[[float, float], float]


def scalar_evaluator(limits: AccelerationLimits, load_kg: float, surface_mu: float = 1.0,
                     planes: TablePlanes | None = None) -> Evaluator:
    """The scalar evaluator of ``limits`` for a vehicle carrying ``load_kg`` [kg] on a surface of peak
    friction ``surface_mu`` [-] (an input of the table basis only; ``planes``: its shared planes)."""
    if limits.table is not None:
        return ScalarTable(limits, load_kg, surface_mu, planes)
    if limits.spline is not None:
        return ScalarSpline(limits, load_kg)
    return ScalarAmax(limits, load_kg)


#: the largest sum of |coefficient| x |u|^power over a file's domain [m/s²]. The sum bounds |a_max|
#: everywhere on the domain, so an evaluation can neither overflow nor lose all its digits; the
#: packaged fits have 4-21 m/s². Engineering bound (10^6: far above any usable fit).
MAX_COEFFICIENT_SUM_MPS2 = 1e6
#: config ``acceleration_model``: the model with the best audit figures (docs/validation.md)
DEFAULT_MODEL = "envelope"


def check_model(value: object) -> str:
    """Config ``acceleration_model``: one of :data:`dynamics.limits.MODELS`; ConfigError otherwise."""
    return choice("acceleration_model", value, tuple(MODELS))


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
    """Each category's limits under one model; ``limits_files`` overrides the packaged files, ``fleet`` (config
    ``categories``, :func:`envs.user_categories.parse_categories`) adds the user categories' files.

    A file given in ``limits_files`` or by a user category is loaded and checked at once; a packaged file
    on first use. Every file must be filed under its own category (a V3 file given as V1 is refused), have
    the basis of ``model`` (:data:`dynamics.limits.MODELS`; a user file may carry it in its ``models``
    section, :func:`dynamics.limits.load_model_limits`) and pass :func:`check_plausible`; a user category's
    file must also hold its payload in its load domain and be fitted for its ``vehicle`` if given."""

    def __init__(self, limits_files: Mapping[str, str | os.PathLike[str]] | None = None,
                 model: str = DEFAULT_MODEL, fleet: Fleet | None = None) -> None:
        self.model = check_model(model)
        #: the categories this registry holds files for: the shipped ones and the user's
        self.fleet = SHIPPED_FLEET if fleet is None else fleet
        files = mapping("limits_files", {} if limits_files is None else limits_files, LIMITS_KEYS)
        self._files: dict[str, str] = {key: _existing_file(f"limits_files.{key}", path)
                                       for key, path in files.items()}
        self._user: dict[str, str] = dict(self.fleet.limits_files)
        self._limits: dict[str, AccelerationLimits] = {}
        self._evaluators: dict[tuple[str, float, float], Evaluator] = {}
        self._planes: dict[tuple[str, float], TablePlanes] = {}
        for key in (*self._files, *self._user):
            self.limits(key)

    def limits(self, key: str) -> AccelerationLimits:
        """The limits of category key ``key`` (ConfigError if neither packaged nor given)."""
        lim = self._limits.get(key)
        if lim is None:
            lim = self._load_user(key) if key in self._user else self._load(key)
            self._limits[key] = lim
        return lim

    def _load(self, key: str) -> AccelerationLimits:
        """Load and check the file of ``key``: the given one, or the packaged one of the model."""
        field = f"limits_files.{key}"
        given = self._files.get(key)
        try:
            lim = load_limits(packaged_name(key, self.model) if given is None else given)
        except ConfigError as err:
            if given is not None:
                raise ConfigError(field, _one_line(str(err))) from None
            raise ConfigError(
                field,
                f"{_one_line(err.problem)}. Pass config 'limits_files': "
                f"{{'{key}': '/path/limits_{key.lower()}.json'}} "
                "or install the packaged coefficient files (dynamics/data/)",
            ) from None
        origin = f"packaged limits {key} ({self.model})" if given is None else given
        self._check(lim, key, field, origin)
        return lim

    def _load_user(self, key: str) -> AccelerationLimits:
        """Load and check user category ``key``'s file under the model (its top level or its ``models`` section)."""
        field, path = f"categories.{key}.limits_file", self._user[key]
        try:
            lim = load_model_limits(path, self.model)
        except ConfigError as err:
            raise ConfigError(field, _one_line(str(err))) from None
        if lim.category != key:
            raise ConfigError(field, f"{path} is a coefficient file of category {show(lim.category)}, not {key}: name "
                                     f"the category {lim.category!r}, or write the file with maxaccel limits "
                                     f"--category {key}")
        self._check(lim, key, field, path)
        cat = self.fleet.categories[key]
        top = lim.domain("load_kg")[1]
        if cat.max_load_kg > top + 1e-9:
            raise ConfigError(f"categories.{key}.payload_kg", f"{cat.max_load_kg:g} kg is above the top of the load "
                                                               f"domain of {path}, {top:g} kg; give at most that")
        expected, found = self.fleet.vehicles.get(key), lim.meta.get("vehicle")
        if expected is not None and found != expected:
            raise ConfigError(f"categories.{key}.vehicle",
                              f"{path} was fitted for vehicle {show(found)}, not {expected!r}")
        return lim

    def _check(self, lim: AccelerationLimits, key: str, field: str, origin: str) -> None:
        """ConfigError naming ``field`` unless ``lim`` is filed under ``key``, has the model's basis and is
        plausible."""
        if lim.category != key:
            raise ConfigError(field, f"{origin} is a coefficient file of category {show(lim.category)}, not {key}")
        basis, expected = lim.meta.get("basis", "power"), MODELS[self.model][0]
        if basis != expected:
            raise ConfigError(field, f"{origin} has basis {show(basis)}, but acceleration_model "
                                     f"{show(self.model)} needs basis {show(expected)}")
        if basis == "power":  # spline and table values lie between their nodes', range-checked by load_limits
            check_plausible(lim, field, origin)

    def evaluator(self, key: str, load_kg: float, surface_mu: float = 1.0) -> Evaluator:
        """A cached :func:`scalar_evaluator` for (category key, load [kg], surface μ [-])."""
        ev = self._evaluators.get((key, load_kg, surface_mu))
        if ev is None:
            lim = self.limits(key)
            planes = None
            if lim.table is not None:
                planes = self._planes.get((key, surface_mu))
                if planes is None:
                    planes = self._planes[(key, surface_mu)] = TablePlanes(lim, surface_mu)
            ev = scalar_evaluator(lim, load_kg, surface_mu, planes)
            if len(self._evaluators) > 4096:
                self._evaluators.clear()
            self._evaluators[(key, load_kg, surface_mu)] = ev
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
