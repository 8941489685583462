"""Export fitted a_max(v, slope, load) limits as SUMO vehicle types (pure functions, no CLI).

SUMO (≥ 1.23) lets every car-following model cap acceleration by a speed-dependent profile: the
vType attributes ``speedTable`` (speeds [m/s]) and ``maxAccelProfile`` (accelerations [m/s²]), two
whitespace-separated lists of equal length. SUMO interpolates them linearly and holds the end values
outside the table (``LinearApproxHelpers::getInterpolatedValue``, eclipse-sumo/sumo
src/utils/common/LinearApproxHelpers.cpp); it rejects negative profile values ("An acceleration
profile value cannot be negative"), and the effective limit is min(accel, profile(v)) — both
measured with SUMO 1.28.0, see docs/sumo_vissim.md.

**Slope.** With the default car-following model (Krauss) the profile does **not** respond to the
edge slope (measured: identical trajectories on a flat and a 5 % edge). Only ``carFollowModel=
"KraussPS"`` subtracts g·sin α from it. The export therefore writes one vType per slope class, each
with the profile a_max(v, α_class, load); :func:`classify_slope` / :class:`SlopeClassSwitcher` /
:func:`edge_slopes_from_net` map edges or vehicles to classes.

Where the fitted a_max reaches 0 (the balance speed on an upgrade or the top speed) the profile ends
with 0 and the vType's ``maxSpeed`` is set to that speed, because SUMO holds the last table value
beyond the table and cannot take negative values.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.limits import AccelerationLimits

#: the first SUMO release with vType ``speedTable`` / ``maxAccelProfile`` (SUMO ChangeLog, v1.23.0:
#: "All carFollowModels now support attributes speedTable, maxAccelProfile and desAccelProfile", #3920)
SUMO_MIN_VERSION = "1.23.0"


@dataclass(frozen=True)
class CategoryBody:
    """Body and braking parameters of a vehicle category for traffic-simulator export.

    Lengths in m, decelerations in m/s² (positive numbers, as SUMO expects them)."""

    vclass: str
    length_m: float
    width_m: float
    #: SUMO ``decel``: the deceleration the driver plans with (not the physical maximum)
    decel_mps2: float
    #: SUMO ``emergencyDecel``: the physically possible maximum
    emergency_decel_mps2: float
    sources: str


#: Category → body. Sources:
#: V1 length 4.027 m / width 1.707 m and V2 3.546 m / 1.627 m: cars-data.com rows 40516 / 39393 via
#: JRCSTU/co2mpas_driver EuroSegmentCar_cleaned.csv (configs/vehicles/v1_pc_si.yaml, v2_pc_ci.yaml).
#: V3 16.5 m / 2.55 m: Directive 96/53/EC Annex I maxima (docs/parameter_sources.md §10), also SUMO's
#: vClass "trailer" default and CommonRoad parameters_vehicle4.py.
#: decel / emergencyDecel: SUMO "Vehicle Type Parameter Defaults" (docs/web/docs/
#: Vehicle_Type_Parameter_Defaults.md): passenger 4.5 m/s² (footnote 27, unfallaufnahme.info braking
#: table) / 9 m/s²; trailer 4.0 / 7.0 m/s². These are SUMO's documented planning/physical values;
#: our simulators model no braking (docs/parameter_sources.md §12 lists UN R13/R13-H minima as unverified).
CATEGORY_BODIES: dict[str, CategoryBody] = {
    "V1": CategoryBody("passenger", 4.027, 1.707, 4.5, 9.0,
                       "length/width: cars-data.com row 40516 (configs/vehicles/v1_pc_si.yaml); "
                       "decel/emergencyDecel: SUMO vClass passenger defaults"),
    "V2": CategoryBody("passenger", 3.546, 1.627, 4.5, 9.0,
                       "length/width: cars-data.com row 39393 (configs/vehicles/v2_pc_ci.yaml); "
                       "decel/emergencyDecel: SUMO vClass passenger defaults"),
    "V3": CategoryBody("trailer", 16.5, 2.55, 4.0, 7.0,
                       "length/width: Directive 96/53/EC Annex I (docs/parameter_sources.md §10); "
                       "decel/emergencyDecel: SUMO vClass trailer defaults"),
}


def category_body(category: str) -> CategoryBody:
    """Body of ``category`` ("V1", "V2", "V3", "V3-loaded", ...: the part before '-' decides)."""
    key = category.split("-")[0]
    if key not in CATEGORY_BODIES:
        raise ConfigError("category", f"no body dimensions known for {category!r}; one of {sorted(CATEGORY_BODIES)}")
    return CATEGORY_BODIES[key]


@dataclass(frozen=True)
class SlopeClass:
    """A slope class [lo_deg, hi_deg) represented by ``slope_deg`` (its midpoint). Degrees, + uphill."""

    index: int
    lo_deg: float
    hi_deg: float
    slope_deg: float

    @property
    def label(self) -> str:
        """Short id fragment, e.g. ``s+2.0`` or ``s-6.0_-2.0``."""
        if self.lo_deg == self.hi_deg:
            return f"s{self.slope_deg:+.1f}"
        return f"s{self.lo_deg:+.1f}_{self.hi_deg:+.1f}"


#: most slope classes of one export (one vType or function each)
MAX_SLOPE_CLASSES = 100
#: largest SUMO ``decel`` / ``emergencyDecel`` [m/s²]: engineering bound above the 9 m/s² of SUMO's
#: passenger emergencyDecel default (a tyre reaching μ ≈ 1.5 would need 15 m/s²)
MAX_DECEL_MPS2 = 15.0


def slope_classes(slope_deg: float | None = None, bins_deg: Sequence[float] | None = None) -> tuple[SlopeClass, ...]:
    """One class at ``slope_deg`` [deg], or one class per interval of the ascending bin edges
    ``bins_deg`` [deg] (represented by the interval midpoint). Neither given: one class at 0°."""
    if slope_deg is not None and bins_deg:
        raise ConfigError("slope", "give either --slope-deg or --slope-bins, not both")
    if not bins_deg:
        s = 0.0 if slope_deg is None else float(slope_deg)
        if not math.isfinite(s):
            raise ConfigError("slope-deg", f"{s!r} is not a number")
        return (SlopeClass(0, s, s, s),)
    edges = [float(b) for b in bins_deg]
    if len(edges) > MAX_SLOPE_CLASSES + 1:
        raise ConfigError("slope-bins", f"{len(edges)} edges give more than {MAX_SLOPE_CLASSES} slope classes")
    pairs = list(zip(edges[:-1], edges[1:], strict=True))
    if len(edges) < 2 or any(not math.isfinite(b) for b in edges) or any(b <= a for a, b in pairs):
        raise ConfigError("slope-bins", f"{list(bins_deg)} must be at least two strictly ascending numbers [deg]")
    return tuple(SlopeClass(i, lo, hi, 0.5 * (lo + hi)) for i, (lo, hi) in enumerate(pairs))


def classify_slope(slope_deg: float, classes: Sequence[SlopeClass]) -> SlopeClass:
    """The class containing ``slope_deg`` [deg]; slopes beyond the outer edges go to the outer classes."""
    for cls in classes:
        if slope_deg < cls.hi_deg:
            return cls
    return classes[-1]


@dataclass(frozen=True)
class AccelProfile:
    """A piecewise-linear table of a_max against speed as SUMO reads it.

    ``speeds_mps`` ascending [m/s], ``accels_mps2`` ≥ 0 [m/s²]; ``max_speed_mps`` [m/s] is where the
    fitted a_max reaches 0 (or the fitted speed domain ends); ``max_interp_error_mps2`` is the largest
    |table − a_max| on a 0.01 m/s grid up to ``max_speed_mps``."""

    speeds_mps: tuple[float, ...]
    accels_mps2: tuple[float, ...]
    max_speed_mps: float
    max_interp_error_mps2: float
    max_interp_error_rel: float


#: tolerance of the table against the fitted a_max: |error| ≤ max(REL·|a|, ABS)
PROFILE_TOL_REL = 0.005
PROFILE_TOL_ABS_MPS2 = 0.002
_FINE_STEP_MPS = 0.01


def build_profile(limits: AccelerationLimits, slope_deg: float, load_kg: float,
                  tol_rel: float = PROFILE_TOL_REL, tol_abs_mps2: float = PROFILE_TOL_ABS_MPS2) -> AccelProfile:
    """Tabulate a_max(v, slope_deg, load_kg) from 0 to the first zero of a_max (or the end of the
    fitted speed domain) with adaptive nodes, so that linear interpolation stays within
    max(tol_rel·|a|, tol_abs_mps2) of the fit. Below the fitted speed domain a_max is the fit's
    clamped value (see :mod:`dynamics.limits`)."""
    v_lo, v_hi = limits.domain("v_mps")
    if not math.isfinite(v_hi):
        raise ConfigError("limits", "the coefficient file has no finite speed domain")
    v_fine = np.arange(0.0, v_hi + 0.5 * _FINE_STEP_MPS, _FINE_STEP_MPS)
    a_fine = np.asarray(limits.a_max(v_fine, slope_deg, load_kg), dtype=np.float64)
    if a_fine[0] <= 0.0:
        raise ConfigError("slope", f"{limits.category} with load {load_kg:g} kg cannot accelerate from standstill "
                                   f"on {slope_deg:+g}° (a_max(0) = {a_fine[0]:.3f} m/s²); narrow the slope classes")
    nonpos = np.nonzero(a_fine <= 0.0)[0]
    if nonpos.size:
        i = int(nonpos[0])
        # linear root between the last positive and the first non-positive fine sample
        v_end = float(v_fine[i - 1] + (v_fine[i] - v_fine[i - 1]) * a_fine[i - 1] / (a_fine[i - 1] - a_fine[i]))
    else:
        v_end = float(v_fine[-1])
    keep = v_fine < v_end
    v_chk = np.append(v_fine[keep], v_end)
    a_chk = np.append(np.maximum(a_fine[keep], 0.0), 0.0 if nonpos.size else float(a_fine[-1]))

    def a_at(v: float) -> float:
        return float(np.interp(v, v_chk, a_chk))

    nodes = sorted({0.0, v_end, *(x for x in (v_lo,) if 0.0 < x < v_end),
                    *np.arange(2.0, v_end, 2.0).tolist()})
    for _ in range(30):
        table = np.array([a_at(v) for v in nodes])
        interp = np.interp(v_chk, nodes, table)
        err = np.abs(interp - a_chk)
        bad = err > np.maximum(tol_rel * np.abs(a_chk), tol_abs_mps2)
        if not bad.any():
            break
        seg = np.unique(np.clip(np.searchsorted(nodes, v_chk[bad], side="right") - 1, 0, len(nodes) - 2))
        new = [0.5 * (nodes[s] + nodes[s + 1]) for s in seg if nodes[s + 1] - nodes[s] > 2 * _FINE_STEP_MPS]
        if not new:
            break
        nodes = sorted(set(nodes) | set(new))
    speeds = tuple(round(v, 3) for v in nodes)
    accels = tuple(round(max(a_at(v), 0.0), 4) for v in nodes)
    interp = np.interp(v_chk, speeds, accels)
    err = np.abs(interp - a_chk)
    big = a_chk > 0.05
    rel = float(np.max(err[big] / a_chk[big])) if big.any() else 0.0
    return AccelProfile(speeds, accels, round(v_end, 3), float(err.max()), rel)


@dataclass(frozen=True)
class SumoVType:
    """One exported SUMO vType: a category at one load [kg] and one slope class."""

    type_id: str
    category: str
    load_kg: float
    slope_class: SlopeClass
    profile: AccelProfile
    body: CategoryBody
    decel_mps2: float
    emergency_decel_mps2: float
    source: str


def make_vtypes(limits: AccelerationLimits, load_kg: float, classes: Sequence[SlopeClass],
                decel_mps2: float | None = None, emergency_decel_mps2: float | None = None,
                id_prefix: str | None = None) -> list[SumoVType]:
    """One vType per slope class for ``limits`` at ``load_kg`` [kg]. Slopes [deg] and the load must
    lie in the fitted domain (ConfigError otherwise; the export never extrapolates silently)."""
    body = category_body(limits.category)
    lo, hi = limits.domain("load_kg")
    if not (math.isfinite(load_kg) and load_kg >= 0.0):
        raise ConfigError("load-kg", f"{load_kg!r} must be a non-negative number [kg]")
    if math.isfinite(lo) and not lo <= load_kg <= hi:
        raise ConfigError("load-kg", f"{load_kg:g} kg is outside the fitted load domain [{lo:g}, {hi:g}] kg "
                                     f"of {limits.category}")
    s_lo, s_hi = limits.domain("slope_deg")
    for cls in classes:
        if not s_lo <= cls.slope_deg <= s_hi:
            raise ConfigError("slope", f"class slope {cls.slope_deg:+g}° is outside the fitted slope domain "
                                       f"[{s_lo:g}, {s_hi:g}]° of {limits.category}")
    decel = body.decel_mps2 if decel_mps2 is None else float(decel_mps2)
    emergency = body.emergency_decel_mps2 if emergency_decel_mps2 is None else float(emergency_decel_mps2)
    if not (0 < decel <= emergency <= MAX_DECEL_MPS2):
        raise ConfigError("decel", f"need 0 < decel ({decel:g}) ≤ emergencyDecel ({emergency:g}) ≤ "
                                   f"{MAX_DECEL_MPS2:g} [m/s²]")
    prefix = id_prefix or f"{limits.category}_m{load_kg:g}"
    source = (f"{limits.meta.get('vehicle', '?')} {limits.meta.get('model_version', '?')} "
              f"basis={limits.meta.get('basis', 'power')} created={limits.meta.get('created_utc', '?')} "
              f"db_sha256={str(limits.meta.get('source_db_sha256', '?'))[:12]}")
    return [SumoVType(f"{prefix}_{cls.label}", limits.category, float(load_kg), cls,
                      build_profile(limits, cls.slope_deg, load_kg), body, decel, emergency, source)
            for cls in classes]


def _fmt(x: float) -> str:
    return f"{x:.4f}".rstrip("0").rstrip(".") if x != 0 else "0"


def check_sigma(sigma: float | None) -> None:
    """SUMO's Krauss ``sigma`` (driver imperfection) must lie in [0, 1] (SUMO docs, "Car-Following-
    Models", Krauss: "sigma ... 0 denotes perfect driving", range [0, 1])."""
    if sigma is not None and not (math.isfinite(sigma) and 0.0 <= sigma <= 1.0):
        raise ConfigError("--sigma", f"must be a number within 0…1, got {sigma!r}")


