"""Issue 15, item 1: the departure observation without artefacts.

* the default "onboard" observation leaves out the privileged a_max; "privileged" is the shipped layout;
* over the training distribution of every shipped training config, no entry is constant in one limits
  mode and varying in the other, except the privileged a_max (off by default);
* a normalizer flooring the variance at OBS_VARIANCE_FLOOR maps no unseen value onto the clip;
* the shipped stock policy, its statistics floored at load, never reaches the clip under realistic limits.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.files import load_yaml
from envs.departure import IntersectionDepartureEnv
from envs.departure.observation import (
    EGO_FEATURES,
    FEATURE_PRESETS,
    OBS_VARIANCE_FLOOR,
    observation_names,
    observation_size,
)

REPO = Path(__file__).resolve().parents[2]
TRAIN_CONFIGS = sorted((REPO / "configs" / "train").glob("departure_*.yaml"))
MODES = ("stock", "realistic")
PRIVILEGED_NAMES = observation_names(FEATURE_PRESETS["privileged"], 3)
#: SB3 VecNormalize's default clip_obs (the shipped policies' too)
CLIP_OBS = 10.0

Actor = Callable[[IntersectionDepartureEnv, NDArray[np.float32]], Any]


def random_actor(env: IntersectionDepartureEnv, obs: NDArray[np.float32]) -> Any:
    """Uniform-random actions from the env's seeded action space."""
    return env.action_space.sample()


def rollouts(config: dict[str, Any], seeds: range, actor: Actor = random_actor,
             max_steps: int = 60) -> NDArray[np.float32]:
    """Every observation (resets included) of one episode per seed, at most ``max_steps`` steps each."""
    env = IntersectionDepartureEnv(config=config)
    env.action_space.seed(seeds.start)
    out = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        out.append(obs)
        for _ in range(max_steps):
            obs, _, terminated, truncated, _ = env.step(actor(env, obs))
            out.append(obs)
            if terminated or truncated:
                break
    return np.asarray(out)


def train_configs(path: Path) -> list[dict[str, Any]]:
    """The env configs of a ``configs/train`` file: its config, or one per split of a list of splits (the
    batched env gives each sub-env one, agents.train_config.sub_env_configs)."""
    config = dict(load_yaml(path, str(path))["env_kwargs"]["config"])
    splits = config.get("split")
    return [{**config, "split": s} for s in splits] if isinstance(splits, list) else [config]


def patient_rollouts(config: dict[str, Any], seeds: range, max_steps: int = 60) -> NDArray[np.float32]:
    """Like :func:`rollouts`, with an actor that brakes until its approach has green and then a random number
    of steps more (0-19, seeded), then acts at random: random actions alone drive into a queued vehicle at
    once, so the observations after green would be missing from one limits mode."""
    env = IntersectionDepartureEnv(config=config)
    env.action_space.seed(seeds.start)
    rng = np.random.default_rng(seeds.start)
    out = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        out.append(obs)
        wait = int(rng.integers(20))
        for _ in range(max_steps):
            if not info["signal_green"] or wait > 0:
                wait -= int(info["signal_green"])
                action = np.full(env.action_space.shape, -1.0, np.float32)
            else:
                action = env.action_space.sample()
            obs, _, terminated, truncated, info = env.step(action)
            out.append(obs)
            if terminated or truncated:
                break
    return np.asarray(out)


def training_rollouts(path: Path, overrides: dict[str, Any]) -> NDArray[np.float32]:
    """:func:`rollouts` of 40 seeds over every env config of a training file, with ``overrides``, and for a
    config with a signal also :func:`patient_rollouts` of 40 more."""
    out = []
    for config in train_configs(path):
        env_config = {**config, **overrides}
        out.append(rollouts(env_config, range(40)))
        if IntersectionDepartureEnv(config=env_config).config["control"] == "signal":
            out.append(patient_rollouts(env_config, range(1000, 1040)))
    return np.concatenate(out)


