"""Benchmarks of the limits pipeline: a_max evaluation rate, one Eq. 3 fit, and the V1+V2+V3 database build.

    .venv/bin/python bench/bench_fit.py [--db runs/maxaccel.db] [--build] [--workers N]

* a_max: ``load_limits(...).a_max(v, slope, load)`` on 1e6 random points (target >= 10 M/s);
  packaged V1 file if present, else a fit to the database, else to synthetic data.
* fit: one ``fit_power`` with degrees (6,1,1) and (8,2,2) incl. 5-fold CV (target < 1 s), with the
  default least-squares objective and with the Eq. 4 (linear programme) objective, on the
  database's V1 samples if ``--db`` holds them, else on N = 3238 synthetic samples.
* ``--build``: sweeps V1, V2 and V3 into a fresh temporary database (target <= 60 s).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dynamics.errors import ConfigError  # noqa: E402
from dynamics.fit import data as fit_data  # noqa: E402
from dynamics.fit import eq3 as fit  # noqa: E402
from dynamics.limits import FileProvenance, limits_from_dict, load_limits  # noqa: E402
from dynamics.sweep import database  # noqa: E402
from dynamics.sweep import runner as sweep  # noqa: E402


def _synthetic(n: int = 3238) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    v = rng.uniform(3, 55, n)
    s = rng.uniform(-6, 10, n)
    m = rng.uniform(0, 440, n)
    a = 4.5 * np.exp(-v / 25) - 0.17 * s - 1e-3 * m + 0.1 * np.sin(v / 3)
    return {"v_mps": v, "slope_deg": s, "load_kg": m, "a_mps2": a, "run_id": np.arange(n) // 35}


def _fit_data(db: str | None) -> tuple[dict[str, np.ndarray], str]:
    if db and Path(db).is_file():
        conn = database.connect(db, create=False)
        try:
            d = fit_data.select(conn, "V1")
            return d.columns, f"database {db} (V1)"
        except ConfigError:
            pass
        finally:
            conn.close()
    return _synthetic(), "synthetic N=3238"


def bench_fit(cols: dict[str, np.ndarray]) -> dict[str, float]:
    out = {}
    for weighting in ("relative", "eq4"):
        for degrees in ((6, 1, 1), (8, 2, 2)):
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                fit.fit_power(cols, cols["a_mps2"], degrees, groups=cols["run_id"], k_folds=5, weighting=weighting)
                best = min(best, time.perf_counter() - t0)
            suffix = "" if weighting == "relative" else f"_{weighting}"
            out[f"fit_{''.join(map(str, degrees))}{suffix}_s"] = best
    return out


def bench_eval(cols: dict[str, np.ndarray], n: int = 1_000_000) -> dict[str, float | str]:
    try:
        lim = load_limits("V1")
        origin = "packaged V1"
    except ConfigError:
        f = fit.fit_power(cols, cols["a_mps2"], (6, 1, 1), k_folds=0)
        lim = limits_from_dict(f.to_limits_dict(FileProvenance("V1", "bench", "bench", "")))
        origin = "fit (6,1,1)"
    rng = np.random.default_rng(1)
    v, s, m = rng.uniform(0, 55, n), rng.uniform(-6, 10, n), rng.uniform(0, 440, n)
    lim.a_max(v[:1000], s[:1000], m[:1000])  # compile / warm up
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        lim.a_max(v, s, m)
        best = min(best, time.perf_counter() - t0)
    out: dict[str, float | str] = {"a_max_evals_per_s": n / best, "a_max_limits": origin}
    spline_file = Path(__file__).resolve().parents[1] / "dynamics" / "data" / "limits_v1_gear_spline.json"
    if spline_file.is_file():
        spline = load_limits(str(spline_file))
        spline.a_max(v[:1000], s[:1000], m[:1000])
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            spline.a_max(v, s, m)
            best = min(best, time.perf_counter() - t0)
        out["a_max_gear_spline_evals_per_s"] = n / best
    return out


def bench_build(workers: int | None) -> dict[str, float | str]:
    out: dict[str, float | str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "bench.db"
        t_all = time.perf_counter()
        for name in ("v1", "v2", "v3"):
            t0 = time.perf_counter()
            try:
                rep = sweep.run_sweep(sweep.load_grid(name), db, workers=workers, progress=False)
            except ConfigError as err:  # e.g. a vehicle preset that does not exist yet
                out[f"build_{name}_error"] = str(err)
                continue
            out[f"build_{name}_s"] = time.perf_counter() - t0
            out[f"build_{name}_runs"] = rep.n_written
            out[f"build_{name}_samples"] = rep.n_samples_written
        out["build_total_s"] = time.perf_counter() - t_all
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--db", default="runs/maxaccel.db")
    parser.add_argument("--build", action="store_true", help="also time the V1+V2+V3 database build")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    cols, origin = _fit_data(args.db)
    result: dict[str, object] = {"fit_data": origin, "N": int(cols["a_mps2"].size)}
    result.update(bench_fit(cols))
    result.update(bench_eval(cols))
    if args.build:
        result.update(bench_build(args.workers))
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
