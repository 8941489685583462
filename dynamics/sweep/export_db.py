"""Export the simulation database to flat files: ``<stem>_runs.{csv,parquet}`` and
``<stem>_samples.{csv,parquet}`` (samples joined with their run's slope [deg], load [kg],
surface, vehicle, category, model version and integrator)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from dynamics.files import check_output_path
from dynamics.sweep import database


def _run_columns(runs: list[dict[str, Any]]) -> dict[str, list[Any]]:
    names = list(runs[0]) if runs else ["run_id"]
    return {n: [r[n] for r in runs] for n in names}


def _sample_columns(conn: Any) -> dict[str, list[Any]]:
    cols = database.query_samples(conn)
    return {k: (v.tolist() if isinstance(v, np.ndarray) else list(v)) for k, v in cols.items()}


def _write_csv(path: Path, columns: dict[str, list[Any]]) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        writer.writerows(zip(*columns.values(), strict=True))


def _write_parquet(path: Path, columns: dict[str, list[Any]]) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ConfigError("format", "parquet needs pyarrow (pip install 'maxaccel[export]')") from None
    pq.write_table(pa.table(columns), str(path))


def export_db(db_path: str | Path, out_dir: str | Path, fmt: str = "csv") -> list[Path]:
    """Write runs and samples of ``db_path`` into ``out_dir`` as ``fmt`` (csv|parquet), after checking
    that both files can be written. Returns the written paths."""
    if fmt not in ("csv", "parquet"):
        raise ConfigError("format", f"{fmt!r} is not one of csv, parquet")
    stem = Path(db_path).stem
    paths = [check_output_path(Path(out_dir) / f"{stem}_{name}.{fmt}", "--out") for name in ("runs", "samples")]
    with database.opened(db_path) as conn:
        runs = _run_columns(database.query_runs(conn))
        samples = _sample_columns(conn)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    writer = _write_csv if fmt == "csv" else _write_parquet
    for path, cols in zip(paths, (runs, samples), strict=True):
        writer(path, cols)
    return paths
