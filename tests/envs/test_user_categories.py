"""Config ``categories``: a vehicle of your own as ego and in traffic, in every maxaccel env, with one schema.

The coefficient file here is derived from the packaged V2 files, filed under a user category (fast); the
end-to-end run from a spec sheet through ``maxaccel limits`` is tests/agents/test_user_vehicle_e2e.py.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from user_vehicle_checks import (
    ENV_IDS,
    HIGHWAY_FAMILY,
    ONE_FRAME,
    assert_pairs_equal,
    bound_pairs,
    derived_limits_file,
)

import envs  # noqa: F401
from dynamics.errors import ConfigError
from dynamics.limits import MODELS, load_model_limits
from envs.bounded_vehicle import CATEGORY_COLOURS
from envs.categories import CATEGORIES, SHIPPED_FLEET, parse_ego_choice, parse_traffic_mix
from envs.departure.observation import observation_names
from envs.user_categories import parse_categories

DEPARTURE = "maxaccel/IntersectionDeparture-v0"


@pytest.fixture(scope="module")
def car_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return derived_limits_file(tmp_path_factory.mktemp("user_category") / "my_car_limits.json")


def spec(path: Path, **extra: Any) -> dict[str, Any]:
    """The keys of user category MYCAR: a V2-like car of 4.2 m x 1.8 m, payload 390 kg, on base V2."""
    return {"limits_file": str(path), "length_m": 4.2, "width_m": 1.8, "payload_kg": 390.0, "base_category": "V2",
            "traffic_load_kg": [0.0, 390.0], **extra}


def config(path: Path, env_id: str, **extra: Any) -> dict[str, Any]:
    """MYCAR as the ego (300 kg) and 80 % of the traffic on a +4 % grade and μ 0.6, one frame per policy step."""
    return {"categories": {"MYCAR": spec(path)}, "ego_category": "MYCAR", "ego_load_kg": 300.0,
            "traffic_mix": {"V1": 0.2, "MYCAR": 0.8}, "grade_pct": 4.0, "surface_mu": 0.6, **ONE_FRAME[env_id],
            **extra}


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_bound_of_a_user_vehicle_is_its_own_file_as_ego_and_in_traffic(car_file, env_id, model):
    """In every env and under every model the file carries: the bound the env applies to the user vehicle, ego and
    traffic, equals dynamics.limits' evaluation of the file at the same speed, grade, load and μ."""
    env = gym.make(env_id, config=config(car_file, env_id, acceleration_model=model))
    _, info = env.reset(seed=3)
    assert info["ego_category"] == "MYCAR"
    limits = load_model_limits(car_file, model)
    ego, traffic = bound_pairs(env, env_id, "MYCAR", limits, 0.6, steps=12)
    assert_pairs_equal(ego, "ego")
    assert_pairs_equal(traffic, "traffic")
    assert max(e for _, e in ego) > 0.5  # a real speed-up bound, not a capped 0
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_without_categories_nothing_changes(car_file, env_id):
    """``categories: {}`` is the default: the same episode for the same seed."""
    runs = []
    for extra in ({}, {"categories": {}}):
        env = gym.make(env_id, config=extra)
        obs, _ = env.reset(seed=1)
        env.action_space.seed(1)
        steps = [obs]
        for _ in range(3):
            steps.append(env.step(env.action_space.sample())[0])
        runs.append(np.asarray(steps))
        env.close()
    np.testing.assert_array_equal(runs[0], runs[1])


