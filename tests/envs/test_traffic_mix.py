"""Traffic mix of categories and loads (also a preset of published traffic statistics by name, in every env);
Linear traffic through other_vehicles_type."""

from __future__ import annotations

from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from dynamics.errors import ConfigError
from envs.bounded_vehicle import BoundedLinearVehicle
from envs.categories import CATEGORIES, parse_traffic_mix

ENV_IDS = ("maxaccel/Intersection-v0", "maxaccel/HighwayFast-v0", "maxaccel/IntersectionDeparture-v0",
           "maxaccel/HighwayDeparture-v0")
HIGHWAY_FAMILY = ENV_IDS[:2]


def test_mix_sampling_follows_shares_and_load_ranges():
    mix = parse_traffic_mix(
        {"V1": {"share": 3, "load_kg": [0, 100]}, "V3": {"share": 1, "load_kg": [10000, 20000]}}
    )
    rng = np.random.default_rng(0)
    draws = [mix.sample(rng) for _ in range(4000)]
    counts = Counter(cat.name for cat, _ in draws)
    assert counts["V3"] / len(draws) == pytest.approx(0.25, abs=0.03)
    assert all(0 <= load <= 100 for cat, load in draws if cat.name == "V1")
    assert all(10000 <= load <= 20000 for cat, load in draws if cat.name == "V3")


def test_traffic_gets_category_size_idm_and_load(limits_files):
    env = gym.make(
        "maxaccel/HighwayFast-v0",
        config={
            "acceleration_model": "eq3", "limits_files": limits_files,
            "traffic_mix": {"V1": {"share": 1.0}, "V3": {"share": 1.0, "load_kg": [5000, 6000]}},
        },
    )
    env.reset(seed=2)
    traffic = [v for v in env.unwrapped.road.vehicles if v is not env.unwrapped.vehicle]
    names = {v.bound.category.name for v in traffic}
    assert names == {"V1", "V3"}
    for v in traffic:
        cat = CATEGORIES[v.bound.category.name]
        assert (v.LENGTH, v.WIDTH) == (cat.length_m, cat.width_m)
        assert v.TIME_WANTED == cat.idm.time_headway_s
        assert v.COMFORT_ACC_MAX == cat.idm.comfort_acc_mps2
        if cat.name == "V3":
            assert 5000 <= v.bound.load_kg <= 6000


def test_linear_traffic_is_mapped_to_bounded_class(limits_files):
    env = gym.make(
        "maxaccel/HighwayFast-v0",
        config={
            "acceleration_model": "eq3", "limits_files": limits_files,
            "other_vehicles_type": "highway_env.vehicle.behavior.LinearVehicle",
        },
    )
    env.reset(seed=0)
    env.step(1)
    traffic = [v for v in env.unwrapped.road.vehicles if v is not env.unwrapped.vehicle]
    assert traffic and all(isinstance(v, BoundedLinearVehicle) and v.bound is not None for v in traffic)
    for v in traffic:
        assert v.a_min_mps2 - 1e-9 <= v.applied_acceleration_mps2 <= v.a_max_mps2 + 1e-9


def test_truck_behind_car_keeps_bumper_gap_at_standstill(limits_files):
    """desired_gap uses s0 + half of both lengths (highway-env measures centre to centre)."""
    from highway_env.road.road import Road, RoadNetwork

    from dynamics.limits import load_limits
    from envs.accel_limits import ScalarAmax
    from envs.bounded_vehicle import BoundedIDMVehicle
    from envs.bounds import VehicleBound

    road = Road(network=RoadNetwork.straight_road_network(1), np_random=np.random.default_rng(0))
    lane = road.network.get_lane(("0", "1", 0))
    car = BoundedIDMVehicle(road, lane.position(100.0, 0), 0.0, 0.0)
    truck = BoundedIDMVehicle(road, lane.position(80.0, 0), 0.0, 0.0)
    for v, cat in ((car, "V1"), (truck, "V3")):
        v.set_bound(VehicleBound(CATEGORIES[cat], 0.0, ScalarAmax(load_limits(limits_files[cat]), 0.0), 1.0))
    gap = truck.desired_gap(truck, car)
    lengths = CATEGORIES["V3"].length_m + CATEGORIES["V1"].length_m
    assert gap == pytest.approx(CATEGORIES["V3"].idm.jam_gap_m + 0.5 * lengths)