def vtype_element(vt: SumoVType, sigma: float | None = None) -> str:
    """The ``<vType>`` element of one exported type (SUMO ≥ 1.23). ``sigma`` (Krauss driver
    imperfection, dimensionless, 0…1) is written only when given."""
    check_sigma(sigma)
    p = vt.profile
    attrs: dict[str, str] = {
        "id": vt.type_id,
        "vClass": vt.body.vclass,
        "length": _fmt(vt.body.length_m),
        "width": _fmt(vt.body.width_m),
        # accel caps the profile (effective limit = min(accel, profile)), so it is the profile maximum
        "accel": _fmt(math.ceil(max(p.accels_mps2) * 1e4) / 1e4),
        "decel": _fmt(vt.decel_mps2),
        "emergencyDecel": _fmt(vt.emergency_decel_mps2),
        "maxSpeed": _fmt(p.max_speed_mps),
        "speedTable": " ".join(_fmt(v) for v in p.speeds_mps),
        "maxAccelProfile": " ".join(_fmt(a) for a in p.accels_mps2),
    }
    if sigma is not None:
        attrs["sigma"] = _fmt(sigma)
    params = {
        "maxaccel.category": vt.category,
        "maxaccel.load_kg": _fmt(vt.load_kg),
        "maxaccel.slope_deg": _fmt(vt.slope_class.slope_deg),
        "maxaccel.slope_lo_deg": _fmt(vt.slope_class.lo_deg),
        "maxaccel.slope_hi_deg": _fmt(vt.slope_class.hi_deg),
        "maxaccel.table_max_error_mps2": f"{p.max_interp_error_mps2:.4f}",
        "maxaccel.source": vt.source,
        "maxaccel.body_sources": vt.body.sources,
    }
    head = "    <vType " + " ".join(f"{k}={quoteattr(v)}" for k, v in attrs.items()) + ">\n"
    body = "".join(f"        <param key={quoteattr(k)} value={quoteattr(v)}/>\n" for k, v in params.items())
    return head + body + "    </vType>\n"


