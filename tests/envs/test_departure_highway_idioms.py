"""highway-env's idioms on the fast departure env ``maxaccel/IntersectionDeparture-v0``: ``configure`` /
``config.update`` / ``reset(options=...)`` at the next reset (the spaces' keys too), highway-env's ``Kinematics``
observation (intersection-v2's space; the same values as ``maxaccel/HighwayDeparture-v0``, which computes them with
highway-env's own code), ``ContinuousAction`` / ``DiscreteAction`` / ``DiscreteMetaAction``, the vector env, and
rendering (``human`` headless, ``rgb_array``, ``RecordVideo``, colours by category)."""

from __future__ import annotations

import copy
import math
import os
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from test_fuzz_config import _check_actions, invalid_actions, valid_actions

import envs  # noqa: F401  (registers the ids)
from dynamics.errors import ConfigError
from envs.bounded_vehicle import CATEGORY_COLOURS, EGO_COLOUR
from envs.departure import DepartureVectorEnv
from envs.departure.actions import DEFAULT_TARGET_SPEEDS_MPS, KP_A_PER_S
from envs.departure.config import DEFAULT_CONFIG
from envs.departure.kinematics import DEFAULT_FEATURES, DEFAULT_VEHICLES_COUNT, PERCEPTION_DISTANCE_M
from envs.departure.render import PX_PER_M, QUEUE_COLOUR, X_RANGE_M, Y_RANGE_M
from envs.highway_config import KINEMATICS_FEATURES
from envs.highway_render import SWATCH_PX

ENV_ID = "maxaccel/IntersectionDeparture-v0"
HIGHWAY_ID = "maxaccel/HighwayDeparture-v0"
#: every Kinematics feature, absolute off, not normalized: the raw values of highway-env's ``Vehicle.to_dict``
RAW_ALL = {"type": "Kinematics", "vehicles_count": 30, "features": list(KINEMATICS_FEATURES), "absolute": False,
           "normalize": False, "see_behind": True, "observe_intentions": True}
RAW_ABSOLUTE = {"type": "Kinematics", "vehicles_count": 8, "features": list(KINEMATICS_FEATURES), "absolute": True,
                "normalize": False}
FULL = np.array([1.0], dtype=np.float32)


def _intersection_config(key: str) -> dict[str, Any]:
    """highway-env's ``intersection-v2`` config entry ``key`` (its observation or action)."""
    return copy.deepcopy(gym.make("intersection-v2").unwrapped.config[key])


def _one_line(err: ConfigError) -> str:
    text = str(err)
    assert "\n" not in text and text == f"{err.field}: {err.problem}"
    return text


def _episode(env: gym.Env[Any, Any], policy: Any, seed: int, steps: int = 10_000) -> list[tuple[Any, ...]]:
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        out.append((obs, info, reward))
        if terminated or truncated:
            break
    return out


# ---------------------------------------------------------------- configure, config.update, reset options
@pytest.mark.parametrize("idiom", ["configure", "config.update", "reset options"])
def test_highway_env_idioms_take_effect_at_the_next_reset(idiom):
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    inner: Any = env.unwrapped
    change = {"ego_category": "V3", "ego_load_kg": 12000.0, "grade_pct": 3.0, "duration_s": 7.0}
    if idiom == "configure":
        inner.configure(change)
    elif idiom == "config.update":
        inner.config.update(change)
    if idiom == "reset options":
        _, info = env.reset(seed=1, options={"config": change})
    else:
        assert env.step(FULL)[-1]["ego_category"] == "V1"  # the running episode keeps its config
        _, info = env.reset(seed=1)
    assert (info["ego_category"], info["ego_load_kg"], info["grade_pct"]) == ("V3", 12000.0, 3.0)
    assert inner.config["duration_s"] == 7.0 and inner.ego.load_kg == 12000.0
    hold = np.array([-1.0], dtype=np.float32)
    assert [env.step(hold)[3] for _ in range(14)][-1]  # truncated at the new 7 s (2 Hz policy)


