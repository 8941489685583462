"""The config of one departure environment between episodes: explicit keys, the split beneath them, validation.

:class:`Conditions` is what ``set_conditions``, ``configure`` and an in-place ``config.update`` change: the keys
given explicitly (at construction and later), the official split applied underneath them
(:mod:`envs.departure.splits`), the validated settings of the next episode
(:class:`envs.departure.config.DepartureSettings`) and the limits registry they were checked against. The single
env holds one, the vector env one per sub-env.

:attr:`Conditions.config` is the full config of the next episode, a plain dict: a key changed in it in place
(highway-env's ``env.unwrapped.config.update(cfg)``) is taken up, as if given explicitly, by the next
:meth:`Conditions.sync` (at the env's reset) or change, and checked then (ConfigError naming the key, at every
later reset too until it is corrected; the settings stay those last checked).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError
from envs.accel_limits import LimitsRegistry
from envs.departure.config import DEFAULT_CONFIG, SPACE_KEYS, DepartureSettings, check_config_keys, make_registry
from envs.departure.splits import split_config


def _same(a: Any, b: Any) -> bool:
    """``a == b`` for config values, False where equality is not a truth value (arrays)."""
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


class Conditions:
    """The config of one env (module docstring); ``config`` as given to the env (None: the defaults).

    ``space_keys``: whether :meth:`configure` and in-place changes may change the keys of the spaces
    (:data:`envs.departure.config.SPACE_KEYS`; the single env rebuilds its spaces at its reset, the vector env's are
    fixed)."""

    def __init__(self, config: Mapping[str, Any] | None = None, space_keys: bool = False) -> None:
        self.space_keys = space_keys
        #: the keys given explicitly (at construction and through :meth:`update`), ``split`` apart
        self.explicit = dict(check_config_keys({} if config is None else config))
        candidate = compose(self.explicit.pop("split", DEFAULT_CONFIG["split"]), self.explicit)
        self.registry: LimitsRegistry = make_registry(candidate)
        #: settings of the next episode
        self.settings = DepartureSettings.parse(candidate, self.registry, self.explicit)
        #: the full config of the next episode (defaults, split, explicit keys); may be changed in place
        self.config: dict[str, Any] = copy.deepcopy(candidate)
        self._checked = copy.deepcopy(candidate)

    def copy(self) -> Conditions:
        """An independent copy (sharing the immutable settings and the registry until one changes them)."""
        out = copy.copy(self)
        out.explicit = dict(self.explicit)
        out.config = copy.deepcopy(self.config)
        out._checked = copy.deepcopy(self._checked)
        return out

    def update(self, **kwargs: Any) -> None:
        """Update config entries for the next reset (``set_conditions``): validated at once (ConfigError, nothing
        changed); keys that change the spaces are refused; ``split=NAME`` switches the split underneath every key
        given explicitly so far, which keep their values."""
        for key in kwargs:
            if key in SPACE_KEYS:
                raise ConfigError(key, "changes the observation/action space, which set_conditions leaves alone; "
                                       "configure it (the single env's next reset rebuilds its spaces) or make a "
                                       "new env")
        self.configure(kwargs)

    def configure(self, changes: Mapping[str, Any]) -> None:
        """Take ``changes`` and the keys changed in place in :attr:`config` as explicit keys of the next episode
        (highway-env's ``configure``): validated at once (ConfigError, nothing changed); the keys of the spaces only
        with :attr:`space_keys`."""
        changes = {**self.edits(), **check_config_keys(changes)}
        if not self.space_keys:
            for key in changes:
                if key in SPACE_KEYS:
                    raise ConfigError(key, "changes the observation/action space, fixed in the vector env; make a "
                                           "new vector env instead")
        explicit = {**self.explicit, **copy.deepcopy(changes)}
        candidate = compose(explicit.pop("split", self._checked["split"]), explicit)
        registry = self.registry
        if {"limits_files", "categories", "acceleration_model", "split"} & set(changes):
            registry = make_registry(candidate)
        settings = DepartureSettings.parse(candidate, registry, explicit)
        self.settings, self.registry, self.explicit = settings, registry, explicit
        self.config, self._checked = copy.deepcopy(candidate), copy.deepcopy(candidate)

    def edits(self) -> dict[str, Any]:
        """The keys of :attr:`config` changed in place since it was last checked, with their values; ConfigError
        for a key deleted from it."""
        for key in self._checked:
            if key not in self.config:
                raise ConfigError(key, "was deleted from the config; set it to a value instead")
        return {k: v for k, v in self.config.items() if k not in self._checked or not _same(self._checked[k], v)}

    def sync(self) -> None:
        """Take up the keys changed in place in :attr:`config` (:meth:`configure`), if any."""
        if self.edits():
            self.configure({})


def compose(split: Any, explicit: Mapping[str, Any]) -> dict[str, Any]:
    """The env config: :data:`DEFAULT_CONFIG`, under split ``split``'s settings, under the ``explicit`` keys."""
    return {**DEFAULT_CONFIG, **split_config(split), **explicit, "split": split}