# ---------------------------------------------------------------- presets of published traffic statistics
def _norway() -> dict[str, float]:
    from dynamics.traffic_mix import traffic_mix

    return traffic_mix("norway_all_roads")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_preset_with_categories_the_env_does_not_ship_is_refused_naming_them(env_id):
    """norway_all_roads gives vans (N1), rigid lorries (N3) and buses (M3) shares; with V1-V3 alone the env says so
    instead of dropping or renaming them."""
    shares = _norway()
    with pytest.raises(ConfigError) as err:
        gym.make(env_id, config={"traffic_mix": "norway_all_roads"}).reset(seed=0)
    text = str(err.value)
    assert "\n" not in text and text.startswith(
        f"traffic_mix: preset 'norway_all_roads' gives N1 {100 * shares['N1']:.1f} %, N3 {100 * shares['N3']:.1f} %, "
        f"M3 {100 * shares['M3']:.1f} % of its traffic to categories this env does not define (defined: V1, V2, V3)")
    assert "{'preset': 'norway_all_roads', 'as': {'N1': None, 'N3': None, 'M3': None}}" in text


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_preset_with_its_categories_said_what_they_count_as_is_the_preset_shares(env_id):
    shares = _norway()
    spec = {"preset": "norway_all_roads", "as": {"N1": "V2", "N3": "V3", "M3": None}}
    env = gym.make(env_id, config={"traffic_mix": spec})
    env.reset(seed=0)
    env.step(env.action_space.sample())
    mix = parse_traffic_mix(spec)
    expected = {"V1": shares["V1"], "V2": shares["V2"] + shares["N1"], "V3": shares["V3"] + shares["N3"]}
    total = sum(expected.values())
    assert mix.names == ("V1", "V2", "V3")
    np.testing.assert_allclose(mix.probabilities, [expected[n] / total for n in mix.names], rtol=1e-12)
    # bare shares: the default loads of each category
    assert [(d.low_kg, d.high_kg) for d in mix.loads] == [(0.0, 300.0), (0.0, 300.0), (0.0, 24000.0)]
    settings = env.unwrapped._mx.mix if env_id in HIGHWAY_FAMILY else env.unwrapped._settings.departure.mix \
        if env_id == "maxaccel/HighwayDeparture-v0" else env.unwrapped._settings.mix
    assert settings == mix


def test_a_preset_takes_user_categories_of_its_category_names(tmp_path):
    """User categories called N1, N3 and M3 carry the preset's shares as published (no share renormalized)."""
    from user_vehicle_checks import derived_limits_file

    from envs.user_categories import parse_categories

    sizes = {"N1": (6.8, 2.0, "V2"), "N3": (10.0, 2.55, "V3"), "M3": (12.0, 2.55, "V3")}
    cats = {name: {"limits_file": str(derived_limits_file(tmp_path / f"{name}.json", name=name, vehicle=name)),
                   "length_m": length, "width_m": width, "payload_kg": 390.0, "base_category": base}
            for name, (length, width, base) in sizes.items()}
    fleet = parse_categories(cats)
    shares = _norway()
    mix = parse_traffic_mix("norway_all_roads", fleet)
    assert mix.names == tuple(n for n in shares if shares[n] > 0)
    np.testing.assert_allclose(mix.probabilities, [shares[n] for n in mix.names], rtol=1e-12)
    partial = parse_categories({"N1": cats["N1"]})
    with pytest.raises(ConfigError, match=r"^traffic_mix: preset 'norway_all_roads' gives N3 3\.1 %, M3 1\.2 % of"):
        parse_traffic_mix("norway_all_roads", partial)
    env = gym.make("maxaccel/IntersectionDeparture-v0", config={"categories": cats, "traffic_mix": "norway_all_roads"})
    env.reset(seed=0)
    assert env.unwrapped._settings.mix == mix


@pytest.mark.parametrize(("spec", "message"), [
    ("urban", "traffic_mix: unknown traffic-mix preset 'urban'; presets: ['norway_all_roads']"),
    ("norway_all_road", "traffic_mix: unknown traffic-mix preset 'norway_all_road'; did you mean norway_all_roads?"),
    ({"preset": "urban"}, "traffic_mix.preset: unknown traffic-mix preset 'urban'"),
    ({"preset": "norway_all_roads", "ass": {}}, "traffic_mix.ass: unknown key; did you mean as?"),
    ({"preset": "norway_all_roads", "as": ["N1"]}, "traffic_mix.as: must be a mapping of preset category"),
    ({"preset": "norway_all_roads", "as": {"N2": None}}, "traffic_mix.as.N2: is not a category of the presets"),
    ({"preset": "norway_all_roads", "as": {"N1": "MYVAN", "N3": None, "M3": None}},
     "traffic_mix.as.N1: unknown vehicle category 'MYVAN'"),
    ({"preset": "norway_all_roads", "as": {"N1": None}},
     "traffic_mix.preset: preset 'norway_all_roads' gives N3 3.1 %, M3 1.2 %"),
    ({"preset": "norway_all_roads", "as": {"N1": None, "N3": None, "M3": None, "V1": None, "V2": None, "V3": None}},
     "traffic_mix.as: leaves out every category of preset 'norway_all_roads': no traffic to draw"),
    (7, "traffic_mix: must be a preset name or a non-empty mapping keyed by category"),
])
def test_a_bad_preset_is_one_line(spec, message):
    with pytest.raises(ConfigError) as err:
        parse_traffic_mix(spec)
    assert str(err.value).startswith(message) and "\n" not in str(err.value), str(err.value)
