"""Experiment conditions on the official benchmark splits: the split's published seeds and scenario."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from agents.experiment import condition_kwargs, eval_plan
from agents.experiment_config import load_experiment
from dynamics.errors import ConfigError
from envs.departure.splits import AD_HOC_EVAL_SEEDS, SPLITS

REPO = Path(__file__).resolve().parents[2]


def _experiment(tmp_path: Path, conditions: dict, episodes: int = 500) -> Path:
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump({
        "name": "unit", "train": {"realistic": str(REPO / "configs/train/departure_ppo_realistic.yaml")},
        "seeds": [0], "eval": {"episodes": episodes, "limits": ["realistic"], "conditions": conditions},
        "baselines": ["critical_gap"], "runs_dir": str(tmp_path / "runs"), "results_dir": str(tmp_path / "results"),
    }))
    return path


def test_a_split_condition_runs_the_split_seeds_and_only_the_policy_interface_of_the_training_config(tmp_path):
    conditions = {"hard": {"split": "hard"}, "hard_v3": {"split": "hard", "ego_category": "V3"}, "own": {}}
    jobs = eval_plan(load_experiment(_experiment(tmp_path, conditions)))
    by_cell = {Path(j[5]).name: j for j in jobs}
    policy = by_cell["realistic__seed0__hard__realistic.json"]
    baseline = by_cell["baseline-critical_gap__hard__realistic.json"]
    for job in (policy, baseline):
        assert job[3] == (SPLITS["hard"].eval_seeds.start,) and job[4] == 500
        # the training config's scenario keys (grade_pct, ego_category, ...) must not override the split
        assert job[2]["config"] == {"action_type": "continuous", "split": "hard", "acceleration_limits": "realistic"}
    assert by_cell["realistic__seed0__hard_v3__realistic.json"][2]["config"]["ego_category"] == "V3"
    own = by_cell["realistic__seed0__own__realistic.json"]
    assert own[3] == (AD_HOC_EVAL_SEEDS.start,) and own[2]["config"]["grade_pct"] == [-4.0, 8.0]


def test_condition_kwargs_with_a_split_drop_the_training_scenario_but_keep_the_interface():
    base = {"config": {"grade_pct": [-4, 8], "observation_features": "privileged", "ego_category": "V3"}}
    config = condition_kwargs(base, "stock", {"split": "easy"})["config"]
    assert config == {"observation_features": "privileged", "split": "easy", "acceleration_limits": "stock"}


@pytest.mark.parametrize(("conditions", "episodes", "field"), [
    ({"x": {"split": "medium"}}, 100, "eval.conditions.x.split"),
    ({"x": {"split": "easy"}}, 1001, "eval.episodes"),
])
def test_a_bad_split_condition_names_the_field(tmp_path, conditions, episodes, field):
    with pytest.raises(ConfigError) as err:
        load_experiment(_experiment(tmp_path, conditions, episodes))
    assert err.value.field.startswith(field)


def _made_up(seed: int, success: bool, clear_s: float, pet_s: float) -> dict:
    return {"seed": seed, "success": success, "crashed": not success, "red_light_violation": False,
            "truncated": False, "time_to_clear_s": clear_s if success else None, "max_decel_imposed_mps2": 0.5,
            "jerk_rms": 2.0, "steps": 30, "steps_at_bound": 3, "episode_return": 0.1, "safe_success": success,
            "hard_braking_events": 0, "severe_braking_events": 0, "pet_s": pet_s, "committed": True,
            "short_lag_accepted": False}


def test_the_report_reads_split_conditions_and_states_the_differences(tmp_path):
    """A split condition's files hold the split's seeds (the report checks them); the differences table gives
    realistic − stock training and realistic − stock evaluation, with the sign of the made-up data."""
    import json

    import numpy as np

    from agents.experiment_report import write_report

    episodes = 40
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump({
        "name": "unit", "train": {"stock": str(REPO / "configs/train/departure_ppo_stock.yaml"),
                                  "realistic": str(REPO / "configs/train/departure_ppo_realistic.yaml")},
        "seeds": [0, 1], "eval": {"episodes": episodes, "limits": ["stock", "realistic"],
                                  "conditions": {"std": {"split": "standard"}}},
        "baselines": [], "runs_dir": str(tmp_path / "runs"), "results_dir": str(tmp_path / "results"),
    }, sort_keys=False))
    exp = load_experiment(path)
    ev = exp.runs_dir / "eval"
    ev.mkdir(parents=True)
    start = SPLITS["standard"].eval_seeds.start
    rng = np.random.default_rng(1)
    # success probability: realistic training 0.9, stock 0.5; the realistic evaluation 1 s slower to clear
    for label, p in (("stock", 0.5), ("realistic", 0.9)):
        for seed in (0, 1):
            for lim, clear in (("stock", 8.0), ("realistic", 9.0)):
                records = [_made_up(start + i, bool(rng.random() < p), clear, float(rng.uniform(1, 4)))
                           for i in range(episodes)]
                (ev / f"{label}__seed{seed}__std__{lim}.json").write_text(json.dumps({"per_episode": records}))
    md = write_report(exp, reps=200).read_text()
    report = json.loads((exp.results_dir / "unit.json").read_text())
    diff = report["differences"]
    primary = diff["realistic − stock"]["std"]["realistic"]
    assert primary["safe_success_rate"]["ci95"][0] > 0  # 0.9 against 0.5
    assert primary["collision_rate"]["ci95"][1] < 0
    evals = diff["stock: realistic − stock eval"]["std"]["realistic − stock"]
    assert evals["time_to_clear_s"]["estimate"] == pytest.approx(1.0)
    assert "| realistic − stock | std | realistic |" in md and "PET p5 [s]" in md
    assert "split `standard`'s first 40 published scenario seeds" in md
    pet = report["cells"]["stock"]["std"]["stock"]["pet_p5_s"]
    assert 1.0 <= pet["estimate"] <= 1.5 and pet["n_scores"] == 2 * episodes
    # a file of other seeds than the split's is refused, naming it
    bad = [_made_up(start + i + 1, True, 8.0, 2.0) for i in range(episodes)]
    (ev / "stock__seed0__std__stock.json").write_text(json.dumps({"per_episode": bad}))
    with pytest.raises(ConfigError, match="stock__seed0__std__stock.json: per_episode"):
        write_report(exp, reps=50)


def test_the_report_stage_refuses_while_evaluations_are_missing_and_writes_nothing(tmp_path):
    from agents.experiment import eval_plan, report_stage

    exp = load_experiment(_experiment(tmp_path, {"hard": {"split": "hard"}}, episodes=2))
    exp.results_dir.mkdir(parents=True)
    published = exp.results_dir / f"{exp.name}.md"
    published.write_text("the published report")
    jobs = eval_plan(exp)
    with pytest.raises(ConfigError, match=rf"--stage report.*{len(jobs)} of {len(jobs)} evaluation files"):
        report_stage(exp)
    assert published.read_text() == "the published report"
    assert sorted(p.name for p in exp.results_dir.iterdir()) == [published.name]
