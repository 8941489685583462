"""The experiment grid: configuration errors, the evaluation plan, job backends and the report."""

from __future__ import annotations

import csv
import gzip
import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.evaluate import EpisodeResult, summarize, to_json
from agents.experiment import condition_kwargs, eval_job, eval_plan, run_jobs
from agents.experiment_config import load_experiment
from agents.experiment_report import aggregate, collect, episode_scores, write_report
from dynamics.errors import ConfigError
from envs.departure.splits import AD_HOC_EVAL_SEEDS, SPLITS, TRAINING_SEEDS

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "configs" / "experiments" / "departure_limits.yaml"


def square(x: int) -> str:
    return str(x * x)


def test_shipped_experiment_plans_every_policy_condition_and_limit():
    exp = load_experiment(EXPERIMENT)
    jobs = eval_plan(exp)
    n_policies = len(exp.train) * len(exp.seeds) + len(exp.baselines)
    assert len(jobs) == n_policies * len(exp.conditions) * len(exp.eval_limits) * len(exp.eval_traffic_limits)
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


@pytest.mark.parametrize(("seed", "problem"), [
    (100_000, "is in the training seed space"),
    (TRAINING_SEEDS.stop - 1, "is in the training seed space"),
    (SPLITS["standard"].eval_seeds[0] - 5, "meet the published seeds of split standard"),
    (SPLITS["hard"].eval_seeds[-1], "meet the published seeds of split hard"),
    (2**32 - 5, "eval.seeds"),
])
def test_experiment_refuses_eval_seeds_outside_the_evaluation_space_or_on_a_split(tmp_path, seed, problem):
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump({"train": {"stock": "configs/train/departure_ppo_stock.yaml"},
                                    "eval": {"episodes": 10, "seeds": [seed]}}))
    with pytest.raises(ConfigError) as err:
        load_experiment(path)
    assert err.value.field == "eval.seeds" and problem in str(err.value) and "\n" not in str(err.value)


def test_experiment_evaluates_in_the_ad_hoc_block_by_default_and_in_the_shipped_config(tmp_path):
    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump({"train": {"stock": "configs/train/departure_ppo_stock.yaml"}}))
    assert load_experiment(path).eval_seeds == (AD_HOC_EVAL_SEEDS.start,)
    shipped = load_experiment(EXPERIMENT)
    assert all(range(s, s + shipped.eval_episodes)[-1] in AD_HOC_EVAL_SEEDS for s in shipped.eval_seeds)
    assert shipped.eval_seeds[0] in AD_HOC_EVAL_SEEDS
    assert max(split.eval_seeds[-1] for split in SPLITS.values()) < AD_HOC_EVAL_SEEDS.start


def test_local_backend_runs_jobs_in_order():
    assert run_jobs(square, [(i,) for i in range(5)], "local", None, workers=2) == ["0", "1", "4", "9", "16"]
    with pytest.raises(ConfigError):
        run_jobs(square, [(1,)], "spark", None, workers=1)


def test_killed_driver_takes_its_workers_with_it(tmp_path):
    """A stage killed by SIGKILL leaves no worker running its queued jobs (they would race the resumed stage)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    driver = (
        "import sys, time, os\n"
        f"sys.path.insert(0, {str(REPO)!r})\n"
        "from agents.experiment import run_jobs\n"
        f"from tests.agents.test_experiment import sleep_and_record\n"
        f"run_jobs(sleep_and_record, [({str(tmp_path)!r}, i) for i in range(6)], 'local', None, workers=2)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", driver], cwd=REPO)
    deadline = time.time() + 120
    while len(list(tmp_path.glob("*.pid"))) < 2 and time.time() < deadline:
        time.sleep(0.2)
    pids = [int(p.read_text()) for p in tmp_path.glob("*.pid")]
    assert len(pids) >= 2
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True

    deadline = time.time() + 15
    while any(alive(p) for p in pids) and time.time() < deadline:
        time.sleep(0.2)
    assert not any(alive(p) for p in pids)
    assert not list(tmp_path.glob("*.done"))  # no job finished after the driver died


def sleep_and_record(folder: str, i: int) -> str:
    """A job of the kill test: writes its worker's pid, sleeps, then marks itself done."""
    import os
    import time

    Path(folder, f"{os.getpid()}.pid").write_text(str(os.getpid()))
    time.sleep(20)
    Path(folder, f"{i}.done").write_text("")
    return str(i)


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


EPISODES = 30  # per evaluation seed in the synthetic experiment
REPS = 200  # bootstrap replicates in these tests (the report's default: agents.stats.BOOTSTRAP_REPS)


