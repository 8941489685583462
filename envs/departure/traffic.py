"""Traffic of ``maxaccel/IntersectionDeparture-v0``: priority vehicles that react, and route vehicles.

Priority (major-road) vehicles live per lane in the batch arrays of :mod:`envs.departure.state`, in
driving order (index 0 is the most downstream vehicle; nobody overtakes); :class:`LaneTraffic` is a view
of one lane. Per simulation frame (:func:`step_lane`):

1. IDM (Treiber, Hennecke, Helbing 2000) with per-category parameters from
   :mod:`envs.categories`. Candidate "leaders" are the vehicle ahead, the minor-road actors (ego and queue
   vehicles) that are in or committed to this lane's conflict area (:func:`obstacle`), and, in the signal
   variant, the major stop line. The IDM interaction term of the most constraining candidate wins
   (``a = min`` over candidates).
2. A driver reacts to a minor-road actor only ``reaction_time_s`` after that actor committed
   (front bumper past the minor stop line), drawn per vehicle from :data:`REACTION_TIME_RANGE_S`.
   An *inattentive* driver (config ``inattentive_share``, :mod:`envs.departure.arrivals`) reacts
   after a time from :data:`INATTENTIVE_REACTION_TIME_RANGE_S` and, while a minor-road actor is its
   binding constraint, brakes at most :data:`INATTENTIVE_MAX_DECEL_MPS2` (never less than the vehicle
   ahead and the signal's stop line require).
3. Bounds (:mod:`envs.departure.bound_tables`, the formulas of :mod:`envs.bounds`) in the traffic's limits
   mode (config ``traffic_acceleration_limits``, :func:`envs.bounds.traffic_mode`; by default the ego's
   ``acceleration_limits``). Realistic: a <= a_max(v, grade, load) of the category and
   a >= -(min(b_brake, mu g cos a) + g sin a), on the level major road -min(b_brake, mu g), b_brake the
   category's ``brake_decel_mps2`` (:mod:`envs.categories`). Stock: highway-env's IDM clip
   +-:data:`STOCK_TRAFFIC_ACC_MPS2` (``IDMVehicle.ACC_MAX``). Never below zero speed.

Route vehicles follow a fixed :class:`envs.departure.road.Route`: the ego and the minor-road queue ahead of
it (:mod:`envs.departure.queue`); :func:`update_route_bounds` and :func:`apply_route` bound and integrate
them, :func:`clearing_time_s` runs a probe of one ahead, :class:`RouteVehicle` is a view of one.
:func:`ego_collisions` tests every route vehicle's footprint against the priority vehicles near it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.bounds import VehicleBound
from envs.categories import CATEGORIES, VehicleCategory
from envs.departure.bound_tables import STOCK_DESCRIPTOR, bounded_mps2, lower_mps2, slope_of, upper_mps2
from envs.departure.jit import flag, kernel
from envs.departure.road import (
    CROSS,
    LANE_DIR,
    LANE_Y_M,
    MAJOR_LENGTH_M,
    MAJOR_STOP_S_M,
    Box,
    ConflictArea,
    Occlusion,
    Route,
    chord_box,
    conflict_areas,
    lane_s,
    lane_x,
    make_route,
    rectangles_overlap,
    route_chord,
    sight_line_clear,
)
from envs.departure.state import (
    ACC,
    AREA_FIELDS,
    BFILE,
    BK0,
    BK1,
    BKIND,
    BW,
    C_ACC,
    C_BRAKE,
    C_DEC,
    C_LEN,
    C_S0,
    C_T,
    C_WID,
    CAT,
    CLEAR_FIELDS,
    COMMIT_FIELDS,
    DEC,
    DEPARTED,
    EGO,
    GO,
    GP_N,
    GRADE_EP,
    INATT,
    KIND0,
    LEFT,
    LEN,
    LO,
    LOAD,
    MU,
    QN,
    RA,
    RACC,
    RADIUS,
    RBFILE,
    RBK0,
    RBK1,
    RBKIND,
    RBRAKE,
    RBW,
    RCAT,
    RCMD,
    REACT,
    REC,
    RGRADE,
    RHI,
    RLEN,
    RLO,
    RLOAD,
    RROW,
    RS,
    RV,
    RWID,
    S0,
    SHIPPED_ROWS,
    TURN,
    V0,
    WID,
    X0,
    Y0,
    A,
    BatchState,
    N,
    S,
    T,
    V,
    category_fields,
)

#: brake reaction time of priority drivers [s], uniform per vehicle: Green (2000), "How long does it
#: take to stop?", Transportation Human Factors 2(3): ~0.7 s for expected, ~1.25 s for unexpected,
#: ~1.5 s for surprise events
REACTION_TIME_RANGE_S = (0.7, 1.5)
#: reaction time of inattentive priority drivers to a minor-road actor [s], uniform per vehicle. Low end:
#: Green (2000) (above) ~1.5 s for surprise events, about the 95th-percentile perception-response time
#: to an unexpected roadway hazard of Olson & Sivak (1986), "Perception-response time to unexpected
#: roadway hazards", Human Factors 28(1): 1.6 s; high end: the 2.5 s design brake reaction time of the
#: AASHTO Green Book (A Policy on Geometric Design of Highways and Streets, 2018, §3.2.2), chosen to
#: cover nearly all drivers, older ones included
INATTENTIVE_REACTION_TIME_RANGE_S = (1.5, 2.5)
#: largest deceleration an inattentive driver applies while a minor-road actor is its binding
#: constraint [m/s²]: 3.4 m/s² (11.2 ft/s²), the Green Book 2018 §3.2.2 design deceleration, which about
#: 90 % of drivers exceed when they brake for an unexpected object (Fambro et al., NCHRP Report 400,
#: 1997): an inattentive driver brakes like the weakest tenth of drivers
INATTENTIVE_MAX_DECEL_MPS2 = 3.4
#: stock-mode traffic bound, braking and acceleration alike [m/s²]: highway-env's value, highway-env
#: 1.12.1 ``IDMVehicle.ACC_MAX`` (vehicle/behavior.py), the clip of its IDM traffic
STOCK_TRAFFIC_ACC_MPS2 = 6.0
# The realistic-mode braking bound has one constant per category, its brake capability
# ``VehicleCategory.brake_decel_mps2`` in envs/categories.py (sources there), applied as -min(b_brake, mu g)
# on the level major road: cars (V1, V2) 8 m/s², an engineering choice (mu-limited ABS stop on dry asphalt,
# above the UN R13-H service-brake minimum of 6.43 m/s² for M1); V3 5 m/s², the UN R13 service-brake
# minimum for category N.
#: route coordinate of the front bumper beyond the stop line at which a minor actor counts as
#: committed to the junction [m] — ESTIMATE (a visible creep past the line)
COMMIT_BEYOND_STOP_LINE_M = 0.5
#: index of each shipped category in the one-hot observation and its row in the traffic arrays (a user
#: category is observed as its base category, and has a row of its own, :meth:`BatchState.category_row`)
CATEGORY_INDEX = {name: row for row, name in enumerate(SHIPPED_ROWS)}
#: the category names by index
CATEGORY_NAMES = tuple(sorted(CATEGORY_INDEX, key=CATEGORY_INDEX.__getitem__))
#: the minor-road actors one lane reacts to per frame: the queue and the ego
MAX_OBSTACLES = 5
#: a priority vehicle near a footprint: its centre within this distance of the footprint's centre beyond
#: half the footprint's length [m] (longer than half the longest vehicle, 8.25 m)
NEAR_M = 12.0
#: the queue's straight route
_STRAIGHT = make_route("straight")
QUEUE_X0_M, QUEUE_Y0_M = _STRAIGHT.x0_m, _STRAIGHT.y0_m
#: per major lane: the first of its area fields (entry, exit, route in, route out) in the route-vehicle arrays
AREA_OF = AREA_FIELDS


@dataclass(frozen=True)
class TrafficParams:
    """Priority-road traffic parameters."""

    #: desired speed [m/s]: 50 km/h urban limit (e.g. German StVO §3(3)) = 13.89 m/s
    desired_speed_mps: float = 13.89
    #: half-width of the uniform desired-speed factor [-]: +-10 % driver spread — ESTIMATE
    desired_speed_spread: float = 0.10
    #: V3 desired speed factor [-]: trucks drive a little slower — ESTIMATE
    truck_speed_factor: float = 0.9
    #: smallest headway of the arrival process, front to front [s] (Cowan's M3 model, Cowan 1975,
    #: Transportation Research 9(6)) — ESTIMATE; the IDM desired gap at entry usually binds first
    min_headway_s: float = 1.0


def category_table() -> NDArray[np.float64]:
    """Per shipped category (rows in :data:`CATEGORY_INDEX` order): the fields ``C_*`` of
    :mod:`envs.departure.state`."""
    return np.asarray([category_fields(CATEGORIES[name]) for name in CATEGORY_NAMES], dtype=np.float64)


# ---------------------------------------------------------------- IDM
@kernel
def idm_interaction(v_mps: float, t_s: float, s0_m: float, sqrt_ab: float, v_lead_mps: float, gap_m: float) -> float:
    """IDM interaction term (s* / s)² [-] behind a leader at bumper gap ``gap_m`` [m] (at least 0.05 m)
    with speed ``v_lead_mps``: s* = s0 + max(0, v T + v (v - v_lead) / (2 sqrt(a b)))."""
    star = s0_m + max(0.0, v_mps * t_s + v_mps * (v_mps - v_lead_mps) / (2.0 * sqrt_ab))
    r = star / max(gap_m, 0.05)
    return r * r


@kernel
def idm_free(v_mps: float, v0_mps: float) -> float:
    """IDM free-road term 1 - (v / v0)⁴ [-]."""
    return 1.0 - math.pow(v_mps / v0_mps, 4.0)


# ---------------------------------------------------------------- priority lanes
@kernel
def priority_acceleration(pf: NDArray[np.float64], pg: NDArray[np.int64], k: int, i: int,  # noqa: C901 - numba kernel: every leader candidate of one vehicle in one pass
                          bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], dt_s: float, t_s: float,
                          obstacles: NDArray[np.float64], n_obstacles: int, stop_line: bool,
                          stock_acc_mps2: float) -> tuple[float, float, bool]:
    """(bounded acceleration [m/s²], deceleration imposed by the ego [m/s²] (0 unless it binds), vehicle i
    overlaps the one ahead) of priority vehicle ``i`` of lane ``k`` (vehicle fields ``pf``, ``pg``: lane, vehicle,
    field) from the frame's state.

    ``obstacles[j]``: (upstream edge [m], speed [m/s], committed at [s], is the ego) of the minor-road actors."""
    v, length, t_head, s0 = pf[k, i, V], pf[k, i, LEN], pf[k, i, T], pf[k, i, S0]
    front = pf[k, i, S] + 0.5 * length
    sqrt_ab = math.sqrt(pf[k, i, ACC] * pf[k, i, DEC])
    follow, overlap = 0.0, False
    if i > 0:
        gap = pf[k, i - 1, S] - 0.5 * pf[k, i - 1, LEN] - front
        overlap = gap <= 0.0
        follow = idm_interaction(v, t_head, s0, sqrt_ab, pf[k, i - 1, V], gap)
    minor = ego_term = 0.0
    for j in range(n_obstacles):
        edge = obstacles[j, 0]
        if front < edge and t_s - obstacles[j, 2] >= pf[k, i, REACT]:
            term = idm_interaction(v, t_head, s0, sqrt_ab, obstacles[j, 1], edge - front)
            if obstacles[j, 3] != 0.0:
                ego_term = max(ego_term, term)
            minor = max(minor, term)
    if stop_line and pg[k, i, GO] == 0 and front < MAJOR_STOP_S_M + 0.5:  # stop with the front on the major stop line
        follow = max(follow, idm_interaction(v, t_head, s0, sqrt_ab, 0.0, MAJOR_STOP_S_M + s0 - front))
    inter = max(follow, minor)
    free = idm_free(v, pf[k, i, V0])
    acc = pf[k, i, ACC]
    a = acc * (free - inter)
    if pg[k, i, INATT]:  # weak braking toward minor actors, never weaker than follow requires
        a = min(max(a, -INATTENTIVE_MAX_DECEL_MPS2), acc * (free - follow))
    upper = upper_mps2(bank_f, bank_i, pg[k, i, BKIND], pg[k, i, BFILE], pg[k, i, BK0], pg[k, i, BK1], pf[k, i, BW],
                       v, 0.0, stock_acc_mps2)
    a = max(min(a, upper), pf[k, i, LO])
    if v + a * dt_s < 0.0:
        a = -v / dt_s
    imposed = -a if (ego_term > 0.0 and ego_term >= inter and a < 0.0) else 0.0
    return a, imposed, overlap


@kernel
def step_lane(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], k: int,
              bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], dt_s: float, t_s: float,
              obstacles: NDArray[np.float64], n_obstacles: int, stop_line: bool, stock_acc_mps2: float,
              scratch: NDArray[np.float64]) -> tuple[int, float]:
    """Advance the vehicles of lane ``k`` (vehicle fields ``pf``, ``pg``, lane fields ``ln``) one frame of ``dt_s``
    [s] at time ``t_s`` [s] (the minor-road actors ``obstacles``, :func:`priority_acceleration`); ``scratch``: room
    for their accelerations.

    Returns (traffic crashes this frame, deceleration imposed by the ego [m/s²])."""
    n = ln[k, N]
    crashes, imposed = 0, 0.0
    for i in range(n):
        a, imp, overlap = priority_acceleration(pf, pg, k, i, bank_f, bank_i, dt_s, t_s, obstacles, n_obstacles,
                                                stop_line, stock_acc_mps2)
        scratch[i] = a
        crashes += int(overlap)
        imposed = max(imposed, imp)
    for i in range(n):  # highway-env's order: position with the old speed, then speed
        pf[k, i, S] = pf[k, i, S] + pf[k, i, V] * dt_s
        pf[k, i, V] = pf[k, i, V] + scratch[i] * dt_s
        pf[k, i, A] = scratch[i]
    return crashes, imposed


@kernel
def decide_yellow(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], k: int,
                  yellow_stop_decel_mps2: float) -> None:
    """At yellow onset: a driver of lane ``k`` who cannot stop at the line with the accepted deceleration runs it."""
    for i in range(ln[k, N]):
        d = MAJOR_STOP_S_M - (pf[k, i, S] + 0.5 * pf[k, i, LEN])
        pg[k, i, GO] = int(d < 0.0 or d < pf[k, i, V] * pf[k, i, V] / (2.0 * yellow_stop_decel_mps2))


@kernel
def drop_leaving(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], k: int) -> None:
    """Remove the vehicles of lane ``k`` whose rear has left the lane end (counted in ``LEFT``)."""
    n = ln[k, N]
    gone = 0
    while gone < n and pf[k, gone, S] - 0.5 * pf[k, gone, LEN] > MAJOR_LENGTH_M:
        gone += 1
    if gone:
        for i in range(n - gone):
            pf[k, i, :] = pf[k, i + gone, :]
            pg[k, i, :] = pg[k, i + gone, :]
        ln[k, N] = n - gone
        ln[k, LEFT] += gone


@kernel
def append_vehicle(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], k: int,
                   cats: NDArray[np.float64], s_m: float, v_mps: float, cat: int, load_kg: float, v0_mps: float,
                   react_s: float, inattentive: int, lower_mps2_: float, kind: int, file: int, k0: int, k1: int,
                   w: float, record: int) -> None:
    """Add a vehicle of category index ``cat`` with bound descriptor (``kind``, ``file``, ``k0``, ``k1``, ``w``)
    and arrival record ``record`` (-1: none) at the upstream end of lane ``k`` (capacity checked by the caller)."""
    i = ln[k, N]
    pf[k, i, S], pf[k, i, V], pf[k, i, A] = s_m, v_mps, 0.0
    pf[k, i, LEN], pf[k, i, WID] = cats[cat, C_LEN], cats[cat, C_WID]
    pf[k, i, ACC], pf[k, i, DEC], pf[k, i, T], pf[k, i, S0] = (cats[cat, C_ACC], cats[cat, C_DEC], cats[cat, C_T],
                                                               cats[cat, C_S0])
    pf[k, i, V0], pf[k, i, REACT], pf[k, i, LOAD], pf[k, i, LO], pf[k, i, BW] = v0_mps, react_s, load_kg, lower_mps2_, w
    pg[k, i, CAT], pg[k, i, GO], pg[k, i, INATT], pg[k, i, REC] = cat, 0, inattentive, record
    pg[k, i, BKIND], pg[k, i, BFILE], pg[k, i, BK0], pg[k, i, BK1] = kind, file, k0, k1
    ln[k, N] = i + 1


@kernel
def level_lower_mps2(cats: NDArray[np.float64], kind: int, cat: int, surface_mu: float, stock_acc_mps2: float) -> float:
    """The braking bound [m/s²] of a category-``cat`` vehicle of bound kind ``kind`` on the level major road."""
    _, sin_a, cos_a = slope_of(0.0)
    return lower_mps2(kind, cats[cat, C_BRAKE], surface_mu, sin_a, cos_a, stock_acc_mps2)


# ---------------------------------------------------------------- queries
@kernel
def lane_lag(pf: NDArray[np.float64], ln: NDArray[np.int64], k: int, entry_s_m: float, exit_s_m: float,
             visible: NDArray[np.bool_], use_visible: bool) -> tuple[float, bool, int]:
    """(time until the next vehicle's front of lane ``k`` reaches ``entry_s_m`` at its current speed [s], whether a
    vehicle occupies [entry, exit], index of that next vehicle or -1).

    With ``use_visible`` only the vehicles with ``visible[k, i]`` count as "next" (the occupancy counts every one)."""
    occupied, nxt = False, -1
    for i in range(ln[k, N]):
        front = pf[k, i, S] + 0.5 * pf[k, i, LEN]
        if front >= entry_s_m and pf[k, i, S] - 0.5 * pf[k, i, LEN] <= exit_s_m:
            occupied = True
        if nxt < 0 and front < entry_s_m and (not use_visible or visible[k, i]):
            nxt = i
    if nxt < 0:
        return math.inf, occupied, -1
    d = entry_s_m - (pf[k, nxt, S] + 0.5 * pf[k, nxt, LEN])
    vi = pf[k, nxt, V]
    if vi > 0.1:
        return d / vi, occupied, nxt
    return (math.inf if d > 5.0 else d / 0.1), occupied, nxt


@kernel
def vehicle_visible(pf: NDArray[np.float64], k: int, i: int, lateral_m: float, corner_y_m: float, eye_x_m: float,
                    eye_y_m: float) -> bool:
    """Priority vehicle ``i`` of lane ``k`` is seen from the eye past the buildings of an occlusion with corners at
    (+-``lateral_m``, ``corner_y_m``): the sight line to one of its footprint's four corners is clear."""
    y, half = LANE_Y_M[k], 0.5 * pf[k, i, WID]
    for end in range(2):
        x = lane_x(k, pf[k, i, S] + 0.5 * pf[k, i, LEN] if end == 0 else pf[k, i, S] - 0.5 * pf[k, i, LEN])
        if (sight_line_clear(lateral_m, corner_y_m, eye_x_m, eye_y_m, x, y - half)
                or sight_line_clear(lateral_m, corner_y_m, eye_x_m, eye_y_m, x, y + half)):
            return True
    return False


