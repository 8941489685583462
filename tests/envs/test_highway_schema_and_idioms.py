"""The highway-env family: one config schema with the departure env, unknown keys refused with a suggestion,
``set_conditions`` in every env, highway-env's idioms (``configure``, ``config.update``, ``reset(options=...)``)
taking effect at the next reset, and rendering (rgb_array under the dummy video driver, human mode, colours by
category, ``RecordVideo``)."""

from __future__ import annotations

import copy
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from highway_env.envs.highway_env import HighwayEnvFast
from highway_env.envs.intersection_env import ConnectedLaneIntersectionEnv
from hypothesis import given
from test_fuzz_config import configs as fuzz_configs

import envs
from dynamics.errors import ConfigError
from envs.bounded_vehicle import CATEGORY_COLOURS, EGO_COLOUR
from envs.checks import known_keys, nearest_key, unknown_key_error
from envs.departure.config import DEFAULT_CONFIG as DEPARTURE_CONFIG
from envs.highway import MaxAccelHighwayFastEnv
from envs.highway_render import SWATCH_PX
from envs.intersection import MaxAccelIntersectionEnv
from envs.limits_env import MAXACCEL_KEYS

INTERSECTION, HIGHWAY = "maxaccel/Intersection-v0", "maxaccel/HighwayFast-v0"
HIGHWAY_FAMILY = (INTERSECTION, HIGHWAY)
#: the concepts every maxaccel env has, under the same key names and value forms
SHARED_KEYS = ("acceleration_limits", "traffic_acceleration_limits", "acceleration_model", "limits_files",
               "categories", "ego_category", "ego_load_kg", "grade_pct", "surface_mu", "traffic_mix")


def _one_line(err: ConfigError) -> str:
    text = str(err)
    assert "\n" not in text and text == f"{err.field}: {err.problem}"
    return text


# ---------------------------------------------------------------- one schema
@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_the_departure_keys_give_what_they_say(env_id):
    env = gym.make(env_id, config={"ego_category": "V3", "ego_load_kg": 24925, "grade_pct": 6})
    _, info = env.reset(seed=0)
    assert (info["ego_category"], info["ego_load_kg"], info["grade_pct"]) == ("V3", 24925.0, 6.0)
    ego = env.unwrapped.vehicle
    assert ego.bound.category.name == "V3" and ego.bound.load_kg == 24925.0
    _, _, _, _, info = env.step(env.action_space.sample())
    assert (info["ego_category"], info["ego_load_kg"], info["grade_pct"]) == ("V3", 24925.0, 6.0)


def test_the_shared_keys_are_keys_of_every_env():
    for config in (MaxAccelIntersectionEnv.default_config(), MaxAccelHighwayFastEnv.default_config(),
                   DEPARTURE_CONFIG):
        assert set(SHARED_KEYS) <= set(config)


@pytest.mark.parametrize("env_id", envs.ENV_IDS)
def test_every_value_form_of_the_shared_keys_is_accepted_by_every_env(env_id):
    config = {"ego_category": {"V1": 0.5, "V3": 0.5}, "ego_load_kg": "random", "grade_pct": [-2.0, 3.0],
              "traffic_mix": {"V1": 0.8, "V3": {"share": 0.2, "load_kg": [0.0, 20000.0]}}, "surface_mu": 0.8,
              "acceleration_limits": "realistic", "traffic_acceleration_limits": "same",
              "acceleration_model": "envelope", "limits_files": {}}
    env = gym.make(env_id, config=config)
    names, loads = set(), []
    for seed in range(6):
        _, info = env.reset(seed=seed)
        names.add(info["ego_category"])
        loads.append((info["ego_category"], info["ego_load_kg"]))
        assert -2.0 <= info["grade_pct"] <= 3.0 or env_id == INTERSECTION  # a plane: turns and far lanes vary
    assert names <= {"V1", "V3"} and len(names) == 2
    assert all(0.0 <= load <= (440.0 if cat == "V1" else 24925.0) for cat, load in loads)


