"""Stock mode reproduces highway-env step for step; highway-env's classes stay untouched."""

from __future__ import annotations

import gymnasium as gym
import highway_env  # noqa: F401
import numpy as np
import pytest
from highway_env.vehicle.behavior import IDMVehicle, LinearVehicle
from highway_env.vehicle.controller import ControlledVehicle, MDPVehicle
from highway_env.vehicle.kinematics import Vehicle

import envs  # noqa: F401

CASES = [
    ("intersection-v2", "maxaccel/Intersection-v0", {}),
    ("highway-fast-v0", "maxaccel/HighwayFast-v0", {}),
    (
        "intersection-v2",
        "maxaccel/Intersection-v0",
        {"action": {"type": "ContinuousAction", "longitudinal": True, "lateral": True}},
    ),
]


def _rollout(env_id, config, seed, steps):
    env = gym.make(env_id, config=config)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    trace = [obs.copy()]
    for _ in range(steps):
        action = _action(env, rng)
        obs, reward, term, trunc, _ = env.step(action)
        trace.append((obs.copy(), float(reward), bool(term), bool(trunc)))
        if term or trunc:
            obs, _ = env.reset()
            trace.append(obs.copy())
    env.close()
    return trace


def _action(env, rng):
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        return int(rng.integers(space.n))
    return rng.uniform(-1, 1, space.shape).astype(np.float32)


def _assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, tuple):
            assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]
        else:
            assert np.array_equal(x, y)


@pytest.mark.parametrize("plain_id,our_id,extra", CASES)
def test_stock_mode_matches_plain_highway_env_step_for_step(limits_files, plain_id, our_id, extra):
    steps = 25
    plain = _rollout(plain_id, dict(extra), seed=7, steps=steps)
    ours = _rollout(our_id, {"acceleration_limits": "stock", **extra}, seed=7, steps=steps)
    _assert_same(plain, ours)


def test_realistic_mode_differs_from_stock(limits_files):
    plain = _rollout("intersection-v2", {}, seed=7, steps=6)
    ours = _rollout("maxaccel/Intersection-v0", {"acceleration_model": "eq3", "limits_files": limits_files},
                    seed=7, steps=6)
    assert not all(np.array_equal(a[0] if isinstance(a, tuple) else a, b[0] if isinstance(b, tuple) else b)
                   for a, b in zip(plain, ours, strict=False))


def _class_state():
    return {
        cls.__name__: {k: v for k, v in vars(cls).items() if not k.startswith("__")}
        for cls in (Vehicle, ControlledVehicle, MDPVehicle, IDMVehicle, LinearVehicle)
    }


def test_highway_env_classes_and_behaviour_untouched_by_realistic_envs(limits_files):
    before_plain = _rollout("intersection-v2", {}, seed=11, steps=8)
    state = _class_state()
    for env_id in envs.ENV_IDS:
        _rollout(env_id, {"acceleration_model": "eq3", "limits_files": limits_files}, seed=11, steps=8)
    # our envs wrote nothing onto highway-env's classes (IntersectionEnv's own mutation lands on ours)
    assert _class_state() == state
    after_plain = _rollout("intersection-v2", {}, seed=11, steps=8)
    _assert_same(before_plain, after_plain)


def test_intersection_class_mutation_lands_on_our_own_traffic_class(limits_files):
    from envs.bounded_vehicle import BoundedIDMVehicle
    from envs.intersection import IntersectionIDMVehicle

    config = {"acceleration_model": "eq3", "limits_files": limits_files}
    gym.make("maxaccel/Intersection-v0", config=config).reset(seed=0)
    assert "COMFORT_ACC_MAX" in vars(IntersectionIDMVehicle)
    assert "COMFORT_ACC_MAX" not in vars(BoundedIDMVehicle)
