"""highway-env's ``Kinematics`` observation on ``maxaccel/IntersectionDeparture-v0``, computed from the core's arrays.

Config ``observation`` (a space key): ``{"type": "DepartureObservation"}`` (default: the env's own vector,
:mod:`envs.departure.observation`) or ``{"type": "Kinematics", ...}`` with highway-env 1.12's
``KinematicObservation`` keys and defaults (highway_env/envs/common/observation.py): ``features`` (default
presence, x, y, vx, vy; any of :data:`envs.highway_config.KINEMATICS_FEATURES`), ``vehicles_count`` (5),
``features_range`` (default :data:`DEFAULT_FEATURES_RANGE`), ``absolute`` (false), ``normalize`` (true),
``clip`` (true), ``see_behind`` (false), ``observe_intentions`` (false), ``order`` (``"sorted"`` only),
``include_obstacles`` (no obstacles here: no effect either way), ``flatten`` (false only; highway-env never
flattens, ``gymnasium.wrappers.FlattenObservation`` does). So ``intersection-v2``'s observation config gives its
space, ``Box(-inf, inf, (15, 7), float32)``.

The scene in highway-env's frame, as ``maxaccel/HighwayDeparture-v0`` builds it (:mod:`envs.highway_departure.road`):
x east, **y south** (y = -y of :mod:`envs.departure.road`), headings negated, the junction centre at the origin;
each vehicle as highway-env's ``Vehicle.to_dict`` reports it:

* the ego and the queue: the centre and heading of the footprint on the rear-to-front chord of the route
  (:func:`envs.departure.road.route_chord`), velocity speed x (cos, sin) of that heading; a priority vehicle: its
  lane position, heading 0 (eastbound) or pi (westbound);
* ``long_off``, ``lat_off``, ``ang_off``: highway-env's ``lane_offset`` on the lane under the vehicle's centre (the
  route's approach, junction and exit lanes, a ``StraightLane`` or ``CircularLane``, or the major lane);
* ``cos_d``, ``sin_d``: the direction to the end of the vehicle's last lane (its route's exit, or its major lane's
  end); the ego's always, the others' with ``observe_intentions`` (else 0, as highway-env's).

Rows: the ego first, then the other vehicles within :data:`PERCEPTION_DISTANCE_M` of it (with ``see_behind``
false, only those more than -2 ego lengths along the ego's lane), sorted by |their longitudinal distance along the
ego's lane| (highway-env's ``Road.close_objects_to``), ties (every vehicle of one major lane while the ego is on the
approach) in the order queue, eastbound, westbound, each front first (the order of the road's vehicles at a reset of
``maxaccel/HighwayDeparture-v0``; there highway-env's 2-D integration later breaks such ties by rounding noise),
the first ``vehicles_count - 1`` of them; with ``occlusion``,
only the priority vehicles the ego's driver sees (:class:`envs.departure.road.Occlusion`). Then, with
``normalize``, each feature with a range is mapped from it onto [-1, 1] (highway-env's ``utils.lmap``) and with
``clip`` clipped to it; missing rows are zeros. Values are computed in float64 and stored as float32.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from envs.checks import known_keys, show
from envs.departure.actions import refuse_explicit
from envs.departure.jit import kernel
from envs.departure.road import (
    APPROACH_LENGTH_M,
    EXIT_LENGTH_M,
    LANE_DIR,
    LANE_WIDTH_M,
    LANE_Y_M,
    MAJOR_HALF_LENGTH_M,
    STOP_LINE_Y_M,
    lane_x,
    route_chord,
)
from envs.departure.state import EGO, QN, RADIUS, RLEN, RS, RV, TURN, X0, Y0, N, S, V
from envs.highway_config import KINEMATICS_FEATURES, check_observation

#: the default observation type: the env's own vector (:mod:`envs.departure.observation`)
DEPARTURE_OBSERVATION = "DepartureObservation"
KINEMATICS = "Kinematics"
#: the env's own observation keys (read by ``DepartureObservation`` only)
OBSERVATION_KEYS = ("observation_features", "vehicles_per_lane")
#: highway-env 1.12 ``KinematicObservation`` defaults: ``FEATURES`` and ``vehicles_count``
DEFAULT_FEATURES = ("presence", "x", "y", "vx", "vy")
DEFAULT_VEHICLES_COUNT = 5
#: the observed radius around the ego [m]: highway-env 1.12 ``AbstractEnv.PERCEPTION_DISTANCE`` = 5 x
#: ``Vehicle.MAX_SPEED`` (40 m/s)
PERCEPTION_DISTANCE_M = 200.0
#: ranges without ``features_range`` [m], [m/s]: highway-env 1.12 ``KinematicObservation.normalize_obs``: x +-5
#: ``Vehicle.MAX_SPEED``, y +- ``AbstractLane.DEFAULT_WIDTH`` (4 m) x the lanes of the ego's road (one here), vx and
#: vy +-2 ``Vehicle.MAX_SPEED``
DEFAULT_FEATURES_RANGE: dict[str, tuple[float, float]] = {"x": (-200.0, 200.0), "y": (-4.0, 4.0),
                                                          "vx": (-80.0, 80.0), "vy": (-80.0, 80.0)}
#: feature codes of the kernel: the index in :data:`envs.highway_config.KINEMATICS_FEATURES`
(F_PRESENCE, F_X, F_Y, F_VX, F_VY, F_HEADING, F_COS_H, F_SIN_H, F_COS_D, F_SIN_D, F_LONG, F_LAT,
 F_ANG) = range(len(KINEMATICS_FEATURES))
#: fields of the kernel's int parameters: on, vehicles count, absolute, normalize, clip, see behind, observe
#: intentions, features, then the feature codes
K_ON, K_COUNT, K_ABS, K_NORM, K_CLIP, K_BEHIND, K_INTENT, K_NF, K_CODES = range(9)
#: the parameters of the env's own observation (Kinematics off)
OFF_I = np.zeros(K_CODES, dtype=np.int64)
OFF_F = np.zeros((1, 3))
#: lane kinds of the kernel's lane tuples (kind, a, b, c, d, f): a straight lane (start x, start y, direction x,
#: direction y), a circular lane (centre x, centre y, radius, start phase, direction +-1)
STRAIGHT, CIRCLE = 0.0, 1.0
#: a vehicle's row of the kernel's table: position, heading, speed, lane offset, destination, sort key
T_X, T_Y, T_H, T_V, T_LONG, T_LAT, T_ANG, T_DX, T_DY, T_KEY = range(10)
T_NF = 10


@dataclass(frozen=True)
class KinematicsSpec:
    """A checked ``Kinematics`` config (module docstring)."""

    features: tuple[str, ...]
    vehicles_count: int
    #: per feature, the range mapped onto [-1, 1] with ``normalize`` (None: not normalized)
    ranges: tuple[tuple[float, float] | None, ...]
    absolute: bool
    normalize: bool
    clip: bool
    see_behind: bool
    observe_intentions: bool

    @property
    def shape(self) -> tuple[int, int]:
        return self.vehicles_count, len(self.features)

    def space(self) -> spaces.Box:
        """highway-env's ``KinematicObservation.space()``: ``Box(-inf, inf, (vehicles_count, features), float32)``."""
        return spaces.Box(-np.inf, np.inf, self.shape, np.float32)

    def arrays(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """The kernel's parameters: (int parameters, per feature (has range, low, high))."""
        head = [1, self.vehicles_count, self.absolute, self.normalize, self.clip, self.see_behind,
                self.observe_intentions, len(self.features)]
        ints = np.asarray(head + [KINEMATICS_FEATURES.index(f) for f in self.features], dtype=np.int64)
        floats = np.zeros((len(self.features), 3))
        for k, rng in enumerate(self.ranges):
            if rng is not None:
                floats[k] = (1.0, rng[0], rng[1])
        return ints, floats


def parse_observation(value: Any, explicit: Mapping[str, Any]) -> KinematicsSpec | None:
    """Config ``observation``: None for the default type (no other key), else the checked ``Kinematics``
    (:func:`envs.highway_config.check_observation`, then what this env does not do refused); ``explicit``: the keys
    the user gave (the env's own observation keys among them are refused alongside ``Kinematics``)."""
    if isinstance(value, Mapping) and value.get("type") == DEPARTURE_OBSERVATION:
        known_keys("observation", value, ("type",))
        return None
    if isinstance(value, Mapping) and value.get("type") not in (None, KINEMATICS):
        raise ConfigError("observation.type", f"{show(value.get('type'))} is not one of "
                                              f"{[DEPARTURE_OBSERVATION, KINEMATICS]}")
    spec = check_observation("observation", value)
    assert isinstance(spec, Mapping)
    refuse_explicit(OBSERVATION_KEYS, explicit, "observation", spec)
    if spec.get("order", "sorted") != "sorted":
        raise ConfigError("observation.order", "only 'sorted' in this env (the rows by distance along the ego's lane)")
    if spec.get("flatten", False):
        raise ConfigError("observation.flatten", "only false: highway-env's Kinematics never flattens (wrap the env "
                                                 "in gymnasium.wrappers.FlattenObservation)")
    features = tuple(spec.get("features", DEFAULT_FEATURES))
    given = spec.get("features_range") or DEFAULT_FEATURES_RANGE  # highway-env: a falsy range takes the defaults
    ranges = tuple((float(given[f][0]), float(given[f][1])) if f in given else None for f in features)
    return KinematicsSpec(features, int(spec.get("vehicles_count", DEFAULT_VEHICLES_COUNT)), ranges,
                          bool(spec.get("absolute", False)), bool(spec.get("normalize", True)),
                          bool(spec.get("clip", True)), bool(spec.get("see_behind", False)),
                          bool(spec.get("observe_intentions", False)))


# ---------------------------------------------------------------- kernels: highway-env's lanes of the scene
@kernel
def wrap_to_pi(x: float) -> float:
    """highway-env's ``utils.wrap_to_pi``: ``x`` [rad] in [-pi, pi)."""
    return ((x + math.pi) % (2.0 * math.pi)) - math.pi


@kernel
def route_lane(x0_m: float, y0_m: float, radius_m: float, turn: int,
               s_m: float) -> tuple[float, float, float, float, float, float]:
    """The lane of a route (``x0_m``, ``y0_m`` [m] in the departure frame, ``radius_m``, ``turn``) under route
    coordinate ``s_m`` [m], in highway-env's frame: the approach (s < 0), the junction lane, the exit
    (``maxaccel/HighwayDeparture-v0``'s lanes ``Route.locate``)."""
    y0 = 0.0 - y0_m
    if s_m < 0.0:
        return STRAIGHT, x0_m, y0 + APPROACH_LENGTH_M, 0.0, -1.0, 0.0
    if radius_m == 0.0:
        s_clear = LANE_WIDTH_M - y0_m  # the major road's far edge (envs.departure.road.Route.s_clear_m)
        if s_m < s_clear:
            return STRAIGHT, x0_m, y0, 0.0, -1.0, 0.0
        return STRAIGHT, x0_m, y0 - s_clear, 0.0, -1.0, 0.0
    if s_m < 0.5 * math.pi * radius_m:
        if turn < 0:  # right: clockwise on the map from phase pi
            return CIRCLE, x0_m + radius_m, y0, radius_m, math.pi, 1.0
        return CIRCLE, x0_m - radius_m, y0, radius_m, 0.0, -1.0
    if turn < 0:
        return STRAIGHT, x0_m + radius_m, y0 - radius_m, 1.0, 0.0, 0.0
    return STRAIGHT, x0_m - radius_m, y0 - radius_m, -1.0, 0.0, 0.0


@kernel
def route_destination(x0_m: float, y0_m: float, radius_m: float, turn: int) -> tuple[float, float]:
    """The end of a route's exit lane (highway-env's ``Vehicle.destination``) [m], highway-env's frame."""
    y0 = 0.0 - y0_m
    if radius_m == 0.0:
        return x0_m, y0 - (LANE_WIDTH_M - y0_m) - EXIT_LENGTH_M
    if turn < 0:
        return x0_m + radius_m + EXIT_LENGTH_M, y0 - radius_m
    return x0_m - radius_m - EXIT_LENGTH_M, y0 - radius_m


@kernel
def local_coordinates(kind: float, a: float, b: float, c: float, d: float, f: float, x_m: float,
                      y_m: float) -> tuple[float, float]:
    """(longitudinal, lateral) [m] of the point (``x_m``, ``y_m``) on a lane tuple: highway-env's
    ``StraightLane.local_coordinates`` / ``CircularLane.local_coordinates``."""
    dx, dy = x_m - a, y_m - b
    if kind == STRAIGHT:
        return dx * c + dy * d, dx * -d + dy * c
    phi = d + wrap_to_pi(math.atan2(dy, dx) - d)
    r = math.sqrt(dx * dx + dy * dy)
    return f * (phi - d) * c, f * (c - r)


@kernel
def lane_heading(kind: float, c: float, d: float, f: float, longitudinal: float) -> float:
    """highway-env's ``heading_at`` [rad] of a lane tuple (kind, a, b, ``c``, ``d``, ``f``) at ``longitudinal`` [m]."""
    if kind == STRAIGHT:
        return math.atan2(d, c)
    phi = f * longitudinal / c + d
    return phi + 0.5 * math.pi * f


@kernel
def _put_vehicle(table: NDArray[np.float64], i: int, x: float, y: float, heading: float, speed: float,
                 lane: tuple[float, float, float, float, float, float], dest_x: float, dest_y: float) -> None:
    """Row ``i`` of the vehicle table: position [m], heading [rad], speed [m/s], lane offset on ``lane``,
    destination [m]."""
    kind, a, b, c, d, f = lane
    long, lat = local_coordinates(kind, a, b, c, d, f, x, y)
    table[i, T_X], table[i, T_Y], table[i, T_H], table[i, T_V] = x, y, heading, speed
    table[i, T_LONG], table[i, T_LAT] = long, lat
    table[i, T_ANG] = wrap_to_pi(heading - lane_heading(kind, c, d, f, long))
    table[i, T_DX], table[i, T_DY] = dest_x, dest_y


@kernel
def _put_route_vehicle(rf: NDArray[np.float64], j: int, x0_m: float, y0_m: float, radius_m: float, turn: int,
                       table: NDArray[np.float64], i: int) -> None:
    """Row ``i`` of the table: route vehicle ``j`` (the ego or a queue vehicle) on its route."""
    s = rf[j, RS]
    cx, cy, ch, sh = route_chord(x0_m, y0_m, radius_m, turn, s, rf[j, RLEN])
    dest_x, dest_y = route_destination(x0_m, y0_m, radius_m, turn)
    _put_vehicle(table, i, cx, 0.0 - cy, math.atan2(0.0 - sh, ch), rf[j, RV],
                 route_lane(x0_m, y0_m, radius_m, turn, s), dest_x, dest_y)


@kernel
def _destination_direction(table: NDArray[np.float64], i: int) -> tuple[float, float]:
    """highway-env's ``Vehicle.destination_direction`` of vehicle ``i`` of the table: the unit vector to its
    destination, (0, 0) at it."""
    dx, dy = table[i, T_DX] - table[i, T_X], table[i, T_DY] - table[i, T_Y]
    if dx == 0.0 and dy == 0.0:
        return 0.0, 0.0
    norm = math.sqrt(dx * dx + dy * dy)
    return dx / norm, dy / norm


@kernel
def _vehicle_features(table: NDArray[np.float64], i: int, ego: bool, relative: bool, intentions: bool,
                      values: NDArray[np.float64]) -> None:
    """Every feature of :data:`envs.highway_config.KINEMATICS_FEATURES` of vehicle ``i`` of the table into ``values``
    (highway-env's ``Vehicle.to_dict``: x, y, vx, vy relative to the ego in row 0 if ``relative``; the destination's
    direction of the ego, or of another vehicle with ``intentions``)."""
    h, v = table[i, T_H], table[i, T_V]
    values[F_PRESENCE] = 1.0
    values[F_X], values[F_Y] = table[i, T_X], table[i, T_Y]
    values[F_VX], values[F_VY] = v * math.cos(h), v * math.sin(h)
    if relative and not ego:
        h0, v0 = table[0, T_H], table[0, T_V]
        values[F_X] -= table[0, T_X]
        values[F_Y] -= table[0, T_Y]
        values[F_VX] -= v0 * math.cos(h0)
        values[F_VY] -= v0 * math.sin(h0)
    values[F_HEADING], values[F_COS_H], values[F_SIN_H] = h, math.cos(h), math.sin(h)
    values[F_COS_D], values[F_SIN_D] = _destination_direction(table, i) if ego or intentions else (0.0, 0.0)
    values[F_LONG], values[F_LAT], values[F_ANG] = table[i, T_LONG], table[i, T_LAT], table[i, T_ANG]


@kernel
def _candidates(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], e: NDArray[np.float64],
                ei: NDArray[np.int64], visible: NDArray[np.bool_], use_visible: bool, see_behind: bool,
                table: NDArray[np.float64]) -> int:
    """The ego in row 0 of ``table``, then every other vehicle it observes (module docstring) with its sort key,
    |distance along the ego's lane| [m]; returns the rows filled."""
    x0, y0, radius, turn = e[X0], e[Y0], e[RADIUS], ei[TURN]
    _put_route_vehicle(rf, EGO, x0, y0, radius, turn, table, 0)
    kind, a, b, c, d, f = route_lane(x0, y0, radius, turn, rf[EGO, RS])
    ego_long = local_coordinates(kind, a, b, c, d, f, table[0, T_X], table[0, T_Y])[0]
    behind = -2.0 * rf[EGO, RLEN]
    n = 1
    straight_x0 = 0.5 * LANE_WIDTH_M  # the queue's straight route (envs.departure.road.make_route)
    for j in range(ei[QN]):
        _put_route_vehicle(rf, j, straight_x0, STOP_LINE_Y_M, 0.0, 0, table, n)
        n += 1
    for k in range(2):
        y = 0.0 - LANE_Y_M[k]
        heading = 0.0 if k == 0 else math.pi
        start_x = -LANE_DIR[k] * MAJOR_HALF_LENGTH_M
        lane = (STRAIGHT, start_x, y, LANE_DIR[k], 0.0, 0.0)
        for i in range(ln[k, N]):
            if use_visible and not visible[k, i]:
                continue
            x = lane_x(k, pf[k, i, S])
            _put_vehicle(table, n, x, y, heading, pf[k, i, V], lane, -start_x, y)
            n += 1
    kept = 1
    for i in range(1, n):
        dx, dy = table[i, T_X] - table[0, T_X], table[i, T_Y] - table[0, T_Y]
        distance = local_coordinates(kind, a, b, c, d, f, table[i, T_X], table[i, T_Y])[0] - ego_long
        if math.sqrt(dx * dx + dy * dy) < PERCEPTION_DISTANCE_M and (see_behind or behind < distance):
            table[kept, :] = table[i, :]
            table[kept, T_KEY] = abs(distance)
            kept += 1
    return kept