@pytest.mark.parametrize("env_cls,base,own", [
    (MaxAccelIntersectionEnv, ConnectedLaneIntersectionEnv, set()),
    (MaxAccelHighwayFastEnv, HighwayEnvFast, {"ego_initial_speed_mps"}),
])
def test_the_valid_keys_are_highway_envs_and_ours(env_cls, base, own):
    assert set(env_cls.default_config()) == set(base.default_config()) | set(MAXACCEL_KEYS) | own


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
@pytest.mark.parametrize("key,value,text", [
    ("acceleration_limit", "stock", "acceleration_limit: unknown key; did you mean acceleration_limits?"),
    ("ego_categroy", "V3", "ego_categroy: unknown key; did you mean ego_category?"),
    ("grade", {"grade_pct": 4.0}, "grade: replaced by grade_pct (a number or [low, high])"),
    ("ego", {"category": "V3", "load_kg": 100.0}, "ego: replaced by ego_category and ego_load_kg"),
    ("duration_s", 30.0, "duration_s: unknown key; did you mean duration?"),  # the departure env's key
    ("observation", {"type": "Kinematics", "vehicle_count": 5},
     "observation.vehicle_count: unknown key; did you mean vehicles_count?"),
    ("traffic_mix", {"V1": {"shares": 1.0}}, "traffic_mix.V1.shares: unknown key; did you mean share?"),
])
def test_an_unknown_or_replaced_key_is_refused_in_one_line_naming_the_nearest_key(env_id, key, value, text):
    with pytest.raises(ConfigError) as err:
        gym.make(env_id, config={key: value})
    assert _one_line(err.value).startswith(text)


def test_the_suggestion_helpers():
    keys = ("acceleration_limits", "traffic_acceleration_limits", "grade_pct")
    assert nearest_key("acceleration_limit", keys) == "acceleration_limits"
    assert nearest_key("zzz", keys) is None and nearest_key(3, keys) is None
    assert str(unknown_key_error("", "grade_cpt", keys)) == "grade_cpt: unknown key; did you mean grade_pct?"
    assert str(unknown_key_error("reward", "zzz", keys)).startswith("reward.zzz: unknown key; known: [")
    assert known_keys("x", {"grade_pct": 1}, keys) == {"grade_pct": 1}
    with pytest.raises(ConfigError) as err:
        known_keys("", [], keys)
    assert err.value.field == "config"


# ---------------------------------------------------------------- the setter of every env
@pytest.mark.parametrize("env_id", envs.ENV_IDS)
def test_set_conditions_through_env_method_in_every_env(env_id):
    from stable_baselines3.common.vec_env import DummyVecEnv

    vec = DummyVecEnv([lambda: gym.make(f"envs:{env_id}")] * 2)
    vec.reset()
    vec.env_method("set_conditions", acceleration_limits="stock", indices=[1])
    vec.env_method("set_conditions", ego_category="V2", ego_load_kg=100.0, grade_pct=2.0, indices=[0])
    assert vec.get_attr("acceleration_limits") == ["realistic", "stock"]  # the next episode's
    vec.reset()
    infos = [env.unwrapped._info(None) if env_id in HIGHWAY_FAMILY else None for env in vec.envs]
    if infos[0] is not None:
        assert (infos[0]["ego_category"], infos[0]["ego_load_kg"], infos[0]["grade_pct"]) == ("V2", 100.0, 2.0)
        assert infos[1]["acceleration_limits"] == "stock"
    with pytest.raises(ConfigError) as err:
        vec.env_method("set_conditions", acceleration_limit="stock", indices=[0])
    assert err.value.field == "acceleration_limit"
    vec.close()


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_set_conditions_refuses_the_space_keys_and_leaves_the_config(env_id):
    env = gym.make(env_id).unwrapped
    before = copy.deepcopy(env.config)
    for key, value in (("observation", {"type": "Kinematics"}), ("action", {"type": "ContinuousAction"})):
        with pytest.raises(ConfigError) as err:
            env.set_conditions(**{key: value})
        assert err.value.field == key and "space" in err.value.problem
    with pytest.raises(ConfigError):
        env.set_conditions(grade_pct=2.0, ego_load_kg=10**6)
    assert env.config == before
    assert not hasattr(env, "set_limits")