def test_a_config_changed_in_place_is_lost_nowhere_and_counts_as_explicit():
    """A key changed in place survives a later ``set_conditions`` and ``configure``, and a split switched later goes
    underneath it (as under a key given at construction)."""
    env = gym.make(ENV_ID)
    inner: Any = env.unwrapped
    inner.config.update({"traffic_flow_vph": 123.0})
    inner.set_conditions(grade_pct=1.0)
    inner.configure({"split": "hard"})
    assert inner.config["traffic_flow_vph"] == 123.0 and inner.config["grade_pct"] == 1.0
    assert inner.config["inattentive_share"] == 0.2 and inner.config["split"] == "hard"  # the hard split's
    env.reset(seed=0)
    assert inner._active.flow_vph == (123.0, 123.0)
    inner.config["split"] = "easy"  # switched in place: the explicit keys stay
    env.reset(seed=0)
    assert inner.config["traffic_flow_vph"] == 123.0 and inner.config["inattentive_share"] == 0.0


@pytest.mark.parametrize("change,text", [
    ({"acceleration_limit": "stock"}, "acceleration_limit: unknown key; did you mean acceleration_limits?"),
    ({"ego_categroy": "V3"}, "ego_categroy: unknown key; did you mean ego_category?"),
    ({"duration": 30.0}, "duration: unknown key; did you mean duration_s?"),  # highway-env's key
    ({"reward": {"colision": -5.0}}, "reward.colision: unknown key; did you mean collision?"),
    ({"observation": {"type": "Kinematics", "vehicle_count": 5}},
     "observation.vehicle_count: unknown key; did you mean vehicles_count?"),
    ({"grade_pct": 50.0}, "grade_pct: 50 is outside"),
])
def test_a_bad_config_update_is_refused_at_the_next_reset_in_one_line(change, text):
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    env.unwrapped.config.update(change)  # type: ignore[attr-defined]
    with pytest.raises(ConfigError) as err:
        env.reset(seed=0)
    assert type(err.value) is ConfigError and _one_line(err.value).startswith(text)
    with pytest.raises(ConfigError) as again:  # refused at every reset until corrected
        env.reset(seed=0)
    assert str(again.value) == str(err.value)
    fresh = gym.make(ENV_ID)
    with pytest.raises(ConfigError) as at_once:
        fresh.unwrapped.configure(change)  # type: ignore[attr-defined]
    assert str(at_once.value) == str(err.value)
    assert fresh.unwrapped.config == gym.make(ENV_ID).unwrapped.config  # type: ignore[attr-defined]


def test_a_deleted_key_and_an_unknown_reset_option_are_refused():
    env = gym.make(ENV_ID)
    del env.unwrapped.config["grade_pct"]  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match="grade_pct: was deleted"):
        env.reset(seed=0)
    env = gym.make(ENV_ID)
    with pytest.raises(ConfigError) as err:
        env.reset(seed=0, options={"configure": {}})
    assert err.value.field == "options.configure"
    assert env.reset(seed=0, options={})[0].shape == (74,)


def test_set_conditions_stays_the_between_episode_setter_and_refuses_the_space_keys():
    env = gym.make(ENV_ID)
    inner: Any = env.unwrapped
    for key, value in (("observation", {"type": "Kinematics"}), ("action", {"type": "DiscreteMetaAction"}),
                       ("action_type", "discrete")):
        with pytest.raises(ConfigError) as err:
            inner.set_conditions(**{key: value})
        assert err.value.field == key and "space" in err.value.problem
    inner.set_conditions(acceleration_limits="stock")
    assert env.reset(seed=0)[1]["acceleration_limits"] == "stock"


