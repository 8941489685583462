"""``maxaccel baselines``, ``maxaccel evaluate`` and ``maxaccel experiment``'s evaluation report the same
numbers for the same episodes (same env config, same seeds, same actor)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from agents.baselines import ENV_ID
from agents.cli import main
from agents.evaluate import summarize
from agents.experiment import eval_stage
from agents.experiment_config import load_experiment
from envs.departure.splits import AD_HOC_EVAL_SEEDS

TRAFFIC = {"traffic_flow_vph": 700.0}
LIMITS = "realistic"
SEED = AD_HOC_EVAL_SEEDS.start  # the ad-hoc evaluation block: an experiment refuses training seeds
EPISODES = 4


def via_baselines_command(baseline: str, capsys: pytest.CaptureFixture[str]) -> dict:
    assert main(["baselines", "--json", "--baselines", baseline, "--limits", LIMITS, "--episodes", str(EPISODES),
                 "--seed", str(SEED), "--config", json.dumps(TRAFFIC)]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    return row


def via_evaluate_command(baseline: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> dict:
    env_config = tmp_path / "env.yaml"
    env_config.write_text(yaml.safe_dump({"env_id": ENV_ID, "config": {**TRAFFIC, "acceleration_limits": LIMITS}}))
    assert main(["evaluate", "--model", f"baseline:{baseline}", "--env-config", str(env_config),
                 "--episodes", str(EPISODES), "--seeds", str(SEED), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def via_experiment_eval_stage(baseline: str, tmp_path: Path) -> dict:
    train = tmp_path / "train.yaml"
    train.write_text(yaml.safe_dump({"env_id": ENV_ID, "env_kwargs": {"config": TRAFFIC}}))
    experiment = tmp_path / "experiment.yaml"
    experiment.write_text(yaml.safe_dump({
        "name": "paths", "train": {"any": str(train)}, "seeds": [], "baselines": [baseline],
        "eval": {"episodes": EPISODES, "seeds": [SEED], "limits": [LIMITS], "conditions": {"dense": {}}},
        "runs_dir": str(tmp_path / "runs"), "results_dir": str(tmp_path / "results"),
    }))
    (out,) = eval_stage(load_experiment(experiment), workers=1)
    return json.loads(Path(out).read_text())


@pytest.mark.parametrize("baseline", ["physics_aware", "full_throttle"])
def test_the_three_commands_report_identical_numbers_for_the_same_episodes(baseline, tmp_path, capsys):
    from_baselines = via_baselines_command(baseline, capsys)
    from_evaluate = via_evaluate_command(baseline, tmp_path, capsys)
    from_experiment = via_experiment_eval_stage(baseline, tmp_path)
    # what was evaluated is the same ...
    for summary in (from_baselines, from_evaluate, from_experiment):
        assert summary["policy"] == f"baseline:{baseline}" and summary["env_id"] == ENV_ID
        assert summary["env_kwargs"] == {"config": {**TRAFFIC, "acceleration_limits": LIMITS}}
        assert summary["seeds"] == [SEED] and summary["episodes_per_seed"] == EPISODES
    # ... and so is every metric, to the last bit
    metrics = set(summarize([]))
    assert metrics <= set(from_experiment) and from_experiment["episodes"] == EPISODES
    assert {m: from_baselines[m] for m in metrics} == {m: from_evaluate[m] for m in metrics}
    assert {m: from_evaluate[m] for m in metrics} == {m: from_experiment[m] for m in metrics}


def test_a_partial_env_config_is_merged_over_the_policys_training_config():
    from agents.evaluate import resolve_actor

    _, env_id, kwargs = resolve_actor("shipped:stock-ppo", None, {"config": {"grade_pct": 6.0, "ego_category": "V3"}})
    _, _, trained = resolve_actor("shipped:stock-ppo", None, None)
    assert env_id == "maxaccel/IntersectionDeparture-v0"
    assert kwargs["config"] == {**trained["config"], "grade_pct": 6.0, "ego_category": "V3"}
    assert kwargs["config"]["action_type"] == "continuous"  # kept from training: the spaces still fit
    _, other_id, replaced = resolve_actor("shipped:stock-ppo", "maxaccel/Intersection-v0", {"config": {}})
    assert other_id == "maxaccel/Intersection-v0" and replaced == {"config": {}}


def test_evaluate_defaults_to_the_ad_hoc_evaluation_block(capsys):
    """Without --seeds, evaluate runs the first seed of the ad-hoc evaluation block: no training seed, no
    split's published seed."""
    from envs.departure.splits import SPLITS, TRAINING_SEEDS

    assert main(["evaluate", "--model", "baseline:full_throttle", "--episodes", "2", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["seeds"] == [AD_HOC_EVAL_SEEDS.start] and AD_HOC_EVAL_SEEDS.start not in TRAINING_SEEDS
    assert all(AD_HOC_EVAL_SEEDS.start > split.eval_seeds[-1] for split in SPLITS.values())


def test_an_env_config_naming_a_split_keeps_only_the_policy_interface_of_its_training_config():
    from agents.evaluate import resolve_actor
    from envs.departure.splits import POLICY_KEYS

    _, _, kwargs = resolve_actor("shipped:realistic-ppo", None, {"config": {"split": "hard"}})
    assert kwargs["config"]["split"] == "hard"
    assert set(kwargs["config"]) - {"split"} <= set(POLICY_KEYS)
    assert kwargs["config"]["action_type"] == "continuous"  # the shipped policy's interface stays
    _, _, partial = resolve_actor("shipped:realistic-ppo", None, {"config": {"grade_pct": 2.0}})
    # without a split the policy's default evaluation config stays, the given key over it
    assert partial["config"] == {"action_type": "continuous", "split": "hard", "acceleration_limits": "realistic",
                                 "grade_pct": 2.0}