def routes_xml(vtypes: Sequence[SumoVType], sigma: float | None = None, extra: Iterable[str] = (),
               comment: str | None = None) -> str:
    """A complete SUMO routes document with the vTypes (then the ``extra`` elements, e.g. vehicles)."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>\n']
    if comment:
        out.append(f"<!-- {comment.replace('--', '- -')} -->\n")
    out.append('<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
               'xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">\n')
    out.extend(vtype_element(vt, sigma) for vt in vtypes)
    out.extend(extra)
    out.append("</routes>\n")
    return "".join(out)


def edge_slopes_from_net(net_path: str | Path) -> dict[str, float]:
    """Mean slope [deg] of every normal edge of a SUMO ``.net.xml`` (first lane's shape: rise over
    horizontal length; shapes without z count as flat). Internal edges are skipped. A file that is
    not readable XML, or a shape that is not numbers, is one ConfigError."""
    path = Path(net_path)
    if not path.is_file():
        raise ConfigError("net", f"{path} is not a file")
    out: dict[str, float] = {}
    try:
        for _, elem in ET.iterparse(path, events=("end",)):
            if elem.tag == "edge" and elem.get("function") in (None, "normal"):
                slope = _lane_slope_deg(elem.find("lane"))
                if slope is not None:
                    out[elem.get("id", "")] = slope
            if elem.tag == "edge":
                elem.clear()
    except (ET.ParseError, OSError, ValueError) as err:
        raise ConfigError("net", f"{str(path)!r} is not a readable SUMO network: {str(err).splitlines()[0]}") from None
    return out


def _lane_slope_deg(lane: ET.Element | None) -> float | None:
    """Slope [deg] of a lane's shape ``x,y[,z] x,y[,z] ...`` from its first to its last point."""
    if lane is None or not lane.get("shape"):
        return None
    pts = [tuple(float(c) for c in p.split(",")) for p in lane.get("shape", "").split()]
    if any(len(p) not in (2, 3) or not all(math.isfinite(c) for c in p) for p in pts):
        raise ValueError(f"lane shape {lane.get('shape', '')[:40]!r} is not x,y[,z] points")
    xy = np.array([p[:2] for p in pts])
    z = np.array([p[2] if len(p) > 2 else 0.0 for p in pts])
    run = float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(pts) > 1 else 0.0
    return math.degrees(math.atan2(z[-1] - z[0], run)) if run > 0 else 0.0


