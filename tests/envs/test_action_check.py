"""Every env's ``step`` refuses an action outside its action space with one ``ActionError`` line,
before anything moves, also through gymnasium's wrappers; valid actions in every form step."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from dynamics.errors import ConfigError
from envs.action_check import ActionError, check_action

#: (env id, config) of every action type of every env
CASES = {
    "departure-continuous": ("maxaccel/IntersectionDeparture-v0", {"action_type": "continuous"}),
    "departure-discrete": ("maxaccel/IntersectionDeparture-v0", {"action_type": "discrete"}),
    "intersection-meta": ("maxaccel/Intersection-v0", {}),
    "intersection-continuous-1d": ("maxaccel/Intersection-v0", {"action": {"type": "ContinuousAction",
                                                                          "lateral": False}}),
    "intersection-continuous-2d": ("maxaccel/Intersection-v0", {"action": {"type": "ContinuousAction"}}),
    "highway-meta": ("maxaccel/HighwayFast-v0", {}),
    "highway-discrete": ("maxaccel/HighwayFast-v0", {"action": {"type": "DiscreteAction"}}),
}
BOX_1D = [key for key in CASES if key.endswith(("continuous", "1d"))]
DISCRETE = [key for key in CASES if key.endswith(("discrete", "meta"))]

COMMON_BAD = [None, "1", b"1", 1 + 2j, {"a": 1}, True, np.zeros(0), np.array(["a"]), object()]
BOX_1D_BAD = [np.zeros(2, np.float32), np.array([math.nan]), np.array([math.inf]), [math.nan], 0.5,
              np.float32(0.5), np.array(0.5), np.array([1.5]), [-1.01], np.array([0.5 + 0j]), np.array([True]),
              [True], np.zeros((1, 1)), [[0.5]], [0.5, 0.5], [None], ["0.5"]]
DISCRETE_BAD = [-1, 99, 1.0, np.float64(1.0), np.array(1.0), np.array([1]), np.bool_(True), [1]]
BOX_1D_GOOD = [np.array([0.5], np.float32), np.array([-1.0]), [1.0], (0.0,), np.array([0]), [1]]
DISCRETE_GOOD = [0, 1, np.int64(2), np.int32(1), np.array(2), np.uint8(0)]


@pytest.fixture(scope="module")
def made(limits_files):
    out = {}
    for key, (env_id, config) in CASES.items():
        out[key] = gym.make(env_id, config={"acceleration_model": "eq3", "limits_files": limits_files, **config})
        out[key].reset(seed=0)
    return out


def _clock(env):
    inner = env.unwrapped
    return inner.t_s if hasattr(inner, "t_s") else (inner.time, inner.steps)


def _assert_refused(env, action):
    before = _clock(env)
    with pytest.raises(ActionError) as err:
        env.step(action)
    assert type(err.value) is ActionError and err.value.field == "action"
    assert "\n" not in str(err.value) and str(err.value).startswith("action: ")
    assert _clock(env) == before


@pytest.mark.parametrize("key", list(CASES))
@pytest.mark.parametrize("action", COMMON_BAD, ids=repr)
def test_common_bad_actions_are_refused(made, key, action):
    _assert_refused(made[key], action)


@pytest.mark.parametrize("key", BOX_1D)
@pytest.mark.parametrize("action", BOX_1D_BAD, ids=repr)
def test_bad_continuous_actions_are_refused_never_clipped_or_cast(made, key, action):
    _assert_refused(made[key], action)


@pytest.mark.parametrize("key", DISCRETE)
@pytest.mark.parametrize("action", DISCRETE_BAD, ids=repr)
def test_bad_discrete_actions_are_refused(made, key, action):
    _assert_refused(made[key], action)


@pytest.mark.parametrize("action", [np.zeros(1), np.zeros(3), np.array([0.5, math.nan]), np.array([0.0, 2.0])],
                         ids=repr)
def test_bad_two_dimensional_continuous_actions_are_refused(made, action):
    _assert_refused(made["intersection-continuous-2d"], action)


@pytest.mark.parametrize("key", BOX_1D)
@pytest.mark.parametrize("action", BOX_1D_GOOD, ids=repr)
def test_valid_continuous_actions_in_every_form_step(made, key, action):
    made[key].step(action)


@pytest.mark.parametrize("key", DISCRETE)
@pytest.mark.parametrize("action", DISCRETE_GOOD, ids=repr)
def test_valid_discrete_actions_in_every_form_step(made, key, action):
    made[key].step(action)


@pytest.mark.parametrize("key", list(CASES))
def test_the_first_step_through_the_passive_env_checker_gives_the_action_error(limits_files, key):
    env_id, config = CASES[key]
    env = gym.make(env_id, config={"acceleration_model": "eq3", "limits_files": limits_files, **config})
    env.reset(seed=0)
    with pytest.raises(ActionError):
        env.step(None)  # the first step is the one gymnasium's PassiveEnvChecker inspects
    env.step(env.action_space.sample())


def test_refused_actions_leave_the_trajectory_unchanged(made):
    env = made["departure-continuous"]
    env.reset(seed=3)
    plain = [env.step(np.array([0.7], np.float32))[0] for _ in range(4)]
    env.reset(seed=3)
    again = []
    for _ in range(4):
        with pytest.raises(ActionError):
            env.step(np.array([math.nan]))
        again.append(env.step(np.array([0.7], np.float32))[0])
    assert all(np.array_equal(a, b) for a, b in zip(plain, again, strict=True))


def test_action_error_is_a_config_error_and_a_value_error():
    assert issubclass(ActionError, ConfigError) and issubclass(ActionError, ValueError)


def test_check_action_honours_the_space_bounds_and_start():
    check_action(spaces.Discrete(3, start=5), 7)
    with pytest.raises(ActionError):
        check_action(spaces.Discrete(3, start=5), 4)
    box = spaces.Box(np.array([0.0, -2.0], np.float32), np.array([1.0, 2.0], np.float32), dtype=np.float32)
    check_action(box, [1.0, -2.0])
    with pytest.raises(ActionError):
        check_action(box, [1.0, -2.5])
