"""The check every maxaccel env's ``step`` runs on its action before anything moves.

An action must lie in the env's action space, exactly, and is then used as given: nothing is
clipped, rounded or cast. Refused, with one :class:`ActionError` line:

* ``Discrete(n)``: anything but an integer 0 .. n-1: a Python ``int`` or a numpy integer (also as a
  0-d array); not a bool, a float (``2.0``), a string, ``None`` or an array of shape (1,);
* ``Box``: anything but an array (or list/tuple) of real numbers of the space's shape, finite and
  inside [low, high]: not a scalar for a (1,) box, not shape (0,) or (2,) for a 1-D box, not a
  bool, complex, string or object array, not NaN or infinity, not 1.5 for a [-1, 1] box.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium import spaces

from dynamics.errors import ConfigError
from envs.checks import show

#: numpy dtype kinds of real numbers: signed and unsigned integers, floats
_REAL_KINDS = "iuf"


class ActionError(ConfigError):
    """An action outside the env's action space (a ``ConfigError``, field ``action``: one line)."""

    def __init__(self, problem: str) -> None:
        super().__init__("action", problem)


def check_action(space: spaces.Space[Any], action: Any) -> None:
    """Raise :class:`ActionError` unless ``action`` lies in ``space`` (a ``Discrete`` or a ``Box``)."""
    if isinstance(space, spaces.Discrete):
        _check_discrete(space, action)
    elif isinstance(space, spaces.Box):
        _check_box(space, action)
    else:  # the maxaccel envs build only these two
        raise TypeError(f"no action check for {space}")


def _check_discrete(space: spaces.Discrete, action: Any) -> None:
    lo, hi = int(space.start), int(space.start) + int(space.n) - 1
    need = f"{space} needs an integer in [{lo}, {hi}]"
    value = action
    if isinstance(action, np.ndarray):
        if action.shape != () or action.dtype.kind not in "iu":
            raise ActionError(f"{need}, got an array of shape {action.shape} and dtype {action.dtype}")
        value = action.item()
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ActionError(f"{need}, got {show(action)}")
    if not lo <= int(value) <= hi:
        raise ActionError(f"{need}, got {int(value)}")


def _real_leaves(value: Any) -> bool:
    """Whether nested lists/tuples hold only real numbers (no bools)."""
    if isinstance(value, list | tuple):
        return all(_real_leaves(x) for x in value)
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _as_real_array(space: spaces.Box, action: Any) -> np.ndarray:
    """``action`` as a numpy array of real numbers (not converted); ActionError otherwise."""
    if not isinstance(action, np.ndarray | list | tuple):
        raise ActionError(f"{space} needs an array of shape {space.shape}, got {show(action)}")
    try:
        leaves_ok = isinstance(action, np.ndarray) or _real_leaves(action)
        arr = np.asarray(action) if leaves_ok else None
    except (ValueError, RecursionError):  # ragged, or nested without end
        raise ActionError(f"{space} needs an array of shape {space.shape}, got {show(action)}") from None
    if arr is None:
        raise ActionError(f"{space} needs real numbers, got {show(action)}")
    if arr.dtype.kind not in _REAL_KINDS:
        raise ActionError(f"{space} needs real numbers, got dtype {arr.dtype}: {show(action)}")
    return arr


def _check_box(space: spaces.Box, action: Any) -> None:
    arr = _as_real_array(space, action)
    if arr.shape != space.shape:
        raise ActionError(f"{space} needs shape {space.shape}, got shape {arr.shape}")
    values = arr.astype(np.float64)
    if not np.all(np.isfinite(values)):
        raise ActionError(f"{space} needs finite numbers, got {show(action)}")
    if np.any(values < space.low) or np.any(values > space.high):
        raise ActionError(f"{space} needs values in [{space.low.min():g}, {space.high.max():g}], got {show(action)}")
