"""Action types of ``maxaccel/IntersectionDeparture-v0``: its own action and highway-env's longitudinal types.

Config ``action`` (a space key, :data:`envs.departure.config.SPACE_KEYS`):

* ``{"type": "DepartureAction"}`` (default): the env's own action, set by ``action_type`` (``"continuous"``:
  ``Box(-1, 1, (1,), float32)``, a level u; ``"discrete"``: ``Discrete(5)``, u in :data:`DISCRETE_LEVELS`),
  ``action_mapping`` (``"nominal"``: u >= 0 -> u x high, u < 0 -> |u| x low of
  ``nominal_acceleration_range_mps2``; ``"feasible"``: the same onto the frame's [braking bound, a_max]).
* highway-env's ``ContinuousAction`` (``Box(-1, 1, (1,), float32)``, mapped linearly onto
  ``acceleration_range``, default [-5, 5] m/s², highway-env's ``utils.lmap``), ``DiscreteAction``
  (``Discrete(actions_per_axis)``, default 3: the levels ``linspace(-1, 1, actions_per_axis)`` mapped the same
  way) and ``DiscreteMetaAction`` (``Discrete(3)``: 0 SLOWER, 1 IDLE, 2 FASTER among ``target_speeds``, default
  ``intersection-v2``'s [0, 4.5, 9] m/s; every frame the command is highway-env's ``MDPVehicle`` speed control
  ``KP_A x (target speed - speed)``), longitudinal only: steering follows the route, so ``lateral`` must be
  absent or false, ``dynamical`` (bicycle model) false and ``longitudinal`` true.

Every type's command passes the ego's bounds of the frame (:func:`envs.departure.traffic.apply_route`), the same
physics for all: the types differ only in how an action becomes the command (the map codes :data:`MAP_NOMINAL`
... :data:`MAP_TRACK`, read by the frame kernel). The rules of the ``action`` key are shared with
``maxaccel/HighwayDeparture-v0`` (:func:`check_action_type`). A key of the env's own action (``action_type``,
``action_mapping``, ``nominal_acceleration_range_mps2``) given explicitly alongside a highway-env type is
refused, unless it names the same action: ``action_type: "continuous"`` with ``ContinuousAction``,
``"discrete"`` with a ``DiscreteAction`` of 5 actions per axis (the same levels, :data:`DISCRETE_LEVELS`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from envs.checks import known_keys, show
from envs.highway_config import check_action_config

#: discrete action levels u of ``action_type: "discrete"`` (mapped like the continuous action): brake, ease, hold,
#: half, full — design choice
DISCRETE_LEVELS = (-1.0, -0.5, 0.0, 0.5, 1.0)
#: the default action type: the env's own action
DEPARTURE_ACTION = "DepartureAction"
#: highway-env action types the departure envs accept, longitudinal only (envs.highway_config.ACTION_TYPES)
HIGHWAY_ACTION_TYPES = ("ContinuousAction", "DiscreteAction", "DiscreteMetaAction")
#: the env's own action keys (read by ``DepartureAction`` only)
ACTION_KEYS = ("action_type", "action_mapping", "nominal_acceleration_range_mps2")
#: target speeds of a ``DiscreteMetaAction`` without ``target_speeds`` [m/s]: highway-env 1.12 ``intersection-v2``'s
#: (highway_env/envs/intersection_env.py ``default_config``), speeds of a junction (highway-env's ``MDPVehicle``
#: default, 20-30 m/s, is a highway's)
DEFAULT_TARGET_SPEEDS_MPS = (0.0, 4.5, 9.0)
#: ``ContinuousAction`` / ``DiscreteAction`` range without ``acceleration_range`` [m/s²]: highway-env 1.12
#: ``ContinuousAction.ACCELERATION_RANGE`` (envs/common/action.py)
DEFAULT_ACCELERATION_RANGE_MPS2 = (-5.0, 5.0)
#: ``DiscreteAction`` levels per axis without ``actions_per_axis``: highway-env 1.12's default
DEFAULT_ACTIONS_PER_AXIS = 3
#: speed-control gain of ``DiscreteMetaAction`` [1/s]: highway-env 1.12 ``ControlledVehicle.KP_A`` = 1 / TAU_ACC,
#: TAU_ACC = 0.6 s (highway_env/vehicle/controller.py)
KP_A_PER_S = 1.0 / 0.6
#: ``DiscreteMetaAction`` longitudinal actions by index: highway-env 1.12 ``DiscreteMetaAction.ACTIONS_LONGI``
META_ACTIONS = ("SLOWER", "IDLE", "FASTER")
SLOWER, IDLE, FASTER = range(3)
#: how the frame kernel turns the level of a step into the ego's command (``env_i[ACTION_MAP]``): u onto the
#: nominal range piecewise (u x high or |u| x low), onto the frame's feasible range the same way, linearly onto
#: the range (highway-env's ``lmap``), or the level is a target speed tracked at ``KP_A`` (highway-env's
#: ``MDPVehicle``)
MAP_NOMINAL, MAP_FEASIBLE, MAP_LINEAR, MAP_TRACK = range(4)


def refuse_explicit(keys: Collection[str], explicit: Collection[str], kind: str, value: Mapping[str, Any]) -> None:
    """ConfigError naming the first of ``keys`` given explicitly: they are read by the env's own ``kind`` type
    (``DepartureObservation`` / ``DepartureAction``) only, and this config's ``kind`` is ``value["type"]``."""
    for key in keys:
        if key in explicit:
            raise ConfigError(key, f"is read by the {kind} type Departure{kind.capitalize()} only; this config's "
                                   f"{kind} is {value['type']!r}")