@kernel
def lane_visibility(pf: NDArray[np.float64], ln: NDArray[np.int64], k: int, lateral_m: float, corner_y_m: float,
                    eye_x_m: float, eye_y_m: float, out: NDArray[np.bool_]) -> int:
    """:func:`vehicle_visible` of every vehicle of lane ``k`` into ``out[k]``; returns how many are seen."""
    seen = 0
    for i in range(ln[k, N]):
        out[k, i] = vehicle_visible(pf, k, i, lateral_m, corner_y_m, eye_x_m, eye_y_m)
        seen += int(out[k, i])
    return seen


# ---------------------------------------------------------------- route vehicles
@kernel
def route_of(e: NDArray[np.float64], ei: NDArray[np.int64], j: int) -> tuple[float, float, float, int]:
    """(x0, y0, radius, turn) of the route of slot ``j`` of an episode (fields ``e``, ``ei``): the ego's, or the
    straight route of the queue."""
    if j == EGO:
        return e[X0], e[Y0], e[RADIUS], ei[TURN]
    return QUEUE_X0_M, QUEUE_Y0_M, 0.0, 0


@kernel
def route_box(rf: NDArray[np.float64], e: NDArray[np.float64], ei: NDArray[np.int64],
              j: int) -> tuple[float, float, float, float, float, float]:
    """Footprint of route vehicle ``j`` (route-vehicle fields ``rf``): (cx, cy, cos h, sin h, length, width), on the
    rear-to-front chord."""
    x0, y0, radius, turn = route_of(e, ei, j)
    cx, cy, c, sn = route_chord(x0, y0, radius, turn, rf[j, RS], rf[j, RLEN])
    return cx, cy, c, sn, rf[j, RLEN], rf[j, RWID]


