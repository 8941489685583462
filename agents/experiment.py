"""The train-limits × eval-limits experiment: train under stock and realistic limits over several
seeds, evaluate every policy and the baselines on a grid of test conditions, and report IQM and mean with
95 % stratified-bootstrap CIs over training seeds × episodes (``configs/experiments/*.yaml``).

The experiment file is parsed by :mod:`agents.experiment_config`, every evaluation runs through
:func:`agents.evaluate.evaluate_policy` and the report is :mod:`agents.experiment_report`.
Stages are resumable: a finished training run (``model.zip``) or evaluation (its JSON file) is
skipped, an unfinished training run continues from its newest checkpoint. Jobs run as local
processes (default) or on a Ray cluster (``backend="ray"``).
"""

from __future__ import annotations

import socket
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from agents.experiment_config import ExperimentConfig, condition_seeds, eval_file
from dynamics.errors import ConfigError
from dynamics.files import load_json

#: seconds to wait for a TCP connection to a Ray address before giving up with one line
RAY_CONNECT_TIMEOUT_S = 10.0


def check_ray_address(address: str | None) -> None:
    """ConfigError unless ``address`` (``HOST:PORT`` or ``ray://HOST:PORT``) accepts a TCP connection within
    :data:`RAY_CONNECT_TIMEOUT_S` (``ray.init`` itself retries for minutes); None and ``auto`` are not probed."""
    if address is None or address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ConfigError("--address", f"must be auto or HOST:PORT, got {address[:80]!r}")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=RAY_CONNECT_TIMEOUT_S).close()
    except (OSError, UnicodeError) as err:
        reason = getattr(err, "strerror", None) or type(err).__name__
        raise ConfigError("--address", f"cannot reach Ray at {address[:80]} within {RAY_CONNECT_TIMEOUT_S:.0f} s: "
                          f"{reason}") from None


# ---- jobs (module-level functions: picklable for process pools and Ray) -------------------------

def train_job(train_config: str, seed: int, runs_dir: str, allow_pickle: bool = False) -> str:
    """Train (or resume, or skip if finished) one run; returns its folder."""
    from agents.train import train
    from agents.train_config import load_train_config

    cfg = load_train_config(train_config)
    out = Path(runs_dir) / cfg.name / f"seed_{seed}"
    meta = out / "run.json"
    if meta.is_file():
        done = load_json(meta, "run.json")
        steps = done.get("timesteps") if isinstance(done, dict) else None
        if isinstance(steps, int) and steps >= cfg.total_timesteps:
            return str(out)
    return str(train(cfg, seed=seed, resume=True, runs_dir=Path(runs_dir), progress_bar=False,
                     allow_pickle=allow_pickle).out_dir)


def condition_kwargs(base_kwargs: dict[str, Any], limits: str, overrides: dict[str, Any],
                     traffic_limits: str = "same") -> dict[str, Any]:
    """Env kwargs of a test condition: the training kwargs with the overrides, the ego's limits mode ``limits``
    and the traffic's ``traffic_limits`` (``traffic_acceleration_limits``). "same" (the traffic's limits switch
    with the ego's) leaves the key out, so those kwargs are exactly those of the experiment before the key.

    A condition that names a benchmark ``split`` keeps of the training config only the keys of the policy's
    interface (:data:`envs.departure.splits.POLICY_KEYS`, as ``maxaccel benchmark`` does), so the split's
    scenario is not overridden by the training distribution; the condition's other overrides apply on top."""
    config = dict(base_kwargs.get("config", {}))
    if "split" in overrides:
        from envs.departure.splits import policy_interface

        config = policy_interface(config)
    config.update(overrides)
    config["acceleration_limits"] = limits
    if traffic_limits != "same":
        config["traffic_acceleration_limits"] = traffic_limits
    return {**base_kwargs, "config": config}


def eval_job(policy: str, env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int], episodes: int,
             out_file: str, allow_pickle: bool = False) -> str:
    """Evaluate a policy spec (run folder, or ``baseline:NAME``) and write its summary JSON with its per-episode
    results (the report's bootstrap resamples them); skipped if the file exists with ``per_episode``, re-run if
    it has none. A trained policy runs its episodes batched (:func:`agents.evaluate.run_episodes`) with torch
    at one thread."""
    from agents.evaluate import evaluate_policy, to_json

    out = Path(out_file)
    if out.is_file():
        done = load_json(out, "evaluation file")
        if isinstance(done, dict) and isinstance(done.get("per_episode"), list):
            return str(out)
    from agents.baselines import BASELINE_PREFIX

    if not policy.startswith(BASELINE_PREFIX):
        import torch

        torch.set_num_threads(1)  # jobs run side by side, one per core (as training runs)
    summary = evaluate_policy(policy, env_id, env_kwargs, seeds=seeds, episodes=episodes, per_episode=True,
                              allow_pickle=allow_pickle)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(to_json(summary, indent=1))
    tmp.replace(out)
    return str(out)