def _episode(rng: np.random.Generator, seed: int, p_success: float) -> EpisodeResult:
    success = bool(rng.random() < p_success)
    steps = int(rng.integers(20, 60))
    margin = float(rng.normal(1.0, 1.5))
    return EpisodeResult(
        seed=seed, success=success, crashed=not success and bool(rng.random() < 0.5), red_light_violation=False,
        truncated=False, time_to_clear_s=float(rng.uniform(6, 12)) if success else math.nan,
        max_decel_imposed_mps2=float(rng.exponential(1.5)), jerk_rms=float(rng.uniform(1, 6)), steps=steps,
        steps_at_bound=int(rng.integers(0, steps)), episode_return=float(rng.normal()),
        safe_success=success and bool(rng.random() < 0.9), hard_braking_events=0, severe_braking_events=0,
        pet_s=float(rng.uniform(1, 5)), committed=True, short_lag_accepted=bool(margin < 0), lag_margin_s=margin)


def _write_eval(path: Path, episodes: list[EpisodeResult], eval_seeds: list[int], with_episodes: bool = True) -> None:
    summary = {**summarize(episodes), "seeds": eval_seeds, "episodes_per_seed": EPISODES}
    if with_episodes:
        summary["per_episode"] = [asdict(e) for e in episodes]
    path.write_text(to_json(summary))


def _synthetic_experiment(tmp_path: Path, p_success: dict[str, list[float]], with_episodes: bool = True):
    """An experiment of two training labels over 3 seeds, one condition, realistic limits, 2 × 30 episodes, and
    the physics-aware baseline, with evaluation files of made-up episodes (success probability per seed)."""
    exp_file = tmp_path / "e.yaml"
    exp_file.write_text(yaml.safe_dump({
        "name": "unit", "train": {"stock": str(REPO / "configs/train/departure_ppo_stock.yaml"),
                                  "realistic": str(REPO / "configs/train/departure_ppo_realistic.yaml")},
        "seeds": [0, 1, 2], "eval": {"episodes": EPISODES, "limits": ["realistic"],
                                     "seeds": [AD_HOC_EVAL_SEEDS.start, AD_HOC_EVAL_SEEDS.start + 500],
                                     "conditions": {"flat": {}}},
        "baselines": ["physics_aware"], "runs_dir": str(tmp_path / "runs"), "results_dir": str(tmp_path / "results"),
    }, sort_keys=False))  # stock first: the reference of the probability of improvement
    exp = load_experiment(exp_file)
    ev = exp.runs_dir / "eval"
    ev.mkdir(parents=True)
    rng = np.random.default_rng(0)
    seeds = [s + i for s in exp.eval_seeds for i in range(EPISODES)]
    stems = [(f"{label}__seed{k}", p) for label, ps in p_success.items() if label != "baseline"
             for k, p in enumerate(ps)] + [("baseline-physics_aware", p_success["baseline"][0])]
    for stem, p in stems:
        _write_eval(ev / f"{stem}__flat__realistic.json", [_episode(rng, s, p) for s in seeds],
                    list(exp.eval_seeds), with_episodes)
    return exp


def test_a_per_episode_score_is_the_summary_of_that_episode_alone():
    """The mean of episode_scores over a seed's episodes is the summary's value of every report metric
    (steps at bound: the episodes' shares, equal here because every episode has as many steps)."""
    rng = np.random.default_rng(3)
    episodes = [_episode(rng, s, 0.7) for s in range(200)]
    episodes = [EpisodeResult(**{**asdict(e), "steps": 40, "steps_at_bound": e.steps_at_bound % 40})
                for e in episodes]
    summary = summarize(episodes)
    scores = [episode_scores(e) for e in episodes]
    for metric in scores[0]:
        assert np.nanmean([s[metric] for s in scores]) == pytest.approx(summary[metric]), metric