@kernel
def grade_at(e: NDArray[np.float64], ei: NDArray[np.int64], gp: NDArray[np.float64], j: int, s_m: float) -> float:
    """Grade [%] at route coordinate ``s_m`` [m] of slot ``j``: the ego's profile ``gp``
    (:meth:`envs.grade.GradeProfile.at`), the episode grade on the queue's straight route."""
    if j != EGO:
        return e[GRADE_EP]
    n = ei[GP_N]
    if n == 1:
        return gp[1, 0]
    if s_m <= gp[0, 0]:
        return gp[1, 0]
    if s_m >= gp[0, n - 1]:
        return gp[1, n - 1]
    i = 1
    while gp[0, i] <= s_m:  # bisect.bisect_right over the points
        i += 1
    x0, x1 = gp[0, i - 1], gp[0, i]
    return gp[1, i - 1] + (gp[1, i] - gp[1, i - 1]) * (s_m - x0) / (x1 - x0)


@kernel
def route_bounds(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
                 gp: NDArray[np.float64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], j: int, s_m: float,
                 v_mps: float, stock_acc_mps2: float) -> tuple[float, float, float]:
    """(grade [%], lower, upper bound [m/s²]) of route vehicle ``j`` at ``s_m`` [m] and ``v_mps`` [m/s]."""
    grade = grade_at(e, ei, gp, j, s_m)
    slope_deg, sin_a, cos_a = slope_of(grade)
    kind = rg[j, RBKIND]
    lo = lower_mps2(kind, rf[j, RBRAKE], e[MU], sin_a, cos_a, stock_acc_mps2)
    hi = upper_mps2(bank_f, bank_i, kind, rg[j, RBFILE], rg[j, RBK0], rg[j, RBK1], rf[j, RBW], v_mps, slope_deg,
                    stock_acc_mps2)
    return grade, lo, hi


