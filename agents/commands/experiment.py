"""``maxaccel experiment``: the train-limits × eval-limits experiment (train, eval, report)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "run the stock-vs-realistic limits experiment grid (local processes or Ray), resumable"

STAGES = ("train", "eval", "report", "all")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", required=True, type=Path, help="configs/experiments/NAME.yaml")
    parser.add_argument("--stage", choices=STAGES, default="all")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray address: auto or HOST:PORT (with --backend ray)")
    parser.add_argument("--workers", type=int, default=2, help="local processes (default: 2)")


def run(args: argparse.Namespace) -> int:
    from agents.experiment import eval_stage, report_stage, train_stage
    from agents.experiment_config import load_experiment
    from dynamics.errors import ConfigError

    if args.address is not None and args.backend != "ray":
        raise ConfigError("--address", "only with --backend ray")
    if args.workers < 1:
        raise ConfigError("--workers", "must be positive")
    exp = load_experiment(args.config)
    if args.stage in ("train", "all"):
        runs = train_stage(exp, args.backend, args.address, args.workers)
        print(f"trained {len(runs)} runs under {exp.runs_dir}")
    if args.stage in ("eval", "all"):
        evals = eval_stage(exp, args.backend, args.address, args.workers)
        print(f"{len(evals)} evaluations under {exp.runs_dir / 'eval'}")
    if args.stage in ("report", "all"):
        print(f"report: {report_stage(exp)}")
    return 0
