"""Official splits of the departure env and its episode seeds: every split is a complete, frozen scenario that
passes check_env; the split applies underneath explicit keys; every episode derives from one seed; training
episode seeds never meet a split's evaluation seeds."""

from __future__ import annotations

import dataclasses
import itertools

import gymnasium as gym
import numpy as np
import pytest

from dynamics.errors import ConfigError
from envs.categories import DEFAULT_TRAFFIC_MIX
from envs.departure.config import DEFAULT_CONFIG
from envs.departure.splits import (
    EVAL_EPISODES,
    EVALUATION_SEEDS,
    POLICY_KEYS,
    SCENARIO_KEYS,
    SPLITS,
    TRAINING_SEEDS,
    get_split,
)

ENV_ID = "maxaccel/IntersectionDeparture-v0"


def make(**config):
    return gym.make(ENV_ID, config=config)


def test_every_split_sets_exactly_the_scenario_keys_and_no_interface_key():
    assert set(SCENARIO_KEYS) | set(POLICY_KEYS) | {"reward", "limits_files", "categories", "split"} == set(
        DEFAULT_CONFIG)
    assert not set(SCENARIO_KEYS) & set(POLICY_KEYS)
    for split in SPLITS.values():
        assert tuple(sorted(split.overrides)) == tuple(sorted(SCENARIO_KEYS)), split.name
        assert split.version >= 1 and split.description


def test_easy_is_the_default_task_with_the_options_off():
    easy = SPLITS["easy"].config()
    assert {k: easy[k] for k in SCENARIO_KEYS if k != "traffic_mix"} == {
        k: DEFAULT_CONFIG[k] for k in SCENARIO_KEYS if k != "traffic_mix"}
    # the split spells out the loads the default's bare shares take from DEFAULT_TRAFFIC_MIX
    assert make(split="easy").unwrapped._settings == make().unwrapped._settings
    assert easy["inattentive_share"] == 0.0 and easy["occlusion"] is None


def test_the_splits_together_span_the_scene():
    cfgs = {name: s.config() for name, s in SPLITS.items()}
    manoeuvres = {c["manoeuvre"] for c in cfgs.values()}
    assert "random" in manoeuvres or {"straight", "left", "right"} <= manoeuvres
    assert {c["control"] for c in cfgs.values()} == {"stop_sign", "signal"}
    flows = [np.atleast_1d(c["traffic_flow_vph"]) for c in cfgs.values()]
    assert min(f.min() for f in flows) <= 400.0 and max(f.max() for f in flows) >= 1200.0
    assert np.max(cfgs["hard"]["traffic_flow_vph"]) >= 1500.0
    assert any(np.max(c["grade_pct"]) > 4.0 for c in cfgs.values())
    egos = set().union(*({c["ego_category"]} if isinstance(c["ego_category"], str) else set(c["ego_category"])
                         for c in cfgs.values()))
    assert egos == {"V1", "V2", "V3"}
    hard = cfgs["hard"]
    assert hard["ego_category"]["V3"] > 0 and hard["ego_load_kg"] == "random"  # V3 up to its full 24.9 t
    assert hard["inattentive_share"] > 0.0 and hard["occlusion"] is not None


def test_a_change_of_the_default_traffic_loads_leaves_every_split_alone(monkeypatch):
    before = {name: make(split=name).unwrapped._settings for name in SPLITS}
    default_before = make().unwrapped._settings
    for name, entry in DEFAULT_TRAFFIC_MIX.items():
        monkeypatch.setitem(DEFAULT_TRAFFIC_MIX, name, {**entry, "load_kg": 100.0})
    assert make().unwrapped._settings.mix != default_before.mix  # the default's bare shares follow it
    for name in SPLITS:
        assert make(split=name).unwrapped._settings == before[name], name


