"""``maxaccel export``: write the database's runs and samples as CSV or Parquet."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "export the simulation database (runs, samples) to CSV or Parquet"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", required=True, help="SQLite database file")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv")
    parser.add_argument("--out", default=None, help="output folder (default: beside the database)")


def run(args: argparse.Namespace) -> int:
    from dynamics.sweep.export_db import export_db

    out_dir = Path(args.out) if args.out else Path(args.db).resolve().parent
    paths = export_db(args.db, out_dir, args.format)
    for p in paths:
        print(p)
    return 0
