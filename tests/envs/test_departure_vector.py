"""DepartureVectorEnv: the batched core reproduces the single env, whatever the batch.

* Equivalence: for the same seeds and actions, every sub-env of the vector env gives the single env's
  observations, rewards, terminations, truncations and info (to 1e-9; the same compiled code runs both, so
  they agree exactly), through auto-resets, on every official split and the defaults, in both limits modes:
  a fast version here, 1000 episodes per split and mode in the slow one.
* Determinism: sub-env i of a batch of 8 seeded s equals a batch of one seeded s + i.
* The Gymnasium API: spaces, SAME_STEP auto-reset (final_obs, final_info, masks), seeds and their streams,
  light infos, set_conditions per sub-env, refused actions; gymnasium's and SB3's env checkers on the single env.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401  (registers the ids)
from dynamics.errors import ConfigError
from envs.action_check import ActionError
from envs.departure.core import EPISODE_FIELDS, INFO_ORDER
from envs.departure.vector import DepartureVectorEnv

ENV_ID = "maxaccel/IntersectionDeparture-v0"
SPLITS = (None, "easy", "standard", "hard")
MODES = ("stock", "realistic")


def _config(split: str | None, mode: str, **extra: Any) -> dict[str, Any]:
    return {**({} if split is None else {"split": split}), "acceleration_limits": mode, **extra}


def _same(vector_value: Any, single_value: Any) -> bool:
    """A vector info entry of one sub-env equals the single env's entry (to 1e-9; inf and NaN as such)."""
    if isinstance(single_value, tuple):
        return len(vector_value) == len(single_value) and all(
            _same(v, s) for v, s in zip(np.asarray(vector_value).tolist(), single_value, strict=True))
    if isinstance(single_value, bool | str | int | np.integer) or single_value is None:
        return bool(vector_value == single_value)
    v, s = float(vector_value), float(single_value)
    return (math.isnan(v) and math.isnan(s)) or v == s or abs(v - s) <= 1e-9 * max(1.0, abs(s))


def _actor(rng: np.random.Generator, action_type: str, n: int) -> Any:
    """Seeded random actions of a batch: throttle-biased uniform levels, or discrete levels."""
    if action_type == "discrete":
        return rng.choice((0, 1, 2, 3, 4, 4), size=n)
    return rng.uniform(-0.4, 1.0, (n, 1)).astype(np.float32)


def compare(config: dict[str, Any], num_envs: int, seed: int, episodes: int, action_seed: int = 0) -> int:
    """Step a vector env of ``num_envs`` sub-envs (reset with ``seed``) and ``num_envs`` single envs (reset with
    ``seed + i``, then unseeded) side by side with the same actions until ``episodes`` episodes have ended;
    assert they agree at every step. Returns the episodes compared."""
    vec = DepartureVectorEnv(num_envs, config)
    singles = [gym.make(ENV_ID, config=config) for _ in range(num_envs)]
    obs, infos = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        s_obs, s_info = env.reset(seed=seed + i)
        assert np.array_equal(obs[i], s_obs) and infos["episode_seed"][i] == s_info["episode_seed"] == seed + i
        assert all(_same(infos[k][i], s_info[k]) for k in INFO_ORDER)
    rng = np.random.default_rng(action_seed)
    action_type = config.get("action_type", "continuous")
    done_episodes = 0
    while done_episodes < episodes:
        actions = _actor(rng, action_type, num_envs)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, env in enumerate(singles):
            s_obs, s_reward, s_term, s_trunc, s_info = env.step(actions[i] if action_type == "continuous"
                                                                 else int(actions[i]))
            assert (bool(terminated[i]), bool(truncated[i])) == (s_term, s_trunc)
            assert _same(rewards[i], s_reward)
            if s_term or s_trunc:
                done_episodes += 1
                assert infos["_final_obs"][i] and np.array_equal(infos["final_obs"][i], s_obs)
                final = infos["final_info"]
                bad = [k for k in INFO_ORDER if not _same(final[k][i], s_info[k])]
                assert not bad, (bad, [(final[k][i], s_info[k]) for k in bad])
                s_obs, s_info = env.reset()
                assert infos["_episode_seed"][i] and infos["episode_seed"][i] == s_info["episode_seed"]
            else:
                assert not infos.get("_final_obs", np.zeros(num_envs, bool))[i]
            assert np.array_equal(obs[i], s_obs)
            bad = [k for k in INFO_ORDER if not _same(infos[k][i], s_info[k])]
            assert not bad, (bad, [(infos[k][i], s_info[k]) for k in bad])
    return done_episodes


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("split", SPLITS)
def test_the_vector_env_reproduces_the_single_env(split, mode):
    assert compare(_config(split, mode), 10, 7000, 50) >= 50


