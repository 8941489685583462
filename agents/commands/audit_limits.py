"""``maxaccel audit-limits``: the bound the environments apply, against the simulator, on random conditions.

Every point is one full-throttle speed-up of the simulator under random off-grid conditions
(speed, slope, load, surface) against :meth:`envs.bounds.VehicleBound.upper_mps2`, the function
the env step calls (:mod:`envs.audit` documents the truth and the scoring).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

HELP = "audit the acceleration bound the environments apply against the simulator (random conditions)"
CATEGORIES = ("V1", "V2", "V3")
#: the models the environments can apply today (the packaged coefficient files)
MODELS = ("eq3",)
#: at most this many conditions per category (each is one speed-up run, about 20-40 ms)
MAX_N = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", default="all", help=f"one of {', '.join(CATEGORIES)} or all")
    parser.add_argument("--model", default="eq3", help=f"the limits model the environments apply: {', '.join(MODELS)}")
    parser.add_argument("--n", type=int, default=2000, help="random conditions per category")
    parser.add_argument("--seed", type=int, default=0, help="seed of the conditions")
    parser.add_argument("--workers", type=int, default=2, help="simulation processes")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--out", type=Path, default=None, help="also write the figures (JSON) to this file")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _check(args: argparse.Namespace) -> list[str]:
    from dynamics.errors import ConfigError
    from dynamics.files import check_output_path

    cats = list(CATEGORIES) if args.category == "all" else [args.category]
    if any(c not in CATEGORIES for c in cats):
        raise ConfigError("--category", f"{args.category!r} is not one of {', '.join(CATEGORIES)} or all")
    if args.model not in MODELS:
        raise ConfigError("--model", f"{args.model!r} is not one of {', '.join(MODELS)}")
    if not 1 <= args.n <= MAX_N:
        raise ConfigError("--n", f"must be 1..{MAX_N} conditions, got {args.n}")
    if not 0 <= args.seed < 2**32:
        raise ConfigError("--seed", f"must be 0..2**32-1, got {args.seed}")
    if not 1 <= args.workers <= 64:
        raise ConfigError("--workers", f"must be 1..64, got {args.workers}")
    if args.out is not None:
        check_output_path(args.out, "--out")
    return cats


def _pct(value: Any) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.1f} %"


def format_rows(report: dict[str, Any]) -> str:
    """The figures as a Markdown table, one row per category × surface."""
    lines = ["| category | surface | N | mean abs. rel. error | p95 | over by > 10 % | worst over | launch (v < 4 m/s) "
             "mean / worst over | past top speed with a > 0 |", "|---|---|---|---|---|---|---|---|---|"]
    for cat, surfaces in report["categories"].items():
        for surface, s in surfaces.items():
            worst = (s.get("worst_over") or {}).get("over_pct")
            launch = s["launch"]
            launch_worst = (launch.get("worst_over") or {}).get("over_pct")
            lines.append(
                f"| {cat} | {surface} | {s['N']} | {_pct(s.get('mean_abs_rel_pct'))} "
                f"| {_pct(s.get('p95_abs_rel_pct'))} "
                f"| {_pct(s.get('over_10pct_share_pct'))} | {_pct(worst)} | {_pct(launch.get('mean_abs_rel_pct'))} / "
                f"{_pct(launch_worst)} | {s['past_top_speed_positive_bound']} of {s['past_top_speed_flat_or_uphill']} |"
            )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from envs.accel_limits import LimitsRegistry
    from envs.audit import run_audit, summarize

    cats = _check(args)
    registry = LimitsRegistry()
    report: dict[str, Any] = {"model": args.model, "n": args.n, "seed": args.seed, "categories": {}}
    for cat in cats:
        points = run_audit(cat, args.n, args.seed, registry, workers=args.workers, progress=not args.no_progress)
        report["categories"][cat] = summarize(points)
    text = json.dumps(report, indent=1)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    print(text if args.json else format_rows(report), file=sys.stdout)
    return 0
