"""The vehicles of ``maxaccel/HighwayDeparture-v0``: subclasses of our bounded highway-env vehicle classes.

**Route vehicles** (the ego and the minor-road queue, :class:`RouteVehicleMixin`) follow their
:class:`~envs.highway_departure.road.Route` exactly: each frame they bound their acceleration command,
integrate it in highway-env's order (position with the old speed, then the speed, as ``Vehicle.step``) along
the route coordinate s, and place their highway-env footprint (``position``, ``heading``) on the chord from
their rear to their front point. Steering follows the route (highway-env's bicycle model cannot take these
corners with a semitrailer; :mod:`envs.highway_departure.road`). Their bounds are those of
:mod:`envs.bounds` at the grade of the route under their centre (the network's ``maxaccel_grade``): in
realistic mode a_max(v, grade, load) above and the friction-limited braking bound below, in stock mode
±:data:`~envs.departure.config.STOCK_EGO_ACC_MPS2` (the ego) or ±:data:`~envs.departure.traffic.STOCK_TRAFFIC_ACC_MPS2`
(the queue); nobody rolls back. A route vehicle is ``crashed`` when its rectangle overlaps another vehicle's
(highway-env's polygon test, ``Road.step``), at the frame, without highway-env's prediction of the next frame
at constant velocity (which a vehicle on a chord does not follow) and without an impact displacement.

**Priority vehicles** (:class:`PriorityVehicle`, a :class:`~envs.bounded_vehicle.BoundedIDMVehicle`) drive a
major lane with highway-env's lateral control (``steering_control``) and the IDM of the fast env
(Treiber, Hennecke, Helbing 2000, bumper-to-bumper gaps, the category's parameters in both limits modes,
δ = 4) toward the most constraining of: the vehicle ahead in their lane, each committed minor-road
vehicle once their reaction time has passed since it committed (:class:`Obstacle`), and, in the signal
variant, the major stop line. Minor-road vehicles are not leaders of highway-env's neighbour search: a
priority driver reacts to them only through :class:`Obstacle` (the fast env's rule). Bounds: the mixin's
realistic bound, or highway-env's IDM clip ±``IDMVehicle.ACC_MAX`` (6 m/s²) in stock mode; never below zero speed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from highway_env import utils
from highway_env.vehicle.kinematics import Vehicle

from envs.bounded_vehicle import (
    CATEGORY_COLOURS,
    EGO_COLOUR,
    BoundedIDMVehicle,
    BoundedMDPVehicle,
    BoundedVehicle,
)
from envs.bounds import SlopeCache, VehicleBound, acceleration_bounds, bounded_acceleration_mps2
from envs.categories import VehicleCategory
from envs.grade import RoadGrade
from envs.highway_departure.road import (
    MAJOR_DIR,
    MAJOR_LANES,
    MAJOR_STOP_S_M,
    ConflictArea,
    Route,
    conflict_areas,
    footprint_corners,
    major_lane_s,
)
from envs.highway_departure.shared import (
    CATEGORY_INDEX,
    COMMIT_BEYOND_STOP_LINE_M,
    CROSS,
    INATTENTIVE_MAX_DECEL_MPS2,
    STOCK_TRAFFIC_ACC_MPS2,
)

#: the IDM acceleration exponent δ: 4, Treiber et al. (2000) and highway-env's ``IDMVehicle.DELTA``
IDM_DELTA = 4.0
#: smallest gap an IDM term divides by [m]: the fast env's guard (envs.departure.traffic)
MIN_GAP_M = 0.05
#: render colour of the queue vehicles [RGB]: a yellow, apart from the ego's green and the categories' colours
#: (envs.bounded_vehicle.CATEGORY_COLOURS) — design choice
QUEUE_COLOUR = (230, 200, 40)
#: time step and horizon of a clearing-time probe [s]: the fast env's (envs.departure.traffic.clearing_time_s)
PROBE_DT_S, PROBE_HORIZON_S = 0.1, 60.0


def idm_term(v_mps: float, v_lead_mps: float, gap_m: float, s0_m: float, t_s: float, sqrt_ab: float) -> float:
    """IDM interaction term (s*/s)² [-] at bumper gap ``gap_m`` [m] behind a leader at ``v_lead_mps`` [m/s]."""
    star = s0_m + max(0.0, v_mps * t_s + v_mps * (v_mps - v_lead_mps) / (2.0 * sqrt_ab))
    return (star / max(gap_m, MIN_GAP_M)) ** 2


def route_grade_pct(grade: RoadGrade | None, route: Route, s_m: float) -> float:
    """Grade [%] of ``grade`` (the network's ``maxaccel_grade``) under route coordinate ``s_m`` of ``route``."""
    if grade is None:
        return 0.0
    k, local = route.locate(s_m)
    return grade.profile(route.indices[k]).at(local)


def clearing_time_s(route: Route, grade: RoadGrade | None, bound: VehicleBound | None, stock_acc_mps2: float,
                    s_m: float, target_s_m: float, accel: Callable[[float], float]) -> float:
    """Time [s] until a vehicle with ``bound`` at rest at route coordinate ``s_m`` puts its centre on
    ``target_s_m``, commanding ``accel(v)`` [m/s²] under its bounds (stock: ±``stock_acc_mps2``); inf beyond
    :data:`PROBE_HORIZON_S`. The fast env's probe: steps of :data:`PROBE_DT_S`, bounds at the start of each."""
    slope = SlopeCache()
    v, t = 0.0, 0.0
    while s_m < target_s_m:
        if t >= PROBE_HORIZON_S:
            return math.inf
        slope.update(route_grade_pct(grade, route, s_m))
        lo, hi = acceleration_bounds(bound, v, slope, stock_acc_mps2)
        a = bounded_acceleration_mps2(accel(v), lo, hi, v, PROBE_DT_S)
        s_m += v * PROBE_DT_S
        v += a * PROBE_DT_S
        t += PROBE_DT_S
    return t


@dataclass
class Obstacle:
    """A committed minor-road vehicle as one major lane sees it: its upstream edge ``s_m`` [m] (lane coordinate),
    its speed along the lane [m/s], when it committed [s], and whether it is the ego."""

    s_m: float
    v_mps: float
    since_s: float
    is_ego: bool


@dataclass
class LaneContext:
    """What the priority vehicles of one major lane read each frame (the env updates it at the frame's start)."""

    lane: int  #: 0 eastbound, 1 westbound
    t_s: float = 0.0  #: episode time at the start of the frame [s]
    stop_line: bool = False  #: signal variant: the major road must stop
    obstacles: list[Obstacle] = field(default_factory=list)


class RouteVehicleMixin:
    """A vehicle on a minor-road :class:`Route` (module docstring); mixed in front of a bounded vehicle class."""

    path: Route  #: the route followed (highway-env's ``route`` holds its lane indices)
    category: VehicleCategory
    load_kg: float = 0.0
    s_m: float = 0.0  #: centre route coordinate [m]
    stock_acc_mps2: float = STOCK_TRAFFIC_ACC_MPS2  #: stock-mode bound [m/s²]
    areas: tuple[ConflictArea | None, ...] = ()
    #: per major lane, when the vehicle committed to it [s] (inf: not yet)
    committed_s: list[float]
    clear_times_s: tuple[float, ...] = (math.inf, math.inf)  #: per lane, from rest (queue vehicles; the env's ego)
    crash_partners: list[Any]  #: the vehicles this one has crashed with
    cos_h: float = 0.0  #: cos of the footprint's heading
    sin_h: float = -1.0  #: sin of the footprint's heading
    # attributes of highway-env's Vehicle and of the bounded mixin
    route: Any
    target_lane_index: Any
    collidable: bool
    solid: bool
    polygon: Callable[[], Any]
    road: Any
    position: Any
    heading: float
    speed: float
    action: dict[str, Any]
    crashed: bool
    history: Any
    lane_index: Any
    lane: Any
    LENGTH: float
    WIDTH: float
    diagonal: float
    bound: VehicleBound | None
    raw_command_mps2: float
    applied_acceleration_mps2: float
    a_max_mps2: float
    a_min_mps2: float
    grade_pct: float
    color: Any
    _cmd_dict: dict[str, Any] | None
    _dt_s: float
    _slope: SlopeCache | None

    def setup_route(self, route: Route, category: VehicleCategory, load_kg: float, bound: VehicleBound | None,
                    s_m: float, stock_acc_mps2: float, colour: tuple[int, int, int]) -> None:
        """Put the vehicle at rest at route coordinate ``s_m`` [m] with its category's size and ``bound``."""
        self.set_bound(bound)  # type: ignore[attr-defined]
        self.LENGTH, self.WIDTH = category.length_m, category.width_m
        self.diagonal = math.hypot(self.LENGTH, self.WIDTH)
        self.path, self.category, self.load_kg, self.s_m = route, category, load_kg, s_m
        self.route = list(route.indices)
        self.stock_acc_mps2 = stock_acc_mps2
        self.areas = conflict_areas(route.manoeuvre, category.length_m, category.width_m)
        self.committed_s = [math.inf, math.inf]
        self.crash_partners = []
        self.speed = 0.0
        self.color = colour
        self.place()
        self.update_bounds()

    @property
    def cat_index(self) -> int:
        """The index of the category's one-hot (a user category: its base category's)."""
        return CATEGORY_INDEX[self.category.base_name]

    @property
    def front_m(self) -> float:
        return self.s_m + 0.5 * self.category.length_m

    @property
    def rear_m(self) -> float:
        return self.s_m - 0.5 * self.category.length_m

    def place(self) -> None:
        """Footprint on the chord of the route at ``s_m``; the lane of the route under the centre."""
        centre, self.cos_h, self.sin_h = self.path.chord(self.s_m, self.category.length_m)
        self.position = centre
        self.heading = math.atan2(self.sin_h, self.cos_h)
        k, _ = self.path.locate(self.s_m)
        self.lane_index = self.path.indices[k]
        self.lane = self.path.lanes[k]

    def route_grade_here_pct(self) -> float:
        """Grade [%] of the route under the centre (the network's ``maxaccel_grade``)."""
        return route_grade_pct(getattr(self.road.network, "maxaccel_grade", None), self.path, self.s_m)

    def update_bounds(self) -> tuple[float, float]:
        """(lower, upper) bound [m/s²] at the current speed and grade; records them and the grade."""
        slope = self._slope
        if slope is None:
            slope = self._slope = SlopeCache()
        self.grade_pct = self.route_grade_here_pct()
        slope.update(self.grade_pct)
        self.a_min_mps2, self.a_max_mps2 = acceleration_bounds(self.bound, float(self.speed), slope,
                                                               self.stock_acc_mps2)
        return self.a_min_mps2, self.a_max_mps2

    def clip_actions(self) -> None:
        """The command of this frame (a crashed vehicle brakes to rest, as highway-env's) within the bounds."""
        if self._cmd_dict is self.action:  # highway-env keeps and clips one action dict over a policy period
            self.action["acceleration"] = self.raw_command_mps2
        Vehicle.clip_actions(self)  # type: ignore[arg-type]
        lo, hi = self.update_bounds()
        a = bounded_acceleration_mps2(float(self.action["acceleration"]), lo, hi, float(self.speed), self._dt_s)
        self.action["acceleration"] = a
        self.applied_acceleration_mps2 = a

    def step(self, dt: float) -> None:
        """One frame of ``dt`` [s] along the route (module docstring)."""
        self._dt_s = dt
        self.clip_actions()
        self.s_m += float(self.speed) * dt
        self.speed = float(self.speed) + float(self.action["acceleration"]) * dt
        self.place()
        if self.road is not None and self.road.record_history:
            self.history.appendleft(self.create_from(self))  # type: ignore[attr-defined]

    def on_state_update(self) -> None:
        """Nothing: :meth:`place` keeps the lane (no closest-lane search)."""

    def handle_collisions(self, other: Any, dt: float = 0.0) -> None:
        """highway-env's collision test of two solid rectangles at this frame (``utils.are_polygons_intersecting``;
        touching counts): both are crashed. Without highway-env's one-frame prediction at constant velocity: a
        route vehicle's velocity vector is not its displacement on a turn (its footprint sits on a chord), and
        the prediction then reports crashes that never happen."""
        if other is self or not (self.collidable and other.collidable and self.solid and other.solid):
            return
        if float(np.linalg.norm(other.position - self.position)) > 0.5 * (self.diagonal + other.diagonal):
            return
        still = np.zeros(2)
        if utils.are_polygons_intersecting(self.polygon(), other.polygon(), still, still)[0]:
            self.crashed = other.crashed = True
            self.crash_partners.append(other)

    def steering_control(self, target_lane_index: Any) -> float:
        """No steering: the route is followed exactly."""
        return 0.0

    def follow_road(self) -> None:
        """The lane under the centre is the target lane."""
        self.target_lane_index = self.lane_index

    def obstacle(self, lane: int, t_s: float) -> Obstacle | None:
        """How major lane ``lane`` sees this vehicle at ``t_s`` [s] (None: not committed, or cleared): the
        upstream edge of its footprint in the lane (before it reaches the lane, that of its conflict area) and its
        speed component along the lane. Records the time it committed."""
        area = self.areas[lane]
        if area is None or self.front_m < COMMIT_BEYOND_STOP_LINE_M or self.s_m >= area.route_out_m:
            return None
        if self.committed_s[lane] == math.inf:
            self.committed_s[lane] = t_s
        if self.s_m >= area.route_in_m:
            corners = footprint_corners(self.position, self.cos_h, self.sin_h, self.LENGTH, self.WIDTH)
            edge = float(np.min(major_lane_s(lane, corners[:, 0])))
        else:
            edge = area.entry_s_m
        return Obstacle(edge, max(0.0, float(self.speed) * self.cos_h * MAJOR_DIR[lane]), self.committed_s[lane],
                        False)

    def out_of_lane_m(self, lane: int) -> float:
        """Route coordinate [m] at which the centre has left major lane ``lane``'s conflict area: ``route_out_m`` of
        a crossed lane, the end of the junction area plus half the length for a merge (the fast env's instants)."""
        area = self.areas[lane]
        if area is None:
            return math.inf
        return area.route_out_m if area.kind == CROSS else self.path.s_clear_m + 0.5 * self.category.length_m


class DepartureEgo(RouteVehicleMixin, BoundedVehicle):
    """The ego of ``DepartureAction`` and of highway-env's ``ContinuousAction`` / ``DiscreteAction`` (longitudinal).

    With ``DepartureAction`` it holds an action level u in [-1, 1] (:meth:`set_level`) and maps it each frame:
    ``nominal``: u x high (u >= 0) or |u| x low of a fixed range; ``feasible``: the same onto the frame's
    [braking bound, a_max]. highway-env's action types set the command dict directly."""

    level: float | None = None
    feasible: bool = False
    nominal_mps2: tuple[float, float] = (-5.0, 5.0)

    def set_level(self, u: float, feasible: bool, nominal_mps2: tuple[float, float]) -> None:
        """Command level ``u`` in [-1, 1] for the frames to come, mapped ``feasible`` or onto ``nominal_mps2``."""
        self.level, self.feasible, self.nominal_mps2 = u, feasible, nominal_mps2

    def act(self, action: Any = None) -> None:
        if self.level is None or action is not None:
            super().act(action)
            return
        u = self.level
        lo, hi = self.update_bounds() if self.feasible else self.nominal_mps2
        super().act({"steering": 0.0, "acceleration": u * hi if u >= 0.0 else -u * lo})


class DepartureMDPEgo(RouteVehicleMixin, BoundedMDPVehicle):
    """The ego of highway-env's ``DiscreteMetaAction``: its speed controller tracks the target speeds."""


class QueueVehicle(RouteVehicleMixin, BoundedVehicle):
    """A minor-road vehicle ahead of the ego (the fast env's queue rule, :mod:`envs.departure.queue`): IDM at
    ``desired_speed_mps`` behind ``leader``, and stopping at the stop line until it has ``departed``."""

    leader: QueueVehicle | None = None
    departed: bool = False
    desired_speed_mps: float = 13.89

    def idm_free_mps2(self, v_mps: float) -> float:
        """IDM free-road acceleration [m/s²] at ``v_mps`` [m/s] toward ``desired_speed_mps``."""
        return self.category.idm.comfort_acc_mps2 * (1.0 - (v_mps / self.desired_speed_mps) ** IDM_DELTA)

    def idm_command_mps2(self) -> float:
        """IDM command [m/s²]: free road, behind ``leader``, and (not departed) toward the stop line."""
        idm = self.category.idm
        v, v0 = float(self.speed), self.desired_speed_mps
        sqrt_ab = math.sqrt(idm.comfort_acc_mps2 * idm.comfort_decel_mps2)
        free = 1.0 - (v / v0) ** IDM_DELTA
        inter = 0.0
        if self.leader is not None:
            inter = idm_term(v, float(self.leader.speed), self.leader.rear_m - self.front_m, idm.jam_gap_m,
                             idm.time_headway_s, sqrt_ab)
        if not self.departed:
            inter = max(inter, idm_term(v, 0.0, idm.jam_gap_m - self.front_m, idm.jam_gap_m, idm.time_headway_s,
                                        sqrt_ab))
        return idm.comfort_acc_mps2 * (free - inter)

    def act(self, action: Any = None) -> None:
        super().act({"steering": 0.0, "acceleration": self.idm_command_mps2()})


class PriorityVehicle(BoundedIDMVehicle):
    """A major-road driver (module docstring). :meth:`setup` gives it its lane, category, load, bound and driver."""

    context: LaneContext
    lane_k: int = 0
    category: VehicleCategory
    load_kg: float = 0.0
    desired_speed_mps: float = 13.89
    reaction_time_s: float = 1.0
    inattentive: bool = False
    go: bool = False  #: signal variant: decided at yellow onset to run it
    leader: PriorityVehicle | None = None  #: the vehicle ahead in its lane (set by the env each frame)
    s_lane_m: float = 0.0  #: centre lane coordinate [m] (updated each frame)
    ego_term: float = 0.0  #: the ego's IDM interaction term of this frame
    interaction: float = 0.0  #: the binding IDM interaction term of this frame
    imposed_decel_mps2: float = 0.0  #: deceleration of this frame whose binding constraint is the ego [m/s²]

    def setup(self, context: LaneContext, category: VehicleCategory, load_kg: float, bound: VehicleBound | None,
              desired_speed_mps: float, reaction_time_s: float, inattentive: bool) -> None:
        """Configure a new vehicle of major lane ``context.lane``; sizes and IDM parameters of ``category`` in
        both modes."""
        self.set_bound(bound)
        idm = category.idm
        self.LENGTH, self.WIDTH = category.length_m, category.width_m
        self.diagonal = math.hypot(self.LENGTH, self.WIDTH)
        self.COMFORT_ACC_MAX, self.COMFORT_ACC_MIN = idm.comfort_acc_mps2, -idm.comfort_decel_mps2
        self.TIME_WANTED, self.DELTA = idm.time_headway_s, IDM_DELTA
        self.DISTANCE_WANTED = idm.jam_gap_m + self.LENGTH
        self.context, self.lane_k, self.category, self.load_kg = context, context.lane, category, load_kg
        self.desired_speed_mps = self.target_speed = desired_speed_mps
        self.reaction_time_s, self.inattentive = reaction_time_s, inattentive
        self.enable_lane_change = False
        self.lane_index = self.target_lane_index = MAJOR_LANES[context.lane]
        self.lane = self.road.network.get_lane(self.lane_index)
        self.route = [self.lane_index]
        self.color = CATEGORY_COLOURS[category.base_name]
        self.s_lane_m = float(major_lane_s(self.lane_k, float(self.position[0])))

    @property
    def front_m(self) -> float:
        return self.s_lane_m + 0.5 * self.LENGTH

    @property
    def rear_m(self) -> float:
        return self.s_lane_m - 0.5 * self.LENGTH

    def _obstacle_terms(self, front: float, sqrt_ab: float) -> tuple[float, float]:
        """(largest interaction term of the minor-road vehicles this driver has reacted to, the ego's)."""
        idm, v, ctx = self.category.idm, float(self.speed), self.context
        minor = ego = 0.0
        for ob in ctx.obstacles:
            if front < ob.s_m and ctx.t_s - ob.since_s >= self.reaction_time_s:
                term = idm_term(v, ob.v_mps, ob.s_m - front, idm.jam_gap_m, idm.time_headway_s, sqrt_ab)
                minor = max(minor, term)
                if ob.is_ego:
                    ego = max(ego, term)
        return minor, ego

    def idm_command_mps2(self) -> float:
        """The IDM command [m/s²] of this frame (module docstring); records the ego's and the binding terms."""
        idm, v = self.category.idm, float(self.speed)
        sqrt_ab = math.sqrt(idm.comfort_acc_mps2 * idm.comfort_decel_mps2)
        front = self.front_m
        follow = 0.0
        if self.leader is not None:
            follow = idm_term(v, float(self.leader.speed), self.leader.rear_m - front, idm.jam_gap_m,
                              idm.time_headway_s, sqrt_ab)
        if self.context.stop_line and not self.go and front < MAJOR_STOP_S_M + 0.5:
            follow = max(follow, idm_term(v, 0.0, MAJOR_STOP_S_M + idm.jam_gap_m - front, idm.jam_gap_m,
                                          idm.time_headway_s, sqrt_ab))
        minor, self.ego_term = self._obstacle_terms(front, sqrt_ab)
        self.interaction = max(follow, minor)
        free = 1.0 - (v / self.desired_speed_mps) ** IDM_DELTA
        a = idm.comfort_acc_mps2 * (free - self.interaction)
        if self.inattentive:  # weak braking toward minor-road vehicles, never weaker than following requires
            a = min(max(a, -INATTENTIVE_MAX_DECEL_MPS2), idm.comfort_acc_mps2 * (free - follow))
        return a

    def act(self, action: Any = None) -> None:
        """highway-env's lateral control and the IDM command of :meth:`idm_command_mps2`."""
        if self.crashed:
            return
        steering = float(np.clip(self.steering_control(self.target_lane_index), -self.MAX_STEERING_ANGLE,
                                 self.MAX_STEERING_ANGLE))
        command = {"steering": steering, "acceleration": self.idm_command_mps2()}
        Vehicle.act(self, command)
        self._cmd_dict, self.raw_command_mps2 = command, command["acceleration"]

    def handle_collisions(self, other: Any, dt: float = 0.0) -> None:
        """highway-env's collision handling with other priority vehicles (after a cheaper form of its own
        distance pre-check: farther apart along x than it allows, never colliding); a route vehicle's own test."""
        if isinstance(other, RouteVehicleMixin):
            other.handle_collisions(self, dt)
            return
        reach = 0.5 * (self.diagonal + other.diagonal) + float(self.speed) * dt
        if abs(float(other.position[0]) - float(self.position[0])) > reach:
            return
        super().handle_collisions(other, dt)

    def clip_actions(self) -> None:
        """The mixin's bound (realistic) or highway-env's IDM clip (stock), no rolling back; then the deceleration
        imposed by the ego this frame: -a where the ego's term is the binding one and a < 0."""
        super().clip_actions()
        if self.bound is None:
            self.action["acceleration"] = bounded_acceleration_mps2(
                float(self.action["acceleration"]), -self.ACC_MAX, self.ACC_MAX, float(self.speed), self._dt_s)
            self.applied_acceleration_mps2 = self.action["acceleration"]
        a = float(self.action["acceleration"])
        binding = self.ego_term > 0.0 and self.ego_term >= self.interaction and a < 0.0
        self.imposed_decel_mps2 = -a if binding else 0.0

    def on_state_update(self) -> None:
        """The lane stays the major lane (no closest-lane search); the lane coordinate follows x."""
        self.s_lane_m = float(major_lane_s(self.lane_k, float(self.position[0])))
        if self.road is not None and self.road.record_history:
            self.history.appendleft(self.create_from(self))


def ego_colour() -> tuple[int, int, int]:
    """The render colour of the ego (that of every maxaccel env's controlled vehicles)."""
    return EGO_COLOUR


def lane_order(vehicles: Sequence[PriorityVehicle]) -> None:
    """Link each vehicle of one lane (driving order, most downstream first) to the one ahead."""
    ahead: PriorityVehicle | None = None
    for v in vehicles:
        v.leader = ahead
        ahead = v