def test_configure_changes_the_spaces_at_the_next_reset_as_highway_env():
    env = gym.make(ENV_ID)
    inner: Any = env.unwrapped
    env.reset(seed=0)
    inner.configure({"observation": _intersection_config("observation"), "action": _intersection_config("action")})
    assert env.observation_space.shape == (74,)  # until the reset
    obs, _ = env.reset(seed=0)
    assert obs.shape == (15, 7) and env.observation_space == gym.make("intersection-v2").observation_space
    assert env.action_space == gym.spaces.Discrete(3) and env.observation_space.contains(obs)
    assert env.step(2)[0].shape == (15, 7)
    inner.config.update({"observation": {"type": "DepartureObservation"}, "action": {"type": "DepartureAction"}})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (74,) and env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    default = gym.make(ENV_ID)
    np.testing.assert_array_equal(obs, default.reset(seed=0)[0])  # the default observation again, bit for bit


# ---------------------------------------------------------------- type configs refused in one line
@pytest.mark.parametrize("config,field", [
    ({"observation": {"type": "OccupancyGrid"}}, "observation.type"),
    ({"observation": {"type": "Kinematics", "order": "shuffled"}}, "observation.order"),
    ({"observation": {"type": "Kinematics", "flatten": True}}, "observation.flatten"),
    ({"observation": {"type": "Kinematics", "features": ["presence", "speed"]}}, "observation.features"),
    ({"observation": {"type": "Kinematics"}, "vehicles_per_lane": 2}, "vehicles_per_lane"),
    ({"observation": {"type": "Kinematics"}, "observation_features": "privileged"}, "observation_features"),
    ({"observation": {"type": "DepartureObservation", "vehicles_count": 3}}, "observation.vehicles_count"),
    ({"action": {"type": "ContinuousAction", "lateral": True}}, "action.lateral"),
    ({"action": {"type": "ContinuousAction", "dynamical": True}}, "action.dynamical"),
    ({"action": {"type": "ContinuousAction", "speed_range": [0.0, 10.0]}}, "action.speed_range"),
    ({"action": {"type": "ContinuousAction", "steering_range": [-0.5, 0.5]}}, "action.steering_range"),
    ({"action": {"type": "ContinuousAction", "clip": False}}, "action.clip"),
    ({"action": {"type": "DiscreteMetaAction", "longitudinal": False}}, "action.longitudinal"),
    ({"action": {"type": "DiscreteMetaAction", "target_speeds": [9.0, 4.5]}}, "action.target_speeds"),
    ({"action": {"type": "MultiAgentAction"}}, "action.type"),
    ({"action": {"type": "DiscreteMetaAction"}, "action_type": "discrete"}, "action_type"),
    ({"action": {"type": "DiscreteMetaAction"}, "action_mapping": "feasible"}, "action_mapping"),
    ({"action": {"type": "ContinuousAction"}, "action_type": "discrete"}, "action_type"),
    ({"action": {"type": "ContinuousAction"}, "nominal_acceleration_range_mps2": [-5.0, 5.0]},
     "nominal_acceleration_range_mps2"),
    ({"action": {"type": "DiscreteAction"}, "action_type": "discrete"}, "action_type"),  # 3 actions, not 5
])
def test_unsupported_or_inconsistent_type_configs_are_refused_in_one_line(config, field):
    with pytest.raises(ConfigError) as err:
        gym.make(ENV_ID, config=config)
    assert err.value.field == field
    _one_line(err.value)


def test_action_type_consistent_with_the_highway_env_action_is_accepted():
    env = gym.make(ENV_ID, config={"action": {"type": "ContinuousAction"}, "action_type": "continuous"})
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    env = gym.make(ENV_ID, config={"action": {"type": "DiscreteAction", "actions_per_axis": 5},
                                   "action_type": "discrete"})
    discrete = gym.make(ENV_ID, config={"action_type": "discrete"})
    assert env.action_space == discrete.action_space == gym.spaces.Discrete(5)
    a, b = _episode(env, lambda o, i: 4, seed=3, steps=6), _episode(discrete, lambda o, i: 4, seed=3, steps=6)
    for (_, ia, *_), (_, ib, *_) in zip(a, b, strict=True):  # the same levels onto the same [-5, 5] m/s² range
        assert ia["command_acceleration_mps2"] == pytest.approx(ib["command_acceleration_mps2"], abs=1e-12)