def run_jobs(fn: Callable[..., str], jobs: list[tuple[Any, ...]], backend: str, address: str | None,
             workers: int) -> list[str]:
    """Run ``fn(*job)`` for every job on local processes or Ray; results in job order."""
    if not jobs:
        return []
    if backend == "ray":
        import ray

        check_ray_address(address)
        ray.init(address=address, ignore_reinit_error=True, include_dashboard=False)
        remote = ray.remote(fn)
        return list(ray.get([remote.remote(*job) for job in jobs]))
    if backend != "local":
        raise ConfigError("--backend", f"must be local or ray, got {backend!r}")
    if workers <= 1:
        return [fn(*job) for job in jobs]
    import os

    from dynamics.sweep import lifetime

    # the workers end with this process (even killed), so a resumed stage never races a leftover worker
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
                             initializer=lifetime.die_with_parent, initargs=(os.getpid(),)) as pool:
        return list(pool.map(fn, *zip(*jobs, strict=True)))


# ---- stages -------------------------------------------------------------------------------------

def train_stage(exp: ExperimentConfig, backend: str = "local", address: str | None = None,
                workers: int = 2, allow_pickle: bool = False) -> list[str]:
    """Train every training file of ``exp`` for every seed; returns the run folders.

    ``allow_pickle`` lets runs of an older maxaccel resume from their SB3 checkpoints (they can run code)."""
    jobs = [(str(path), seed, str(exp.runs_dir), allow_pickle) for path in exp.train.values() for seed in exp.seeds]
    return run_jobs(train_job, jobs, backend, address, workers)


def eval_plan(exp: ExperimentConfig) -> list[tuple[Any, ...]]:
    """Every (policy, condition, traffic limits, limits) evaluation job of the experiment: :func:`eval_job`
    arguments. ``eval.traffic_limits`` "same" gives the contrast of everyone's limits switched together, a
    fixed mode the contrast of the ego's limits alone (:func:`condition_kwargs`, :func:`eval_cell_name`).

    The baselines are evaluated on the conditions built from the first training file's env kwargs.
    """
    from agents.baselines import BASELINE_PREFIX
    from agents.train_config import load_train_config

    jobs = []
    for label, path in exp.train.items():
        cfg = load_train_config(path)
        for cond, overrides in exp.conditions.items():
            for traffic, lim in ((t, lim) for t in exp.eval_traffic_limits for lim in exp.eval_limits):
                kwargs = condition_kwargs(cfg.env_kwargs, lim, overrides, traffic)
                seeds = condition_seeds(exp, overrides)
                for seed in exp.seeds:
                    run = exp.runs_dir / cfg.name / f"seed_{seed}"
                    out = eval_file(exp, f"{label}__seed{seed}", cond, lim, traffic)
                    jobs.append((str(run), cfg.env_id, kwargs, seeds, exp.eval_episodes, str(out)))
                if label == next(iter(exp.train)):
                    for base in exp.baselines:
                        out = eval_file(exp, f"baseline-{base}", cond, lim, traffic)
                        jobs.append((f"{BASELINE_PREFIX}{base}", cfg.env_id, kwargs, seeds, exp.eval_episodes,
                                     str(out)))
    return jobs


def eval_stage(exp: ExperimentConfig, backend: str = "local", address: str | None = None,
               workers: int = 2, allow_pickle: bool = False) -> list[str]:
    """Run every job of :func:`eval_plan`; returns the summary JSON files.

    ``allow_pickle`` lets run folders of an older maxaccel (SB3 zip and pickles) load; they can run code."""
    return run_jobs(eval_job, [(*job, allow_pickle) for job in eval_plan(exp)], backend, address, workers)


def report_stage(exp: ExperimentConfig) -> Path:
    """Aggregate the evaluation JSONs into docs/results/<name>.md (+ .json, + plots); ConfigError, writing nothing,
    while any evaluation of the plan is missing (:func:`agents.experiment_report.write_report`)."""
    from agents.experiment_report import write_report

    return write_report(exp)