def _consistent(key: str, given: Any, spec: Mapping[str, Any]) -> bool:
    """Whether the explicit ``action_type`` ``given`` names the action of the highway-env type ``spec``."""
    if key != "action_type":
        return False
    if spec["type"] == "ContinuousAction":
        return bool(given == "continuous")
    return bool(spec["type"] == "DiscreteAction" and given == "discrete"
                and spec.get("actions_per_axis", DEFAULT_ACTIONS_PER_AXIS) == len(DISCRETE_LEVELS))


def check_action_type(value: Any, explicit: Mapping[str, Any]) -> dict[str, Any]:
    """Config ``action`` (module docstring): the default type (no other key) or a longitudinal highway-env type,
    checked by :func:`envs.highway_config.check_action_config`; returns it with ``lateral`` false and the
    ``target_speeds`` of a ``DiscreteMetaAction`` filled in. ``explicit``: the keys the user gave, with their values
    (the env's own action keys among them are refused unless consistent, module docstring)."""
    if isinstance(value, Mapping) and value.get("type") == DEPARTURE_ACTION:
        known_keys("action", value, ("type",))
        return dict(value)
    if isinstance(value, Mapping) and value.get("type") not in (None, *HIGHWAY_ACTION_TYPES):
        raise ConfigError("action.type", f"{show(value.get('type'))} is not one of "
                                         f"{[DEPARTURE_ACTION, *HIGHWAY_ACTION_TYPES]}")
    spec = dict(check_action_config("action", value))  # type: ignore[call-overload]
    if spec.get("lateral", False):
        raise ConfigError("action.lateral", "must be false: steering follows the route in this env")
    if spec.get("dynamical", False):
        raise ConfigError("action.dynamical", "must be false: the ego follows its route (no bicycle dynamics)")
    if not spec.get("longitudinal", True):
        raise ConfigError("action.longitudinal", "must be true: the action is the longitudinal command")
    if spec["type"] == "ContinuousAction" and spec.get("clip", True) is False:
        raise ConfigError("action.clip", "must be true: the action space refuses actions outside [-1, 1], "
                          "so there is nothing left to clip or not")
    spec["lateral"] = False
    if spec["type"] == "DiscreteMetaAction" and spec.get("target_speeds") is None:
        spec["target_speeds"] = list(DEFAULT_TARGET_SPEEDS_MPS)
    refuse_explicit([k for k in ACTION_KEYS if not _consistent(k, explicit.get(k), spec)], explicit, "action", spec)
    return spec


