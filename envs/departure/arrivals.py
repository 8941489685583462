"""Priority-road arrivals of ``maxaccel/IntersectionDeparture-v0``: who enters a major lane, and when.

Headways are shifted exponential (mean 3600 / flow, at least ``TrafficParams.min_headway_s``), so
arrivals are a Poisson process thinned by a minimum headway. At reset each lane is pre-placed from
its downstream end upstream at headways of that process; during the episode a due arrival enters
at the upstream end as soon as it has its IDM safe gap to the last vehicle (it waits upstream
otherwise). Categories and loads come from the traffic mix, desired speeds are spread around the
priority desired speed (trucks a little slower), reaction times are uniform in
:data:`envs.departure.traffic.REACTION_TIME_RANGE_S`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from envs.bounds import VehicleBound
from envs.categories import CategoryChoice, VehicleCategory
from envs.departure.road import MAJOR_LENGTH_M
from envs.departure.traffic import (
    CATEGORY_INDEX,
    REACTION_TIME_RANGE_S,
    STOCK_TRAFFIC_ACC_MPS2,
    LaneTraffic,
    TrafficParams,
)


@dataclass(frozen=True)
class _Arrival:
    """One drawn priority vehicle before it enters."""

    category: VehicleCategory
    load_kg: float
    desired_speed_mps: float
    reaction_time_s: float


class PriorityArrivals:
    """Draws and places the priority vehicles of one episode (see module docstring).

    ``make_bound(category name, load_kg)``: the vehicle's bound under the traffic's limits
    (``traffic_acceleration_limits``; None in stock mode, where it brakes at most at
    :data:`envs.departure.traffic.STOCK_TRAFFIC_ACC_MPS2`)."""

    def __init__(self, rng: np.random.Generator, mix: CategoryChoice, desired_speed_mps: float, flow_vph: float,
                 make_bound: Callable[[str, float], VehicleBound | None], params: TrafficParams) -> None:
        self.rng = rng
        self.mix = mix
        self.desired_speed_mps = desired_speed_mps
        self.flow_vph = flow_vph  #: arrivals per hour and lane [veh/h]
        self.make_bound = make_bound
        self.params = params

    def _draw(self) -> _Arrival:
        rng = self.rng
        cat, load = self.mix.sample(rng)
        spread = self.params.desired_speed_spread
        v0 = self.desired_speed_mps * float(rng.uniform(1.0 - spread, 1.0 + spread))
        if cat.name == "V3":
            v0 *= self.params.truck_speed_factor
        react = float(rng.uniform(*REACTION_TIME_RANGE_S))
        return _Arrival(cat, load, v0, react)

    def _add(self, lane: LaneTraffic, s_m: float, v_mps: float, arrival: _Arrival) -> None:
        cat, load = arrival.category, arrival.load_kg
        lane.append(s_m, v_mps, cat, CATEGORY_INDEX[cat.name], load, self.make_bound(cat.name, load),
                    arrival.desired_speed_mps, arrival.reaction_time_s, STOCK_TRAFFIC_ACC_MPS2)

    def _headway_s(self) -> float:
        """A headway [s]: shifted exponential with mean 3600 / flow."""
        h_min = self.params.min_headway_s
        mean = 3600.0 / self.flow_vph
        return h_min + float(self.rng.exponential(max(mean - h_min, 0.1)))

    def _safe_gap_m(self, cat: VehicleCategory, v_mps: float) -> float:
        """Bumper gap [m] a ``cat`` vehicle at ``v_mps`` [m/s] needs behind another: IDM s0 + v (T + h_min)."""
        return cat.idm.jam_gap_m + v_mps * (cat.idm.time_headway_s + self.params.min_headway_s)

    def populate(self, lane: LaneTraffic) -> None:
        """Pre-place vehicles from the downstream end upstream, at headways of the arrival process."""
        if self.flow_vph <= 0.0:
            lane.next_arrival_s = math.inf
            return
        rear_prev = MAJOR_LENGTH_M * (1.0 + float(self.rng.uniform(0.0, 0.3)))
        v_prev = math.inf
        while True:
            arrival = self._draw()
            cat = arrival.category
            v = min(arrival.desired_speed_mps, v_prev)
            front = rear_prev - max(self._safe_gap_m(cat, v), v * self._headway_s())
            if front - cat.length_m < 0.0:
                lane.next_arrival_s = (cat.length_m - front) / max(v, 1.0)
                break
            if front < MAJOR_LENGTH_M:
                self._add(lane, front - 0.5 * cat.length_m, v, arrival)
                v_prev = v
            rear_prev = front - cat.length_m
        lane.pending = 0

    def spawn(self, lane: LaneTraffic, t_s: float) -> None:
        """At time ``t_s`` [s]: count a due arrival, and let a waiting one enter if it has room."""
        if t_s >= lane.next_arrival_s:
            lane.pending += 1
            lane.next_arrival_s = t_s + self._headway_s()
        if lane.pending <= 0:
            return
        arrival = self._draw()
        cat = arrival.category
        v = arrival.desired_speed_mps
        if lane.n:
            last_rear = float(lane.s[-1] - 0.5 * lane.length[-1])
            v = min(v, float(lane.v[-1]))
            if last_rear - cat.length_m < self._safe_gap_m(cat, v):
                return  # no room yet: the arrival waits upstream (the drawn numbers are discarded)
        self._add(lane, 0.5 * cat.length_m, v, arrival)
        lane.pending -= 1
