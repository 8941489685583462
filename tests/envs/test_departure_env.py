"""maxaccel/IntersectionDeparture-v0: registration, checkers, determinism, info, bounds, config."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import envs
from dynamics.errors import ConfigError
from envs.departure import IntersectionDepartureEnv

ENV_ID = "maxaccel/IntersectionDeparture-v0"
TERMINAL_KEYS = ("is_success", "crashed", "clear_or_elapsed_s", "max_decel_imposed_mps2", "jerk_rms")
STEP_KEYS = ("accel_at_bound", "applied_acceleration_mps2", "command_acceleration_mps2")


def make(**config):
    return gym.make(ENV_ID, config=config)


def test_registered_and_module_form():
    assert ENV_ID in envs.ENV_IDS
    env = gym.make(f"envs:{ENV_ID}")
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert "Action space" in env.unwrapped.__doc__ and "Version history" in env.unwrapped.__doc__


@pytest.mark.parametrize("action_type", ["continuous", "discrete"])
@pytest.mark.parametrize("config", [{"control": "stop_sign"}, {"control": "signal"},
                                    {"split": "easy"}, {"split": "standard"}, {"split": "hard"}])
def test_gymnasium_and_sb3_check_env(action_type, config):
    """Every control and every official split."""
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make(action_type=action_type, **config)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(make(action_type=action_type, **config), warn=False)


def _rollout(config, seed, steps=40):
    env = make(**config)
    env.action_space.seed(123)
    obs, info = env.reset(seed=seed)
    out = [obs]
    infos = [info]
    for _ in range(steps):
        obs, r, te, tr, info = env.step(env.action_space.sample())
        out.append(obs)
        infos.append(info)
        if te or tr:
            obs, info = env.reset()
    return np.array(out), infos


def test_deterministic_under_seed():
    cfg = {"manoeuvre": "random", "ego_category": {"V1": 1, "V3": 1}, "ego_load_kg": "random",
           "control": "signal", "queue_length": 1}
    a, ia = _rollout(cfg, seed=5)
    b, ib = _rollout(cfg, seed=5)
    np.testing.assert_array_equal(a, b)
    assert [i["ego_category"] for i in ia] == [i["ego_category"] for i in ib]
    c, _ = _rollout(cfg, seed=6)
    assert not np.array_equal(a, c)


def test_info_keys_every_step_and_types():
    env = make(duration_s=3.0)
    obs, info = env.reset(seed=1)
    for key in TERMINAL_KEYS + STEP_KEYS:
        assert key in info
    done = False
    while not done:
        obs, r, te, tr, info = env.step(np.array([-1.0], np.float32))
        assert isinstance(r, float)
        for key in TERMINAL_KEYS + STEP_KEYS:
            assert key in info
        done = te or tr
    assert tr and not te  # holding at the line: truncated at duration
    assert info["is_success"] is False and not info["cleared"]
    assert info["clear_or_elapsed_s"] == pytest.approx(3.0)  # never cleared: the episode time


def test_arrival_terminates_with_success_on_an_empty_road():
    env = make(traffic_flow_vph=0.0, grade_pct=0.0, manoeuvre="left")
    env.reset(seed=0)
    done = False
    while not done:
        obs, r, te, tr, info = env.step(np.array([1.0], np.float32))
        done = te or tr
    assert te and info["is_success"] and not info["crashed"]
    assert 0.0 < info["clear_or_elapsed_s"] < info["elapsed_s"]
    assert info["jerk_rms"] > 0.0 and info["max_decel_imposed_mps2"] == 0.0


def test_crash_terminates_with_penalty():
    for seed in range(40):  # full throttle at once: some seeds crash
        env = make(traffic_flow_vph=900.0)
        env.reset(seed=seed)
        done = False
        while not done:
            obs, r, te, tr, info = env.step(np.array([1.0], np.float32))
            done = te or tr
        if info["crashed"]:
            assert te and not info["is_success"] and r < -4.0
            return
    pytest.fail("no crash in 40 full-throttle episodes at 900 veh/h")


def _full_throttle_speed(config, seconds):
    env = make(traffic_flow_vph=0.0, **config)
    env.reset(seed=0)
    for _ in range(int(seconds * 2)):
        obs, r, te, tr, info = env.step(np.array([1.0], np.float32))
    return info


@pytest.mark.parametrize("model", ["envelope", "gear_spline", "eq3"])
def test_realistic_truck_uphill_follows_its_a_max_curve_and_car_is_faster(model):
    from envs.accel_limits import LimitsRegistry, grade_pct_to_slope_deg
    from envs.categories import DEFAULT_SURFACE_MU

    info = _full_throttle_speed({"ego_category": "V3", "ego_load_kg": 24000.0, "grade_pct": 4.0,
                                 "acceleration_model": model}, 3.0)
    ev = LimitsRegistry(model=model).evaluator("V3", 24000.0, DEFAULT_SURFACE_MU)
    v, slope = 0.0, grade_pct_to_slope_deg(4.0)
    for _ in range(30):  # 3 s of 0.1 s explicit Euler frames on the straight approach (constant grade)
        v += ev(v, slope) * 0.1
    assert info["speed_mps"] == pytest.approx(v, rel=1e-9)
    assert info["accel_at_bound"] and info["command_acceleration_mps2"] == 5.0
    car = _full_throttle_speed({"ego_category": "V1", "ego_load_kg": 0.0, "grade_pct": 0.0,
                                "acceleration_model": model}, 3.0)
    assert car["speed_mps"] > 2.0 * info["speed_mps"]


def test_stock_mode_is_the_idealized_5_mps2():
    info = _full_throttle_speed({"acceleration_limits": "stock", "ego_category": "V3", "ego_load_kg": 24000.0,
                                 "grade_pct": 4.0}, 1.0)
    assert info["applied_acceleration_mps2"] == 5.0 and info["speed_mps"] == pytest.approx(5.0)


def test_feasible_mapping_reaches_the_bound_without_being_at_it():
    info = _full_throttle_speed({"action_mapping": "feasible", "ego_category": "V2", "grade_pct": 2.0}, 1.0)
    assert info["applied_acceleration_mps2"] == pytest.approx(info["a_max_mps2"], rel=1e-6, abs=0.05)
    assert info["command_acceleration_mps2"] <= info["a_max_mps2"] + 1e-9
    assert not info["accel_at_bound"]


def test_discrete_levels_and_no_roll_back_uphill():
    env = make(action_type="discrete", ego_category="V3", ego_load_kg=24000.0, grade_pct=8.0, traffic_flow_vph=0.0)
    env.reset(seed=0)
    s0 = env.unwrapped.ego.s_m
    for _ in range(4):
        obs, r, te, tr, info = env.step(2)  # hold: 0 m/s² at standstill on an 8 % upgrade
    assert env.unwrapped.ego.s_m == s0 and info["speed_mps"] == 0.0
    obs, r, te, tr, info = env.step(4)
    assert info["speed_mps"] > 0.0


def test_observation_features_switch_changes_size():
    full = make().observation_space.shape[0]
    reduced = make(observation_features={"category": False, "load": False, "a_max": False})
    assert reduced.observation_space.shape[0] == full - 4  # a_max (privileged) is off by default
    obs, _ = reduced.reset(seed=0)
    assert reduced.observation_space.contains(obs)


def test_grade_on_approach_and_turn_only():
    env = make(grade_pct=5.0, manoeuvre="right", traffic_flow_vph=0.0)
    obs, info = env.reset(seed=0)
    assert info["grade_pct"] == 5.0
    prof = env.unwrapped.ego.grade
    assert prof(-10.0) == 5.0 and prof(100.0) == 0.0 and 0.0 < prof(3.0) < 5.0


@pytest.mark.parametrize("bad", [
    {"ego_category": "V9"},
    {"ego_category": "V1", "ego_load_kg": 900.0},
    {"grade_pct": [-4.0, 30.0]},
    {"control": "roundabout"},
    {"manoeuvre": "u_turn"},
    {"no_such_key": 1},
    {"observation_features": {"colour": True}},
    {"reward": {"speed": 1.0}},
    {"acceleration_limits": "ideal"},
    {"queue_length": 9},
])
def test_config_errors(bad):
    with pytest.raises(ConfigError):
        IntersectionDepartureEnv(config=bad)


def test_set_conditions_through_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    vec = DummyVecEnv([lambda: make()] * 2)
    vec.reset()
    vec.env_method("set_conditions", acceleration_limits="stock", indices=[1])
    vec.env_method("set_conditions", ego_category="V3", ego_load_kg=[1000.0, 2000.0], grade_pct=3.0, indices=[0])
    assert vec.get_attr("acceleration_limits") == ["realistic", "stock"]
    vec.reset()
    ego0 = vec.envs[0].unwrapped.ego
    assert ego0.category.name == "V3" and 1000.0 <= ego0.load_kg <= 2000.0 and ego0.grade_pct == 3.0
    assert vec.envs[1].unwrapped.ego.bound is None
    with pytest.raises(ConfigError):
        vec.envs[0].unwrapped.set_conditions(action_type="discrete")
    with pytest.raises(ConfigError):
        vec.envs[0].unwrapped.set_conditions(grade_pct=40.0)
    assert vec.envs[0].unwrapped.config["grade_pct"] == 3.0


def test_signal_red_violation_and_green_after_clearance():
    env = make(control="signal", signal_wait_s=[8.0, 8.0], traffic_flow_vph=0.0)
    env.reset(seed=0)
    done = False
    while not done:
        obs, r, te, tr, info = env.step(np.array([1.0], np.float32))
        done = te or tr
    assert te and info["red_light_violation"] and not info["is_success"]
    env = make(control="signal", signal_wait_s=[8.0, 8.0], traffic_flow_vph=800.0)
    env.reset(seed=0)
    for _ in range(16):  # wait for green, holding
        obs, r, te, tr, info = env.step(np.array([-1.0], np.float32))
    assert info["signal_green"]
    from envs.departure.road import MAJOR_STOP_S_M

    for lane in env.unwrapped.lanes:  # the major road has cleared: nobody between its stop line and the far side
        inside = (lane.front > MAJOR_STOP_S_M + 0.5) & (lane.rear < 160.0)
        assert not np.any(inside)


def test_rgb_array_render():
    env = gym.make(ENV_ID, render_mode="rgb_array", config={"control": "signal", "queue_length": 1})
    env.reset(seed=0)
    env.step(np.array([0.0], np.float32))
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    from envs.bounded_vehicle import EGO_COLOUR

    assert (img == EGO_COLOUR).all(axis=2).any()  # the ego is drawn (every maxaccel env's ego colour)


def test_observation_names_take_a_preset_name_or_feature_names():
    from envs.departure.observation import observation_names, observation_size, parse_features

    env = make()
    for preset in ("onboard", "privileged"):
        names = observation_names(preset, 3)
        assert names == observation_names(parse_features(preset), 3)
        assert len(names) == observation_size(preset, 3)
    assert len(observation_names("onboard", 3)) == env.observation_space.shape[0]  # the default layout
    assert "a_max" in observation_names("privileged", 3) and "a_max" not in observation_names("onboard", 3)