@kernel
def update_route_bounds(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64],
                        ei: NDArray[np.int64], gp: NDArray[np.float64], bank_f: NDArray[np.float64],
                        bank_i: NDArray[np.int64], j: int, stock_acc_mps2: float) -> None:
    """Grade at the centre and the (lower, upper) bound of this frame of route vehicle ``j``."""
    rf[j, RGRADE], rf[j, RLO], rf[j, RHI] = route_bounds(rf, rg, e, ei, gp, bank_f, bank_i, j, rf[j, RS], rf[j, RV],
                                                         stock_acc_mps2)


@kernel
def apply_route(rf: NDArray[np.float64], j: int, command_mps2: float, dt_s: float) -> float:
    """Bound ``command_mps2`` [m/s²] (bounds updated first), integrate one frame of ``dt_s`` [s]; returns a."""
    rf[j, RCMD] = command_mps2
    a = bounded_mps2(command_mps2, rf[j, RLO], rf[j, RHI], rf[j, RV], dt_s)
    rf[j, RS] = rf[j, RS] + rf[j, RV] * dt_s
    rf[j, RV] = rf[j, RV] + a * dt_s
    rf[j, RA] = a
    return a


@kernel
def clearing_time_s(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
                    gp: NDArray[np.float64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], j: int,
                    s_m: float, target_s_m: float, idm: bool, v0_mps: float, stock_acc_mps2: float) -> float:
    """Time [s] until route vehicle ``j``'s centre gets from rest at ``s_m`` [m] to ``target_s_m`` [m] at
    full throttle (``idm``: at the IDM free-road acceleration toward ``v0_mps`` instead), within its bounds,
    in steps of 0.1 s; inf beyond 60 s. The vehicle is untouched."""
    dt, s, v, t = 0.1, s_m, 0.0, 0.0
    while s < target_s_m:
        if t >= 60.0:
            return math.inf
        _, lo, hi = route_bounds(rf, rg, e, ei, gp, bank_f, bank_i, j, s, v, stock_acc_mps2)
        command = rf[j, RACC] * idm_free(v, v0_mps) if idm else math.inf
        a = bounded_mps2(command, lo, hi, v, dt)
        s += v * dt
        v += a * dt
        t += dt
    return t