# ---------------------------------------------------------------- Kinematics
def test_kinematics_defaults_and_constants_are_highway_envs():
    from highway_env.envs.common.abstract import AbstractEnv
    from highway_env.envs.common.observation import KinematicObservation
    from highway_env.vehicle.controller import ControlledVehicle

    assert DEFAULT_FEATURES == tuple(KinematicObservation.FEATURES) and DEFAULT_VEHICLES_COUNT == 5
    assert PERCEPTION_DISTANCE_M == AbstractEnv.PERCEPTION_DISTANCE and KP_A_PER_S == ControlledVehicle.KP_A
    assert list(DEFAULT_TARGET_SPEEDS_MPS) == _intersection_config("action")["target_speeds"]
    env = gym.make(ENV_ID, config={"observation": {"type": "Kinematics"}})
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (5, 5), np.float32)


def test_intersection_v2_observation_gives_its_space_with_the_ego_first():
    plain = gym.make("intersection-v2")
    env = gym.make(ENV_ID, config={"observation": _intersection_config("observation"), "queue_length": 1})
    assert env.observation_space == plain.observation_space
    obs, info = env.reset(seed=0)
    assert obs.shape == (15, 7) and obs.dtype == np.float32 and env.observation_space.contains(obs)
    ego: Any = env.unwrapped.ego  # type: ignore[attr-defined]
    cx, cy, c, s, _, _ = ego.box()
    # presence, x, y normalized by [-100, 100] m (y south), vx, vy by [-20, 20] m/s, cos_h, sin_h: heading north
    np.testing.assert_allclose(obs[0], [1.0, cx / 100.0, -cy / 100.0, 0.0, 0.0, c, -s], atol=1e-7)
    assert obs[0, 6] == -1.0 and obs[1, 0] == 1.0 and obs[1, 2] < obs[0, 2]  # the queue vehicle ahead (north)


def test_ego_row_is_the_envs_own_state():
    """Unnormalized, absolute: the ego's row is its footprint centre (mirrored into highway-env's y-south frame), its
    heading and its speed from the info; long_off its lane coordinate on the approach."""
    env = gym.make(ENV_ID, config={"observation": RAW_ABSOLUTE, "manoeuvre": "left", "traffic_flow_vph": 600.0})
    env.reset(seed=2)
    for _ in range(8):
        obs, _, terminated, truncated, info = env.step(FULL)
        row = dict(zip(KINEMATICS_FEATURES, obs[0].astype(float), strict=True))
        cx, cy, c, s, _, _ = env.unwrapped.ego.box()  # type: ignore[attr-defined]
        assert (row["x"], row["y"]) == pytest.approx((cx, -cy), abs=1e-4)
        assert (row["cos_h"], row["sin_h"]) == pytest.approx((c, -s), abs=1e-6)
        assert math.hypot(row["vx"], row["vy"]) == pytest.approx(info["speed_mps"], abs=1e-4)
        assert row["heading"] == pytest.approx(math.atan2(0.0 - s, c), abs=1e-6)  # due west: +pi, as highway-env
        front = info["ego_front_m"]
        if front < 0.0:  # on the approach lane, 120 m long, up to the stop line
            assert row["long_off"] == pytest.approx(120.0 + front - 0.5 * env.unwrapped.ego.length_m, abs=1e-4)
        others = obs[1:][obs[1:, 0] == 1.0]
        assert len(others) >= 1 and np.all(np.abs(np.abs(others[:, 2]) - 1.75) < 1e-4)  # on a major lane
        if terminated or truncated:
            break


