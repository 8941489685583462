"""highway-env action types whose controlled vehicle is our bounded class.

highway-env's ``action_factory`` is a closed if/elif on type strings (envs/common/action.py
L336-346), so :func:`bounded_action_factory` mirrors it for the three supported types and the env
overrides ``define_spaces``. Only ``vehicle_class`` changes: spaces, mapping and clipping stay
highway-env's. The action config is checked by :mod:`envs.highway_config` before it gets here.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from highway_env.envs.common.action import ActionType, ContinuousAction, DiscreteAction, DiscreteMetaAction

from envs.bounded_vehicle import BoundedBicycleVehicle, BoundedMDPVehicle, BoundedVehicle


class BoundedContinuousAction(ContinuousAction):
    """``ContinuousAction`` driving a :class:`BoundedVehicle` (or bicycle if ``dynamical``)."""

    @property
    def vehicle_class(self) -> Callable[..., Any]:
        return BoundedBicycleVehicle if self.dynamical else BoundedVehicle


class BoundedDiscreteAction(DiscreteAction):
    """``DiscreteAction`` (gridded continuous commands) driving a bounded vehicle."""

    @property
    def vehicle_class(self) -> Callable[..., Any]:
        return BoundedBicycleVehicle if self.dynamical else BoundedVehicle


class BoundedDiscreteMetaAction(DiscreteMetaAction):
    """``DiscreteMetaAction`` driving a :class:`BoundedMDPVehicle`."""

    @property
    def vehicle_class(self) -> Callable[..., Any]:
        return functools.partial(BoundedMDPVehicle, target_speeds=self.target_speeds)


#: highway-env action type -> its bounded counterpart (the types envs.highway_config.ACTION_TYPES accepts)
BOUNDED_ACTIONS: dict[str, type[ActionType]] = {
    "ContinuousAction": BoundedContinuousAction,
    "DiscreteAction": BoundedDiscreteAction,
    "DiscreteMetaAction": BoundedDiscreteMetaAction,
}


def bounded_action_factory(env: Any, config: dict[str, Any]) -> ActionType:
    """Build the bounded counterpart of highway-env's action type ``config["type"]`` (a checked config)."""
    return BOUNDED_ACTIONS[config["type"]](env, **config)