# ---------------------------------------------------------------- highway-env's idioms
def _episode_info(env: gym.Env, seed: int) -> dict:
    _, info = env.reset(seed=seed)
    return info


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
@pytest.mark.parametrize("idiom", ["configure", "config.update", "reset options"])
def test_highway_env_idioms_take_effect_at_the_next_reset(env_id, idiom):
    env = gym.make(env_id)
    env.reset(seed=0)
    change = {"ego_category": "V3", "ego_load_kg": 12000.0, "grade_pct": 3.0, "duration": 7}
    inner = env.unwrapped
    if idiom == "configure":
        inner.configure(change)
    elif idiom == "config.update":
        inner.config.update(change)
    if idiom == "reset options":
        _, info = env.reset(seed=1, options={"config": change})
    else:
        assert env.step(env.action_space.sample())[-1]["ego_category"] == "V1"  # the running episode's
        _, info = env.reset(seed=1)
    assert (info["ego_category"], info["ego_load_kg"], info["grade_pct"]) == ("V3", 12000.0, 3.0)
    assert inner.config["duration"] == 7 and inner.vehicle.bound.load_kg == 12000.0


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
@pytest.mark.parametrize("change,field", [
    ({"ego_load_kg": 10**6}, "ego_load_kg"),
    ({"acceleration_limit": "stock"}, "acceleration_limit"),
    ({"grade": {"grade_pct": 2.0}}, "grade"),
    ({"simulation_frequency": "15"}, "simulation_frequency"),
    ({"other_vehicles_type": "os.system"}, "other_vehicles_type"),
])
def test_a_bad_config_update_is_refused_at_the_next_reset_in_one_line(env_id, change, field):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.unwrapped.config.update(change)
    with pytest.raises(ConfigError) as err:
        env.reset(seed=0)
    assert type(err.value) is ConfigError and err.value.field == field
    _one_line(err.value)
    with pytest.raises(ConfigError):
        env.unwrapped.configure(change)  # the same error at once


def test_config_update_maps_highway_envs_traffic_class_to_ours():
    env = gym.make(INTERSECTION)
    env.unwrapped.config.update({"other_vehicles_type": "highway_env.vehicle.behavior.LinearVehicle"})
    env.reset(seed=0)
    assert env.unwrapped.config["other_vehicles_type"] == "envs.intersection.IntersectionLinearVehicle"


def test_a_configure_during_an_episode_leaves_the_episode_alone():
    env = gym.make(INTERSECTION)
    env.reset(seed=0)
    env.unwrapped.configure({"acceleration_limits": "stock", "traffic_acceleration_limits": "stock"})
    info = env.step(1)[-1]
    assert info["acceleration_limits"] == "realistic" and env.unwrapped.acceleration_limits == "stock"
    assert env.reset(seed=0)[1]["acceleration_limits"] == "stock"


@pytest.mark.parametrize("plain_id,our_id", [("intersection-v2", INTERSECTION), ("highway-fast-v0", HIGHWAY)])
def test_stock_through_config_update_reproduces_highway_env_step_for_step(plain_id, our_id):
    def rollout(env_id, update):
        env = gym.make(env_id)
        env.unwrapped.config.update(update)
        obs, _ = env.reset(seed=3)
        trace = [obs]
        for k in range(12):
            obs, reward, term, trunc, _ = env.step(k % env.action_space.n)
            trace.append((obs, reward, term, trunc))
            if term or trunc:
                trace.append(env.reset()[0])
        return trace

    plain, ours = rollout(plain_id, {}), rollout(our_id, {"acceleration_limits": "stock"})
    for a, b in zip(plain, ours, strict=True):
        if isinstance(a, tuple):
            assert np.array_equal(a[0], b[0]) and a[1:] == b[1:]
        else:
            assert np.array_equal(a, b)