def test_onboard_is_the_default_and_privileged_adds_a_max_to_the_shipped_layout():
    default = IntersectionDepartureEnv()
    assert default.config["observation_features"] == "onboard"
    assert default._settings.features == FEATURE_PRESETS["onboard"]
    assert not any(EGO_FEATURES[f].privileged for f in FEATURE_PRESETS["onboard"])
    assert [f for f, spec in EGO_FEATURES.items() if spec.privileged] == ["a_max"]
    assert default.observation_space.shape == (74,)
    privileged = IntersectionDepartureEnv(config={"observation_features": "privileged"})
    assert privileged.observation_space.shape == (75,) == (len(PRIVILEGED_NAMES),)
    # switches sit on top of "onboard": a_max only when asked for
    assert IntersectionDepartureEnv(config={"observation_features": {"speed": False}}).observation_space.shape == (73,)
    assert IntersectionDepartureEnv(config={"observation_features": {"a_max": True}})._settings.features == \
        FEATURE_PRESETS["privileged"]
    assert observation_size(FEATURE_PRESETS["onboard"], 3) == len(observation_names(FEATURE_PRESETS["onboard"], 3))


def test_onboard_observation_is_the_privileged_one_without_a_max():
    config = {"ego_category": {"V1": 0.4, "V2": 0.3, "V3": 0.3}, "ego_load_kg": "random", "grade_pct": [-4.0, 8.0]}
    onboard = rollouts(config, range(3))
    privileged = rollouts({**config, "observation_features": "privileged"}, range(3))
    np.testing.assert_array_equal(onboard, np.delete(privileged, PRIVILEGED_NAMES.index("a_max"), axis=1))


@pytest.mark.parametrize(("value", "problem"), [
    ("full", "is not one of ['onboard', 'privileged']"),
    (3, "must be 'onboard' or 'privileged' or a mapping"),
    ({"a_max": "yes"}, ""),
])
def test_bad_observation_features_name_the_key(value, problem):
    with pytest.raises(ConfigError) as err:
        IntersectionDepartureEnv(config={"observation_features": value})
    assert str(err.value).startswith("observation_features") and problem in str(err.value)


@pytest.mark.parametrize("path", TRAIN_CONFIGS, ids=lambda p: p.stem)
def test_no_entry_is_constant_in_one_limits_mode_and_varying_in_the_other(path):
    """Over the config's training distribution (40 seeds, random actions) in both limits modes: every
    entry varies in both, or is constant in both with the same value (fixed by the config); the one
    exception is the privileged a_max, constant 1.0 in stock mode and off in the default observation."""
    obs = {mode: training_rollouts(path, {"observation_features": "privileged", "acceleration_limits": mode})
           for mode in MODES}
    varies = {mode: np.ptp(obs[mode], axis=0) > 0.0 for mode in MODES}
    mode_dependent = [n for n, s, r in zip(PRIVILEGED_NAMES, varies["stock"], varies["realistic"], strict=True)
                      if s != r]
    assert mode_dependent == ["a_max"]
    a_max = PRIVILEGED_NAMES.index("a_max")
    assert set(obs["stock"][:, a_max].tolist()) == {1.0}
    constant = ~varies["stock"] & ~varies["realistic"]
    np.testing.assert_array_equal(obs["stock"][0, constant], obs["realistic"][0, constant])
    assert "a_max" not in observation_names(FEATURE_PRESETS["onboard"], 3)


