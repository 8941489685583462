"""Acceleration-bound mixin and the bounded counterparts of highway-env's vehicle classes.

Every acceleration highway-env integrates passes through ``Vehicle.step -> clip_actions()``
(highway-env 1.12.1, vehicle/kinematics.py L130-168). :class:`BoundedVehicleMixin` overrides
``clip_actions`` in *subclasses only*; highway-env's own classes are never modified.

A vehicle whose ``bound`` is ``None`` behaves exactly like its highway-env base class (stock
mode); the env assigns a :class:`envs.bounds.VehicleBound` in realistic mode. With a bound, per frame:

1. the raw command of the current action is restored (highway-env reuses and clips the action
   dict in place across the frames of a policy period), then highway-env's own clipping runs
   (crash braking, soft speed window);
2. the grade [%] at the vehicle's position is looked up on ``road.network.maxaccel_grade``;
3. the command is clipped to the vehicle's upper bound a_max(v, slope, load) and its
   friction-respecting braking bound, and the vehicle never rolls back (:mod:`envs.bounds`).

Each vehicle records ``raw_command_mps2`` (what its controller asked for), ``applied_acceleration_mps2``
(what was integrated), ``a_max_mps2``, ``a_min_mps2`` and ``grade_pct`` of the last frame.

Rendering: highway-env's ``VehicleGraphics.get_color`` draws a vehicle's ``color`` when it has one. A bounded
vehicle's ``color`` is the one set on it (the env sets :data:`EGO_COLOUR` on its egos), else its category's
(:data:`CATEGORY_COLOURS`; a user category: its base category's) once it has a bound, else None (highway-env's
colours, as in stock mode); a crashed vehicle has none, so highway-env draws it red.
"""

from __future__ import annotations

import math
from typing import Any

from highway_env.vehicle.behavior import AggressiveVehicle, DefensiveVehicle, IDMVehicle, LinearVehicle
from highway_env.vehicle.controller import MDPVehicle
from highway_env.vehicle.dynamics import BicycleVehicle
from highway_env.vehicle.kinematics import Vehicle

from envs.bounds import SlopeCache, VehicleBound, bounded_acceleration_mps2

Colour = tuple[int, int, int]
#: render colour [RGB] of each category's realistic vehicles. Design choice: V1 highway-env's traffic blue
#: (``VehicleGraphics.BLUE``), V2 a violet and V3 an orange, apart from highway-env's ego green, crash red and
#: Linear-traffic yellow
CATEGORY_COLOURS: dict[str, Colour] = {"V1": (100, 200, 255), "V2": (150, 120, 255), "V3": (255, 150, 40)}
#: render colour of the controlled vehicles [RGB]: highway-env's ``VehicleGraphics.EGO_COLOR``, for every action type
EGO_COLOUR: Colour = (50, 200, 0)


class BoundedVehicleMixin:
    """Bounds the integrated acceleration of any highway-env ``Vehicle`` subclass. See module doc."""

    bound: VehicleBound | None = None
    raw_command_mps2: float = 0.0
    applied_acceleration_mps2: float = 0.0
    a_max_mps2: float = math.inf  # +inf: unbounded (stock mode, or before the first frame)
    a_min_mps2: float = -math.inf
    grade_pct: float = 0.0
    _cmd_dict: dict[str, Any] | None = None
    _dt_s: float = 0.0
    _slope: SlopeCache | None = None
    _colour: Colour | None = None
    crashed: bool

    # attributes provided by highway-env's Vehicle
    action: dict[str, Any]
    speed: float
    road: Any
    lane: Any
    lane_index: Any
    position: Any
    LENGTH: float
    WIDTH: float
    diagonal: float

    def set_bound(self, bound: VehicleBound | None) -> None:
        """Switch this vehicle to realistic (``bound``) or stock (``None``) mode; applies its size."""
        self.bound = bound
        if bound is not None:
            self.LENGTH = bound.category.length_m
            self.WIDTH = bound.category.width_m
            self.diagonal = math.hypot(self.LENGTH, self.WIDTH)

    @property
    def color(self) -> Colour | None:
        """The render colour (see module docstring); None: highway-env's colour for the class or the crash."""
        if self.crashed:
            return None
        if self._colour is not None:
            return self._colour
        return CATEGORY_COLOURS[self.bound.category.base_name] if self.bound is not None else None

    @color.setter
    def color(self, value: Colour | None) -> None:
        self._colour = value

    @color.deleter
    def color(self) -> None:
        """highway-env's ``RegulatedRoad`` sets a yielding vehicle's colour and deletes it afterwards."""
        self._colour = None

    def act(self, action: Any = None) -> None:
        super().act(action)  # type: ignore[misc]
        current = self.action
        if current is not self._cmd_dict:  # a new command (a dict is stored by reference)
            self._cmd_dict = current
            self.raw_command_mps2 = float(current["acceleration"])

    def step(self, dt: float) -> None:
        self._dt_s = dt
        super().step(dt)  # type: ignore[misc]

    def grade_here_pct(self) -> float:
        """Grade [%] at the vehicle's lane and position (0 off the graded lanes)."""
        grade = getattr(self.road.network, "maxaccel_grade", None) if self.road is not None else None
        if grade is None:
            return 0.0
        prof = grade.profiles.get(self.lane_index)
        if prof is None:
            return 0.0
        if prof.constant_pct is not None:
            return float(prof.constant_pct)
        return prof.at(float(self.lane.local_coordinates(self.position)[0]))

    def clip_actions(self) -> None:
        bound = self.bound
        if bound is None:
            super().clip_actions()  # type: ignore[misc]
            self.applied_acceleration_mps2 = self.action["acceleration"]
            return
        if self._cmd_dict is self.action:
            self.action["acceleration"] = self.raw_command_mps2
        super().clip_actions()  # type: ignore[misc]
        g_pct = self.grade_here_pct()
        slope = self._slope
        if slope is None:
            slope = self._slope = SlopeCache()
        slope.update(g_pct)
        v = float(self.speed)
        a_up = bound.upper_mps2(v, slope.slope_deg)
        a_lo = bound.lower_mps2(slope)
        a = bounded_acceleration_mps2(self.action["acceleration"], a_lo, a_up, v, self._dt_s)
        self.action["acceleration"] = a
        self.applied_acceleration_mps2 = a
        self.a_max_mps2 = a_up
        self.a_min_mps2 = a_lo
        self.grade_pct = g_pct


