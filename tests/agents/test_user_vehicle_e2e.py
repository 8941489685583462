"""The README's worked example end to end: a spec sheet, ``maxaccel limits`` on a tiny grid, then the vehicle as ego
and in traffic of every maxaccel env, each bound the envs apply equal to dynamics.limits' evaluation of the file
the command wrote at the same speed, grade, load and μ.

Slow (the command's 18 simulator runs and four envs: 10-20 s on a shared 2-core machine); the env side alone on a
file derived from the packaged ones runs in the default suite (tests/envs/test_user_categories.py).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

import envs  # noqa: F401
from agents.cli import main
from dynamics.limits import MODELS, load_model_limits
from dynamics.vehicle.loader import load_vehicle
from tests.envs.user_vehicle_checks import ENV_IDS, ONE_FRAME, assert_pairs_equal, bound_pairs

REPO = Path(__file__).resolve().parents[2]
SPEC_SHEET = REPO / "configs" / "limits" / "example_van.yaml"
TINY_GRID = REPO / "configs" / "limits" / "tiny.yaml"
#: the README's category: the van's size and payload as the spec sheet loads them (light_commercial defaults)
MYVAN = {"length_m": 6.836, "width_m": 2.0, "payload_kg": 1325.0, "base_category": "V2",
         "traffic_load_kg": [0.0, 600.0]}

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def van_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("e2e") / "my_van_limits.json"
    assert main(["limits", "--vehicle", str(SPEC_SHEET), "--out", str(out), "--grid", str(TINY_GRID), "--category",
                 "MYVAN", "--workers", "1", "--no-progress", "--audit-n", "0"]) == 0
    return out


def test_the_readme_sizes_are_the_spec_sheets():
    van = load_vehicle(str(SPEC_SHEET))
    assert (van.body.length_m, van.body.width_m, van.payload_max_kg) == (
        MYVAN["length_m"], MYVAN["width_m"], MYVAN["payload_kg"])


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_van_of_maxaccel_limits_is_bounded_by_its_file_as_ego_and_in_traffic(van_file, env_id, model):
    config = {"categories": {"MYVAN": {"limits_file": str(van_file), **MYVAN}}, "ego_category": "MYVAN",
              "ego_load_kg": 800.0, "traffic_mix": {"V1": 0.5, "V3": 0.1, "MYVAN": 0.4}, "grade_pct": 5.0,
              "surface_mu": 0.5, "acceleration_model": model, **ONE_FRAME[env_id]}
    env = gym.make(env_id, config=config)
    _, info = env.reset(seed=2)
    assert info["ego_category"] == "MYVAN"
    limits = load_model_limits(van_file, model)
    assert limits.category == "MYVAN" and limits.meta["vehicle"] == "example_van"
    ego, traffic = bound_pairs(env, env_id, "MYVAN", limits, 0.5, steps=12)
    assert_pairs_equal(ego, "ego")
    assert_pairs_equal(traffic, "traffic")
    env.close()


def test_the_readme_example_gives_what_the_readme_prints(van_file, monkeypatch):
    """The README's snippet, run in the folder of the file: 2 s at full throttle on +5 %."""
    monkeypatch.chdir(van_file.parent)
    van = {"limits_file": "my_van_limits.json", **MYVAN}
    env = gym.make("maxaccel/IntersectionDeparture-v0", config={
        "categories": {"MYVAN": van}, "ego_category": "MYVAN", "ego_load_kg": 800, "grade_pct": 5.0,
        "traffic_mix": {"V1": 0.5, "V3": 0.1, "MYVAN": 0.4}})
    env.reset(seed=0)
    for _ in range(4):
        *_, info = env.step([1.0])
    assert (info["ego_category"], round(info["speed_mps"], 2), round(info["a_max_mps2"], 2)) == ("MYVAN", 6.42, 2.99)
