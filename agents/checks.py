"""Typed, range-checked values of the agents' config files and command-line flags.

Each check is a small frozen object called as ``check(value, field)``: it returns the value in its
Python type or raises one :class:`~dynamics.errors.ConfigError` naming ``field``. The tables of
:mod:`agents.train_config` and :mod:`agents.experiment_config` are built from them, one line per field.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from dynamics.errors import ConfigError

#: the largest seed accepted anywhere. Engineering bound: numpy's legacy seeding takes seeds below
#: 2**32, and training adds offsets of up to 10 000 + n_envs to the run's seed (eval env, env i)
SEED_MAX = 2**31 - 1
#: names that become file or folder names (run names, experiment labels and conditions): no path
#: separators, no leading dot, no ``__`` (the experiment's file names split on it)
_NAME = re.compile(r"^(?!.*__)[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$")


def _short(value: Any) -> str:
    """``repr(value)`` cut to 60 characters, for messages."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


@dataclass(frozen=True)
class Real:
    """A finite number in ``[low, high]`` (``(low, high]`` with ``low_open``)."""

    low: float
    high: float
    low_open: bool = False

    def __call__(self, value: Any, field: str) -> float:
        ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
        if ok and (value > self.low or (value == self.low and not self.low_open)) and value <= self.high:
            return float(value)
        bracket = "(" if self.low_open else "["
        raise ConfigError(field, f"must be a number in {bracket}{self.low:g}, {self.high:g}], got {_short(value)}")


@dataclass(frozen=True)
class Integer:
    """An integer in ``[low, high]`` (a float with an integral value counts)."""

    low: int
    high: int

    def __call__(self, value: Any, field: str) -> int:
        ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
        if ok and int(value) == value and self.low <= value <= self.high:
            return int(value)
        raise ConfigError(field, f"must be an integer in [{self.low}, {self.high}], got {_short(value)}")


@dataclass(frozen=True)
class Flag:
    """``true`` or ``false`` (not a string, not a number)."""

    def __call__(self, value: Any, field: str) -> bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(field, f"must be true or false, got {_short(value)}")


@dataclass(frozen=True)
class Choice:
    """One of ``options`` (strings)."""

    options: tuple[str, ...]

    def __call__(self, value: Any, field: str) -> str:
        if isinstance(value, str) and value in self.options:
            return value
        raise ConfigError(field, f"must be one of {', '.join(self.options)}, got {_short(value)}")


@dataclass(frozen=True)
class Name:
    """A name that becomes part of a file or folder name (see ``_NAME``)."""

    def __call__(self, value: Any, field: str) -> str:
        if isinstance(value, str) and _NAME.match(value):
            return value
        raise ConfigError(field, "must be 1-64 letters, digits or _.+- (no leading dot, no '/', no '__'), "
                          f"got {_short(value)}")


def check_keys(data: Any, allowed: Iterable[str], field: str) -> dict[str, Any]:
    """``data`` as a dict whose keys are all in ``allowed``; ConfigError naming the first stray key."""
    if not isinstance(data, Mapping):
        raise ConfigError(field, f"must be a mapping, got {type(data).__name__}")
    allowed = tuple(allowed)
    for key in data:
        if not isinstance(key, str) or key not in allowed:
            where = f"{field}.{str(key)[:40]}" if field else str(key)[:40]
            raise ConfigError(where, f"unknown key; allowed: {', '.join(sorted(allowed))}")
    return dict(data)


def check_list(value: Any, item: Any, field: str, max_len: int) -> list[Any]:
    """``value`` as a non-empty list of at most ``max_len`` items, each passed through ``item(v, field)``."""
    if not isinstance(value, list | tuple) or not 1 <= len(value) <= max_len:
        raise ConfigError(field, f"must be a list of 1 to {max_len} items, got {_short(value)}")
    return [item(v, f"{field}[{i}]") for i, v in enumerate(value)]


def check_seed(value: Any, field: str) -> int:
    """A seed in ``[0, SEED_MAX]``."""
    return Integer(0, SEED_MAX)(value, field)
