"""``maxaccel sweep``: run a parameter grid of full-throttle speed-ups into the database."""

from __future__ import annotations

import argparse
import sys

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
        "--workers", type=int, default=None, help="local worker processes (default: all cores)"
    )
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray address: auto, HOST:PORT, or omit to start one")
    parser.add_argument("--limit", type=int, default=None, help="run at most this many new grid points")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--simulate", default=None, help=argparse.SUPPRESS)  # module:function, for tests
    parser.add_argument("--loader", default=None, help=argparse.SUPPRESS)  # module:function, for tests


def run(args: argparse.Namespace) -> int:
    from dynamics.sweep import runner as sweep

    if args.workers is not None and args.workers < 1:
        raise ConfigError("workers", "must be >= 1")
    grid = sweep.load_grid(args.grid) if args.grid else sweep.grid_for(args.vehicle)
    vehicle_ref = args.vehicle
    if vehicle_ref.lower() in (grid.category.lower(), grid.name.lower()):
        vehicle_ref = grid.vehicle
    report = sweep.run_sweep(
        grid,
        args.db,
        vehicle_ref=vehicle_ref,
        workers=args.workers,
        backend=args.backend,
        address=args.address,
        simulate=sweep.resolve_callable(args.simulate) if args.simulate else None,
        loader=sweep.resolve_callable(args.loader) if args.loader else None,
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
