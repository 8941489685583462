"""The config of one departure environment between episodes: explicit keys, the split beneath them, validation.

:class:`Conditions` is what ``set_conditions`` changes: the keys given explicitly (at construction and
through ``set_conditions``), the official split applied underneath them (:mod:`envs.departure.splits`),
the validated settings of the next episode (:class:`envs.departure.config.DepartureSettings`) and the
limits registry they were checked against. The single env holds one, the vector env one per sub-env.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError
from envs.accel_limits import LimitsRegistry
from envs.departure.config import DEFAULT_CONFIG, SPACE_KEYS, DepartureSettings, check_config_keys, make_registry
from envs.departure.splits import split_config


class Conditions:
    """The config of one env (module docstring); ``config`` as given to the env (None: the defaults)."""

    def __init__(self, config: Mapping[str, Any] | None = None) -> None:
        #: the keys given explicitly (at construction and through :meth:`update`), ``split`` apart
        self.explicit = dict(check_config_keys({} if config is None else config))
        candidate = compose(self.explicit.pop("split", DEFAULT_CONFIG["split"]), self.explicit)
        self.registry: LimitsRegistry = make_registry(candidate)
        #: settings of the next episode
        self.settings = DepartureSettings.parse(candidate, self.registry)
        #: the full config of the next episode (defaults, split, explicit keys)
        self.config: dict[str, Any] = copy.deepcopy(candidate)

    def copy(self) -> Conditions:
        """An independent copy (sharing the immutable settings and the registry until one changes them)."""
        out = copy.copy(self)
        out.explicit = dict(self.explicit)
        out.config = copy.deepcopy(self.config)
        return out

    def update(self, **kwargs: Any) -> None:
        """Update config entries for the next reset (``set_conditions``): validated at once (ConfigError, nothing
        changed); keys that change the spaces are refused; ``split=NAME`` switches the split underneath every key
        given explicitly so far, which keep their values."""
        for key in kwargs:
            if key in SPACE_KEYS:
                raise ConfigError(key, "changes the observation/action space; make a new env instead")
        explicit = {**self.explicit, **check_config_keys(kwargs)}
        candidate = compose(explicit.pop("split", self.config["split"]), explicit)
        registry = self.registry
        if {"limits_files", "categories", "acceleration_model", "split"} & set(kwargs):
            registry = make_registry(candidate)
        settings = DepartureSettings.parse(candidate, registry)
        self.config, self.settings, self.registry = copy.deepcopy(candidate), settings, registry
        self.explicit = explicit


def compose(split: Any, explicit: Mapping[str, Any]) -> dict[str, Any]:
    """The env config: :data:`DEFAULT_CONFIG`, under split ``split``'s settings, under the ``explicit`` keys."""
    return {**DEFAULT_CONFIG, **split_config(split), **explicit, "split": split}