def test_report_aggregates_seeds_times_episodes_and_publishes_them(tmp_path):
    exp = _synthetic_experiment(tmp_path, {"stock": [0.6, 0.7, 0.8], "realistic": [0.95, 0.97, 0.99],
                                           "baseline": [0.5]})
    data = collect(exp)
    assert [r.train_seed for r in data["stock"]["flat"]["realistic"]] == [0, 1, 2]
    cell = aggregate(exp, data, reps=REPS)["stock"]["flat"]["realistic"]
    success = cell["success_rate"]
    pooled = np.mean([json.loads(r.path.read_text())["success_rate"] for r in data["stock"]["flat"]["realistic"]])
    assert success["statistic"] == "mean" and success["estimate"] == pytest.approx(pooled)
    assert success["ci95"][0] <= success["estimate"] <= success["ci95"][1]
    assert success["n_seeds"] == 3 and success["n_scores"] == 3 * 2 * EPISODES
    assert cell["time_to_clear_s"]["statistic"] == "iqm" and cell["time_to_clear_s"]["n_scores"] < 3 * 2 * EPISODES

    md = write_report(exp, reps=REPS).read_text()
    results = exp.results_dir
    with open(results / "unit_per_seed.csv") as f:
        per_seed = list(csv.DictReader(f))
    with gzip.open(results / "unit_per_episode.csv.gz", "rt") as f:
        per_episode = list(csv.DictReader(f))
    assert len(per_seed) == 2 * 3 + 1  # two labels × 3 seeds, one baseline row
    assert len(per_episode) == (2 * 3 + 1) * 2 * EPISODES
    baseline = [r for r in per_seed if r["policy"] == "baseline-physics_aware"]
    assert len(baseline) == 1 and baseline[0]["train_seed"] == "" and baseline[0]["episodes"] == str(2 * EPISODES)
    stock0 = [r for r in per_episode if r["policy"] == "stock" and r["train_seed"] == "0"]
    eval_seeds = (AD_HOC_EVAL_SEEDS.start, AD_HOC_EVAL_SEEDS.start + 500)
    assert [int(r["episode_seed"]) for r in stock0] == [s + i for s in eval_seeds for i in range(EPISODES)]
    assert {r["eval_seed"] for r in stock0} == {str(s) for s in eval_seeds}
    # a seed's row is the mean of its episodes; an unsuccessful episode has no time to clear
    seed_row = next(r for r in per_seed if r["policy"] == "stock" and r["train_seed"] == "0")
    assert float(seed_row["success_rate"]) == pytest.approx(np.mean([float(r["success_rate"]) for r in stock0]))
    assert all((r["time_to_clear_s"] == "") == (r["success_rate"] == "0") for r in stock0)

    assert "[per training seed](unit_per_seed.csv)" in md and "[per episode](unit_per_episode.csv.gz)" in md
    assert "| stock | flat | realistic |" in md and "| realistic over stock | flat | realistic |" in md
    report = json.loads((results / "unit.json").read_text())
    poi = report["probability_of_improvement"]["realistic over stock"]["flat"]["realistic"]
    assert poi["safe_success"]["ci95"][0] > 0.5  # the realistic label's seeds succeed far more often
    assert report["aggregation"]["per_episode"] == "unit_per_episode.csv.gz"
    assert (results / "unit.png").is_file()


def test_report_without_per_episode_results_names_the_file(tmp_path):
    exp = _synthetic_experiment(tmp_path, {"stock": [0.6] * 3, "realistic": [0.9] * 3, "baseline": [0.5]},
                                with_episodes=False)
    with pytest.raises(ConfigError) as err:
        write_report(exp, reps=REPS)
    assert err.value.field.endswith(".json") and "--stage eval" in err.value.problem


def test_report_rejects_per_episode_results_of_other_episodes_or_bad_records(tmp_path):
    exp = _synthetic_experiment(tmp_path, {"stock": [0.6] * 3, "realistic": [0.9] * 3, "baseline": [0.5]})
    path = exp.runs_dir / "eval" / "stock__seed1__flat__realistic.json"
    summary = json.loads(path.read_text())
    for key, value, field in (("seed", 7, "per_episode[3].seed"), ("success", "yes", "per_episode[3].success"),
                              ("surprise", 1, "per_episode[3]")):
        bad = json.loads(json.dumps(summary))
        bad["per_episode"][3][key] = value
        path.write_text(json.dumps(bad))
        with pytest.raises(ConfigError) as err:
            write_report(exp, reps=REPS)
        assert err.value.field == f"stock__seed1__flat__realistic.json: {field}"


def test_eval_job_stores_per_episode_results_and_redoes_a_file_without_them(tmp_path, monkeypatch):
    import agents.evaluate

    calls = []

    def fake(policy, env_id, env_kwargs, seeds, episodes, per_episode=False, allow_pickle=False):
        calls.append(per_episode)
        return {"episodes": 1, "per_episode": [{"seed": 1}] if per_episode else None}

    monkeypatch.setattr(agents.evaluate, "evaluate_policy", fake)
    out = tmp_path / "eval" / "x.json"
    out.parent.mkdir()
    out.write_text(json.dumps({"episodes": 1}))  # an older file: summary only
    eval_job("baseline:physics_aware", "maxaccel/IntersectionDeparture-v0", {}, [1], 1, str(out))
    assert calls == [True] and json.loads(out.read_text())["per_episode"] == [{"seed": 1}]
    eval_job("baseline:physics_aware", "maxaccel/IntersectionDeparture-v0", {}, [1], 1, str(out))
    assert calls == [True]  # finished: skipped
