"""``maxaccel sweep``: run a parameter grid of full-throttle speed-ups into the database."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from dynamics.errors import ConfigError

HELP = "simulate a grid of speed-ups (slope × load × surface) into the SQLite database"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--vehicle",
        required=True,
        help="category label of a grid (V1, V2, V3), a vehicle preset or a vehicle file",
    )
    parser.add_argument("--db", required=True, help="SQLite database file (created if missing)")
    parser.add_argument(
        "--grid",
        default=None,
        help="grid name in configs/sweeps/ or a YAML path (default: the one named like --vehicle)",
    )
    parser.add_argument(
        "--workers", type=int, default=None, help="local worker processes, 1…4 × the cores (default: all cores)"
    )
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray address: auto, HOST:PORT, or omit to start one")
    parser.add_argument("--limit", type=int, default=None, help="run at most this many new grid points (>= 0)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    # module:function replacing the simulator / vehicle loader (tests): only the documented
    # allow-list (dynamics.sweep.runner.ALLOWED_CALLABLES) unless --allow-import is given too
    parser.add_argument("--simulate", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--loader", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--allow-import", action="store_true", help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    from dynamics.files import check_output_path
    from dynamics.sweep import runner as sweep

    sweep.check_knobs(args.workers, args.limit)
    if args.address is not None and args.backend != "ray":
        raise ConfigError("--address", "applies to --backend ray only")
    check_output_path(args.db, "db")
    grid = sweep.load_grid(args.grid) if args.grid else sweep.grid_for(args.vehicle)
    vehicle_ref = args.vehicle
    if vehicle_ref.lower() in (grid.category.lower(), grid.name.lower()):
        vehicle_ref = grid.vehicle

    def injected(ref: str | None, flag: str) -> Any:
        return None if ref is None else sweep.resolve_callable(ref, flag, allow_import=args.allow_import)

    report = sweep.run_sweep(
        grid,
        args.db,
        vehicle_ref=vehicle_ref,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        simulate=injected(args.simulate, "--simulate"),
        loader=injected(args.loader, "--loader"),
        progress=not args.no_progress,
        limit=args.limit,
    )
    print(
        f"{grid.category}: {report.n_total} grid points, {report.n_existing} already in {args.db}, "
        f"{report.n_written} written ({report.n_samples_written} samples), {report.n_failed} failed, "
        f"{report.wall_s:.1f} s"
    )
    for line in report.failures[:20]:
        print(f"  failed: {line}", file=sys.stderr)
    return 1 if report.n_failed else 0
