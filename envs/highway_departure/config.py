"""Config of ``maxaccel/HighwayDeparture-v0``: the fast departure env's keys plus highway-env's own.

Every key of the fast env's :data:`envs.departure.config.DEFAULT_CONFIG` is accepted with the same values and
defaults, and validated by the fast env's own parser (:meth:`envs.departure.config.DepartureSettings.parse`),
so a bad value gets the same one-line ``ConfigError``. On top, highway-env's keys of an ``AbstractEnv``
(:data:`HIGHWAY_DEFAULTS`): ``observation`` and ``action`` type configs and the rendering keys, checked by
:mod:`envs.highway_config` (the checks of the other highway-env envs). The ``split`` key applies an official
split's scenario underneath the keys given explicitly, as in the fast env.

``observation``: ``{"type": "DepartureObservation"}`` (default: the fast env's observation vector, laid out by
``observation_features`` and ``vehicles_per_lane``) or highway-env's ``{"type": "Kinematics", ...}``.
``action``: ``{"type": "DepartureAction"}`` (default: the fast env's action, ``action_type``, ``action_mapping``,
``nominal_acceleration_range_mps2``) or highway-env's ``ContinuousAction``, ``DiscreteAction`` or
``DiscreteMetaAction``, longitudinal only (steering follows the route: ``lateral`` absent or false, no
``dynamical`` bicycle), the fast env's rules (:mod:`envs.departure.actions`). A key of the fast env's observation
or action given explicitly alongside a highway-env type is refused (it would have no effect), unless it names the
same action (:func:`envs.departure.actions.check_action_type`).
"""

from __future__ import annotations

import copy
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from typing import Any

from dynamics.errors import ConfigError
from envs.accel_limits import LimitsRegistry
from envs.checks import boolean, known_keys, show
from envs.highway_config import COMMON_CHECKS, check_observation
from envs.highway_departure.shared import (
    DEFAULT_CONFIG,
    DEPARTURE_ACTION,
    DEPARTURE_OBSERVATION,
    OBSERVATION_KEYS,
    DepartureSettings,
    check_action_type,
    fast_registry,
    refuse_explicit,
    split_config,
)

#: highway-env's rendering keys accepted here (checked by :data:`envs.highway_config.COMMON_CHECKS`)
RENDER_KEYS = ("screen_width", "screen_height", "centering_position", "scaling", "show_trajectories",
               "render_agent", "offscreen_rendering", "manual_control", "real_time_rendering")
#: highway-env's keys and their defaults. The view: 1000 x 400 px at 4 px/m shows ±125 m of the major road
#: around the ego, 9 s of approaching traffic at 50 km/h (above the 6.5-7.1 s HCM critical gaps) — design choice
HIGHWAY_DEFAULTS: dict[str, Any] = {
    "observation": {"type": DEPARTURE_OBSERVATION},
    "action": {"type": DEPARTURE_ACTION},
    "screen_width": 1000,  # [px]
    "screen_height": 400,  # [px]
    "centering_position": [0.5, 0.5],
    "scaling": 4.0,  # [px/m]
    "show_trajectories": False,
    "render_agent": True,
    "offscreen_rendering": None,
    "manual_control": False,
    "real_time_rendering": False,
    # highway-env's neighbour search over connected lanes: no vehicle of this env searches neighbours, so only
    # its default is accepted
    "neighbour_vehicles_connected_lanes": False,
}


def default_config() -> dict[str, Any]:
    """A fresh copy of the default config: the fast env's keys and :data:`HIGHWAY_DEFAULTS`."""
    return copy.deepcopy({**DEFAULT_CONFIG, **HIGHWAY_DEFAULTS})


def known_config_keys() -> tuple[str, ...]:
    """Every key this env accepts."""
    return tuple(dict.fromkeys((*DEFAULT_CONFIG, *HIGHWAY_DEFAULTS)))