@dataclass(frozen=True)
class ActionSpec:
    """The action of an episode: its space and how an action becomes the level of a step (module docstring)."""

    kind: str  #: :data:`DEPARTURE_ACTION` or one of :data:`HIGHWAY_ACTION_TYPES`
    map_code: int  #: :data:`MAP_NOMINAL`, :data:`MAP_FEASIBLE`, :data:`MAP_LINEAR` or :data:`MAP_TRACK`
    range_mps2: tuple[float, float]  #: the map of u = -1 and u = +1 [m/s²] (nominal or linear maps)
    #: a discrete action's level u per index (None: a continuous action, or target speeds)
    levels: tuple[float, ...] | None = None
    target_speeds_mps: tuple[float, ...] | None = None  #: ``DiscreteMetaAction``'s speeds [m/s]

    @staticmethod
    def of(config: Mapping[str, Any], action_type: str, action_mapping: str,
           nominal_mps2: tuple[float, float]) -> ActionSpec:
        """The action of a checked ``action`` config (:func:`check_action_type`) and, for ``DepartureAction``, of
        ``action_type``, ``action_mapping`` and ``nominal_acceleration_range_mps2`` [m/s²]."""
        kind = config["type"]
        if kind == DEPARTURE_ACTION:
            return ActionSpec(kind, MAP_FEASIBLE if action_mapping == "feasible" else MAP_NOMINAL, nominal_mps2,
                              DISCRETE_LEVELS if action_type == "discrete" else None)
        if kind == "DiscreteMetaAction":
            return ActionSpec(kind, MAP_TRACK, nominal_mps2,
                              target_speeds_mps=tuple(float(v) for v in config["target_speeds"]))
        lo, hi = (float(x) for x in config.get("acceleration_range", DEFAULT_ACCELERATION_RANGE_MPS2))
        levels = None
        if kind == "DiscreteAction":
            n = int(config.get("actions_per_axis", DEFAULT_ACTIONS_PER_AXIS))
            levels = tuple(float(u) for u in np.linspace(-1.0, 1.0, n))
        return ActionSpec(kind, MAP_LINEAR, (lo, hi), levels)

    def space(self) -> spaces.Space[Any]:
        """The action space: ``Box(-1, 1, (1,), float32)`` or ``Discrete(n)``."""
        if self.target_speeds_mps is not None:
            return spaces.Discrete(len(META_ACTIONS))
        if self.levels is not None:
            return spaces.Discrete(len(self.levels))
        return spaces.Box(-1.0, 1.0, (1,), np.float32)

    @property
    def same_space(self) -> tuple[Any, ...]:
        """What fixes the action space and how an action becomes a level (an env rebuilds its spaces when it
        changes)."""
        return self.kind, self.levels, self.target_speeds_mps

    def initial_level(self) -> float:
        """The level of a new episode before its first step (the ego at rest): 0, or the target speed highway-env's
        ``MDPVehicle`` starts with at speed 0 (the target speed nearest 0) [m/s]."""
        if self.target_speeds_mps is None:
            return 0.0
        return self.target_speeds_mps[int(self._speed_index(np.zeros(1))[0])]

    def _speed_index(self, speeds_mps: NDArray[np.float64]) -> NDArray[np.int64]:
        """highway-env's ``MDPVehicle.speed_to_index``: the index of the target speed nearest each speed [m/s],
        assuming evenly spaced target speeds (its own assumption), rounded half to even as ``np.round``."""
        ts = self.target_speeds_mps
        assert ts is not None
        x = (speeds_mps - ts[0]) / (ts[-1] - ts[0])
        return np.clip(np.round(x * (len(ts) - 1)), 0, len(ts) - 1).astype(np.int64)

    def step_levels(self, actions: NDArray[Any], speeds_mps: NDArray[np.float64],
                    current: NDArray[np.float64]) -> NDArray[np.float64]:
        """The level of the coming step of each episode: ``actions`` (checked against the space; continuous values
        or discrete indices), the egos' speeds [m/s] and their levels of the last step ``current`` (a
        ``DiscreteMetaAction`` IDLE keeps its target speed; FASTER / SLOWER take the target speed one above / below
        the one nearest the current speed, highway-env's ``MDPVehicle.act``)."""
        if self.target_speeds_mps is not None:
            a = np.asarray(actions, dtype=np.int64)
            step = np.where(a == FASTER, 1, -1)
            index = np.clip(self._speed_index(speeds_mps) + step, 0, len(self.target_speeds_mps) - 1)
            targets = np.asarray(self.target_speeds_mps, dtype=np.float64)[index]
            return np.where(a == IDLE, current, targets)
        if self.levels is not None:
            return np.asarray(self.levels, dtype=np.float64)[np.asarray(actions, dtype=np.int64)]
        return np.asarray(actions, dtype=np.float64)


__all__ = ["ACTION_KEYS", "DEFAULT_TARGET_SPEEDS_MPS", "DEPARTURE_ACTION", "DISCRETE_LEVELS", "HIGHWAY_ACTION_TYPES",
           "KP_A_PER_S", "MAP_FEASIBLE", "MAP_LINEAR", "MAP_NOMINAL", "MAP_TRACK", "META_ACTIONS", "ActionSpec",
           "check_action_type", "refuse_explicit"]