@kernel
def set_clear_times(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
                    gp: NDArray[np.float64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], j: int,
                    s_m: float, idm: bool, v0_mps: float, s_clear_m: float, stock_acc_mps2: float) -> None:
    """Per major lane: :func:`clearing_time_s` of route vehicle ``j`` from rest at ``s_m`` until it has left that
    lane's conflict area (a crossed area when the centre passes its route-out coordinate, a merge lane when the
    whole vehicle is past ``s_clear_m``, the end of the junction area); inf where the route does not meet it."""
    for k in range(2):
        kind = rg[j, KIND0 + k]
        if kind == 0:
            rf[j, CLEAR_FIELDS[k]] = math.inf
        else:
            target = s_clear_m + 0.5 * rf[j, RLEN] if kind != CROSS else rf[j, AREA_OF[k] + 3]
            rf[j, CLEAR_FIELDS[k]] = clearing_time_s(rf, rg, e, ei, gp, bank_f, bank_i, j, s_m, target, idm, v0_mps,
                                                     stock_acc_mps2)


@kernel
def obstacle(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64], j: int,
             k: int, t_s: float) -> tuple[bool, float, float, float]:
    """How major lane ``k`` sees route vehicle ``j`` now: (it is an obstacle, its upstream edge on the lane [m],
    its speed along the lane [m/s], the time it committed [s]); not one before it committed or once cleared.
    Records the time it first committed to the lane."""
    s, length = rf[j, RS], rf[j, RLEN]
    area = AREA_OF[k]
    if rg[j, KIND0 + k] == 0 or s + 0.5 * length < COMMIT_BEYOND_STOP_LINE_M or s >= rf[j, area + 3]:
        return False, 0.0, 0.0, 0.0
    commit = COMMIT_FIELDS[k]
    if rf[j, commit] == math.inf:
        rf[j, commit] = t_s
    cx, cy, c, sn, _, width = route_box(rf, e, ei, j)
    if s >= rf[j, area + 2]:
        hl, hw = 0.5 * length, 0.5 * width
        ax, bx = c * hl, -sn * hw
        edge = min(min(lane_s(k, cx + ax + bx), lane_s(k, cx + ax - bx)),
                   min(lane_s(k, cx - ax - bx), lane_s(k, cx - ax + bx)))
    else:
        edge = rf[j, area]
    v_along = rf[j, RV] * c * LANE_DIR[k]
    return True, edge, (v_along if v_along > 0.0 else 0.0), rf[j, commit]