class BoundedIDMMixin(BoundedVehicleMixin):
    """IDM/Linear traffic: per-category IDM parameters on the *instance*, bumper-to-bumper jam gap."""

    _jam_gap_m: float = 0.0
    COMFORT_ACC_MAX: float
    COMFORT_ACC_MIN: float
    TIME_WANTED: float
    DISTANCE_WANTED: float

    def set_bound(self, bound: VehicleBound | None) -> None:
        super().set_bound(bound)
        if bound is not None:
            idm = bound.category.idm
            # instance attributes: immune to IntersectionEnv's class-level mutation
            self.COMFORT_ACC_MAX = idm.comfort_acc_mps2
            self.COMFORT_ACC_MIN = -idm.comfort_decel_mps2
            self.TIME_WANTED = idm.time_headway_s
            self.DISTANCE_WANTED = idm.jam_gap_m + self.LENGTH  # used by LinearVehicle's features
            self._jam_gap_m = idm.jam_gap_m

    def desired_gap(self, ego_vehicle: Any, front_vehicle: Any = None, projected: bool = True) -> float:
        if self.bound is None:
            return float(super().desired_gap(ego_vehicle, front_vehicle, projected))  # type: ignore[misc]
        # highway-env gaps are centre to centre: add half of both lengths to the bumper gap s0
        d0 = self._jam_gap_m + 0.5 * (ego_vehicle.LENGTH + front_vehicle.LENGTH)
        ab = -self.COMFORT_ACC_MAX * self.COMFORT_ACC_MIN
        if projected:
            ev, fv = ego_vehicle.velocity, front_vehicle.velocity
            d = ego_vehicle.direction
            dv = (ev[0] - fv[0]) * d[0] + (ev[1] - fv[1]) * d[1]
        else:
            dv = ego_vehicle.speed - front_vehicle.speed
        return float(d0 + ego_vehicle.speed * self.TIME_WANTED + ego_vehicle.speed * dv / (2 * math.sqrt(ab)))


class BoundedVehicle(BoundedVehicleMixin, Vehicle):
    """Kinematic ego for ``ContinuousAction`` / ``DiscreteAction`` (dynamical=False)."""


class BoundedBicycleVehicle(BoundedVehicleMixin, BicycleVehicle):
    """Dynamic bicycle ego for ``ContinuousAction`` with ``dynamical=True``."""


class BoundedMDPVehicle(BoundedVehicleMixin, MDPVehicle):
    """Ego for ``DiscreteMetaAction``: its speed controller's command is bounded."""


class BoundedIDMVehicle(BoundedIDMMixin, IDMVehicle):
    """IDM + MOBIL traffic with realistic limits."""


class BoundedLinearVehicle(BoundedIDMMixin, LinearVehicle):
    """Linear-controller traffic with realistic limits."""


class BoundedAggressiveVehicle(BoundedIDMMixin, AggressiveVehicle):
    """highway-env's aggressive Linear vehicle with realistic limits."""


class BoundedDefensiveVehicle(BoundedIDMMixin, DefensiveVehicle):
    """highway-env's defensive Linear vehicle with realistic limits."""


#: highway-env behaviour class path -> our bounded counterpart (for ``other_vehicles_type``)
BOUNDED_TRAFFIC = {
    "highway_env.vehicle.behavior.IDMVehicle": "envs.bounded_vehicle.BoundedIDMVehicle",
    "highway_env.vehicle.behavior.LinearVehicle": "envs.bounded_vehicle.BoundedLinearVehicle",
    "highway_env.vehicle.behavior.AggressiveVehicle": "envs.bounded_vehicle.BoundedAggressiveVehicle",
    "highway_env.vehicle.behavior.DefensiveVehicle": "envs.bounded_vehicle.BoundedDefensiveVehicle",
}
