"""The experiment grid: configuration errors, the evaluation plan, job backends and the report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from agents.experiment import condition_kwargs, eval_plan, run_jobs
from agents.experiment_config import load_experiment
from agents.experiment_report import aggregate, collect, write_report
from dynamics.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "configs" / "experiments" / "departure_limits.yaml"


def square(x: int) -> str:
    return str(x * x)


def test_shipped_experiment_plans_every_policy_condition_and_limit():
    exp = load_experiment(EXPERIMENT)
    jobs = eval_plan(exp)
    n_policies = len(exp.train) * len(exp.seeds) + len(exp.baselines)
    assert len(jobs) == n_policies * len(exp.conditions) * len(exp.eval_limits)
    # the realistic-mode uphill V3 cell keeps the training distribution's other keys
    kwargs = condition_kwargs({"config": {"grade_pct": [-4, 8], "action_type": "continuous"}}, "realistic",
                              exp.conditions["uphill_loaded_v3"])
    assert kwargs["config"]["acceleration_limits"] == "realistic"
    assert kwargs["config"]["grade_pct"] == 6.0 and kwargs["config"]["action_type"] == "continuous"


@pytest.mark.parametrize(
    ("data", "field"),
    [({"train": {}}, "train"), ({"train": {"x": "no/such.yaml"}}, "train.x"),
     ({"train": {"stock": "configs/train/departure_ppo_stock.yaml"}, "eval": {"limits": ["magic"]}}, "eval.limits")],
)
def test_bad_experiment_file_names_the_field(tmp_path, data, field):
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_experiment(path)
    assert err.value.field == field


def test_local_backend_runs_jobs_in_order():
    assert run_jobs(square, [(i,) for i in range(5)], "local", None, workers=2) == ["0", "1", "4", "9", "16"]
    with pytest.raises(ConfigError):
        run_jobs(square, [(1,)], "spark", None, workers=1)


@pytest.mark.ray
def test_ray_backend_runs_jobs_on_a_local_instance():
    ray = pytest.importorskip("ray")
    import os

    pythonpath = os.pathsep.join([str(REPO), str(Path(__file__).parent)])
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1",
             runtime_env={"env_vars": {"PYTHONPATH": pythonpath}})
    try:
        assert run_jobs(square, [(i,) for i in range(4)], "ray", None, workers=1) == ["0", "1", "4", "9"]
    finally:
        ray.shutdown()


def test_report_aggregates_seeds_into_iqm_with_intervals(tmp_path):
    exp_file = tmp_path / "e.yaml"
    exp_file.write_text(yaml.safe_dump({
        "name": "unit", "train": {"stock": str(REPO / "configs/train/departure_ppo_stock.yaml")}, "seeds": [0, 1, 2, 3],
        "eval": {"limits": ["realistic"], "conditions": {"flat": {}}}, "baselines": ["physics_aware"],
        "runs_dir": str(tmp_path / "runs"), "results_dir": str(tmp_path / "results"),
    }))
    exp = load_experiment(exp_file)
    ev = exp.runs_dir / "eval"
    ev.mkdir(parents=True)
    for seed, success in enumerate([0.9, 0.8, 1.0, 0.95]):
        (ev / f"stock__seed{seed}__flat__realistic.json").write_text(json.dumps(
            {"episodes": 100, "success_rate": success, "collision_rate": 1 - success, "time_to_clear_s": 5.0,
             "max_decel_imposed_mps2": 1.0, "jerk_rms": 2.0, "pct_steps_at_bound": 10.0}))
    (ev / "baseline-physics_aware__flat__realistic.json").write_text(json.dumps(
        {"episodes": 100, "success_rate": 0.5, "collision_rate": 0.0, "time_to_clear_s": 8.0,
         "max_decel_imposed_mps2": 0.0, "jerk_rms": 1.0, "pct_steps_at_bound": 50.0}))
    agg = aggregate(collect(exp), ("success_rate", "collision_rate"))
    cell = agg["stock"]["flat"]["realistic"]["success_rate"]
    assert cell["iqm"] == pytest.approx((0.9 + 0.95) / 2) and cell["n_seeds"] == 4
    assert cell["ci95"][0] <= cell["iqm"] <= cell["ci95"][1]
    md = write_report(exp).read_text()
    assert "| stock | flat | realistic |" in md and "+85.0" in md  # (0.925 − 0.5) / 0.5
    assert (exp.results_dir / "unit.png").is_file()
