"""Traffic mix of categories and loads; Linear traffic through other_vehicles_type."""

from __future__ import annotations

from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.bounded_vehicle import BoundedLinearVehicle
from envs.categories import CATEGORIES, parse_traffic_mix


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