@kernel
def fill_kinematics(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], e: NDArray[np.float64],
                    ei: NDArray[np.int64], visible: NDArray[np.bool_], use_visible: bool, kin_i: NDArray[np.int64],
                    kin_f: NDArray[np.float64], out: NDArray[np.float32]) -> None:
    """The Kinematics observation of an episode (module docstring) into ``out`` (vehicles count x features, row
    major); ``kin_i``, ``kin_f``: :meth:`KinematicsSpec.arrays`."""
    table = np.zeros((1 + ei[QN] + ln[0, N] + ln[1, N], T_NF))
    n = _candidates(pf, ln, rf, e, ei, visible, use_visible, kin_i[K_BEHIND] != 0, table)
    order = np.arange(n)
    for i in range(2, n):  # stable insertion sort of rows 1.. by key
        j = i
        while j > 1 and table[order[j - 1], T_KEY] > table[order[j], T_KEY]:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    rows, n_features = min(n, kin_i[K_COUNT]), kin_i[K_NF]
    relative, intentions = kin_i[K_ABS] == 0, kin_i[K_INTENT] != 0
    out[:] = np.float32(0.0)
    values = np.empty(len(KINEMATICS_FEATURES))
    for r in range(rows):
        _vehicle_features(table, order[r], r == 0, relative, intentions, values)
        for k in range(n_features):
            value = values[kin_i[K_CODES + k]]
            if kin_i[K_NORM] != 0 and kin_f[k, 0] != 0.0:
                lo, hi = kin_f[k, 1], kin_f[k, 2]
                value = -1.0 + (value - lo) * 2.0 / (hi - lo)
                if kin_i[K_CLIP] != 0:
                    value = min(max(value, -1.0), 1.0)
            out[r * n_features + k] = np.float32(value)


__all__ = ["DEFAULT_FEATURES_RANGE", "DEPARTURE_OBSERVATION", "KINEMATICS", "OBSERVATION_KEYS", "OFF_F", "OFF_I",
           "PERCEPTION_DISTANCE_M", "KinematicsSpec", "fill_kinematics", "parse_observation"]