def test_the_vector_env_reproduces_the_single_env_on_other_paths():
    """Discrete actions, the feasible map, a queue, every manoeuvre, the other limits models, traffic limits apart
    from the ego's, other frequencies."""
    for config in ({"action_type": "discrete", "action_mapping": "feasible", "queue_length": 2, "control": "signal"},
                   {"acceleration_model": "eq3", "manoeuvre": "random", "traffic_acceleration_limits": "stock"},
                   {"acceleration_model": "gear_spline", "manoeuvre": "random", "simulation_frequency": 20,
                    "policy_frequency": 4, "ego_category": "V3", "ego_load_kg": "random"}):
        assert compare(config, 4, 300, 12) >= 12


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("split", SPLITS)
def test_the_vector_env_reproduces_the_single_env_over_1000_episodes(split, mode):
    assert compare(_config(split, mode), 50, 9000, 1000, action_seed=1) >= 1000


def _trajectory(vec: DepartureVectorEnv, i: int, actions: np.ndarray, seed: int | list[int]) -> list[np.ndarray]:
    """Sub-env ``i``'s observations, rewards and flags over ``actions`` (steps, num_envs, 1)."""
    obs, _ = vec.reset(seed=seed)
    out = [obs[i].copy()]
    for a in actions:
        obs, r, te, tr, _ = vec.step(a)
        out.append(np.concatenate([obs[i], [r[i], te[i], tr[i]]]))
    return out


@pytest.mark.parametrize("split", ["standard", "hard"])
def test_a_sub_env_does_not_depend_on_the_batch(split):
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.4, 1.0, (150, 8, 1)).astype(np.float32)
    batch = DepartureVectorEnv(8, {"split": split})
    for i in (0, 3, 7):
        alone = _trajectory(DepartureVectorEnv(1, {"split": split}), 0, actions[:, i:i + 1], 500 + i)
        assert all(np.array_equal(a, b) for a, b in zip(_trajectory(batch, i, actions, 500), alone, strict=True))


def test_seeds_streams_and_auto_reset():
    vec = DepartureVectorEnv(3, {"duration_s": 2.0})  # 4 steps at 2 Hz, then truncation
    _, infos = vec.reset(seed=[5, None, 7])
    seeds = infos["episode_seed"].tolist()
    assert seeds[0] == 5 and seeds[2] == 7 and infos["_episode_seed"].all()
    single = gym.make(ENV_ID, config={"duration_s": 2.0})
    single.reset(seed=5)
    hold = np.full((3, 1), -1.0, np.float32)
    for _ in range(4):
        obs, _, te, tr, infos = vec.step(hold)
    assert tr.all() and not te.any() and infos["_final_obs"].all() and infos["_final_info"].all()
    assert infos["final_info"]["elapsed_s"].tolist() == [2.0] * 3 and infos["elapsed_s"].tolist() == [0.0] * 3
    _, info = single.reset()  # the next seed of the stream of seed 5
    assert infos["episode_seed"][0] == info["episode_seed"] != 5
    obs, _, _, _, infos = vec.step(hold)
    assert "final_obs" not in infos and "episode_seed" not in infos


def test_light_infos_hold_only_the_episode_outcomes():
    vec = DepartureVectorEnv(4, {"duration_s": 1.0}, info="light")
    _, infos = vec.reset(seed=0)
    assert set(infos) == {"episode_seed", "_episode_seed"}
    hold = np.full((4, 1), -1.0, np.float32)
    _, _, _, _, infos = vec.step(hold)
    assert infos == {}
    _, _, _, tr, infos = vec.step(hold)
    assert tr.all() and set(infos) == {"final_obs", "_final_obs", "final_info", "_final_info"}
    assert {k for k in infos["final_info"] if not k.startswith("_")} == set(EPISODE_FIELDS)


def test_set_conditions_per_sub_env_and_get_attr():
    vec = DepartureVectorEnv(3)
    vec.reset(seed=0)
    vec.set_conditions(indices=[1], acceleration_limits="stock")
    assert vec.get_attr("acceleration_limits") == ("realistic", "stock", "realistic")
    assert vec.call("set_conditions", indices=2, grade_pct=3.0) == (None,)
    _, infos = vec.reset(seed=0)
    assert infos["acceleration_limits"].tolist() == ["realistic", "stock", "realistic"]
    assert infos["grade_pct"][2] == 3.0 and infos["a_max_mps2"][1] == 5.0
    with pytest.raises(ConfigError):
        vec.set_conditions(action_type="discrete")
    with pytest.raises(ConfigError):
        vec.set_conditions(indices=[0], grade_pct=40.0)
    assert vec.get_attr("config", 0)[0]["grade_pct"] == [-4.0, 4.0]


