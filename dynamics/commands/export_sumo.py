"""``maxaccel export-sumo``: write SUMO vTypes with speed-dependent maximal-acceleration profiles."""

from __future__ import annotations

import argparse
import datetime as dt
import sys
from pathlib import Path

HELP = "write SUMO vTypes (speedTable + maxAccelProfile, SUMO >= 1.23) from a fitted limit"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", required=True, help="V1, V2, V3, V3-loaded, V3-unloaded or a coefficient file")
    parser.add_argument("--load-kg", type=float, required=True, help="additional load [kg]")
    slope = parser.add_mutually_exclusive_group()
    slope.add_argument("--slope-deg", type=float, default=None, help="one slope class at this slope [deg, + uphill]")
    slope.add_argument("--slope-bins", type=float, nargs="+", default=None, metavar="DEG",
                       help="ascending slope-class edges [deg]; one vType per class (midpoint slope)")
    parser.add_argument("--out", required=True, help="output .rou.xml")
    parser.add_argument("--decel-mps2", type=float, default=None, help="override SUMO decel [m/s²]")
    parser.add_argument("--emergency-decel-mps2", type=float, default=None, help="override SUMO emergencyDecel [m/s²]")
    parser.add_argument("--sigma", type=float, default=None, help="write Krauss sigma (driver imperfection)")
    parser.add_argument("--net", default=None, help="optional .net.xml: also write OUT.edge_types.csv (edge → vType)")


def run(args: argparse.Namespace) -> int:
    from dynamics.errors import ConfigError
    from dynamics.export.sumo import check_sigma, edge_vtype_map, make_vtypes, routes_xml, slope_classes
    from dynamics.files import check_output_path
    from dynamics.limits import load_limits

    out = Path(args.out)
    if not out.name.endswith(".xml"):
        raise ConfigError("out", f"{out} should be a SUMO routes file (*.rou.xml)")
    check_sigma(args.sigma)
    check_output_path(out, "--out")
    csv_path = out.with_name(out.name.removesuffix(".xml").removesuffix(".rou") + ".edge_types.csv")
    if args.net:
        check_output_path(csv_path, "--net")
    limits = load_limits(args.category)
    if limits.domain("load_kg")[0] == float("-inf"):
        print(f"note: {limits.category} was fitted at a fixed load; --load-kg {args.load_kg:g} is recorded only",
              file=sys.stderr)
    classes = slope_classes(args.slope_deg, args.slope_bins)
    vtypes = make_vtypes(limits, args.load_kg, classes, args.decel_mps2, args.emergency_decel_mps2)
    stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    comment = (f"maxaccel export-sumo {' '.join(sys.argv[2:]) if len(sys.argv) > 2 else ''} ({stamp}); "
               "needs SUMO >= 1.23; the profile ignores edge slope: one vType per slope class")
    mapping = edge_vtype_map(args.net, vtypes) if args.net else None  # a bad network: nothing is written
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(routes_xml(vtypes, args.sigma, comment=comment))
    for vt in vtypes:
        p = vt.profile
        print(f"{vt.type_id}: {len(p.speeds_mps)} points, maxSpeed {p.max_speed_mps:g} m/s, "
              f"table error <= {p.max_interp_error_mps2:.4f} m/s²")
    if mapping is not None:
        csv_path.write_text("edge_id,vtype_id\n" + "".join(f"{e},{t}\n" for e, t in sorted(mapping.items())))
        print(csv_path)
    print(out)
    return 0
