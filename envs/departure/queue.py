"""The minor-road queue of ``maxaccel/IntersectionDeparture-v0``: vehicles ahead of the ego, straight on.

Queue vehicles stand bumper to bumper (IDM jam gap s0 apart) behind the stop line at reset. The
first one at the line departs when every lane it conflicts with is free and the lag of that lane
exceeds its clearing time from rest + :data:`QUEUE_GAP_MARGIN_S` (signal variant: and the light is
green), a conservative physics-aware gap rule so that traffic itself never crashes. Each vehicle
follows its leader with IDM at the priority desired speed; one that has not departed also stops
at the line.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from envs.categories import CategoryChoice, VehicleCategory
from envs.departure.road import Route, make_route
from envs.departure.traffic import (
    STOCK_TRAFFIC_ACC_MPS2,
    LaneTraffic,
    RouteVehicle,
    clear_times_s,
    idm_follow,
    idm_free_acceleration,
)

#: safety margin of the queue vehicles' gap rule [s] — ESTIMATE (conservative on purpose)
QUEUE_GAP_MARGIN_S = 2.5
#: a queue vehicle is at the line when its front bumper is within this distance of it [m]
AT_LINE_M = 1.0
#: ... and slower than this [m/s]
AT_REST_MPS = 0.5
#: a departed queue vehicle leaves the scene this far past its route's exit [m]
GONE_BEYOND_EXIT_M = 20.0

#: makes a route vehicle: (route, category name, load [kg], episode grade [%], centre s [m])
VehicleFactory = Callable[[Route, str, float, float, float], RouteVehicle]


def build_queue(length: int, mix: CategoryChoice, rng: np.random.Generator, grade_pct: float,
                desired_speed_mps: float, make_vehicle: VehicleFactory) -> tuple[list[RouteVehicle], float]:
    """``length`` queue vehicles drawn from ``mix``, the first with its front on the stop line.

    Returns the queue (front first) and the route coordinate [m] behind which the ego stands."""
    straight = make_route("straight")
    queue: list[RouteVehicle] = []
    front = 0.0
    for _ in range(length):
        cat, load = mix.sample(rng)
        qv = make_vehicle(straight, cat.name, load, grade_pct, front - 0.5 * cat.length_m)
        qv.update_bounds(STOCK_TRAFFIC_ACC_MPS2)

        def free(v: float, s: float, c: VehicleCategory = cat) -> float:
            return idm_free_acceleration(c, v, desired_speed_mps)

        qv.clear_times_s = clear_times_s(qv, free, STOCK_TRAFFIC_ACC_MPS2)
        queue.append(qv)
        front -= cat.length_m + cat.idm.jam_gap_m
    return queue, front


def _gap_accepted(qv: RouteVehicle, lanes: Sequence[LaneTraffic]) -> bool:
    """Every lane ``qv`` conflicts with is free and its lag exceeds the clearing time + margin."""
    for lane_idx, area in enumerate(qv.areas):
        if area is None:
            continue
        lag, occupied, _ = lanes[lane_idx].lag_s(area.entry_s_m, area.exit_s_m)
        if occupied or lag < qv.clear_times_s[lane_idx] + QUEUE_GAP_MARGIN_S:
            return False
    return True


def _acceleration_mps2(qv: RouteVehicle, leader: RouteVehicle | None, desired_speed_mps: float) -> float:
    """IDM command [m/s²]: free road, behind ``leader``, and (not departed) stopping at the line."""
    a = idm_free_acceleration(qv.category, qv.v_mps, desired_speed_mps)
    if leader is not None:
        a = min(a, idm_follow(qv.category, qv.v_mps, desired_speed_mps, leader.rear_m - qv.front_m, leader.v_mps))
    if not qv.departed:
        a = min(a, idm_follow(qv.category, qv.v_mps, desired_speed_mps,
                              qv.category.idm.jam_gap_m - qv.front_m, 0.0))
    return a


def step_queue(queue: list[RouteVehicle], lanes: Sequence[LaneTraffic], green: bool, desired_speed_mps: float,
               dt_s: float) -> None:
    """Advance the queue one frame of ``dt_s`` [s]; drops the vehicles that have left the scene."""
    leader: RouteVehicle | None = None
    for qv in queue:
        qv.update_bounds(STOCK_TRAFFIC_ACC_MPS2)
        at_line = qv.front_m >= -AT_LINE_M and qv.v_mps < AT_REST_MPS
        if not qv.departed and leader is None and at_line and green:
            qv.departed = _gap_accepted(qv, lanes)
        qv.apply(_acceleration_mps2(qv, leader, desired_speed_mps), dt_s)
        leader = qv
    while queue and queue[0].rear_m > queue[0].route.s_exit_m + GONE_BEYOND_EXIT_M:
        queue.pop(0)