def test_a_split_is_frozen():
    split = SPLITS["hard"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        split.version = 2  # type: ignore[misc]
    with pytest.raises(TypeError):
        split.overrides["grade_pct"] = 0.0  # type: ignore[index]
    with pytest.raises(TypeError):
        split.overrides["occlusion"]["corner_setback_m"] = 0.0
    with pytest.raises(TypeError):
        split.overrides["traffic_mix"]["V3"]["share"] = 0.5
    config = split.config()
    config["grade_pct"][0] = 0.0
    config["occlusion"]["corner_setback_m"] = 0.0
    assert split.config() != config and isinstance(split.config()["grade_pct"], list)


def test_the_split_applies_underneath_explicit_keys():
    env = make(split="hard", grade_pct=0.0).unwrapped
    hard = SPLITS["hard"].config()
    assert env.config["grade_pct"] == 0.0 and env.config["split"] == "hard"
    assert all(env.config[k] == hard[k] for k in SCENARIO_KEYS if k != "grade_pct")
    env.set_conditions(split="standard")
    standard = SPLITS["standard"].config()
    assert env.config["grade_pct"] == 0.0
    assert all(env.config[k] == standard[k] for k in SCENARIO_KEYS if k != "grade_pct")
    env.set_conditions(split=None, traffic_flow_vph=700.0)
    assert env.config["grade_pct"] == 0.0 and env.config["traffic_flow_vph"] == 700.0
    assert all(env.config[k] == DEFAULT_CONFIG[k] for k in SCENARIO_KEYS if k not in ("grade_pct", "traffic_flow_vph"))
    env.reset(seed=1)
    assert env.ego.grade_pct == 0.0


@pytest.mark.parametrize("bad", ["medium", "", 3, ["hard"], "Hard"])
def test_an_unknown_split_is_one_line_naming_split_and_the_names(bad):
    with pytest.raises(ConfigError) as err:
        make(split=bad)
    assert err.value.field == "split" and "\n" not in str(err.value)
    assert all(name in str(err.value) for name in SPLITS)
    env = make(split="easy").unwrapped
    with pytest.raises(ConfigError, match="^split: "):
        env.set_conditions(split=bad)
    assert env.config["split"] == "easy"
    with pytest.raises(ConfigError):
        get_split(bad)


def test_seed_spaces_are_disjoint_and_every_split_publishes_its_own_block():
    assert TRAINING_SEEDS.stop <= EVALUATION_SEEDS.start and EVALUATION_SEEDS.stop <= 2**32
    blocks = [set(s.eval_seeds) for s in SPLITS.values()]
    for split in SPLITS.values():
        assert len(split.eval_seeds) == EVAL_EPISODES
        assert split.eval_seeds[0] in EVALUATION_SEEDS and split.eval_seeds[-1] in EVALUATION_SEEDS
    for a, b in itertools.combinations(blocks, 2):
        assert not a & b


def _evaluation_seeds() -> set[int]:
    return set().union(*(set(s.eval_seeds) for s in SPLITS.values()))


def test_plain_resets_draw_training_seeds_only():
    env = make(split="hard").unwrapped
    seeds = [env.reset(seed=0)[1]["episode_seed"]]
    seeds += [env.reset()[1]["episode_seed"] for _ in range(1000)]
    unseeded = make().unwrapped  # never seeded: the stream starts from OS entropy
    seeds += [unseeded.reset()[1]["episode_seed"] for _ in range(200)]
    assert all(isinstance(s, int) and s in TRAINING_SEEDS for s in seeds)
    assert len(set(seeds)) == len(seeds)
    assert not set(seeds) & _evaluation_seeds()


def test_training_vec_envs_as_train_builds_them_never_meet_an_evaluation_seed():
    from agents.train import make_vec_env
    from agents.train_config import config_from_dict

    cfg = config_from_dict({"env_id": ENV_ID, "env_kwargs": {"config": {"split": "easy", "duration_s": 1.0}},
                            "n_envs": 2, "vec_env": "dummy"})
    vec = make_vec_env(cfg, 0, cfg.n_envs, cfg.env_kwargs, cfg.vec_env, None)
    vec.reset()
    seeds = [info["episode_seed"] for info in vec.reset_infos]
    assert seeds == [0, 1]  # SB3 seeds env i with seed + i at the first reset
    rng = np.random.default_rng(0)
    for _ in range(700):
        _, _, dones, _ = vec.step(rng.uniform(-1, 1, (2, 1)).astype(np.float32))
        seeds += [vec.reset_infos[i]["episode_seed"] for i in np.flatnonzero(dones)]
    vec.close()
    assert len(seeds) > 700
    assert all(s in TRAINING_SEEDS for s in seeds)
    assert not set(seeds) & _evaluation_seeds()


def _episode(env, seed, actions_seed=3):
    """The observations, rewards and final info of one episode from ``reset(seed=seed)`` (None: unseeded)."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(actions_seed)
    trace, rewards = [obs], []
    while True:
        obs, reward, terminated, truncated, last = env.step(rng.uniform(-1, 1, (1,)).astype(np.float32))
        trace.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return info["episode_seed"], np.array(trace), rewards, last


@pytest.mark.parametrize("name", sorted(SPLITS))
def test_every_episode_derives_from_its_seed(name):
    env = make(split=name)
    seed = SPLITS[name].eval_seeds[0]
    s1, a, ra, ia = _episode(env, seed)
    s2, b, rb, ib = _episode(env, seed)
    assert s1 == s2 == seed
    np.testing.assert_array_equal(a, b)
    assert ra == rb and ia == ib
    # an unseeded episode is the episode of the seed it reports, whatever ran before it
    drawn, c, rc, _ = _episode(env, None)
    _, d, rd, _ = _episode(make(split=name), drawn)
    np.testing.assert_array_equal(c, d)
    assert rc == rd
    # the stream restarts with every seeded reset, and a fresh env replays it
    first = [env.reset(seed=5)[1]["episode_seed"]] + [env.reset()[1]["episode_seed"] for _ in range(3)]
    other = make(split=name)
    assert first == [other.reset(seed=5)[1]["episode_seed"]] + [other.reset()[1]["episode_seed"] for _ in range(3)]
    _, e, _, _ = _episode(env, seed + 1)
    assert not np.array_equal(a, e)
