"""Official, versioned benchmark splits of ``maxaccel/IntersectionDeparture-v0`` and its seed spaces.

**Splits** (:data:`SPLITS`): ``easy``, ``standard`` and ``hard``. A split fixes every *scenario* key
of the env config (:data:`SCENARIO_KEYS`: limits and their model, control, manoeuvre, ego fleet and
loads, grades, flows, traffic mix and speed, queue, duration, signal timing, simulation frequency,
friction, driver inattention, sight obstruction), so that a change of the env's defaults never
changes a split; a split never sets the keys of a policy's interface (:data:`POLICY_KEYS`: the
spaces, the action map, the policy frequency), the reward weights, ``limits_files`` or ``categories``.
The config key ``split`` applies a split's settings as defaults *underneath* the keys given explicitly:
``gym.make(ENV_ID, config={"split": "hard"})`` is the hard split, and
``config={"split": "hard", "grade_pct": 0.0}`` is the hard split on the level (no longer the
official one). A split's ``version`` grows whenever its settings change; results are comparable at
the same version only.

**Seed spaces**: every episode's whole scenario (manoeuvre, ego category and load, grade, flow,
signal wait, queue, every arrival and driver draw) derives from one *episode seed*.
``reset(seed=s)`` runs the episode of seed ``s``; ``reset()`` without a seed draws the next episode
seed from a per-env stream of :data:`TRAINING_SEEDS`, ``[0, 2**31)``; the stream itself is seeded by
the last ``reset(seed=s)`` (:func:`seed_stream`; from OS entropy before any). Each split publishes
:data:`EVAL_EPISODES` evaluation scenario seeds in its own block of :data:`EVALUATION_SEEDS`,
``[2**31, 2**32)``, so no training episode (an unseeded reset, or a seeded one from ``maxaccel train``,
whose seeds stay below ``2**31``) ever runs an evaluation scenario. Both spaces stay below ``2**32``,
so every seed also seeds numpy's legacy ``RandomState`` (SB3's ``set_random_seed``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from envs.checks import show

#: episode seeds of training: ``reset()`` without a seed draws from here — design choice, the lower half
#: of numpy's legacy 32-bit seed range
TRAINING_SEEDS = range(0, 2**31)
#: episode seeds reserved for evaluation: the splits' published seeds lie here — design choice, the upper half
EVALUATION_SEEDS = range(2**31, 2**32)
#: spacing of the splits' seed blocks inside :data:`EVALUATION_SEEDS` — design choice (room for 2**20
#: published seeds per split, and 2**11 splits)
SPLIT_SEED_BLOCK = 2**20
#: the ad-hoc evaluation block, ``[2**31 + 2**30, 2**32)``: the upper half of :data:`EVALUATION_SEEDS`,
#: where ``maxaccel evaluate`` (its default seed) and experiment files evaluate. No split's block lies
#: there (split blocks 0 … 1023 fill the lower half), and training never draws it — design choice
AD_HOC_EVAL_SEEDS = range(EVALUATION_SEEDS.start + 2**30, EVALUATION_SEEDS.stop)
#: evaluation scenario seeds each split publishes — design choice: 1000 episodes bound a rate's 95 %
#: Wilson interval to ±3.1 points (benchmark default: 500, ±4.4 points)
EVAL_EPISODES = 1000
#: SeedSequence spawn key of the per-env stream of training episode seeds (a child of the reset seed,
#: independent of the episode drawn from that seed itself) — design choice, any fixed key
SEED_STREAM_KEY = 0x5EED

#: config keys of a policy's interface: a split never sets them (a trained policy brings its own)
POLICY_KEYS = ("observation", "action", "action_type", "action_mapping", "nominal_acceleration_range_mps2",
               "observation_features", "vehicles_per_lane", "policy_frequency")
#: config keys every split sets: the scenario (all keys of the env config but the interface, the reward
#: weights, ``limits_files``, ``categories`` and ``split`` itself; a test keeps this list complete)
SCENARIO_KEYS = ("acceleration_limits", "traffic_acceleration_limits", "acceleration_model", "control", "manoeuvre",
                 "ego_category", "ego_load_kg", "grade_pct", "traffic_flow_vph", "traffic_mix", "traffic_speed_mps",
                 "queue_length", "duration_s", "signal_wait_s", "simulation_frequency", "surface_mu",
                 "inattentive_share", "occlusion")


def policy_interface(config: Mapping[str, Any]) -> dict[str, Any]:
    """The entries of ``config`` that belong to a policy's interface (:data:`POLICY_KEYS`), in ``config``'s order:
    what a trained policy brings to a split or to another scenario."""
    return {k: v for k, v in config.items() if k in POLICY_KEYS}


def seed_stream(seed: int | None) -> np.random.Generator:
    """The stream of training episode seeds after ``reset(seed=seed)`` (OS entropy for None)."""
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(SEED_STREAM_KEY,)))


def draw_training_seed(stream: np.random.Generator) -> int:
    """The next episode seed of ``stream``, uniform on :data:`TRAINING_SEEDS`."""
    return int(stream.integers(TRAINING_SEEDS.start, TRAINING_SEEDS.stop))


@dataclass(frozen=True)
class Split:
    """An official benchmark split: the scenario settings, their version and the published evaluation seeds."""

    name: str
    version: int  #: grows with every change of ``overrides``
    #: the scenario config keys (:data:`SCENARIO_KEYS`), applied underneath a user's explicit keys
    overrides: Mapping[str, Any]
    description: str
    eval_seeds: range  #: published evaluation scenario seeds, one per episode, inside :data:`EVALUATION_SEEDS`

    def config(self) -> dict[str, Any]:
        """A fresh, mutable copy of :attr:`overrides` (mappings as dicts, sequences as lists)."""
        return {k: _thaw(v) for k, v in self.overrides.items()}


def _freeze(value: Any) -> Any:
    """``value`` read-only all the way down: mappings as ``MappingProxyType``, lists as tuples."""
    if isinstance(value, Mapping):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(_freeze(v) for v in value)
    return value


def _thaw(value: Any) -> Any:
    """The mutable form of a :func:`_freeze` result: dicts and lists."""
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    return value


def _seeds(block: int) -> range:
    """The published seeds of the split in seed block ``block``."""
    start = EVALUATION_SEEDS.start + block * SPLIT_SEED_BLOCK
    return range(start, start + EVAL_EPISODES)


#: the settings shared by every split (each may override them)
_BASE: dict[str, Any] = {
    "acceleration_limits": "realistic",  # the benchmark's world: realistic limits for everyone
    "traffic_acceleration_limits": "same",
    "acceleration_model": "envelope",  # the env's default model, the best audit figures (docs/validation.md)
    # the env's default mix, loads spelled out so that a change of the env's default loads leaves the split
    # alone — ESTIMATE (envs.categories.DEFAULT_TRAFFIC_MIX: shares after DfT TRA0104, V3 loads to the 24 t of a
    # VECTO ST1 semitrailer)
    "traffic_mix": {"V1": {"share": 0.55, "load_kg": [0.0, 300.0]},
                    "V2": {"share": 0.35, "load_kg": [0.0, 300.0]},
                    "V3": {"share": 0.10, "load_kg": [0.0, 24000.0]}},
    "traffic_speed_mps": 13.89,  # 50 km/h, an urban major road (the env's default)
    "queue_length": 0,
    "duration_s": 30.0,  # the env's default; ~4x the clearing time of a loaded truck on an upgrade — ESTIMATE
    "signal_wait_s": [6.0, 15.0],  # the env's default — ESTIMATE (>= yellow 3.5 s + all-red 2 s)
    "simulation_frequency": 10,  # Hz, the env's default (design choice)
    "surface_mu": 1.0,  # dry tarmac (the env's default)
    "inattentive_share": 0.0,
    "occlusion": None,
}

EASY = Split(
    name="easy", version=1,
    overrides=_freeze({
        **_BASE,
        "control": "stop_sign", "manoeuvre": "straight",
        "ego_category": "V1", "ego_load_kg": [0.0, 300.0],  # the env's default ego: a car with 0-300 kg
        "grade_pct": [-4.0, 4.0],  # the env's default, a moderate grade — ESTIMATE
        "traffic_flow_vph": 400.0,  # a moderate two-lane load (HCM capacity ~1700 pc/h/ln) — ESTIMATE
    }),
    description="the env's default task: a car crosses straight at a stop sign, 400 veh/h per direction, "
                "grades of ±4 %, attentive drivers, clear sight",
    eval_seeds=_seeds(0),
)

STANDARD = Split(
    name="standard", version=1,
    overrides=_freeze({
        **_BASE,
        "control": "signal", "manoeuvre": "random",
        # the shipped policies' training fleet: 40 % cars, 30 % vans, 30 % trucks, each with a load uniform
        # over its whole fitted range (a V3 up to 24.9 t, a loaded articulated truck)
        "ego_category": {"V1": 0.4, "V2": 0.3, "V3": 0.3}, "ego_load_kg": "random",
        "grade_pct": [-6.0, 6.0],  # design maxima of urban/rural roads are 6-8 % — ESTIMATE
        "traffic_flow_vph": [400.0, 1200.0],  # moderate to heavy (HCM capacity ~1700 pc/h/ln) — ESTIMATE
        "queue_length": 1,  # one vehicle queued ahead: the ego departs behind it at green
        # 45 s: a loaded truck behind the queue on +6 % clears within it after the longest wait (15 s) —
        # engineering bound, measured: full throttle at green arrives in 100 of 100 episodes at 45 s, 90 at 30 s
        "duration_s": 45.0,
    }),
    description="a signalized approach (green after 6-15 s, the major road stopped), one vehicle queued ahead, "
                "every manoeuvre, a fleet of cars, vans and trucks up to fully loaded, grades of ±6 %, "
                "400-1200 veh/h per direction, 45 s",
    eval_seeds=_seeds(1),
)

HARD = Split(
    name="hard", version=1,
    overrides=_freeze({
        **_BASE,
        "control": "stop_sign", "manoeuvre": "random",
        "ego_category": {"V1": 0.25, "V2": 0.25, "V3": 0.5}, "ego_load_kg": "random",
        "grade_pct": [-4.0, 8.0],  # up to an 8 % upgrade, the steep end of design maxima — ESTIMATE
        # busy to a demand at the lane's IDM capacity (~1440 veh/h with this mix; more queues upstream) — ESTIMATE
        "traffic_flow_vph": [600.0, 1500.0],
        # 60 s: a driver waits up to a minute for a gap at a busy stop sign — ESTIMATE (design choice)
        "duration_s": 60.0,
        # one priority driver in five reacts late and brakes weakly for the ego (envs.departure.traffic) —
        # ESTIMATE, below the 52 % of driving time with an observable distraction in the SHRP2 naturalistic
        # study (Dingus et al. 2016, PNAS 113(10):2636-2641)
        "inattentive_share": 0.2,
        # a building on each corner: 6 m from the minor road's centreline (its 3.5 m lane and a 2.5 m
        # footway), 4 m back from the major road's near edge: from the stop line (the eye 4.9 m from that edge)
        # the driver sees the approaching vehicles from 50-55 m (3.6-4.0 s at 50 km/h, below the HCM critical
        # gaps), the whole simulated road after creeping 0.8 m forward — ESTIMATE (an urban corner plot)
        "occlusion": {"corner_lateral_m": 6.0, "corner_setback_m": 4.0},
    }),
    description="a stop sign in busy traffic (600-1500 veh/h per direction), every manoeuvre, half of the egos "
                "trucks up to fully loaded, grades from -4 % to +8 %, one priority driver in five inattentive, "
                "the view of the major road obstructed by corner buildings, 60 s",
    eval_seeds=_seeds(2),
)

#: the official splits by name
SPLITS: Mapping[str, Split] = MappingProxyType({s.name: s for s in (EASY, STANDARD, HARD)})


def get_split(name: Any) -> Split:
    """The split ``name``; ConfigError naming ``split`` and the valid names otherwise."""
    if isinstance(name, str) and name in SPLITS:
        return SPLITS[name]
    raise ConfigError("split", f"unknown split {show(name)}; one of {', '.join(SPLITS)} (or None)")


def split_config(name: Any) -> dict[str, Any]:
    """The settings of split ``name`` (a fresh copy); ``{}`` for None."""
    return {} if name is None else get_split(name).config()