@pytest.mark.parametrize("manoeuvre", ["straight", "left", "right"])
def test_kinematics_equals_highway_envs_own_computation_on_highway_departure(manoeuvre):
    """``maxaccel/HighwayDeparture-v0`` runs the same scene on highway-env's vehicles and observes it with highway-env's
    ``KinematicObservation``: every feature, with and without normalization, agrees along a departure. The ego's row
    exactly; the other rows as a set: vehicles of one lane tie on their distance along the ego's approach, and
    highway-env's 2-D integration breaks those ties by rounding noise (at a reset they agree in order too, below)."""
    base = {"traffic_flow_vph": 900.0, "queue_length": 0, "manoeuvre": manoeuvre}
    for observation in (RAW_ALL, _intersection_config("observation")):
        fast = gym.make(ENV_ID, config={**base, "observation": observation})
        highway = gym.make(HIGHWAY_ID, config={**base, "observation": observation})
        assert fast.observation_space == highway.observation_space
        for seed in (0, 1):
            a, b = fast.reset(seed=seed)[0], highway.reset(seed=seed)[0]
            for _ in range(16):
                np.testing.assert_allclose(a[0], b[0], atol=1e-5)
                assert int(a[:, 0].sum()) < a.shape[0]  # every observed vehicle has its row
                np.testing.assert_allclose(_rows(a[1:]), _rows(b[1:]), atol=1e-5)
                a, _, t1, u1, _ = fast.step(FULL)
                b, _, t2, u2, _ = highway.step(FULL)
                if t1 or u1 or t2 or u2:
                    break


def _rows(obs: np.ndarray) -> np.ndarray:
    """The rows of ``obs`` in lexicographic order (of values rounded to 1e-4)."""
    return obs[np.lexsort(np.round(obs, 4).T[::-1])]


def test_kinematics_at_reset_with_a_queue_equals_highway_departures():
    base = {"traffic_flow_vph": 1200.0, "queue_length": 3, "manoeuvre": "random", "observation": RAW_ALL}
    fast, highway = gym.make(ENV_ID, config=base), gym.make(HIGHWAY_ID, config=base)
    for seed in range(4):
        np.testing.assert_allclose(fast.reset(seed=seed)[0], highway.reset(seed=seed)[0], atol=1e-5)


def test_occlusion_hides_the_priority_vehicles_the_driver_does_not_see():
    corner = {"corner_lateral_m": 5.0, "corner_setback_m": 2.0}
    config = {"observation": {**RAW_ABSOLUTE, "vehicles_count": 50, "see_behind": True}, "traffic_flow_vph": 1200.0,
              "occlusion": corner}
    env = gym.make(ENV_ID, config=config)
    obs, info = env.reset(seed=0)
    assert int(obs[:, 0].sum()) - 1 == sum(info["visible_vehicles"]) < sum(
        lane.n for lane in env.unwrapped.lanes)  # type: ignore[attr-defined]


def _hand_rule(obs: np.ndarray, info: Any) -> int:
    """A policy written for intersection-v2's observation: row 0 is the ego, vx and vy normalized by 20 m/s; FASTER
    (2) below 4 m/s, IDLE (1) above (with highway-env's MDPVehicle: up to 9 m/s, the next target speed above the one
    nearest the current speed)."""
    speed = 20.0 * math.hypot(float(obs[0, 3]), float(obs[0, 4]))
    return 2 if speed < 4.0 else 1


