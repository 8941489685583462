"""Benchmark: one full V1 speed-up on a flat dry road with every integrator, side by side.

Reports wall time per run and the error against a tight reference (compiled RK4 at 0.25 ms, checked
against DOP853 at rtol 1e-10) for the 0-100 km/h time and the speed trace, plus the speed-up of
the compiled path over scipy LSODA and Radau with the pure-Python right-hand side, and the start-up
time of `maxaccel simulate`. Pinned to one core.

    python bench/bench_integrators.py [--repeat 20] [--markdown]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

from dynamics import load_vehicle, simulate_speed_up
from dynamics.sim.integrate import SCIPY_METHODS, IntegratorOptions


def fixed_step_ms(vehicle) -> float:
    """The automatic fixed step the compiled path uses for this vehicle on the flat [ms]."""
    from dynamics import steady_top_speed_mps
    from dynamics.sim.integrate import auto_step_s

    return 1000 * auto_step_s(vehicle.tyre.relaxation_length_m, steady_top_speed_mps(vehicle))


def speed_trace_error(ref, res) -> float:
    """RMS speed difference [m/s] over the common time span."""
    t_end = min(ref.series["t_s"][-1], res.series["t_s"][-1])
    grid = np.arange(0.0, t_end, 0.05)
    a = np.interp(grid, ref.series["t_s"], ref.series["v_mps"])
    b = np.interp(grid, res.series["t_s"], res.series["v_mps"])
    return float(np.sqrt(np.mean((a - b) ** 2)))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=20, help="runs of the compiled path (median reported)")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    vehicle = load_vehicle("v1_pc_si")
    simulate_speed_up(vehicle)  # load the compiled kernels from the cache (or compile them)

    ref = simulate_speed_up(vehicle, options=IntegratorOptions(dt_s=0.00025))
    check = simulate_speed_up(vehicle, integrator="DOP853", options=IntegratorOptions(rtol=1e-10, atol=1e-10))
    ref_t100 = ref.summary["t_0_100_s"]
    rows = []

    walls = []
    for _ in range(args.repeat):
        r = simulate_speed_up(vehicle)
        walls.append(r.summary["wall_s"])
    rows.append((f"compiled (RK4, automatic step {fixed_step_ms(vehicle):g} ms, numba)", statistics.median(walls), r))
    for dt in (0.002, 0.005):
        walls = []
        for _ in range(max(3, args.repeat // 4)):
            r = simulate_speed_up(vehicle, options=IntegratorOptions(dt_s=dt))
            walls.append(r.summary["wall_s"])
        rows.append((f"compiled (RK4 {dt * 1000:g} ms)", statistics.median(walls), r))
    r = simulate_speed_up(vehicle, integrator="rk4")
    rows.append((f"rk4 ({fixed_step_ms(vehicle):g} ms, Python RHS)", r.summary["wall_s"], r))
    for method in SCIPY_METHODS:
        r = simulate_speed_up(vehicle, integrator=method)
        rows.append((f"{method} (rtol 1e-6, Python RHS)", r.summary["wall_s"], r))

    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "agents.cli", "simulate", "--vehicle", "v1_pc_si", "--json"],
        check=True,
        capture_output=True,
    )
    startup = time.perf_counter() - t0

    compiled_wall = rows[0][1]
    by_name = {name.split(" ")[0]: wall for name, wall, _ in rows}
    lines = [
        f"date: {datetime.date.today().isoformat()}  python {platform.python_version()}  "
        f"machine {platform.machine()}  command: python bench/bench_integrators.py --repeat {args.repeat}",
        f"reference: compiled RK4 dt=0.25 ms, 0-100 km/h = {ref_t100:.4f} s; DOP853 rtol 1e-10 gives "
        f"{check.summary['t_0_100_s']:.4f} s ({(check.summary['t_0_100_s'] / ref_t100 - 1) * 100:+.3f} %)",
        "",
        "| integrator | wall per run [ms] | 0-100 km/h [s] | error vs reference [%] | speed-trace RMS error [m/s] "
        "| compiled speed-up [×] |",
        "|---|---|---|---|---|---|",
    ]
    for name, wall, r in rows:
        err = (r.summary["t_0_100_s"] / ref_t100 - 1) * 100
        lines.append(
            f"| {name} | {wall * 1000:.1f} | {r.summary['t_0_100_s']:.4f} | {err:+.3f} | "
            f"{speed_trace_error(ref, r):.4f} | {wall / compiled_wall:.0f} |"
        )
    lines += [
        "",
        f"compiled vs LSODA: {by_name['LSODA'] / compiled_wall:.0f}×, "
        f"vs Radau: {by_name['Radau'] / compiled_wall:.0f}× "
        "(target ≥ 50×); compiled per run: "
        f"{compiled_wall * 1000:.1f} ms (target ≤ 25 ms)",
        f"`maxaccel simulate --vehicle v1_pc_si` start-to-exit with a warm JIT cache: {startup:.2f} s (target ≤ 3 s)",
    ]
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