# ---------------------------------------------------------------- rendering
def _pixels(img: np.ndarray, colour: tuple[int, int, int]) -> int:
    return int(np.all(img == np.array(colour, dtype=img.dtype), axis=2).sum())


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_rgb_array_draws_under_the_dummy_video_driver_with_category_colours(env_id):
    import os

    assert os.environ.get("SDL_VIDEODRIVER") == "dummy"  # tests/conftest.py
    env = gym.make(env_id, render_mode="rgb_array", config={"traffic_mix": {"V3": 1.0}})
    env.reset(seed=0)
    env.step(env.action_space.sample())
    img = env.render()
    width, height = env.unwrapped.config["screen_width"], env.unwrapped.config["screen_height"]
    assert img.shape == (height, width, 3) and img.mean() > 20  # highway-env's viewer alone draws black
    legend = SWATCH_PX**2  # one swatch per colour in the legend
    assert _pixels(img, CATEGORY_COLOURS["V3"]) > legend + 50 and _pixels(img, EGO_COLOUR) > legend + 10
    assert _pixels(img, CATEGORY_COLOURS["V1"]) == legend  # no V1 on the road
    env.close()


def test_stock_traffic_keeps_highway_envs_colours():
    env = gym.make(HIGHWAY, render_mode="rgb_array", config={"acceleration_limits": "stock"})
    env.reset(seed=0)
    img = env.render()
    assert all(_pixels(img, c) == 0 for c in (CATEGORY_COLOURS["V2"], CATEGORY_COLOURS["V3"]))
    assert _pixels(img, (100, 200, 255)) > 10  # highway-env's IDM blue (VehicleGraphics.BLUE)


def test_the_intersection_view_is_fixed_on_the_junction_and_shows_the_approaches():
    env = gym.make(INTERSECTION, render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    viewer = env.unwrapped.viewer
    assert np.array_equal(viewer.window_position(), [0.0, 0.0])
    half_view_m = env.unwrapped.config["screen_width"] / env.unwrapped.config["scaling"] / 2
    assert half_view_m >= 75.0
    ego = env.unwrapped.vehicle
    assert np.all(np.abs(ego.position) < half_view_m)


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_human_render_mode_runs_headless(env_id):
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.render() is None and env.unwrapped.viewer is not None and not env.unwrapped.viewer.offscreen
    env.close()


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_record_video_writes_a_file(env_id, tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"
    env = RecordVideo(gym.make(env_id, render_mode="rgb_array", config={"duration": 3}), str(folder),
                      episode_trigger=lambda episode: True, disable_logger=True)
    env.unwrapped.set_record_video_wrapper(env)  # highway-env's hook: the frames between policy steps too
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        done = term or trunc
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


# ---------------------------------------------------------------- config.update is checked like the config
def _outcome(make: Any) -> str | None:
    """None if ``make()`` builds and resets an env, else the field of its one ConfigError."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            make()
    except ConfigError as err:
        assert type(err) is ConfigError and "\n" not in str(err)
        return err.field
    return None


def _updated_and_reset(env_id: str, config: dict[Any, Any]) -> None:
    env = gym.make(env_id)
    env.unwrapped.config.update(config)
    env.reset(seed=0)


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_a_fuzzed_config_update_is_accepted_or_refused_as_the_same_config_given_to_make(env_id, limits_files):
    """The fuzz configs of test_fuzz_config.py (with the synthetic coefficient files): ``config.update`` then
    ``reset`` builds exactly when ``gym.make(config=...)`` does, and refuses with a ConfigError naming the
    same key otherwise."""

    @given(config=fuzz_configs(env_id, {"paths": list(limits_files.values())}))
    def check(config):
        made = _outcome(lambda: gym.make(env_id, config=config).reset(seed=0))
        assert _outcome(lambda: _updated_and_reset(env_id, config)) == made

    check()