# ---------------------------------------------------------------- one schema, one-line errors
def _bad_cases(path: Path, tmp: Path) -> list[tuple[dict[str, Any], str]]:
    envelope_only = derived_limits_file(tmp / "envelope_only.json", models=False)
    other = derived_limits_file(tmp / "other_limits.json", name="OTHER", vehicle="other_car")
    return [
        ({"categories": {"MYCAR": {**spec(path), "lenght_m": 4.0}}},
         "categories.MYCAR.lenght_m: unknown key; did you mean length_m?"),
        ({"categories": {"MYCAR": {k: v for k, v in spec(path).items() if k != "limits_file"}}},
         "categories.MYCAR.limits_file: missing (MYCAR needs limits_file, length_m, width_m, payload_kg, "
         "base_category)"),
        ({"categories": {"MYCAR": spec(tmp / "nowhere.json")}},
         "categories.MYCAR.limits_file: no such coefficient file: "),
        ({"categories": {"V3": spec(path)}}, "categories.V3: 'V3' is a shipped category (V1, V2, V3, V3-loaded, "
                                             "V3-unloaded)"),
        ({"categories": {"v3-loaded": spec(path)}}, "categories.v3-loaded: 'v3-loaded' is a shipped category"),
        ({"categories": {"Preset": spec(path)}}, "categories.Preset: 'Preset' is reserved"),
        ({"categories": {"my car": spec(path)}}, "categories.my car: a category name must be 1-32 letters"),
        ({"categories": {"MYCAR": spec(path, length_m=25.0)}},
         "categories.MYCAR.length_m: 25 is outside [1.5, 16.5] m"),
        ({"categories": {"MYCAR": spec(path, width_m=3.0)}}, "categories.MYCAR.width_m: 3 is outside [1, 2.6] m"),
        ({"categories": {"MYCAR": spec(path, payload_kg=0)}}, "categories.MYCAR.payload_kg: 0 is outside"),
        ({"categories": {"MYCAR": spec(path, payload_kg=500.0, traffic_load_kg=0)}},
         "categories.MYCAR.payload_kg: 500 kg is above the top of the load domain of"),
        ({"categories": {"MYCAR": spec(path, base_category="V4")}},
         "categories.MYCAR.base_category: 'V4' is not one of ['V1', 'V2', 'V3']"),
        ({"categories": {"MYCAR": spec(path, brake_decel_mps2=12.0)}},
         "categories.MYCAR.brake_decel_mps2: 12 is outside [1, 8] m/s²"),
        ({"categories": {"MYCAR": spec(path, traffic_load_kg=[0, 1000])}},
         "categories.MYCAR.traffic_load_kg: 1000 kg is above the MYCAR limit of 390 kg"),
        ({"categories": {"MYCAR": spec(path, vehicle="my_van")}},
         "categories.MYCAR.vehicle: " + str(path) + " was fitted for vehicle 'my_car', not 'my_van'"),
        ({"categories": {"MYCAR": spec(other)}},
         f"categories.MYCAR.limits_file: {other} is a coefficient file of category 'OTHER', not MYCAR"),
        ({"categories": {"MYCAR": spec(envelope_only)}, "acceleration_model": "eq3"},
         "categories.MYCAR.limits_file: " + str(envelope_only) + ": carries no eq3 limits"),
        ({"categories": [spec(path)]}, "categories: must be a mapping of category name"),
        ({"categories": {"MYCAR": 3}}, "categories.MYCAR: must be a mapping with limits_file"),
        ({"categories": {"MYCAR": spec(path)}, "ego_category": "MYCARR"},
         "ego_category: unknown vehicle category 'MYCARR'; did you mean MYCAR? defined: ['V1', 'V2', 'V3', 'MYCAR']"),
        ({"traffic_mix": {"V1": 0.5, "MYCAR": 0.5}},
         "traffic_mix.MYCAR: unknown vehicle category 'MYCAR'; defined: ['V1', 'V2', 'V3'] (a vehicle of your "
         "own: config 'categories')"),
    ]


#: the two config paths (the highway-env family's mixin, the departure envs' settings); HighwayFast-v0 and
#: HighwayDeparture-v0 parse with the same code, checked on a few cases below
CONFIG_PATHS = ("maxaccel/Intersection-v0", DEPARTURE)


