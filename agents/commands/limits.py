"""``maxaccel limits``: a vehicle of your own into one coefficient file the environments load, and its audit.

The sweep, the envelope runs, the fits and the file are :mod:`dynamics.commands.limits` (resumable
through ``--db``); this command then audits the file end to end against the simulator on
``--audit-n`` random conditions of the vehicle (:func:`envs.audit.audit_vehicle_file`: the bound the
environments apply under each model the file carries, the envelope, Eq. 3 and gear_spline, against
full-throttle speed-ups), prints the figures as ``maxaccel audit-limits`` does, and records them in the
file (``audit``). It lives here, not in ``dynamics``, because the audit uses the environments' bound.

The file is then a category of every environment through config ``categories`` (:mod:`envs.user_categories`;
README, "From a spec sheet to your vehicle in traffic", with the tiny grid ``configs/limits/tiny.yaml``).
"""

from __future__ import annotations

import argparse
from typing import Any

HELP = ("sweep, tabulate and fit a vehicle of your own (a spec sheet) into one coefficient file the environments "
        "load, and audit it")
#: most audit conditions (each is one speed-up run)
MAX_AUDIT_N = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from dynamics.commands import limits

    limits.add_arguments(parser)
    parser.add_argument("--audit-n", type=int, default=500,
                        help="random conditions of the end-to-end audit (0: no audit; default 500)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the audit's conditions")


def _check(args: argparse.Namespace) -> None:
    from dynamics.errors import ConfigError

    if not 0 <= args.audit_n <= MAX_AUDIT_N:
        raise ConfigError("--audit-n", f"must be 0..{MAX_AUDIT_N} conditions, got {args.audit_n}")
    if not 0 <= args.seed < 2**32:
        raise ConfigError("--seed", f"must be 0..2**32-1, got {args.seed}")


def audit(built: Any, n: int, seed: int, workers: int, progress: bool) -> dict[str, Any]:
    """The audit report of the file ``built`` wrote (every model it carries)."""
    from dynamics.limits import MODELS
    from envs.audit import audit_vehicle_file

    return audit_vehicle_file(built.vehicle_ref, str(built.out), list(MODELS), n, seed, workers=workers,
                              progress=progress)


def run(args: argparse.Namespace) -> int:
    import os

    from agents.commands.audit_limits import format_load_bands, format_rows
    from dynamics.commands import limits
    from dynamics.sweep.database import code_version

    _check(args)
    built = limits.build(args)
    for line in built.lines:
        print(line)
    if args.audit_n == 0:
        return 0
    report = audit(built, args.audit_n, args.seed, args.workers or os.cpu_count() or 1, not args.no_progress)
    report["code_version"] = code_version()
    limits.write_limits_file({**built.doc, "audit": report}, built.out)
    print(f"\nEnd-to-end audit of {built.out} ({args.audit_n} random conditions of {built.vehicle.name}, seed "
          f"{args.seed}; the bound the environments apply against the simulator):\n")
    print(format_rows(report))
    print()
    print(format_load_bands(report))
    return 0