def edge_vtype_map(net_path: str | Path, vtypes: Sequence[SumoVType]) -> dict[str, str]:
    """edge id → id of the vType whose slope class contains the edge's mean slope."""
    classes = [vt.slope_class for vt in vtypes]
    by_index = {vt.slope_class.index: vt.type_id for vt in vtypes}
    return {edge: by_index[classify_slope(s, classes).index] for edge, s in edge_slopes_from_net(net_path).items()}


class _VehicleDomain(Protocol):
    def getIDList(self) -> Any: ...  # noqa: N802 - TraCI names
    def getSlope(self, vehID: str) -> float: ...  # noqa: N802, N803
    def getTypeID(self, vehID: str) -> str: ...  # noqa: N802, N803
    def setType(self, vehID: str, typeID: str) -> None: ...  # noqa: N802, N803


class SlopeClassSwitcher:
    """Keeps every vehicle of an exported family on the vType of the slope it is driving on.

    Call :meth:`step` after each ``simulationStep()``; ``vehicle_domain`` is ``traci.vehicle`` or
    ``libsumo.vehicle`` (the caller imports SUMO; this module does not). Only vehicles whose current
    type belongs to ``vtypes`` are touched; their slope is SUMO's ``vehicle.getSlope`` [deg]."""

    def __init__(self, vehicle_domain: _VehicleDomain, vtypes: Sequence[SumoVType]) -> None:
        self._veh = vehicle_domain
        self._classes = [vt.slope_class for vt in vtypes]
        self._ids = {vt.slope_class.index: vt.type_id for vt in vtypes}
        self._members = set(self._ids.values())
        self.switches = 0

    def step(self) -> None:
        """Re-type vehicles whose slope class changed since the last call."""
        for vid in self._veh.getIDList():
            current = self._veh.getTypeID(vid)
            if current not in self._members:
                continue
            wanted = self._ids[classify_slope(self._veh.getSlope(vid), self._classes).index]
            if wanted != current:
                self._veh.setType(vid, wanted)
                self.switches += 1


def profile_arrays(vt: SumoVType) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(speeds [m/s], accelerations [m/s²]) of a vType's table, as arrays."""
    return np.asarray(vt.profile.speeds_mps), np.asarray(vt.profile.accels_mps2)
