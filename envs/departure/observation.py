"""Observation of ``maxaccel/IntersectionDeparture-v0``: a flat, normalized float32 vector.

Layout (in this order; every block is always present except the switchable ego features):

1. **ego features** (each switchable through ``observation_features``; :func:`parse_features`).
   *Onboard* (on by default: what the driver of that vehicle knows): ``speed`` v / 20 m/s;
   ``applied_acceleration`` a / 5 m/s² (felt); ``last_command`` command / 5 m/s² (the pedal; under
   ``action_mapping: feasible`` it is u x a_max, so it then carries the bound); ``grade`` grade_pct /
   10 %; ``category`` one-hot (V1, V2, V3; a user category, config ``categories``: its
   ``base_category``'s); ``load`` load / category max load.
   *Privileged* (off by default: only the simulator knows it): ``a_max`` the exact current upper
   acceleration bound / 5 m/s². In stock mode it is the constant 5 m/s² -> 1, so a policy that sees
   it meets under realistic limits a value it never saw in stock training (an observation artefact).
2. **scene** (9): ego front bumper relative to the stop line / 50 m; ego rear relative to the
   end of the junction area / 50 m; bumper gap to the vehicle ahead on the ego's route / 50 m,
   clipped to [0, 1] (1 if none, 0 touching); its speed / 20 m/s; signal variant flag; minor green
   flag; elapsed time / duration; time since green / 10 s (0 before green or without signal);
   collision-free flag of the last frame (always 1 in a live episode).
3. **manoeuvre** one-hot (straight, left, right) (3) and the conflict kind of each major lane
   one-hot (none, cross, merge) x (eastbound, westbound) (6).
4. **vehicles** for each major lane (eastbound, westbound) the ``vehicles_per_lane`` priority
   vehicles nearest to the ego's conflict area that have not left it and that its driver sees (with
   ``occlusion``, a vehicle hidden by a building is absent, like one beyond the simulated road;
   :class:`envs.departure.road.Occlusion`), nearest first, 8 features:
   presence; dx, dy to the ego centre / 100 m; vx / 20 m/s; distance of its front to the conflict
   entry / 100 m (negative: inside); time to reach the entry at its speed / 10 s (clipped to
   [0, 1], 0 if inside); length / 20 m; acceleration / 5 m/s².

All entries are clipped to [-5, 5], the observation space's bounds. Every entry is scaled to about unit
size; the flags, one-hots, the load fraction and a_max / 5 never differ by more than 1 between two
scenes. A normalizer should assume a variance of at least :data:`OBS_VARIANCE_FLOOR` for every entry,
so that an entry constant in training (a flag in a stop-sign-only training distribution, a_max in stock
mode) cannot saturate on a value it never saw.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from envs.departure.jit import flag, kernel
from envs.departure.road import LANE_DIR, LANE_Y_M, lane_s, lane_x, route_pose
from envs.departure.state import (
    DURATION,
    EGO,
    ENTRY0,
    GREEN_S,
    KIND0,
    LEN,
    MANOEUVRE,
    QN,
    RA,
    RADIUS,
    RCAT,
    RCMD,
    RGRADE,
    RHI,
    RLEN,
    RLOAD,
    RMAXLOAD,
    RS,
    RV,
    S_CLEAR,
    SIGNAL,
    TIME,
    TURN,
    X0,
    Y0,
    A,
    N,
    S,
    V,
)
from envs.departure.traffic import RouteVehicle


@dataclass(frozen=True)
class EgoFeature:
    """One switchable ego feature: how many entries it has and how they are read off the ego."""

    size: int
    values: Callable[[RouteVehicle], tuple[float, ...]]
    #: only the simulator knows it (not a driver of that vehicle): off in the default "onboard" preset
    privileged: bool = False


#: the switchable ego features, in layout order
EGO_FEATURES: dict[str, EgoFeature] = {
    "speed": EgoFeature(1, lambda ego: (ego.v_mps / 20.0,)),
    "applied_acceleration": EgoFeature(1, lambda ego: (ego.a_mps2 / 5.0,)),
    "last_command": EgoFeature(1, lambda ego: (ego.command_mps2 / 5.0,)),
    "grade": EgoFeature(1, lambda ego: (ego.grade_pct / 10.0,)),
    "category": EgoFeature(3, lambda ego: tuple(float(ego.cat_index == k) for k in range(3))),
    "load": EgoFeature(1, lambda ego: (ego.load_kg / ego.category.max_load_kg,)),
    "a_max": EgoFeature(1, lambda ego: (ego.a_hi_mps2 / 5.0,), privileged=True),
}
#: presets of ``observation_features``: "onboard" (the default: every non-privileged feature) and
#: "privileged" (every feature: the 75-entry layout the shipped policies were trained on)
FEATURE_PRESETS: dict[str, tuple[str, ...]] = {
    "onboard": tuple(k for k, f in EGO_FEATURES.items() if not f.privileged),
    "privileged": tuple(EGO_FEATURES),
}
SCENE_FEATURES = ("front_to_stop_line", "rear_to_clear", "leader_gap", "leader_speed", "signal_variant",
                  "minor_green", "elapsed", "since_green", "collision_free", "manoeuvre_straight",
                  "manoeuvre_left", "manoeuvre_right", "east_none", "east_cross", "east_merge", "west_none",
                  "west_cross", "west_merge")
SCENE_SIZE = len(SCENE_FEATURES)
VEHICLE_FEATURES = ("presence", "dx", "dy", "vx", "dist_to_conflict", "time_to_conflict", "length", "acceleration")
N_VEHICLE_FEATURES = len(VEHICLE_FEATURES)
OBS_BOUND = 5.0
#: the least variance a normalizer should assume for any entry [-]: a standard deviation of 0.2. An
#: entry constant in training (a flag, a one-hot, a privileged a_max in stock mode) then maps a
#: deviation of d units to at most 5 d: a flag, one-hot, load fraction or a_max / 5 (d <= 1, module
#: docstring) to at most 5, half of SB3 VecNormalize's default clip_obs = 10, instead of the clip; an
#: entry that varies (standard deviation >= 0.2) is scaled down by at most 1/sqrt(2). Engineering
#: bound; VecNormalize adds its ``epsilon`` to the variance, so this value is passed as its ``epsilon``.
OBS_VARIANCE_FLOOR = 0.04


def parse_features(spec: str | Mapping[str, bool] | None) -> tuple[str, ...]:
    """The enabled ego features, in layout order: a preset name (:data:`FEATURE_PRESETS`) or switches on
    top of the "onboard" preset (privileged features stay off unless switched on). Unknown names raise
    KeyError (the env maps it)."""
    if isinstance(spec, str):
        return FEATURE_PRESETS[spec]
    enabled = {k: k in FEATURE_PRESETS["onboard"] for k in EGO_FEATURES}
    for key, value in (spec or {}).items():
        if key not in EGO_FEATURES:
            raise KeyError(key)
        enabled[key] = bool(value)
    return tuple(k for k in EGO_FEATURES if enabled[k])


def _features(features: Sequence[str] | str) -> Sequence[str]:
    """``features`` as feature names: a preset name (``"onboard"``, ``"privileged"``) is expanded."""
    return parse_features(features) if isinstance(features, str) else features


def observation_size(features: Sequence[str] | str, vehicles_per_lane: int) -> int:
    """Length of the observation vector with the ego ``features`` (names or a preset name) and
    ``vehicles_per_lane``."""
    features = _features(features)
    return sum(EGO_FEATURES[f].size for f in features) + SCENE_SIZE + 2 * vehicles_per_lane * len(VEHICLE_FEATURES)


def observation_names(features: Sequence[str] | str, vehicles_per_lane: int) -> tuple[str, ...]:
    """The name of every entry of the observation vector, in layout order (e.g. ``east1.vx``); ``features``:
    feature names or a preset name."""
    names: list[str] = []
    for f in _features(features):
        size = EGO_FEATURES[f].size
        names.extend([f] if size == 1 else [f"{f}.{k}" for k in range(size)])
    names.extend(SCENE_FEATURES)
    for lane in ("east", "west"):
        names.extend(f"{lane}{i + 1}.{v}" for i in range(vehicles_per_lane) for v in VEHICLE_FEATURES)
    return tuple(names)


def feature_codes(features: Sequence[str]) -> NDArray[np.int64]:
    """The enabled ego features as the codes :func:`fill_observation` takes (their index in :data:`EGO_FEATURES`)."""
    names = list(EGO_FEATURES)
    return np.asarray([names.index(f) for f in features], dtype=np.int64)


@kernel
def _put(out: NDArray[np.float32], i: int, x: float) -> int:
    """``out[i]`` = ``x`` as float32, NaN as 0, ±inf as ±:data:`OBS_BOUND`, clipped to ±OBS_BOUND; returns i + 1."""
    y = np.float32(x)
    if y != y:
        y = np.float32(0.0)
    out[i] = min(max(y, np.float32(-OBS_BOUND)), np.float32(OBS_BOUND))
    return i + 1


@kernel
def _ego_block(rf: NDArray[np.float64], rg: NDArray[np.int64], codes: NDArray[np.int64], out: NDArray[np.float32],
               i: int) -> int:
    """The switchable ego features (:data:`EGO_FEATURES`, in ``codes``) from ``out[i]`` on; returns the next index."""
    cat = rg[EGO, RCAT]
    for code in codes:
        if code == 0:
            i = _put(out, i, rf[EGO, RV] / 20.0)
        elif code == 1:
            i = _put(out, i, rf[EGO, RA] / 5.0)
        elif code == 2:
            i = _put(out, i, rf[EGO, RCMD] / 5.0)
        elif code == 3:
            i = _put(out, i, rf[EGO, RGRADE] / 10.0)
        elif code == 4:
            for k in range(3):
                i = _put(out, i, flag(cat == k))
        elif code == 5:
            i = _put(out, i, rf[EGO, RLOAD] / rf[EGO, RMAXLOAD])
        else:
            i = _put(out, i, rf[EGO, RHI] / 5.0)
    return i


@kernel
def _scene_block(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
                 out: NDArray[np.float32], i: int) -> int:
    """The scene block: route position, vehicle ahead, signal, time, manoeuvre and conflict kinds."""
    qn, signal = ei[QN], ei[SIGNAL]
    front = rf[EGO, RS] + 0.5 * rf[EGO, RLEN]
    gap, v_lead = 1.0, 0.0
    if qn:
        gap, v_lead = (rf[qn - 1, RS] - 0.5 * rf[qn - 1, RLEN] - front) / 50.0, rf[qn - 1, RV] / 20.0
    t = e[TIME]
    green = not signal or t >= e[GREEN_S]
    since_green = min(max(t - e[GREEN_S], 0.0), 10.0) / 10.0 if signal and green else 0.0
    i = _put(out, i, front / 50.0)
    i = _put(out, i, (rf[EGO, RS] - 0.5 * rf[EGO, RLEN] - e[S_CLEAR]) / 50.0)
    i = _put(out, i, min(max(gap, 0.0), 1.0))
    i = _put(out, i, v_lead)
    i = _put(out, i, flag(signal != 0))
    i = _put(out, i, flag(green))
    i = _put(out, i, t / e[DURATION])
    i = _put(out, i, since_green)
    i = _put(out, i, 1.0)
    for k in range(3):
        i = _put(out, i, flag(ei[MANOEUVRE] == k))
    for lane in range(2):
        for k in range(3):
            i = _put(out, i, flag(rg[EGO, KIND0 + lane] == k))
    return i


@kernel
def _lane_block(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], rg: NDArray[np.int64],
                lane: int, cx: float, cy: float, vehicles_per_lane: int, visible: NDArray[np.bool_], use_visible: bool,
                out: NDArray[np.float32], i: int) -> int:
    """The vehicles block of major lane ``lane`` (the episode's priority vehicles ``pf``), zero-padded to
    ``vehicles_per_lane`` vehicles; ``cx``, ``cy``: the ego centre [m]; with ``use_visible`` only the vehicles with
    ``visible[lane, j]`` (seen by the ego's driver)."""
    if rg[EGO, KIND0 + lane] != 0:
        entry, exit_ = rf[EGO, ENTRY0 + 4 * lane], rf[EGO, ENTRY0 + 4 * lane + 1]
    else:  # not in conflict: measure to the ego's abscissa
        entry = exit_ = lane_s(lane, cx)
    shown = 0
    for j in range(ln[lane, N]):
        if shown == vehicles_per_lane:
            break
        s_j, v_j, l_j = pf[lane, j, S], pf[lane, j, V], pf[lane, j, LEN]
        if not (s_j - 0.5 * l_j <= exit_ and (not use_visible or visible[lane, j])):
            continue
        dist = entry - (s_j + 0.5 * l_j)
        ttc = 0.0 if dist <= 0.0 else (min(dist / v_j, 10.0) if v_j > 0.1 else 10.0)
        i = _put(out, i, 1.0)
        i = _put(out, i, (lane_x(lane, s_j) - cx) / 100.0)
        i = _put(out, i, (LANE_Y_M[lane] - cy) / 100.0)
        i = _put(out, i, LANE_DIR[lane] * v_j / 20.0)
        i = _put(out, i, dist / 100.0)
        i = _put(out, i, ttc / 10.0)
        i = _put(out, i, l_j / 20.0)
        i = _put(out, i, pf[lane, j, A] / 5.0)
        shown += 1
    for _ in range(N_VEHICLE_FEATURES * (vehicles_per_lane - shown)):
        i = _put(out, i, 0.0)
    return i


@kernel
def fill_observation(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], rg: NDArray[np.int64],
                     e: NDArray[np.float64], ei: NDArray[np.int64], codes: NDArray[np.int64], vehicles_per_lane: int,
                     visible: NDArray[np.bool_], use_visible: bool, out: NDArray[np.float32]) -> None:
    """The observation of an episode into ``out`` (length :func:`observation_size`); ``visible[lane, i]``: the ego's
    driver sees vehicle i (with ``use_visible``; else all)."""
    i = _ego_block(rf, rg, codes, out, 0)
    i = _scene_block(rf, rg, e, ei, out, i)
    cx, cy, _ = route_pose(e[X0], e[Y0], e[RADIUS], ei[TURN], rf[EGO, RS])
    for lane in range(2):
        i = _lane_block(pf, ln, rf, rg, lane, cx, cy, vehicles_per_lane, visible, use_visible, out, i)


__all__ = ["EGO_FEATURES", "FEATURE_PRESETS", "OBS_BOUND", "OBS_VARIANCE_FLOOR", "SCENE_FEATURES", "EgoFeature",
           "VEHICLE_FEATURES", "feature_codes", "fill_observation", "observation_names",
           "observation_size", "parse_features"]