def _refusal(env_id: str, bad: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as err:
        gym.make(env_id, config=bad).reset(seed=0)
    text = str(err.value)
    assert "\n" not in text
    return text


def test_every_bad_user_category_is_one_line_naming_the_field(car_file, tmp_path):
    for bad, message in _bad_cases(car_file, tmp_path):
        for env_id in CONFIG_PATHS:
            text = _refusal(env_id, bad)
            assert text.startswith(message), (env_id, text, message)


def test_a_bad_user_category_is_the_same_line_in_every_env(car_file, tmp_path):
    cases = _bad_cases(car_file, tmp_path)
    for bad, message in (cases[0], cases[10], cases[-1]):
        assert {_refusal(env_id, bad) for env_id in ENV_IDS} == {_refusal(DEPARTURE, bad)}
        assert _refusal(DEPARTURE, bad).startswith(message)


def test_a_user_category_is_one_set_conditions_away(car_file):
    """Switching ``categories`` in and out between episodes (the registry is made again)."""
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        env.reset(seed=0)
        env.unwrapped.set_conditions(categories={"MYCAR": spec(car_file)}, ego_category="MYCAR")
        assert env.reset(seed=0)[1]["ego_category"] == "MYCAR"
        with pytest.raises(ConfigError, match="^ego_category: unknown vehicle category 'MYCAR'"):
            env.unwrapped.set_conditions(categories={})
        env.unwrapped.set_conditions(categories={}, ego_category="V3", ego_load_kg=0.0)
        assert env.reset(seed=0)[1]["ego_category"] == "V3"
        env.close()


# ---------------------------------------------------------------- what the base category gives
def test_a_user_category_drives_observes_and_renders_as_its_base(car_file):
    fleet = parse_categories({"MYCAR": spec(car_file, brake_decel_mps2=7.0)})
    cat = fleet.categories["MYCAR"]
    assert (cat.base, cat.base_name, cat.idm, cat.brake_decel_mps2) == ("V2", "V2", CATEGORIES["V2"].idm, 7.0)
    assert (cat.length_m, cat.width_m, cat.max_load_kg, cat.limits_key) == (4.2, 1.8, 390.0, "MYCAR")
    assert list(fleet.categories) == ["V1", "V2", "V3", "MYCAR"] and fleet.user == ("MYCAR",)
    # the departure observation: the space of V1-V3, the one-hot of the base, the load over the payload
    env = gym.make(DEPARTURE, config={**config(car_file, DEPARTURE), "ego_load_kg": 195.0})
    assert env.observation_space == gym.make(DEPARTURE).observation_space
    obs, _ = env.reset(seed=0)
    names = observation_names("onboard", 3)
    one_hot = [obs[names.index(f"category.{k}")] for k in range(3)]
    assert one_hot == [0.0, 1.0, 0.0] and obs[names.index("load")] == pytest.approx(0.5)
    # the departure task on highway-env: the same observation
    twin = gym.make("maxaccel/HighwayDeparture-v0", config={**config(car_file, DEPARTURE), "ego_load_kg": 195.0})
    twin_obs, _ = twin.reset(seed=0)
    assert [twin_obs[names.index(f"category.{k}")] for k in range(3)] == one_hot
    assert twin_obs[names.index("load")] == pytest.approx(0.5)
    # highway-env family: traffic of the category in its base's colour, IDM parameters of its base
    env = gym.make("maxaccel/HighwayFast-v0", config=config(car_file, "maxaccel/HighwayFast-v0"))
    env.reset(seed=0)
    mine = [v for v in env.unwrapped.road.vehicles[1:] if v.bound is not None and v.bound.category.name == "MYCAR"]
    assert mine and all(v.color == CATEGORY_COLOURS["V2"] and v.LENGTH == 4.2 for v in mine)
    assert all(v.TIME_WANTED == CATEGORIES["V2"].idm.time_headway_s for v in mine)


def test_a_batch_gives_each_sub_env_its_own_categories_and_the_same_episodes(car_file, tmp_path):
    """Sub-envs of one vector env with different user categories: each its own, rows added to the batch's
    category table, and each episode the same as in a single env of its config."""
    other = derived_limits_file(tmp_path / "other.json", name="TRUCKISH", vehicle="truckish")
    cfg = config(car_file, DEPARTURE)
    truckish = {"categories": {"TRUCKISH": {**spec(other), "length_m": 12.0, "width_m": 2.5, "base_category": "V3",
                                            "payload_kg": 390.0}},
                "ego_category": "TRUCKISH", "traffic_mix": {"V1": 0.5, "TRUCKISH": 0.5}}
    vec = gym.make_vec(DEPARTURE, num_envs=2, config=cfg)
    vec.unwrapped.set_conditions(0, **truckish)
    obs, info = vec.reset(seed=[5, 6])
    assert list(info["ego_category"]) == ["TRUCKISH", "MYCAR"]
    single = gym.make(DEPARTURE, config=cfg)
    ref, _ = single.reset(seed=6)
    np.testing.assert_array_equal(obs[1], ref)
    action = np.ones((2, 1), dtype=np.float32)
    for _ in range(15):
        obs, _, _, _, info = vec.step(action)
        ref, *_ = single.step(action[1])
        np.testing.assert_array_equal(obs[1], ref)
    names = [c.name for c in vec.unwrapped._core.state.categories]
    assert names[:3] == ["V1", "V2", "V3"] and set(names[3:]) == {"MYCAR", "TRUCKISH"}
    vec.close()


# ---------------------------------------------------------------- the shared parsers
def test_the_parsers_take_the_fleet(car_file):
    fleet = parse_categories({"MYCAR": spec(car_file)})
    mix = parse_traffic_mix({"V1": 1.0, "MYCAR": 3.0}, fleet)
    assert mix.names == ("V1", "MYCAR") and mix.probabilities == (0.25, 0.75)
    assert mix.categories == (CATEGORIES["V1"], fleet.categories["MYCAR"])
    assert (mix.loads[1].low_kg, mix.loads[1].high_kg) == (0.0, 390.0)  # its traffic_load_kg
    ego = parse_ego_choice("MYCAR", "random", lambda cat: 200.0, fleet)
    assert ego.categories == (fleet.categories["MYCAR"],) and ego.loads[0].high_kg == 200.0
    rng = np.random.default_rng(0)
    assert {mix.sample(rng)[0].name for _ in range(50)} == {"V1", "MYCAR"}
    assert parse_categories({}) is SHIPPED_FLEET and parse_categories(None) is SHIPPED_FLEET


@pytest.mark.parametrize("env_id", HIGHWAY_FAMILY)
def test_the_departure_envs_and_the_highway_family_parse_the_same_mix(car_file, env_id):
    from envs.departure.conditions import Conditions

    spec_mix = {"V1": 0.2, "MYCAR": {"share": 0.8, "load_kg": 100.0}}
    departure = Conditions({"categories": {"MYCAR": spec(car_file)}, "traffic_mix": spec_mix}).settings.mix
    env = gym.make(env_id, config={"categories": {"MYCAR": spec(car_file)}, "traffic_mix": spec_mix})
    env.reset(seed=0)
    assert env.unwrapped._mx.mix == departure


def test_user_categories_on_v3_drive_at_the_truck_speed_factor(car_file):
    """Priority traffic of a category built on V3 is drawn as V3's: desired speeds x the truck factor, in both
    departure envs' arrival draws."""
    from envs.departure.arrivals import PriorityArrivals, draw_arrival
    from envs.departure.state import R_CAT, R_V0, BatchState
    from envs.departure.traffic import TrafficParams, category_table

    fleet = parse_categories({"TRUCKISH": spec(car_file, base_category="V3", length_m=12.0, width_m=2.5),
                              "CARISH": spec(car_file)})
    params = TrafficParams()
    top = 13.89 * (1.0 + params.desired_speed_spread)
    for name, factor in (("TRUCKISH", params.truck_speed_factor), ("CARISH", 1.0)):
        mix = parse_traffic_mix({name: 1.0}, fleet)
        state = BatchState(1, category_table())
        arrivals = PriorityArrivals(np.random.default_rng(0), mix, 13.89, 900.0, params, 0.0, state, 0)
        arrivals.start()
        arrivals.draw_records(0, 200)
        v0 = state.rc_f[0, 0, :200, R_V0]
        assert top * factor * 0.97 < v0.max() <= top * factor
        assert {state.categories[int(c)].name for c in state.rc_i[0, 0, :200, R_CAT]} == {name}
        rng = np.random.default_rng(1)
        drawn = [draw_arrival(rng, None, mix, params, 13.89, 0.0).desired_speed_mps for _ in range(200)]
        assert top * factor * 0.97 < max(drawn) <= top * factor
