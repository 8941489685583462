"""``maxaccel fit``: fit Eq. 3 to the database and write a coefficient file."""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

HELP = "fit the paper's Eq. 3 polynomial to the database and write a coefficient JSON file"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", required=True, help="SQLite database file")
    parser.add_argument("--vehicle", required=True, help="category label (V1, V2, V3) or vehicle name")
    parser.add_argument(
        "--degrees",
        default=None,
        help="--model power: n1,n2,n3 for (v, slope, load), default 6,1,1; two values fit (v, slope) and need"
        " --load. Not for --model gear_spline (its bases are fixed; --load drops its load axis)",
    )
    parser.add_argument(
        "--load",
        default=None,
        help="only runs at this load: unloaded, loaded or kg (V3 reading of the paper's r = 1)",
    )
    parser.add_argument("--surface", default="dry_asphalt", help="surface of the runs to fit")
    parser.add_argument(
        "--category",
        default=None,
        help="category written to the file (default: the label, plus -unloaded/-loaded)",
    )
    parser.add_argument("--folds", type=int, default=5,
                        help=f"k of the k-fold cross-validated E: 0 (off) or 2…{MAX_FOLDS}, at most the number of runs")
    parser.add_argument(
        "--model",
        choices=("power", "gear_spline"),
        default="power",
        help="power: the paper's Eq. 3 (default); gear_spline: the beyond-the-paper model",
    )
    parser.add_argument(
        "--weighting",
        choices=("relative", "uniform", "eq4"),
        default=None,
        help="Eq. 3 (--model power) only: objective of the solve. relative: least squares weighted by"
        " 1/|a_k| (default); uniform: ordinary least squares; eq4: not least squares, minimizes E of"
        " Eq. 4 itself by linear programming",
    )
    add_run_choice(parser)
    parser.add_argument("--out", required=True, help="coefficient file to write")


def add_run_choice(parser: argparse.ArgumentParser) -> None:
    """``--model-version`` and ``--vehicle-sha256``: which runs of a database that holds several sets."""
    parser.add_argument("--model-version", action="append", default=None, metavar="VERSION",
                        help="use only runs of this model version (repeatable); needed when the database holds"
                        " several for the vehicle")
    parser.add_argument("--vehicle-sha256", action="append", default=None, metavar="HEX",
                        help="use only runs of the vehicle parameter set with this SHA-256 (a prefix of >= 6 hex"
                        " digits; repeatable); needed when one vehicle name was swept with several spec sheets")


def run_choice(args: argparse.Namespace) -> Any:
    """The :class:`dynamics.fit.data.RunChoice` of ``--model-version`` / ``--vehicle-sha256``."""
    from dynamics.fit.data import RunChoice

    return RunChoice(tuple(args.model_version or ()), tuple(args.vehicle_sha256 or ()))


#: most folds of the cross-validation
MAX_FOLDS = 20
#: most coefficients of an Eq. 3 fit, ∏(n_i + 1): (8, 2, 2) has 81; beyond this the solve's time and
#: memory grow without use (the degrees themselves are 0…20, dynamics.fit.eq3.parse_degrees)
MAX_COEFFICIENTS = 1000


def _check_options(args: argparse.Namespace) -> tuple[int, ...]:
    """The Eq. 3 degrees, after every option is checked against the others and its range."""
    from dynamics.errors import ConfigError
    from dynamics.fit import eq3 as fit

    if args.model == "gear_spline":
        if args.degrees is not None:
            raise ConfigError("--degrees", "applies to --model power only: gear_spline's bases are fixed (B-splines "
                                           "with knots at the shift speeds); --load drops its load axis")
        if args.weighting is not None:
            raise ConfigError("--weighting", "applies to --model power only (gear_spline is ordinary least squares)")
    degrees = fit.parse_degrees(args.degrees or "6,1,1")
    if len(degrees) > 3:
        raise ConfigError("degrees", "at most three: n1,n2,n3")
    n_coefficients = int(np.prod([d + 1 for d in degrees]))
    if n_coefficients > MAX_COEFFICIENTS:
        raise ConfigError("--degrees", f"{args.degrees} gives {n_coefficients} coefficients, "
                                       f"more than {MAX_COEFFICIENTS}")
    if args.folds != 0 and not 2 <= args.folds <= MAX_FOLDS:
        raise ConfigError("--folds", f"must be 0 (no cross-validation) or 2…{MAX_FOLDS}, got {args.folds}")
    return degrees


def run(args: argparse.Namespace) -> int:
    from dynamics.errors import ConfigError
    from dynamics.files import check_output_path
    from dynamics.fit import data as fit_data
    from dynamics.fit import eq3 as fit
    from dynamics.limits import FileProvenance, limits_from_dict
    from dynamics.sweep import database

    degrees = _check_options(args)
    out = check_output_path(args.out, "--out")
    with database.opened(args.db) as conn:
        data = fit_data.select(conn, args.vehicle, surface=args.surface, load_state=args.load, choice=run_choice(args))
    print(f"using {data.describe()}")
    if args.folds > data.n_runs:
        raise ConfigError("--folds", f"{args.folds} folds need at least {args.folds} runs; the fit has {data.n_runs}")
    if args.model == "power" and len(degrees) < 3 and args.load is None and np.unique(data.columns["load_kg"]).size > 1:
        raise ConfigError("degrees", "a fit without the load axis needs --load (the runs have several loads)")
    result: Any
    if args.model == "gear_spline":
        result = _fit_gear_spline(data.columns, data.columns["a_mps2"], use_load=args.load is None,
                                  groups=data.columns["run_id"], k_folds=args.folds)
    else:
        result = fit.fit_power(
            data.columns,
            data.columns["a_mps2"],
            degrees,
            ("v_mps", "slope_deg", "load_kg")[: len(degrees)],
            groups=data.columns["run_id"],
            k_folds=args.folds,
            weighting=args.weighting or "relative",
        )
    category = args.category or (data.category + (f"-{args.load}" if args.load in ("unloaded", "loaded") else ""))
    doc = result.to_limits_dict(
        FileProvenance(
            category=category,
            vehicle=data.vehicle,
            model_version=data.model_version,
            source_db_sha256=data.source_sha256,
            code_version=database.code_version(),
            created_utc=datetime.now(UTC).isoformat(timespec="seconds"),
            extra={"fit": {"surface": args.surface, "load": args.load, "db": Path(args.db).name,
                           "runs": data.n_runs, "vehicle_sha256": data.vehicle_sha256}},
        )
    )
    limits_from_dict(doc, args.out)  # the file must load
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n")
    e = result.errors
    cv = "—" if e.cv_E_pct is None else f"{e.cv_E_pct:.2f} %"
    model = args.model + ("" if args.model == "gear_spline" else f" degrees {list(degrees)}")
    print(
        f"{category} {model}: N={e.N}, E={e.E_pct:.2f} % ({e.n_near_zero} samples with "
        f"|a| < {e.a_eps_mps2} m/s² left out), CV E={cv}, RMSE={e.rmse_mps2:.4f} m/s², "
        f"max|err|={e.max_abs_mps2:.3f} m/s² -> {out}"
    )
    return 0


def _fit_gear_spline(data: Any, a_mps2: Any, *, use_load: bool, groups: Any, k_folds: int) -> Any:
    """The gear_spline model (imported only when asked for); ``use_load``: with its load axis."""
    from dynamics.fit.gear_spline import fit_gear_spline

    return fit_gear_spline(data, a_mps2, use_load=use_load, groups=groups, k_folds=k_folds)
