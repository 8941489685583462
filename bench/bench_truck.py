"""Benchmarks of the V3 tractor-semitrailer (18 DOF, fifth-wheel constraints).

    .venv/bin/python bench/bench_truck.py [--repeats 7] [--reference DOP853 Radau] [--append docs/benchmarks.md]

* wall time of a compiled full speed-up (fixed-step RK4, 5 ms; target ≤ 100 ms on one core), loaded
  and unloaded on the flat, after a warm-up run (numba compilation / cache load excluded);
* the constrained formulation against reference integrators: the same model through
  ``simulate_speed_up(..., integrator=...)`` with scipy's DOP853 / Radau at rtol 1e-8, atol 1e-10
  (pure-Python right-hand side, driveline switches as located events), compared on v(t), the
  0-60 km/h time and the fifth-wheel reactions' effect on the speed trace.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dynamics  # noqa: E402
from dynamics.sim import integrate as it  # noqa: E402
from dynamics.sim.manoeuvre import time_to_speed  # noqa: E402

T_COMPARE_S = 40.0


def wall_times(vehicle: dynamics.Vehicle, load_kg: float, repeats: int) -> tuple[list[float], dict[str, object]]:
    """Wall times [s] of ``repeats`` compiled speed-ups (after one warm-up) and the last summary."""
    dynamics.simulate_speed_up(vehicle, 0.0, load_kg)
    times = []
    summary: dict[str, object] = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = dynamics.simulate_speed_up(vehicle, 0.0, load_kg)
        times.append(time.perf_counter() - t0)
        summary = res.summary
    return times, summary


def compare(vehicle: dynamics.Vehicle, load_kg: float, methods: list[str]) -> list[str]:
    """Rows of the reference-integrator comparison (markdown)."""
    rows = []
    ref_opts = it.IntegratorOptions(rtol=1e-8, atol=1e-10, max_step_s=0.05)
    base = dynamics.simulate_speed_up(vehicle, 0.0, load_kg, t_max_s=T_COMPARE_S)
    grid = np.arange(1.0, T_COMPARE_S - 1.0, 0.5)
    v_base = np.interp(grid, base.series["t_s"], base.series["v_mps"])
    t60_base = time_to_speed(base.series["t_s"], base.series["v_mps"], 60 / 3.6)
    for dt in (0.0025,):
        fine = dynamics.simulate_speed_up(vehicle, 0.0, load_kg, t_max_s=T_COMPARE_S,
                                          options=it.IntegratorOptions(dt_s=dt))
        v_f = np.interp(grid, fine.series["t_s"], fine.series["v_mps"])
        t60 = time_to_speed(fine.series["t_s"], fine.series["v_mps"], 60 / 3.6)
        rows.append(f"| compiled RK4 dt = {dt * 1e3:g} ms | {fine.summary['wall_s']:.3f} | "
                    f"{np.max(np.abs(v_f - v_base)):.4f} | {t60:.3f} (5 ms: {t60_base:.3f}) | "
                    f"{fine.summary['energy_residual_rel']:.1e} |")
    for method in methods:
        t0 = time.perf_counter()
        ref = dynamics.simulate_speed_up(vehicle, 0.0, load_kg, integrator=method, t_max_s=T_COMPARE_S,
                                         options=ref_opts)
        wall = time.perf_counter() - t0
        v_r = np.interp(grid, ref.series["t_s"], ref.series["v_mps"])
        t60 = time_to_speed(ref.series["t_s"], ref.series["v_mps"], 60 / 3.6)
        rows.append(f"| {method} rtol 1e-8 | {wall:.1f} | {np.max(np.abs(v_r - v_base)):.4f} | "
                    f"{t60:.3f} (5 ms: {t60_base:.3f}) | {ref.summary['energy_residual_rel']:.1e} |")
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--reference", nargs="*", default=["DOP853", "Radau"])
    ap.add_argument("--append", type=Path, default=None, help="append the results to this markdown file")
    args = ap.parse_args(argv)
    v3 = dynamics.load_vehicle("v3_tractor_semitrailer")
    lines = [
        "",
        "## V3 tractor-semitrailer (18 DOF, constrained)",
        "",
        f"Command: `.venv/bin/python bench/bench_truck.py --append docs/benchmarks.md`; "
        f"{datetime.date.today().isoformat()}, {platform.processor() or platform.machine()}, "
        f"NUMBA_NUM_THREADS={os.environ['NUMBA_NUM_THREADS']} (one core; the CPU is shared with other jobs).",
        "",
        "Compiled full speed-up from rest on the flat (fixed-step RK4, 5 ms, 48 states, fifth-wheel "
        "reactions solved in every right-hand-side call; warm-up run excluded). Target ≤ 100 ms.",
        "",
        "| case | simulated time [s] | stop | wall min [ms] | wall median [ms] | RHS calls / s |",
        "|---|---|---|---|---|---|",
    ]
    for label, load in (("loaded 40 t", v3.payload_max_kg), ("unloaded 15.1 t", 0.0)):
        times, summary = wall_times(v3, load, args.repeats)
        t_end = float(summary["t_end_s"])  # type: ignore[arg-type]
        rate = 4 * t_end / 0.005 / min(times)
        lines.append(f"| {label} | {t_end:.1f} | {summary['stop_reason']} | {1e3 * min(times):.1f} | "
                     f"{1e3 * statistics.median(times):.1f} | {rate / 1e6:.2f} M |")
    lines += [
        "",
        f"Constrained formulation against reference integrators: loaded, flat, first {T_COMPARE_S:g} s "
        "(launch and 7 shifts). Max |Δv| against the compiled 5 ms run on a 0.5 s grid.",
        "",
        "| integrator | wall [s] | max abs Δv [m/s] | t 0-60 km/h [s] | energy residual |",
        "|---|---|---|---|---|",
    ]
    lines += compare(v3, v3.payload_max_kg, args.reference)
    text = "\n".join(lines) + "\n"
    print(text)
    if args.append is not None:
        with args.append.open("a") as fh:
            fh.write(text)


if __name__ == "__main__":
    main()