def test_a_policy_written_for_intersection_v2_runs_unchanged_on_the_departure_env():
    config = {"observation": _intersection_config("observation"), "action": _intersection_config("action"),
              "traffic_flow_vph": 0.0}
    for env, speed_key in ((gym.make("intersection-v2"), "speed"), (gym.make(ENV_ID, config=config), "speed_mps")):
        steps = _episode(env, _hand_rule, seed=0, steps=12)
        assert len(steps) > 5
        for obs, info, *_ in steps[1:]:
            assert obs.shape == (15, 7) and env.observation_space.contains(obs)
            assert 20.0 * math.hypot(obs[0, 3], obs[0, 4]) == pytest.approx(info[speed_key], abs=1e-3)
    speeds = [info["speed_mps"] for _, info, *_ in steps]
    assert all(b >= a for a, b in zip(speeds, speeds[1:], strict=False)) and max(speeds) <= 9.0 + 1e-9
    assert speeds[-1] == pytest.approx(9.0, abs=0.1)  # FASTER at rest (4.5 m/s), then at 2-4 m/s (9 m/s)


# ---------------------------------------------------------------- actions
def test_discrete_meta_action_tracks_the_target_speeds_within_the_bound():
    """FASTER, SLOWER, IDLE as highway-env's MDPVehicle among [0, 1, 2] m/s (slow: the ego stays short of the exit)."""
    config = {"action": {"type": "DiscreteMetaAction", "target_speeds": [0.0, 1.0, 2.0]}, "traffic_flow_vph": 0.0,
              "manoeuvre": "straight",
              "ego_category": "V1", "ego_load_kg": 0.0, "grade_pct": 0.0, "simulation_frequency": 20}
    env = gym.make(ENV_ID, config=config)
    env.reset(seed=0)
    dt = 1.0 / 20
    speeds, infos = [], []
    for action in [2] + [1] * 9 + [2] + [1] * 9 + [0] + [1] * 9:  # FASTER, IDLE ..., FASTER, ..., SLOWER, ...
        before = env.unwrapped.ego.v_mps  # type: ignore[attr-defined]
        _, _, terminated, truncated, info = env.step(action)
        speeds.append(info["speed_mps"])
        infos.append((before, info))
        assert info["applied_acceleration_mps2"] <= info["a_max_mps2"] + 1e-9
        assert terminated is False and truncated is False
    assert speeds[9] == pytest.approx(1.0, abs=0.005)  # after FASTER from rest: 1 m/s, then IDLE holds it
    assert speeds[19] == pytest.approx(2.0, abs=0.005)
    assert speeds[29] == pytest.approx(1.0, abs=0.005)  # SLOWER from 2 m/s: 1 m/s
    # the last frame's command is highway-env's speed control, KP_A x (target - speed at the frame's start)
    for before, info in infos[21:29]:
        v_frame = info["speed_mps"] - info["applied_acceleration_mps2"] * dt
        assert info["command_acceleration_mps2"] == pytest.approx(KP_A_PER_S * (1.0 - v_frame), abs=1e-9)
        assert before >= info["speed_mps"] - 1e-12


def test_discrete_meta_action_of_a_loaded_truck_is_held_to_its_a_max():
    config = {"action": {"type": "DiscreteMetaAction", "target_speeds": [0.0, 10.0, 20.0]},
              "traffic_flow_vph": 0.0, "ego_category": "V3", "ego_load_kg": 24925.0, "grade_pct": 6.0}
    env = gym.make(ENV_ID, config=config)
    env.reset(seed=0)
    info = env.step(2)[-1]  # FASTER: 10 m/s asks for 16.7 m/s² from rest
    assert info["command_acceleration_mps2"] > 10.0 and info["accel_at_bound"]
    assert info["applied_acceleration_mps2"] == pytest.approx(info["a_max_mps2"], abs=1e-9)
    assert info["a_max_mps2"] < 1.5