@kernel
def collect_obstacles(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
                      k: int, t_s: float, out: NDArray[np.float64]) -> int:
    """The minor-road actors lane ``k`` reacts to into ``out`` (:func:`obstacle`): committed queue vehicles,
    then the ego (flag 1.0); returns how many."""
    n, qn = 0, ei[QN]
    for j in range(qn + 1):
        slot = EGO if j == qn else j
        ok, edge, v, since = obstacle(rf, rg, e, ei, slot, k, t_s)
        if ok:
            out[n, 0], out[n, 1], out[n, 2], out[n, 3] = edge, v, since, flag(slot == EGO)
            n += 1
    return n


# ---------------------------------------------------------------- collisions
@kernel
def overlaps(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], e: NDArray[np.float64],
             ei: NDArray[np.int64], j: int) -> int:
    """How many priority vehicles (fields ``pf``: lane, vehicle, field; counts in ``ln``) the footprint of route
    vehicle ``j`` overlaps."""
    cx, cy, c, sn, length, width = route_box(rf, e, ei, j)
    reach = 0.5 * length + NEAR_M
    count = 0
    for k in range(2):
        for i in range(ln[k, N]):
            x = lane_x(k, pf[k, i, S])
            if abs(x - cx) < reach and rectangles_overlap(cx, cy, c, sn, length, width, x, LANE_Y_M[k], LANE_DIR[k],
                                                          0.0, pf[k, i, LEN], pf[k, i, WID]):
                count += 1
    return count


@kernel
def ego_collisions(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], e: NDArray[np.float64],
                   ei: NDArray[np.int64]) -> tuple[bool, int]:
    """(the ego overlaps a priority or queue vehicle, number of queue-priority overlaps) this frame."""
    crashed = overlaps(pf, ln, rf, e, ei, EGO) > 0
    ex, ey, ec, es, el, ew = route_box(rf, e, ei, EGO)
    traffic = 0
    for j in range(ei[QN]):
        qx, qy, qc, qs, ql, qw = route_box(rf, e, ei, j)
        if not crashed and rectangles_overlap(ex, ey, ec, es, el, ew, qx, qy, qc, qs, ql, qw):
            crashed = True
        traffic += overlaps(pf, ln, rf, e, ei, j)
    return crashed, traffic


