"""Turn one full-throttle speed-up time series into maximal-acceleration samples along speed.

The sampling rule (documented in docs/fitting.md):

1. **Speed grid.** Samples are taken at the fixed speeds ``v_g = k * v_step_mps`` (k = 1, 2, ...),
   so every run contributes points at the same speeds and runs are comparable; N per vehicle is
   tuned with ``v_step_mps`` in the sweep grid file.
2. **Launch transient excluded.** Everything before the vehicle first reaches ``v_launch_mps``
   is dropped: there the clutch slips and the acceleration is a property of the launch control,
   not of the traction characteristic the paper parameterizes.
3. **Gear shifts excluded.** Time steps with ``shift_in_progress`` set, and the following
   ``shift_settle_s`` seconds (driveline oscillation after the clutch re-engages), are invalid.
   A grid speed that the vehicle passes only while a time step is invalid yields no sample; it
   is counted in :attr:`SampleSet.n_skipped_shift`. Interpolating across a shift is never done.
4. **First upward crossing.** A grid speed is sampled where the speed first crosses it upwards
   between two consecutive valid time steps; ``a``, ``t`` are linearly interpolated between the
   two steps, ``gear`` is the gear of the earlier step and ``traction_limited`` is set if either
   step was traction limited. Later crossings (e.g. after a speed dip during a shift) are ignored.
5. **Top speed.** Speeds above the highest speed reached are never sampled, so samples stop at
   the run's top speed; accelerations there approach zero (see the near-zero treatment of Eq. 4
   in :mod:`dynamics.fit.eq3`). Only samples with ``a > 0`` and ``a >= a_min_mps2`` are kept (default
   ``a_min_mps2 = 0``: keep every positive acceleration).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError


@dataclass(frozen=True)
class SamplingRule:
    """Parameters of the sampling rule. Speeds in m/s, times in s, accelerations in m/s²."""

    v_step_mps: float = 1.0
    v_launch_mps: float = 3.0
    shift_settle_s: float = 0.2
    a_min_mps2: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.v_step_mps) and self.v_step_mps > 0):
            raise ConfigError("sampling.v_step_mps", f"must be a positive number, got {self.v_step_mps!r}")
        if not (np.isfinite(self.v_launch_mps) and self.v_launch_mps >= 0):
            raise ConfigError("sampling.v_launch_mps", f"must be >= 0, got {self.v_launch_mps!r}")
        if not (np.isfinite(self.shift_settle_s) and self.shift_settle_s >= 0):
            raise ConfigError("sampling.shift_settle_s", f"must be >= 0, got {self.shift_settle_s!r}")
        if not np.isfinite(self.a_min_mps2):
            raise ConfigError("sampling.a_min_mps2", "must be finite")

    def to_dict(self) -> dict[str, float]:
        """Plain dict (JSON-able) of the rule's parameters."""
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> SamplingRule:
        """Build from a grid file's ``sampling:`` mapping; unknown keys raise ConfigError."""
        data = dict(data or {})
        known = set(cls.__dataclass_fields__)
        unknown = set(data) - known
        if unknown:
            raise ConfigError("sampling", f"unknown keys {sorted(unknown)}; known: {sorted(known)}")
        try:
            return cls(**{k: float(v) for k, v in data.items()})
        except (TypeError, ValueError) as err:
            if isinstance(err, ConfigError):
                raise
            raise ConfigError("sampling", str(err)) from None


@dataclass(frozen=True)
class SampleSet:
    """Maximal-acceleration samples of one run, ordered by speed.

    ``v_mps`` [m/s], ``a_mps2`` [m/s²], ``t_s`` [s] (time of the crossing), ``gear`` (engaged gear),
    ``traction_limited`` (bool). ``n_skipped_shift`` counts grid speeds passed only during a shift.
    """

    v_mps: NDArray[np.float64]
    a_mps2: NDArray[np.float64]
    t_s: NDArray[np.float64]
    gear: NDArray[np.int64]
    traction_limited: NDArray[np.bool_]
    n_skipped_shift: int = 0

    def __len__(self) -> int:
        return int(self.v_mps.size)


def settle_mask(t_s: NDArray[np.float64], shift: NDArray[np.bool_], settle_s: float) -> NDArray[np.bool_]:
    """True for time steps within ``settle_s`` after the end of a shift (the step where the
    ``shift`` flag falls)."""
    if settle_s <= 0 or not shift.any():
        return np.zeros_like(shift)
    ends = np.flatnonzero(shift[:-1] & ~shift[1:]) + 1  # first step after each shift
    if ends.size == 0:
        return np.zeros_like(shift)
    # For each step, the time since the most recent shift end (inf before the first one).
    last_end = np.searchsorted(ends, np.arange(t_s.size), side="right") - 1
    since = np.full(t_s.size, np.inf)
    has = last_end >= 0
    since[has] = t_s[has] - t_s[ends[last_end[has]]]
    return has & (since < settle_s)