def check_keys(config: Any, field: str = "config") -> Mapping[str, Any]:
    """``config`` if it is a mapping of known keys; ConfigError naming the first unknown one (nearest suggested)."""
    if not isinstance(config, Mapping):
        raise ConfigError(field, f"must be a mapping of config keys, got {show(config)}")
    return known_keys("", config, known_config_keys())


def compose(explicit: Mapping[str, Any]) -> dict[str, Any]:
    """The env config: the defaults, under the settings of the split ``explicit["split"]``, under ``explicit``."""
    split = explicit.get("split", DEFAULT_CONFIG["split"])
    return copy.deepcopy({**default_config(), **split_config(split), **explicit, "split": split})


@dataclass(frozen=True)
class HighwayDepartureSettings:
    """Validated config of one :class:`envs.highway_departure.env.HighwayDepartureEnv` (see :meth:`parse`)."""

    departure: DepartureSettings  #: the fast env's keys, parsed by its own parser
    observation: dict[str, Any]  #: the ``observation`` type config
    action: dict[str, Any]  #: the ``action`` type config (a DiscreteMetaAction with its target speeds)

    @property
    def departure_observation(self) -> bool:
        return bool(self.observation["type"] == DEPARTURE_OBSERVATION)

    @property
    def departure_action(self) -> bool:
        return bool(self.action["type"] == DEPARTURE_ACTION)

    @staticmethod
    def parse(config: Mapping[str, Any], registry: LimitsRegistry,
              explicit: Mapping[str, Any]) -> HighwayDepartureSettings:
        """Validate ``config`` (every key of :func:`known_config_keys`); ConfigError naming the first bad key.

        ``registry``: the limits of ``config`` (:func:`make_registry`); ``explicit``: the keys the user gave."""
        check_keys(config)
        fast = {k: (config[k] if k not in HIGHWAY_DEFAULTS else DEFAULT_CONFIG[k]) for k in DEFAULT_CONFIG}
        departure = DepartureSettings.parse(fast, registry)
        for key in RENDER_KEYS:
            COMMON_CHECKS[key](key, config[key])
        if boolean("neighbour_vehicles_connected_lanes", config["neighbour_vehicles_connected_lanes"]):
            raise ConfigError("neighbour_vehicles_connected_lanes", "only false: no vehicle of this env searches "
                              "highway-env's neighbours (priority drivers follow their lane's vehicle ahead)")
        observation = _observation(config["observation"], explicit)
        action = _action(config["action"], explicit)
        return HighwayDepartureSettings(departure, observation, action)


def make_registry(config: Mapping[str, Any]) -> LimitsRegistry:
    """The limits of ``config``: its ``limits_files`` and the files of its ``categories`` under its
    ``acceleration_model``, as the fast env's (:func:`envs.departure.config.make_registry`)."""
    return fast_registry(config)


def _observation(value: Any, explicit: Collection[str]) -> dict[str, Any]:
    """Config ``observation``: the default type (no other key) or highway-env's checked ``Kinematics``."""
    if isinstance(value, Mapping) and value.get("type") == DEPARTURE_OBSERVATION:
        known_keys("observation", value, ("type",))
        return dict(value)
    if isinstance(value, Mapping) and value.get("type") not in (None, "Kinematics"):
        raise ConfigError("observation.type", f"{show(value.get('type'))} is not one of "
                                              f"{[DEPARTURE_OBSERVATION, 'Kinematics']}")
    spec = dict(check_observation("observation", value))  # type: ignore[call-overload]
    refuse_explicit(OBSERVATION_KEYS, explicit, "observation", spec)
    return spec


def _action(value: Any, explicit: Mapping[str, Any]) -> dict[str, Any]:
    """Config ``action``: the fast env's rules (:func:`envs.departure.actions.check_action_type`): the default type
    (no other key) or a longitudinal highway-env type."""
    return check_action_type(value, explicit)