@pytest.mark.parametrize("path", TRAIN_CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_training_config_observes_nothing_constant_in_one_mode_only(path):
    """The config's own observation (onboard unless it says otherwise): no entry varies in one limits
    mode and is constant in the other over its training distribution (40 seeds, random actions)."""
    obs = {mode: training_rollouts(path, {"acceleration_limits": mode}) for mode in MODES}
    varies = {mode: np.ptp(obs[mode], axis=0) > 0.0 for mode in MODES}
    assert not np.any(varies["stock"] != varies["realistic"])


def _normalizer(train_obs: NDArray[np.float32], epsilon: float) -> Any:
    """An SB3 VecNormalize whose running statistics have seen ``train_obs``, frozen."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    vec = VecNormalize(DummyVecEnv([lambda: IntersectionDepartureEnv(config={"observation_features": "privileged"})]),
                       norm_obs=True, norm_reward=False, epsilon=epsilon, training=False)
    vec.obs_rms = RunningMeanStd(shape=train_obs.shape[1:])
    vec.obs_rms.update(train_obs.astype(np.float64))
    return vec


def test_variance_floor_maps_no_unseen_value_onto_the_clip():
    """Statistics of the stock training distribution (straight, stop sign), then scenes it never saw:
    realistic limits (a_max), a signal, left and right turns, another grade and category. With SB3's
    default epsilon 1e-8 the entries constant in training hit the clip; floored at OBS_VARIANCE_FLOOR
    none comes closer than half of it."""
    config = {**train_configs(REPO / "configs" / "train" / "departure_ppo_stock.yaml")[0],
              "observation_features": "privileged"}
    train = rollouts(config, range(40))
    unseen = np.concatenate([
        rollouts({**config, "acceleration_limits": "realistic"}, range(100, 110)),
        rollouts({**config, "control": "signal", "manoeuvre": "random", "queue_length": 2}, range(200, 220)),
        rollouts({**config, "ego_category": "V3", "ego_load_kg": 24000.0, "grade_pct": 10.0,
                  "acceleration_limits": "realistic"}, range(300, 310)),
    ])
    constant = np.ptp(train, axis=0) == 0.0
    assert {PRIVILEGED_NAMES[i] for i in np.flatnonzero(constant)} >= {"a_max", "signal_variant", "manoeuvre_left"}
    stock_default = np.abs(_normalizer(train, 1e-8).normalize_obs(unseen))
    assert (stock_default[:, constant] >= CLIP_OBS).any(axis=0).sum() >= 10  # the artefact: many entries clip
    floored = np.abs(_normalizer(train, OBS_VARIANCE_FLOOR).normalize_obs(unseen))
    assert floored[:, constant].max() <= CLIP_OBS / 2 + 1e-6
    # unseen values of constant entries are never more than one unit away (the floor's premise)
    assert np.abs(unseen[:, constant] - train[0, constant]).max() <= 1.0


def test_shipped_stock_policy_observation_stays_inside_the_clip_under_realistic_limits():
    """The shipped stock-ppo (trained in stock mode by ``maxaccel train``, whose VecNormalize epsilon is the
    floor, so loading leaves its statistics as stored) acting under realistic limits on its evaluation env:
    no entry of its normalized observation reaches the clip on any step of 40 seeded episodes (stock mode
    too), so the stock-trained policy sees the realistic world unsaturated."""
    from agents.policies import load_policy

    policy = load_policy("shipped:stock-ppo")
    stats = policy.normalization
    raw = policy.files.record.normalization if policy.files.record is not None else None
    assert stats is not None and stats.obs_mean is not None and stats.obs_var is not None and raw is not None
    assert raw.epsilon == pytest.approx(OBS_VARIANCE_FLOOR)
    np.testing.assert_array_equal(stats.obs_var, raw.obs_var)  # nothing floored
    config = dict(policy.files.env_kwargs["config"])
    assert config["acceleration_limits"] == "stock"

    def actor(env: IntersectionDepartureEnv, obs: NDArray[np.float32]) -> Any:
        return policy(obs)

    for mode in MODES:
        obs = rollouts({**config, "acceleration_limits": mode}, range(1000, 1040), actor)
        assert obs.shape[1] == stats.obs_mean.shape[0]
        z = np.abs((obs - stats.obs_mean) / np.sqrt(stats.obs_var + stats.epsilon))  # before the clip
        assert z.max() < stats.clip_obs, np.flatnonzero(z.max(axis=0) >= stats.clip_obs)
