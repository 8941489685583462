"""Export fitted a_max(v, slope, load) limits as Vissim maximum-acceleration functions (pure functions).

Layout followed: Vissim's acceleration-function data points, one row per point with speed
``x`` [km/h], median acceleration ``y`` [m/s²] and the two limiting curves ``yMin``/``yMax`` [m/s²]
(PTV Vissim COM ``MaxAccelerationFunctions.AddMaxAccelerationFunction(Key, AccelFuncDataPts)`` with
AccelFuncDataPts = (X1 speed, Y1 acceleration, YMin1, YMax1, X2, ...); the same x/y/yMin/yMax
attributes as the ``accelerationFunctionDataPoint`` elements of ``maxAccelerationFunction`` in an
.inpx file). One function per (category, load, slope class); yMin = y = yMax because a_max is a
deterministic vehicle limit (Vissim otherwise places a vehicle between the curves at random, or by
power/weight for HGV types — Vissim 2024 help, "Stochastic distribution of values for maximum
acceleration and deceleration").

Vissim itself lowers the maximum acceleration by 0.1 m/s² per percent of link gradient (same help
page). So that a vehicle on a link of the class gradient ends up at our a_max, ``y`` is
gradient-compensated: y = a_max(v, α) + 0.1·G with G = 100·tan α [%]. The uncompensated a_max and
the value Vissim's own rule would give from the flat curve are written alongside for comparison.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dynamics.errors import ConfigError
from dynamics.export.sumo import SlopeClass
from dynamics.limits import AccelerationLimits

#: Vissim's built-in gradient adjustment of maximum acceleration [m/s² per % gradient]
#: (PTV Vissim 2024 help, "Using acceleration and deceleration functions": −0.1 m/s² per % incline)
VISSIM_GRADIENT_MPS2_PER_PCT = 0.1
#: speed grid step of the exported functions [km/h], and its range: 0.1 km/h gives ≈ 2000 points
#: over a 200 km/h domain, 50 km/h still 4 (Vissim's own default functions use ≈ 10 km/h steps)
DEFAULT_STEP_KMH = 5.0
STEP_RANGE_KMH = (0.1, 50.0)
COLUMNS = ("function_no", "name", "category", "load_kg", "slope_lo_deg", "slope_hi_deg", "slope_deg",
           "gradient_pct", "x_kmh", "y_mps2", "ymin_mps2", "ymax_mps2", "a_max_mps2",
           "vissim_rule_from_flat_mps2")


@dataclass(frozen=True)
class VissimPoint:
    """One data point: speed [km/h], Vissim input y (= yMin = yMax) [m/s²], our a_max [m/s²] and
    the flat curve with Vissim's gradient rule applied [m/s²]."""

    x_kmh: float
    y_mps2: float
    a_max_mps2: float
    vissim_rule_from_flat_mps2: float


@dataclass(frozen=True)
class VissimFunction:
    """A maximum-acceleration function for one category, load [kg] and slope class."""

    number: int
    name: str
    category: str
    load_kg: float
    slope_class: SlopeClass
    gradient_pct: float
    points: tuple[VissimPoint, ...]


def make_functions(limits: AccelerationLimits, load_kgs: Sequence[float], classes: Sequence[SlopeClass],
                   step_kmh: float = DEFAULT_STEP_KMH, first_number: int = 1) -> list[VissimFunction]:
    """Functions for every load [kg] × slope class, on a speed grid 0, step_kmh, … up to the end
    of the fitted speed domain. Negative a_max (above the balance speed) is kept: Vissim accepts
    negative values in acceleration functions (decelerations are negative accelerations)."""
    lo, hi = STEP_RANGE_KMH
    if not (math.isfinite(step_kmh) and lo <= step_kmh <= hi):
        raise ConfigError("--step-kmh", f"must be a number within {lo:g}…{hi:g} km/h, got {step_kmh!r}")
    v_hi = limits.domain("v_mps")[1]
    l_lo, l_hi = limits.domain("load_kg")
    s_lo, s_hi = limits.domain("slope_deg")
    x = np.arange(0.0, v_hi * 3.6 + 1e-9, step_kmh)
    if x[-1] < v_hi * 3.6 - 1e-6:
        x = np.append(x, v_hi * 3.6)
    v = x / 3.6
    out: list[VissimFunction] = []
    number = first_number
    for load in load_kgs:
        if not (math.isfinite(load) and load >= 0.0):
            raise ConfigError("--load-kg", f"{load!r} must be a non-negative number [kg]")
        if math.isfinite(l_lo) and not l_lo <= load <= l_hi:
            raise ConfigError("load-kg", f"{load:g} kg is outside the fitted load domain [{l_lo:g}, {l_hi:g}] kg")
        flat = np.asarray(limits.a_max(v, 0.0, load))
        for cls in classes:
            if not s_lo <= cls.slope_deg <= s_hi:
                raise ConfigError("slope", f"class slope {cls.slope_deg:+g}° is outside the fitted slope domain "
                                           f"[{s_lo:g}, {s_hi:g}]°")
            grade = 100.0 * math.tan(math.radians(cls.slope_deg))
            a = np.asarray(limits.a_max(v, cls.slope_deg, load))
            comp = VISSIM_GRADIENT_MPS2_PER_PCT * grade
            pts = tuple(VissimPoint(round(float(xk), 3), round(float(ak + comp), 4), round(float(ak), 4),
                                    round(float(fk - comp), 4)) for xk, ak, fk in zip(x, a, flat, strict=True))
            name = f"maxaccel {limits.category} {load:g} kg {cls.label}"
            out.append(VissimFunction(number, name, limits.category, float(load), cls, round(grade, 3), pts))
            number += 1
    return out


def functions_csv(functions: Sequence[VissimFunction]) -> str:
    """Long-format CSV, one row per data point, columns :data:`COLUMNS`."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for f in functions:
        c = f.slope_class
        for p in f.points:
            w.writerow([f.number, f.name, f.category, f"{f.load_kg:g}", f"{c.lo_deg:g}", f"{c.hi_deg:g}",
                        f"{c.slope_deg:g}", f"{f.gradient_pct:g}", f"{p.x_kmh:g}", f"{p.y_mps2:g}",
                        f"{p.y_mps2:g}", f"{p.y_mps2:g}", f"{p.a_max_mps2:g}", f"{p.vissim_rule_from_flat_mps2:g}"])
    return buf.getvalue()


def com_data_points(function: VissimFunction) -> list[float]:
    """The flat AccelFuncDataPts list (X1, Y1, YMin1, YMax1, X2, ...) for Vissim COM
    ``AddMaxAccelerationFunction`` / ``AccelFuncDataPts.ReplaceAll``."""
    out: list[float] = []
    for p in function.points:
        out += [p.x_kmh, p.y_mps2, p.y_mps2, p.y_mps2]
    return out
