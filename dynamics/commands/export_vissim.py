"""``maxaccel export-vissim``: write Vissim maximum-acceleration functions (speed km/h vs m/s²)."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "write Vissim maximum-acceleration functions (x km/h, y/yMin/yMax m/s²) as CSV"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", required=True, help="V1, V2, V3, V3-loaded, V3-unloaded or a coefficient file")
    parser.add_argument("--load-kg", type=float, nargs="+", required=True, help="one or more additional loads [kg]")
    slope = parser.add_mutually_exclusive_group()
    slope.add_argument("--slope-deg", type=float, default=None, help="one slope class at this slope [deg]")
    slope.add_argument("--slope-bins", type=float, nargs="+", default=None, metavar="DEG",
                       help="ascending slope-class edges [deg] (midpoint slope per class)")
    parser.add_argument("--step-kmh", type=float, default=5.0, help="speed grid step [km/h], 0.1…50")
    parser.add_argument("--out", required=True, help="output .csv")


def run(args: argparse.Namespace) -> int:
    from dynamics.export.sumo import slope_classes
    from dynamics.export.vissim import functions_csv, make_functions
    from dynamics.files import check_output_path
    from dynamics.limits import load_limits

    out = check_output_path(Path(args.out), "--out")
    limits = load_limits(args.category)
    functions = make_functions(limits, args.load_kg, slope_classes(args.slope_deg, args.slope_bins), args.step_kmh)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(functions_csv(functions))
    for f in functions:
        print(f"function {f.number}: {f.name} ({len(f.points)} points, gradient {f.gradient_pct:+g} %)")
    print(out)
    return 0