@pytest.mark.parametrize("u,expected", [(-1.0, -3.0), (0.0, 1.0), (0.5, 3.0), (1.0, 5.0)])
def test_continuous_action_maps_linearly_onto_the_acceleration_range(u, expected):
    """highway-env's ``utils.lmap`` of u from [-1, 1] onto [-3, 5] m/s² (u = 0 is 1 m/s², not 0 as the nominal map);
    stock limits (ego ±5 m/s²) on top."""
    config = {"action": {"type": "ContinuousAction", "acceleration_range": [-3.0, 5.0]},
              "acceleration_limits": "stock", "traffic_flow_vph": 0.0}
    env = gym.make(ENV_ID, config=config)
    env.reset(seed=0)
    env.step(np.array([1.0], dtype=np.float32))  # moving, so braking is applied too
    info = env.step(np.array([u], dtype=np.float32))[-1]
    assert info["command_acceleration_mps2"] == pytest.approx(expected, abs=1e-12)
    assert info["applied_acceleration_mps2"] == pytest.approx(expected, abs=1e-12)


def test_continuous_action_is_bounded_by_the_realistic_limits():
    config = {"action": {"type": "ContinuousAction", "acceleration_range": [-8.0, 8.0]}, "traffic_flow_vph": 0.0,
              "ego_category": "V3", "ego_load_kg": 20000.0, "grade_pct": 4.0}
    env = gym.make(ENV_ID, config=config)
    env.reset(seed=0)
    info = env.step(FULL)[-1]
    assert info["command_acceleration_mps2"] == 8.0 and info["accel_at_bound"]
    assert info["applied_acceleration_mps2"] == pytest.approx(info["a_max_mps2"], abs=1e-12)
    assert info["a_max_mps2"] < 2.0


ACTION_CASES = [{"action": {"type": "ContinuousAction"}}, {"action": {"type": "DiscreteAction"}},
                {"action": {"type": "DiscreteMetaAction"}}]


@pytest.mark.parametrize("config", ACTION_CASES, ids=["continuous", "discrete", "meta"])
def test_fuzzed_highway_env_action_steps_or_refuses_in_one_line(config):
    env = gym.make(ENV_ID, config=config)
    env.reset(seed=0)

    @given(good=valid_actions(env.action_space), bad=invalid_actions(env.action_space))
    def check(good, bad):
        _check_actions(env, good, bad)

    check()


# ---------------------------------------------------------------- the vector env
def test_the_vector_env_gives_the_single_envs_kinematics_observations():
    config = {"observation": _intersection_config("observation"), "action": _intersection_config("action"),
              "traffic_flow_vph": 700.0, "duration_s": 4.0}
    n = 3
    vec = DepartureVectorEnv(n, config)
    singles = [gym.make(ENV_ID, config=config) for _ in range(n)]
    assert vec.single_observation_space == singles[0].observation_space == gym.make("intersection-v2").observation_space
    assert vec.single_action_space == gym.spaces.Discrete(3)
    obs, _ = vec.reset(seed=10)
    np.testing.assert_array_equal(obs, np.stack([env.reset(seed=10 + i)[0] for i, env in enumerate(singles)]))
    rng = np.random.default_rng(0)
    endings = 0
    for _ in range(20):
        actions = rng.integers(3, size=n)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(int(actions[i]))
            assert r == rewards[i] and (te, tr) == (terminated[i], truncated[i])
            if te or tr:
                endings += 1
                np.testing.assert_array_equal(infos["final_obs"][i], o)
                o = env.reset()[0]  # the next seed of its stream, as the vector env's auto-reset
            np.testing.assert_array_equal(obs[i], o)
    assert endings >= n  # every sub-env ran into its 4 s truncation at least once


def test_the_vector_env_refuses_to_change_its_spaces():
    vec = DepartureVectorEnv(2, {"observation": {"type": "Kinematics"}})
    with pytest.raises(ConfigError) as err:
        vec.set_conditions(observation={"type": "DepartureObservation"})
    assert err.value.field == "observation"
    with pytest.raises(ConfigError) as err:
        vec.set_conditions(indices=[1], action={"type": "DiscreteMetaAction"})
    assert err.value.field == "action"
    vec = DepartureVectorEnv(2)
    vec.get_attr("config", indices=[1])[0]["ego_category"] = "V2"  # a copy: no effect
    vec.set_conditions(indices=[1], ego_category="V3")  # the setter
    _, infos = vec.reset(seed=0)
    assert list(infos["ego_category"]) == ["V1", "V3"]


