"""``maxaccel audit-limits``: the bound the environments apply, against the simulator, on random conditions.

Every point is one full-throttle speed-up of the simulator under random off-grid conditions
(speed, slope, load, surface) against :meth:`envs.bounds.VehicleBound.upper_mps2`, the function
the env step calls, under the limits model of ``--model`` (:mod:`envs.audit` documents the truth
and the scoring). Several models (``--model eq3 envelope``, ``--model eq3,envelope`` or
``--model all``) are scored on the same simulated points, side by side.

The JSON report (``--json``, ``--out``) records the models, N, the seed, the code version
(``git describe``) and the UTC time of the run, and per model, category and surface the figures of
:func:`envs.audit.summarize` (with the launch and the load bands at ¼, ½ and ¾ payload).
``--plot`` writes the figure of :mod:`envs.audit_plot`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

HELP = "audit the acceleration bound the environments apply against the simulator (random conditions)"
CATEGORIES = ("V1", "V2", "V3")
#: at most this many conditions per category (each is one speed-up run, about 20-40 ms)
MAX_N = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from dynamics.limits import MODELS
    from envs.accel_limits import DEFAULT_MODEL

    parser.add_argument("--category", default="all", help=f"one of {', '.join(CATEGORIES)} or all")
    parser.add_argument("--model", nargs="+", default=[DEFAULT_MODEL],
                        help=f"the limits model(s) the environments apply: {', '.join(MODELS)}, or all "
                             f"(several: space or comma separated; default {DEFAULT_MODEL}, the envs' default)")
    parser.add_argument("--n", type=int, default=2000, help="random conditions per category")
    parser.add_argument("--seed", type=int, default=0, help="seed of the conditions")
    parser.add_argument("--workers", type=int, default=2, help="simulation processes")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--out", type=Path, default=None, help="also write the figures (JSON) to this file")
    parser.add_argument("--plot", type=Path, default=None, help="write the audit figure (PNG) to this file")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def parse_models(values: list[str]) -> list[str]:
    """The models of ``--model``: names of :data:`dynamics.limits.MODELS` or ``all``, space or comma
    separated, in the order given without repeats; ConfigError for an unknown name."""
    from dynamics.errors import ConfigError
    from dynamics.limits import MODELS

    models: list[str] = []
    for name in (part.strip() for value in values for part in value.split(",")):
        for model in (MODELS if name == "all" else [name]):
            if model not in MODELS:
                raise ConfigError("--model", f"{name!r} is not one of {', '.join(MODELS)} or all")
            if model not in models:
                models.append(model)
    return models


def _check(args: argparse.Namespace) -> tuple[list[str], list[str]]:
    """The categories and models to audit; ConfigError for any bad flag, before any work."""
    from dynamics.errors import ConfigError
    from dynamics.files import check_output_path

    cats = list(CATEGORIES) if args.category == "all" else [args.category]
    if any(c not in CATEGORIES for c in cats):
        raise ConfigError("--category", f"{args.category!r} is not one of {', '.join(CATEGORIES)} or all")
    models = parse_models(args.model)
    if not 1 <= args.n <= MAX_N:
        raise ConfigError("--n", f"must be 1..{MAX_N} conditions, got {args.n}")
    if not 0 <= args.seed < 2**32:
        raise ConfigError("--seed", f"must be 0..2**32-1, got {args.seed}")
    if not 1 <= args.workers <= 64:
        raise ConfigError("--workers", f"must be 1..64, got {args.workers}")
    for field, path in (("--out", args.out), ("--plot", args.plot)):
        if path is not None:
            check_output_path(path, field)
    return cats, models


def _pct(value: Any) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.1f} %"


def _rows(report: dict[str, Any]) -> list[tuple[str, str, str, dict[str, Any]]]:
    """(category, surface, model, figures) in table order: the models of one surface side by side."""
    results = report["results"]
    rows = []
    for cat in report["categories"]:
        for surface in results[report["models"][0]][cat]:
            rows += [(cat, surface, model, results[model][cat][surface]) for model in report["models"]]
    return rows


def _worst_pct(figures: dict[str, Any]) -> str:
    return _pct((figures.get("worst_over") or {}).get("over_pct"))


def format_rows(report: dict[str, Any]) -> str:
    """The figures as a Markdown table, one row per category × surface × model."""
    lines = ["| category | surface | model | N | mean abs. rel. error | p95 | over by > 10 % | worst over "
             "| launch (v < 4 m/s) mean / worst over | past top speed with a > 0 |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for cat, surface, model, s in _rows(report):
        launch = s["launch"]
        lines.append(
            f"| {cat} | {surface} | {model} | {s['N']} | {_pct(s.get('mean_abs_rel_pct'))} "
            f"| {_pct(s.get('p95_abs_rel_pct'))} | {_pct(s.get('over_10pct_share_pct'))} | {_worst_pct(s)} "
            f"| {_pct(launch.get('mean_abs_rel_pct'))} / {_worst_pct(launch)} "
            f"| {s['past_top_speed_positive_bound']} of {s['past_top_speed_flat_or_uphill']} |"
        )
    return "\n".join(lines)


def format_load_bands(report: dict[str, Any]) -> str:
    """The load bands as a Markdown table: per category × surface × model, for ¼, ½ and ¾ payload
    the mean abs. rel. error / worst over-prediction (N)."""
    from envs.audit import LOAD_BAND_FRACTIONS, LOAD_BAND_HALF_WIDTH, load_band_key

    names = {0.25: "¼", 0.5: "½", 0.75: "¾"}
    head = " | ".join(f"{names.get(f, f'{f:g}')} payload mean / worst over (N)" for f in LOAD_BAND_FRACTIONS)
    lines = [f"Load bands: points within ±{100 * LOAD_BAND_HALF_WIDTH:g} % of payload around each.", "",
             f"| category | surface | model | {head} |", "|---|---|---|" + "---|" * len(LOAD_BAND_FRACTIONS)]
    for cat, surface, model, s in _rows(report):
        cells = []
        for f in LOAD_BAND_FRACTIONS:
            band = s["load_bands"][load_band_key(f)]
            cells.append(f"{_pct(band.get('mean_abs_rel_pct'))} / {_worst_pct(band)} ({band['N']})")
        lines.append(f"| {cat} | {surface} | {model} | {' | '.join(cells)} |")
    return "\n".join(lines)


def _write(path: Path, field: str, write: Any) -> None:
    """Run ``write(path)``; an OSError becomes a one-line ConfigError naming ``field``."""
    from dynamics.errors import ConfigError
    from dynamics.files import replace_atomically

    try:
        replace_atomically(path, write)
    except OSError as err:
        raise ConfigError(field, f"cannot write {str(path)!r}: {err.strerror or err}") from None


def _write_json(text: str) -> Any:
    def write(path: Path) -> None:
        path.write_text(text, encoding="utf-8")
    return write


def run(args: argparse.Namespace) -> int:
    from dynamics.sweep.database import code_version
    from envs.accel_limits import LimitsRegistry
    from envs.audit import AuditPoint, launch_curves, score, simulate_truths, summarize

    cats, models = _check(args)
    registries = {model: LimitsRegistry(model=model) for model in models}
    first = registries[models[0]]  # names the vehicle and slope domain (shared by every packaged model)
    points: dict[str, dict[str, list[AuditPoint]]] = {model: {} for model in models}
    for cat in cats:
        truths = simulate_truths(cat, args.n, args.seed, first, workers=args.workers, progress=not args.no_progress)
        for model, registry in registries.items():
            points[model][cat] = score(truths, registry)
    report: dict[str, Any] = {
        "models": models, "categories": cats, "n": args.n, "seed": args.seed, "code_version": code_version(),
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "results": {model: {cat: summarize(pts) for cat, pts in by_cat.items()} for model, by_cat in points.items()},
    }
    text = json.dumps(report, indent=1)
    if args.out is not None:
        _write(args.out, "--out", _write_json(text))
    if args.plot is not None:
        from envs.audit_plot import plot_audit

        curves = {cat: launch_curves(cat, registries) for cat in cats}
        _write(args.plot, "--plot", lambda path: plot_audit(points, curves, path))
    print(text if args.json else f"{format_rows(report)}\n\n{format_load_bands(report)}", file=sys.stdout)
    return 0
