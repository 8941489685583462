"""``maxaccel fit``: fit Eq. 3 to the database and write a coefficient file."""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

HELP = "fit the paper's Eq. 3 polynomial to the database and write a coefficient JSON file"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", required=True, help="SQLite database file")
    parser.add_argument("--vehicle", required=True, help="category label (V1, V2, V3) or vehicle name")
    parser.add_argument(
        "--degrees",
        default="6,1,1",
        help="n1,n2,n3 for (v, slope, load); two values fit (v, slope) and need --load",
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
    parser.add_argument("--folds", type=int, default=5, help="k of the k-fold cross-validated E (0: off)")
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
    parser.add_argument("--out", required=True, help="coefficient file to write")


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from dynamics.errors import ConfigError
    from dynamics.fit import data as fit_data
    from dynamics.fit import eq3 as fit
    from dynamics.limits import FileProvenance, limits_from_dict
    from dynamics.sweep import database

    degrees = fit.parse_degrees(args.degrees)
    variables = ("v_mps", "slope_deg", "load_kg")[: len(degrees)]
    if len(degrees) > 3:
        raise ConfigError("degrees", "at most three: n1,n2,n3")
    conn = database.connect(args.db, create=False)
    try:
        data = fit_data.select(conn, args.vehicle, surface=args.surface, load_state=args.load)
    finally:
        conn.close()
    if len(degrees) < 3 and args.load is None and np.unique(data.columns["load_kg"]).size > 1:
        raise ConfigError("degrees", "a fit without the load axis needs --load (the runs have several loads)")
    if args.model == "gear_spline" and args.weighting is not None:
        raise ConfigError("--weighting", "applies to --model power only (gear_spline is ordinary least squares)")
    result: Any
    if args.model == "gear_spline":
        result = _fit_gear_spline(
            data.columns, data.columns["a_mps2"], degrees, variables, groups=data.columns["run_id"], k_folds=args.folds
        )
    else:
        result = fit.fit_power(
            data.columns,
            data.columns["a_mps2"],
            degrees,
            variables,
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
            extra={"fit": {"surface": args.surface, "load": args.load, "db": Path(args.db).name}},
        )
    )
    limits_from_dict(doc, args.out)  # the file must load
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n")
    e = result.errors
    cv = "—" if e.cv_E_pct is None else f"{e.cv_E_pct:.2f} %"
    print(
        f"{category} {args.model} degrees {list(degrees)}: N={e.N}, E={e.E_pct:.2f} % ({e.n_near_zero} samples with "
        f"|a| < {e.a_eps_mps2} m/s² left out), CV E={cv}, RMSE={e.rmse_mps2:.4f} m/s², "
        f"max|err|={e.max_abs_mps2:.3f} m/s² -> {out}"
    )
    return 0


def _fit_gear_spline(data: Any, a_mps2: Any, degrees: Any, variables: Any, *, groups: Any, k_folds: int) -> Any:
    """Adapter: the gear_spline model with the load axis iff three variables are asked for."""
    from dynamics.fit.gear_spline import fit_gear_spline

    return fit_gear_spline(data, a_mps2, use_load=len(variables) == 3, groups=groups, k_folds=k_folds)