# ---------------------------------------------------------------- views
class LaneTraffic:
    """The priority vehicles of one major lane (index 0 most downstream): a live view of the batch arrays
    of episode ``b`` (or of arrays of its own, ``LaneTraffic(lane)``). Attributes are arrays over the lane's
    vehicles, read at access time."""

    def __init__(self, lane: int, state: BatchState | None = None, b: int = 0, owner: Any = None) -> None:
        self.lane = lane
        self._state = BatchState(1, category_table()) if state is None else state
        self._b = b
        #: the episode's env core (bounds of the priority vehicles), None for a lane of its own
        self._owner = owner

    @property
    def n(self) -> int:
        return int(self._state.ln_i[self._b, self.lane, N])

    def _f(self, field: int) -> NDArray[np.float64]:
        return self._state.pv_f[self._b, self.lane, :self.n, field]

    def _i(self, field: int) -> NDArray[np.int64]:
        return self._state.pv_i[self._b, self.lane, :self.n, field]

    s = property(lambda self: self._f(S), doc="centre position on the lane [m]")
    v = property(lambda self: self._f(V), doc="speed [m/s]")
    a = property(lambda self: self._f(A), doc="applied acceleration of the last frame [m/s²]")
    length = property(lambda self: self._f(LEN), doc="length [m]")
    width = property(lambda self: self._f(WID), doc="width [m]")
    acc = property(lambda self: self._f(ACC), doc="IDM a [m/s²]")
    dec = property(lambda self: self._f(DEC), doc="IDM b [m/s²]")
    T = property(lambda self: self._f(T), doc="IDM T [s]")
    s0 = property(lambda self: self._f(S0), doc="IDM s0 [m] (bumper to bumper)")
    v0 = property(lambda self: self._f(V0), doc="desired speed [m/s]")
    react = property(lambda self: self._f(REACT), doc="reaction time [s]")
    load = property(lambda self: self._f(LOAD), doc="load [kg]")
    lo = property(lambda self: self._f(LO), doc="braking bound [m/s²] (flat major road: constant per vehicle)")
    cat = property(lambda self: self._i(CAT), doc="category row (0 V1, 1 V2, 2 V3, then user categories: "
                                                   "``BatchState.categories``)")
    go = property(lambda self: self._i(GO).astype(bool), doc="signal variant: decided to run the yellow")
    inattentive = property(lambda self: self._i(INATT).astype(bool),
                           doc="slow reaction and weak braking toward minor-road actors (``inattentive_share``)")

    @property
    def left(self) -> int:
        """How many vehicles have left the lane's end so far this episode."""
        return int(self._state.ln_i[self._b, self.lane, LEFT])

    @property
    def front(self) -> NDArray[np.float64]:
        return self.s + 0.5 * self.length

    @property
    def rear(self) -> NDArray[np.float64]:
        return self.s - 0.5 * self.length

    @property
    def bounds(self) -> list[VehicleBound | None]:
        """Each vehicle's bound under the episode's traffic limits (None: stock)."""
        if self._owner is None:
            return [None] * self.n
        return [self._owner.traffic_bound(self._state.categories[int(c)], float(m))
                for c, m in zip(self.cat, self.load, strict=True)]

    def append(self, s_m: float, v_mps: float, cat: VehicleCategory, cat_index: int, load_kg: float,
               bound: VehicleBound | None, v0_mps: float, react_s: float, stock_acc_mps2: float,
               inattentive: bool = False) -> None:
        """Add a vehicle at the upstream end of the lane (``bound`` None: stock limits ``stock_acc_mps2``)."""
        if bound is not None and self._owner is None:
            raise ValueError("a lane of its own takes stock vehicles only (bound None)")
        descriptor = self._owner.descriptor_of(bound) if bound is not None else STOCK_DESCRIPTOR
        self._state.ensure_capacity(vehicles=self.n + 1)
        mu = bound.surface_mu if bound is not None else 1.0
        state, b, k = self._state, self._b, self.lane
        lo = level_lower_mps2(state.cats, descriptor[0], cat_index, mu, stock_acc_mps2)
        kind, file, k0, k1, w = descriptor
        append_vehicle(state.pv_f[b], state.pv_i[b], state.ln_i[b], k, state.cats, float(s_m), float(v_mps),
                       int(cat_index), float(load_kg), float(v0_mps), float(react_s), int(inattentive), float(lo),
                       kind, file, k0, k1, float(w), -1)

    def lag_s(self, entry_s_m: float, exit_s_m: float,
              visible: NDArray[np.bool_] | None = None) -> tuple[float, bool, int]:
        """(time until the next vehicle's front reaches ``entry_s_m`` at its current speed [s], whether a vehicle
        occupies [entry, exit], index of that next vehicle or -1); ``visible``: which vehicles count as next."""
        seen = np.ones((2, max(self.n, 1)), dtype=bool)
        if visible is not None:
            seen[self.lane, :self.n] = np.asarray(visible, dtype=bool)
        lag, occupied, i = lane_lag(self._state.pv_f[self._b], self._state.ln_i[self._b], self.lane, float(entry_s_m),
                                    float(exit_s_m), seen, visible is not None)
        return float(lag), bool(occupied), int(i)

    def visible(self, occlusion: Occlusion | None, eye_x_m: float, eye_y_m: float) -> NDArray[np.bool_]:
        """Per vehicle: seen from the eye at (``eye_x_m``, ``eye_y_m``) [m] past ``occlusion``'s buildings
        (:func:`vehicle_visible`); all without one."""
        out = np.ones((2, max(self.n, 1)), dtype=bool)
        if occlusion is not None:
            lane_visibility(self._state.pv_f[self._b], self._state.ln_i[self._b], self.lane,
                            occlusion.corner_lateral_m, occlusion.corner_y_m, float(eye_x_m), float(eye_y_m), out)
        return out[self.lane, :self.n].copy()

    def box(self, i: int) -> Box:
        """Footprint of vehicle ``i``: (cx, cy, cos h, sin h, length, width)."""
        return (float(lane_x(self.lane, float(self.s[i]))), LANE_Y_M[self.lane], LANE_DIR[self.lane], 0.0,
                float(self.length[i]), float(self.width[i]))