def sample_series(series: Mapping[str, NDArray[Any]], rule: SamplingRule | None = None) -> SampleSet:
    """Apply the sampling rule (module docstring) to a speed-up time series.

    ``series`` needs ``t_s``, ``v_mps``, ``a_mps2``; ``gear``, ``shift_in_progress`` and
    ``traction_limited`` are optional (defaults: gear 0, no shifts, not limited).
    """
    rule = rule or SamplingRule()
    for key in ("t_s", "v_mps", "a_mps2"):
        if key not in series:
            raise ConfigError(f"series.{key}", "missing from the simulation result")
    t = np.asarray(series["t_s"], dtype=np.float64)
    v = np.asarray(series["v_mps"], dtype=np.float64)
    a = np.asarray(series["a_mps2"], dtype=np.float64)
    n = t.size
    gear = np.asarray(series.get("gear", np.zeros(n)), dtype=np.int64)
    shift = np.asarray(series.get("shift_in_progress", np.zeros(n, dtype=bool)), dtype=bool)
    limited = np.asarray(series.get("traction_limited", np.zeros(n, dtype=bool)), dtype=bool)
    if not (v.size == n and a.size == n and gear.size == n and shift.size == n and limited.size == n):
        raise ConfigError("series", "time-series arrays have different lengths")
    empty = SampleSet(
        np.empty(0), np.empty(0), np.empty(0), np.empty(0, dtype=np.int64), np.empty(0, dtype=bool)
    )
    if n < 2:
        return empty

    # Steps after the first time the launch speed is reached.
    reached = np.flatnonzero(v >= rule.v_launch_mps)
    after_launch = np.zeros(n, dtype=bool)
    if reached.size:
        after_launch[reached[0] :] = True
    finite = np.isfinite(v) & np.isfinite(a) & np.isfinite(t)
    valid = after_launch & finite & ~shift & ~settle_mask(t, shift, rule.shift_settle_s)

    step = rule.v_step_mps
    # Grid index of the highest grid speed at or below v; a pair (i, i+1) crosses grid speeds
    # k in (floor(v_i/step), floor(v_{i+1}/step)].
    with np.errstate(invalid="ignore"):
        k_of_v = np.floor(np.where(finite, v, -np.inf) / step)
    k_lo = k_of_v[:-1] + 1
    k_hi = k_of_v[1:]
    rising = np.isfinite(k_lo) & np.isfinite(k_hi) & (k_hi >= k_lo)
    pair_ok = rising & valid[:-1] & valid[1:]

    def crossings(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        idx = np.flatnonzero(mask)
        counts = (k_hi[idx] - k_lo[idx] + 1).astype(np.int64)
        pair = np.repeat(idx, counts)
        first = np.repeat(np.cumsum(counts) - counts, counts)
        k = k_lo[pair].astype(np.int64) + (np.arange(pair.size) - first)
        return pair, k

    pair, k = crossings(pair_ok)
    v_launch_k = int(np.ceil(rule.v_launch_mps / step - 1e-12))
    keep = k >= max(v_launch_k, 1)
    pair, k = pair[keep], k[keep]
    k_unique, first_index = np.unique(k, return_index=True)
    pair = pair[first_index]

    # Grid speeds crossed only by invalid (shift/settle) pairs after launch.
    bad_pair, bad_k = crossings(rising & after_launch[:-1] & ~pair_ok)
    skipped = np.setdiff1d(bad_k[bad_k >= max(v_launch_k, 1)], k_unique)

    v_g = k_unique * step
    v0, v1 = v[pair], v[pair + 1]
    w = (v_g - v0) / np.where(v1 > v0, v1 - v0, 1.0)
    a_g = a[pair] + w * (a[pair + 1] - a[pair])
    t_g = t[pair] + w * (t[pair + 1] - t[pair])
    out_keep = (a_g > 0.0) & (a_g >= rule.a_min_mps2)
    return SampleSet(
        v_mps=v_g[out_keep].astype(np.float64),
        a_mps2=a_g[out_keep],
        t_s=t_g[out_keep],
        gear=gear[pair][out_keep],
        traction_limited=(limited[pair] | limited[pair + 1])[out_keep],
        n_skipped_shift=int(skipped.size),
    )
