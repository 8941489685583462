"""IntersectionDeparture-v0 traffic: reaction to the ego, bounded braking, no traffic-traffic crashes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.categories import CATEGORIES
from envs.departure.traffic import REACTION_TIME_RANGE_S

ENV_ID = "maxaccel/IntersectionDeparture-v0"

CONFIGS = [
    {},
    {"manoeuvre": "random", "traffic_flow_vph": 900.0, "traffic_mix": {"V1": 0.4, "V3": 0.6}},
    {"control": "signal", "manoeuvre": "random", "traffic_flow_vph": [300.0, 900.0], "queue_length": 2},
    {"queue_length": 3, "ego_category": "V3", "ego_load_kg": "random", "grade_pct": [-6.0, 6.0]},
    {"acceleration_limits": "stock", "manoeuvre": "random", "queue_length": 1, "traffic_flow_vph": 700.0},
]


def _run(config, seeds):
    worst = 0
    for seed in seeds:
        env = gym.make(ENV_ID, config=config)
        env.action_space.seed(seed)
        env.reset(seed=seed)
        done = False
        while not done:  # random ego: it often blocks the junction, which traffic must handle
            obs, r, te, tr, info = env.step(env.action_space.sample())
            done = te or tr
        worst = max(worst, info["traffic_crashes"])
    return worst


@pytest.mark.parametrize("config", CONFIGS)
def test_traffic_never_crashes_into_traffic(config):
    assert _run(config, range(8)) == 0


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIGS)
def test_traffic_never_crashes_into_traffic_many_episodes(config):
    assert _run(config, range(100, 300)) == 0


def _one_vehicle_scene(distance_m, category="V1", ego="V1"):
    env = gym.make(ENV_ID, config={"traffic_flow_vph": 0.0, "grade_pct": 0.0, "ego_category": ego,
                                   "ego_load_kg": 0.0, "simulation_frequency": 10, "policy_frequency": 10})
    env.reset(seed=3)
    u = env.unwrapped
    cat = CATEGORIES[category]
    lane = u.lanes[0]
    entry = u.ego.areas[0].entry_s_m
    lane.append(entry - distance_m - 0.5 * cat.length_m, 13.89, cat, 0, 0.0, u._bound(category, 0.0), 13.89,
                1.0, 6.0)
    return env, u, lane


def test_priority_vehicle_reacts_after_its_reaction_time_with_bounded_braking():
    env, u, lane = _one_vehicle_scene(45.0)
    t_commit = None
    accs = []
    for _ in range(60):
        obs, r, te, tr, info = env.step(np.array([1.0], np.float32))
        if t_commit is None and u.ego.front_m >= 0.5:
            t_commit = info["elapsed_s"] - 0.1
        if lane.n:
            accs.append((info["elapsed_s"], float(lane.a[0])))
        if te or tr:
            break
    assert not info["crashed"]
    before = [a for t, a in accs if t_commit is not None and t <= t_commit + 1.0 - 1e-9]
    after = [a for t, a in accs if t_commit is not None and t > t_commit + 1.0 + 0.1]
    assert min(before) > -0.5  # cruising, no reaction before the 1.0 s reaction time
    assert min(after) < -1.0  # then it brakes for the ego
    assert min(a for _, a in accs) >= -CATEGORIES["V1"].brake_decel_mps2 - 1e-9
    assert info["max_decel_imposed_mps2"] > 1.0


def test_reaction_time_range_is_bounded_and_sourced():
    lo, hi = REACTION_TIME_RANGE_S
    assert 0.5 <= lo < hi <= 2.5
    env = gym.make(ENV_ID, config={"traffic_flow_vph": 1200.0})
    env.reset(seed=0)
    for lane in env.unwrapped.lanes:
        assert np.all((lane.react >= lo) & (lane.react <= hi))


def test_queue_departs_and_ego_reaches_the_line():
    env = gym.make(ENV_ID, config={"queue_length": 2, "traffic_flow_vph": 200.0, "duration_s": 40.0})
    env.reset(seed=2)
    u = env.unwrapped
    assert len(u.queue) == 2 and u.ego.front_m < -8.0
    for _ in range(80):
        obs, r, te, tr, info = env.step(np.array([-1.0], np.float32))
        if te or tr:
            break
    assert all(q.departed for q in u.queue) and info["traffic_crashes"] == 0