class RouteVehicle:
    """A vehicle on a minor-road :class:`Route`, the ego or a queue vehicle: a live view of slot ``slot`` of
    episode ``b`` of the batch arrays. ``grade(s)``: its grade profile [%]; ``bound()``: its bound (None:
    stock), made on demand."""

    def __init__(self, state: BatchState, b: int, slot: int, route: Route, grade: Callable[[float], float],
                 bound: Callable[[VehicleCategory, float], VehicleBound | None]) -> None:
        self._state, self._b, self._slot = state, b, slot
        self.route = route
        #: grade_pct(route s of the centre)
        self.grade = grade
        self._bound = bound

    def _f(self, field: int) -> float:
        return float(self._state.rv_f[self._b, self._slot, field])

    s_m = property(lambda self: self._f(RS), doc="centre route coordinate [m]")
    v_mps = property(lambda self: self._f(RV), doc="speed [m/s]")
    a_mps2 = property(lambda self: self._f(RA), doc="applied acceleration of the last frame [m/s²]")
    command_mps2 = property(lambda self: self._f(RCMD), doc="command of the last frame [m/s²]")
    a_lo_mps2 = property(lambda self: self._f(RLO), doc="lower bound of the last frame [m/s²]")
    a_hi_mps2 = property(lambda self: self._f(RHI), doc="upper bound of the last frame [m/s²]")
    grade_pct = property(lambda self: self._f(RGRADE), doc="grade at the centre [%]")
    load_kg = property(lambda self: self._f(RLOAD), doc="load [kg]")

    @property
    def cat_index(self) -> int:
        """The index of its category's one-hot (:data:`CATEGORY_INDEX`; a user category: its base category's)."""
        return int(self._state.rv_i[self._b, self._slot, RCAT])

    @property
    def category(self) -> VehicleCategory:
        return self._state.categories[int(self._state.rv_i[self._b, self._slot, RROW])]

    @property
    def areas(self) -> tuple[ConflictArea | None, ...]:
        """The conflict area with each major lane (None where the route does not meet it)."""
        cat = self.category
        return conflict_areas(self.route, cat.length_m, cat.width_m)

    @property
    def bound(self) -> VehicleBound | None:
        """Its bound (None: stock limits)."""
        return self._bound(self.category, self.load_kg)

    @property
    def departed(self) -> bool:
        """A queue vehicle has accepted a gap and left the line."""
        return bool(self._state.rv_i[self._b, self._slot, DEPARTED])

    @property
    def length_m(self) -> float:
        return self.category.length_m

    @property
    def front_m(self) -> float:
        return self.s_m + 0.5 * self.category.length_m

    @property
    def rear_m(self) -> float:
        return self.s_m - 0.5 * self.category.length_m

    @property
    def committed_s(self) -> list[float]:
        """Per major lane: when it committed to that lane's conflict area [s] (inf: not yet)."""
        return [self._f(f) for f in COMMIT_FIELDS]

    @property
    def clear_times_s(self) -> tuple[float, ...]:
        """Per major lane: time [s] to clear its conflict area from rest at the stop line."""
        return tuple(self._f(f) for f in CLEAR_FIELDS)

    def box(self) -> Box:
        """Footprint: (cx, cy, cos h, sin h, length, width), on the rear-to-front chord."""
        cat = self.category
        cx, cy, c, s = chord_box(self.route, self.s_m, cat.length_m)
        return cx, cy, c, s, cat.length_m, cat.width_m
