"""``maxaccel table1``: the paper's Table 1 rebuilt from our database, beside the paper's values."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

HELP = "rebuild the paper's Table 1 (E of Eq. 4 vs degrees) from the database"
DEFAULT_DB = "runs/maxaccel.db"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", default=DEFAULT_DB, help=f"SQLite database file (default {DEFAULT_DB})")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a Markdown table")
    parser.add_argument(
        "--weighting",
        choices=("uniform", "relative", "eq4"),
        default="relative",
        help="objective of the solve: relative (least squares weighted by 1/|a_k|, the squared form of"
        " Eq. 4; default), uniform (ordinary least squares in m/s²) or eq4 (not least squares: E of"
        " Eq. 4 minimized by linear programming)",
    )
    parser.add_argument(
        "--no-bounds",
        action="store_true",
        help="skip the two bounds per cell (the lowest E any coefficients of the cell's degrees reach,"
        " and the floor no Eq. 3 of that speed degree can beat); saves about 6 s",
    )
    parser.add_argument(
        "--plot",
        default=None,
        metavar="PNG",
        help="also draw Table 1 against its bounds, the per-slope floor and two V1 runs (needs the bounds)",
    )
    parser.add_argument(
        "--compare",
        action="store_true",
        help="also compare Eq. 3 (6,1,1) with the beyond-the-paper gear_spline model",
    )
    from dynamics.commands.fit import add_run_choice

    add_run_choice(parser)


#: the model comparison of ``--compare``: (vehicle, Eq. 3 degrees, V3 load state)
COMPARED_FITS = (("V1", (6, 1, 1), None), ("V2", (6, 1, 1), None), ("V3", (6, 1), "unloaded"), ("V3", (6, 1), "loaded"))


def _plot_bounds(conn: Any, table: dict[str, Any], path: str, choice: Any) -> Any:
    """Write the Table 1 bounds figure to ``path``; returns the path written."""
    from pathlib import Path

    from dynamics.fit import table1_bounds
    from dynamics.plots import bounds as plots_bounds
    from dynamics.plots import paper as plots

    inputs = table1_bounds.figure_inputs(conn, choice)
    fig = plots_bounds.figure_bounds(table, inputs["floors"], inputs["examples"])
    return plots.save_figure(fig, Path(path), dpi=110)


def _comparison(conn: Any, weighting: str, choice: Any) -> list[dict[str, Any]]:
    """Rows of the model comparison for every vehicle the database holds."""
    from dynamics.fit import table1
    from dynamics.fit.data import NoRunsError

    rows: list[dict[str, Any]] = []
    for label, degrees, state in COMPARED_FITS:
        try:
            rows += table1.compare_models(conn, label, degrees, state, weighting=weighting, choice=choice)
        except NoRunsError:
            continue
    return rows


def _print_text(table: dict[str, Any], comparison: list[dict[str, Any]], bounds: bool) -> None:
    """The table, the target checks and the comparison as text."""
    from dynamics.fit import table1

    for label, runs in table["runs"].items():
        print(f"{label} uses {runs}")
    print(f"objective of the solve (--weighting): {table['weighting']}")
    if bounds:
        print(
            "[min: lowest E of any coefficients with the cell's degrees; floor: lowest E of any Eq. 3"
            " with the row's n1, whatever n2, n3 (docs/fitting.md)]"
        )
    print(table1.format_table1(table))
    print()
    for label, t in table["targets"].items():
        bound = ""
        if "E_min_at_6_1_pct" in t:
            bound = (
                f" (attainable minimum {t['E_min_at_6_1_pct']:.2f} %,"
                f" floor for n1 = 6 {table1.format_pct(t['E_floor_at_n1_6_pct'])} %)"
            )
        print(
            f"{label}: E falls with n1: {t['E_falls_with_n1']};"
            f" E <= 5 % at (6,1): {t['E_le_5pct_at_6_1']}{bound};"
            f" below the paper in {t['below_paper_cells']}/{t['cells']} cells"
        )
    if comparison:
        print()
        print(table1.format_comparison(comparison))


def run(args: argparse.Namespace) -> int:
    from dynamics.commands.fit import run_choice
    from dynamics.errors import ConfigError
    from dynamics.files import check_output_path
    from dynamics.fit import table1
    from dynamics.sweep import database

    if args.plot and args.no_bounds:
        raise ConfigError("--plot", "draws the bounds; it cannot be combined with --no-bounds")
    if args.plot:
        check_output_path(args.plot, "--plot")
    choice = run_choice(args)
    with database.opened(args.db) as conn:
        table = table1.build_table1(conn, weighting=args.weighting, bounds=not args.no_bounds, choice=choice)
        written = _plot_bounds(conn, table, args.plot, choice) if args.plot else None
        comparison = _comparison(conn, args.weighting, choice) if args.compare else []
    if args.json:
        out = {"rows": list(table["rows"]), "targets": table["targets"], "weighting": table["weighting"],
               "runs": table["runs"]}
        if args.compare:
            out["comparison"] = comparison
        print(json.dumps(out, indent=1))
    else:
        _print_text(table, comparison, bounds=not args.no_bounds)
    if args.plot:
        print(f"wrote {written}", file=sys.stderr if args.json else sys.stdout)
    return 0