# ---------------------------------------------------------------- rendering
def _pixels(img: np.ndarray, colour: tuple[int, ...]) -> int:
    return int(np.all(img == np.array(colour, dtype=img.dtype), axis=2).sum())


def test_rgb_array_shows_the_whole_major_road_with_colours_by_category():
    env = gym.make(ENV_ID, render_mode="rgb_array", config={"traffic_mix": {"V3": 1.0}, "traffic_flow_vph": 900.0,
                                                             "queue_length": 1})
    env.reset(seed=0)
    env.step(FULL)
    img: Any = env.render()
    assert img.shape == (int((Y_RANGE_M[1] - Y_RANGE_M[0]) * PX_PER_M), int((X_RANGE_M[1] - X_RANGE_M[0]) * PX_PER_M),
                         3) == (210, 1050, 3)
    assert X_RANGE_M == (-150.0, 150.0)  # the whole simulated major road: 10.8 s of approach at 13.9 m/s
    legend = SWATCH_PX**2
    assert _pixels(img, CATEGORY_COLOURS["V3"]) > legend + 100 and _pixels(img, EGO_COLOUR) > legend + 20
    assert _pixels(img, CATEGORY_COLOURS["V1"]) == legend  # no V1 on the road: its legend swatch only
    assert _pixels(img, QUEUE_COLOUR) > legend + 20
    far = [(lane, i) for lane in env.unwrapped.lanes for i in range(lane.n)  # type: ignore[attr-defined]
           if 100.0 < abs(lane.box(i)[0]) < 145.0]
    assert far, "no priority vehicle 100-145 m out in this scene"
    for lane, i in far:  # drawn well before the junction
        x, y = lane.box(i)[:2]
        assert tuple(img[int((Y_RANGE_M[1] - y) * PX_PER_M), int((x - X_RANGE_M[0]) * PX_PER_M)]) == \
            CATEGORY_COLOURS["V3"]
    assert env.unwrapped.metadata["render_fps"] == 2  # type: ignore[attr-defined]


def test_human_render_mode_runs_headless():
    import pygame

    assert os.environ.get("SDL_VIDEODRIVER") == "dummy"  # tests/conftest.py
    env = gym.make(ENV_ID, render_mode="human")
    env.reset(seed=0)
    env.step(FULL)
    assert env.render() is None
    viewer: Any = env.unwrapped._viewer  # type: ignore[attr-defined]
    assert viewer is not None and pygame.display.get_surface().get_size() == (1050, 210)
    shown = pygame.surfarray.array3d(pygame.display.get_surface()).swapaxes(0, 1)
    assert _pixels(shown, EGO_COLOUR) > SWATCH_PX**2
    env.close()
    assert env.unwrapped._viewer is None  # type: ignore[attr-defined]
    from envs.departure import IntersectionDepartureEnv

    with pytest.raises(ConfigError, match="render_mode"):
        IntersectionDepartureEnv(render_mode="ansi")


def test_record_video_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"
    env = RecordVideo(gym.make(ENV_ID, render_mode="rgb_array", config={"duration_s": 3.0, "policy_frequency": 5}),
                      str(folder), episode_trigger=lambda episode: True, disable_logger=True)
    assert env.frames_per_sec == 5  # the env's policy frequency
    _episode(env, lambda obs, info: FULL, seed=0)
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_the_default_config_has_the_type_keys_of_the_highway_env_version():
    from envs.highway_departure.config import HIGHWAY_DEFAULTS

    assert DEFAULT_CONFIG["observation"] == HIGHWAY_DEFAULTS["observation"] == {"type": "DepartureObservation"}
    assert DEFAULT_CONFIG["action"] == HIGHWAY_DEFAULTS["action"] == {"type": "DepartureAction"}
