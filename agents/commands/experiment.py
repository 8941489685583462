"""``maxaccel experiment``: the train-limits × eval-limits experiment (train, eval, report)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "run the stock-vs-realistic limits experiment grid (local processes or Ray), resumable"

STAGES = ("train", "eval", "report", "all")
#: engineering bound: local worker processes (each trains or evaluates one job; see agents.train_config.N_ENVS_MAX)
WORKERS_MAX = 64


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", required=True, type=Path, help="configs/experiments/NAME.yaml")
    parser.add_argument("--stage", choices=STAGES, default="all",
                        help="train (every run; resumes), eval (into runs/experiments/NAME/eval/; skips finished), "
                             "report (docs/results/NAME.*; refused while evaluations are missing) or all "
                             "(default: all three, which trains)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="local processes (default) or a Ray cluster (--address)")
    parser.add_argument("--address", default=None, help="Ray address: auto or HOST:PORT (with --backend ray)")
    parser.add_argument("--workers", type=int, default=2, help="local processes (default: 2)")
    parser.add_argument("--allow-pickle", action="store_true",
                        help="let runs of an older maxaccel (SB3 zip and pickles) resume and evaluate: they can run "
                        "code, so only for files you trust")


def run(args: argparse.Namespace) -> int:
    from agents.checks import Integer
    from agents.experiment import check_ray_address, eval_stage, report_stage, train_stage
    from agents.experiment_config import load_experiment
    from dynamics.errors import ConfigError
    from dynamics.files import check_output_path

    if args.address is not None and args.backend != "ray":
        raise ConfigError("--address", "only with --backend ray")
    workers = Integer(1, WORKERS_MAX)(args.workers, "--workers")
    exp = load_experiment(args.config)
    if args.stage != "report":
        check_output_path(exp.runs_dir / "eval" / "probe.json", "runs_dir")
    check_output_path(exp.results_dir / f"{exp.name}.md", "results_dir")
    if args.backend == "ray":
        check_ray_address(args.address)
    if args.stage in ("train", "all"):
        runs = train_stage(exp, args.backend, args.address, workers, args.allow_pickle)
        print(f"trained {len(runs)} runs under {exp.runs_dir}")
    if args.stage in ("eval", "all"):
        evals = eval_stage(exp, args.backend, args.address, workers, args.allow_pickle)
        print(f"{len(evals)} evaluations under {exp.runs_dir / 'eval'}")
    if args.stage in ("report", "all"):
        print(f"report: {report_stage(exp)}")
    return 0