def test_spaces_and_refused_actions():
    vec = DepartureVectorEnv(4)
    assert vec.observation_space.shape == (4, 74) and vec.action_space.shape == (4, 1)
    assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    with pytest.raises(RuntimeError):
        vec.step(np.zeros((4, 1), np.float32))
    vec.reset(seed=0)
    for bad in (np.full((4, 1), 1.5, np.float32), np.zeros((3, 1), np.float32), np.full((4, 1), np.nan, np.float32)):
        with pytest.raises(ActionError):
            vec.step(bad)
    discrete = DepartureVectorEnv(2, {"action_type": "discrete"})
    discrete.reset(seed=0)
    discrete.step(np.array([0, 4]))
    for bad in (np.array([0, 5]), np.array([0.0, 1.0]), np.array([[0], [1]])):
        with pytest.raises(ActionError):
            discrete.step(bad)
    for bad_n in (0, 5000, "8"):
        with pytest.raises(ConfigError):
            DepartureVectorEnv(bad_n)  # type: ignore[arg-type]
    with pytest.raises(ConfigError):
        DepartureVectorEnv(2, info="some")


def test_make_vec_and_the_env_checkers():
    vec = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", config={"split": "easy"})
    obs, _ = vec.reset(seed=1)
    assert obs.shape == (3, 74) and isinstance(vec.unwrapped, DepartureVectorEnv)
    single = gym.make(ENV_ID)
    check_env(single.unwrapped, skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(gym.make(ENV_ID).unwrapped, warn=True)


def test_reset_mask_resets_only_the_masked_sub_envs():
    """Gymnasium's ``reset_mask`` option: the masked sub-envs start the seeded episode the single env starts, the
    others keep theirs; a bad mask or an unknown option is refused naming it."""
    config = _config("standard", "realistic")
    vec = DepartureVectorEnv(3, config)
    vec.reset(seed=[11, 12, 13])
    throttle = np.full((3, 1), 0.2, np.float32)
    for _ in range(2):
        obs_before, *_ = vec.step(throttle)
    mask = np.array([False, True, False])
    obs, infos = vec.reset(seed=[None, 99, None], options={"reset_mask": mask})
    single = gym.make(ENV_ID, config=config)
    obs_single, _ = single.reset(seed=99)
    assert np.array_equal(obs[1], obs_single)
    assert np.array_equal(obs[[0, 2]], obs_before[[0, 2]])
    assert infos["episode_seed"][1] == 99 and infos["_episode_seed"].tolist() == [False, True, False]
    # the reset sub-env then steps as the single env
    obs, *_ = vec.step(throttle)
    obs_single, *_ = single.step(throttle[1])
    assert np.array_equal(obs[1], obs_single)
    for options, field in (({"reset_mask": [True, False, True]}, "options.reset_mask"),
                           ({"reset_mask": np.zeros(3, bool)}, "options.reset_mask"),
                           ({"mask": mask}, "options.mask")):
        with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
            vec.reset(seed=[None, 1, None], options=options)
    with pytest.raises(ConfigError, match="first reset must reset every sub-env"):
        DepartureVectorEnv(3, config).reset(options={"reset_mask": mask})


def test_reset_seeds_are_checked_before_any_sub_env_is_reset():
    vec = DepartureVectorEnv(3, _config("standard", "realistic"))
    vec.reset(seed=np.array([10, 20, 30]))  # numpy integers are integers
    assert vec.get_attr("episode_seed") == (10, 20, 30)
    for seed, field in ((1.5, "seed"), (True, "seed"), ([40, 50, -1], r"seed\[2\]"), ([2**63, 1, 2], r"seed\[0\]"),
                        ([1, 2], "seed"), ("7", "seed"), (object(), "seed")):
        with pytest.raises(ConfigError, match=field):
            vec.reset(seed=seed)
        assert vec.get_attr("episode_seed") == (10, 20, 30)  # nothing reset


def test_get_attr_config_is_a_copy():
    vec = DepartureVectorEnv(2, {"duration_s": 1.0})
    vec.reset(seed=0)
    vec.get_attr("config")[0]["grade_pct"] = "steep"
    vec.step(np.zeros((2, 1), np.float32))
    vec.step(np.zeros((2, 1), np.float32))  # the auto-reset reads the sub-env's own config, unchanged
    assert vec.get_attr("config")[0].get("grade_pct") != "steep"
