"""The main job, ``make demo``: from vehicle physics to what realistic limits change in RL policies.

1. simulate full-throttle speed-ups of V1 and V2 (flat and 6° upgrade) and V3 (empty and loaded);
2. read the shipped coefficient files and print a_max(v) for a few conditions (envelope and Eq. 3);
3. build ``maxaccel/IntersectionDeparture-v0``;
4. evaluate the shipped PPO policies (trained under stock and under realistic limits) and the
   non-learning baselines, under stock and realistic limits, on two test conditions;
5. print the comparison table;
6. write the plots and a GIF of one departure episode to ``demo_output/``.

Everything runs on shipped files; nothing is trained or fitted here. ``--episodes`` sets the
evaluation budget per cell (default 100, about 40 s on 2 cores; the demo stays well under 5 minutes). The
cells are the first episodes of the splits experiment's cells (docs/results/departure_splits_findings.md, 5 000
episodes per trained cell), which is where the conclusions come from.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from envs.departure.splits import SPLITS

OUT = Path("demo_output")
#: two of the splits experiment's vehicle conditions (configs/experiments/departure_splits.yaml): the ``hard``
#: split's scene with the ego fixed
CONDITIONS = {
    "car, flat": {"split": "hard", "ego_category": "V1", "ego_load_kg": 0.0, "grade_pct": 0.0},
    "loaded V3, +6 % upgrade": {"split": "hard", "ego_category": "V3", "ego_load_kg": 24925.0, "grade_pct": 6.0},
}
POLICIES = ("shipped:stock-ppo", "shipped:realistic-ppo")
BASELINES = ("physics_aware", "critical_gap", "full_throttle")
#: the ``hard`` split's first published scenario seed: episode i of a demo cell is episode i of the experiment's
#: cell (docs/results/departure_splits.md), so the demo's figures are its first episodes
EVAL_SEED = SPLITS["hard"].eval_seeds.start


def simulate_stage() -> None:
    """Full-throttle speed-ups of the three vehicles, printed as a table and plotted."""
    from dynamics import load_vehicle, simulate_speed_up
    from dynamics.commands.simulate import print_table
    from dynamics.plots.paper import plot_speed_up

    cars = [load_vehicle("v1_pc_si"), load_vehicle("v2_pc_ci")]
    summaries = []
    for slope in (0.0, 6.0):
        results = [simulate_speed_up(v, slope_deg=slope) for v in cars]
        summaries += [r.summary for r in results]
        plot_speed_up(cars, results, slope, 0.0, OUT / f"speed_up_cars_slope_{slope:g}deg.png")
    truck = load_vehicle("v3_tractor_semitrailer")
    for load in (0.0, truck.payload_max_kg):
        summaries.append(simulate_speed_up(truck, slope_deg=0.0, load_kg=load).summary)
    print("== 1. full-throttle speed-up, dry asphalt ==")
    print_table(summaries)


def limits_stage() -> None:
    """a_max(v) [m/s²] from the shipped coefficient files for a few grades and loads, under the envs'
    default model (the tabulated envelope) and the paper's Eq. 3."""
    import numpy as np

    from dynamics import load_limits
    from dynamics.limits import packaged_name
    from envs.accel_limits import DEFAULT_MODEL

    v = np.array([0.0, 5.0, 10.0, 15.0, 20.0])
    print("\n== 2. a_max [m/s²] from the shipped coefficient files (dry asphalt) ==")
    print("category, slope, load, model          " + "  ".join(f"{x:>5.0f} m/s" for x in v))
    for cat, slope, load in (("V1", 0.0, 0.0), ("V1", 4.6, 0.0), ("V3", 0.0, 24925.0), ("V3", 3.4, 24925.0)):
        for model in (DEFAULT_MODEL, "eq3"):
            a = load_limits(packaged_name(cat, model)).a_max(v, slope, load)
            print(f"{cat}, {slope:4.1f}°, {load:7.0f} kg, {model:9s}" + "  ".join(f"{x:9.2f}" for x in a))


def evaluate_stage(episodes: int) -> list[dict[str, Any]]:
    """Every shipped policy and baseline under stock and realistic limits on every demo condition."""
    from agents.baselines import BASELINE_PREFIX, ENV_ID
    from agents.evaluate import evaluate_policy
    from agents.policies import shipped_names

    missing = [p for p in POLICIES if p.split(":", 1)[1] not in shipped_names()]
    if missing:
        print(f"(shipped policies missing: {', '.join(missing)}; evaluating the baselines only)", file=sys.stderr)
    specs = [p for p in POLICIES if p not in missing] + [BASELINE_PREFIX + b for b in BASELINES]
    print(f"\n== 3-5. {ENV_ID}: {episodes} seeded episodes per cell, on the hard split's scene (stop sign, "
          "600-1500 veh/h, inattentive drivers, occluded corners) ==", flush=True)
    print("(one training seed per policy and the first episodes of the experiment's cells: indicative only; the "
          "10-seed x 5000-episode results are in docs/results/departure_splits_findings.md)", flush=True)
    rows = []
    for cond, overrides in CONDITIONS.items():
        for limits in ("stock", "realistic"):
            config = {"acceleration_limits": limits, "action_type": "continuous", **overrides}
            for spec in specs:  # a policy's training config, with ``config`` merged over it (resolve_actor)
                summary = evaluate_policy(spec, ENV_ID, {"config": config}, seeds=[EVAL_SEED], episodes=episodes)
                rows.append({"condition": cond, "limits": limits, **summary})
    return rows


def print_comparison(rows: list[dict[str, Any]]) -> None:
    """Efficiency (safe success, success, time to clear) and safety (collisions, hard braking imposed on
    the priority traffic) of every demo cell."""
    from agents.evaluate import format_value

    header = (f"{'condition':<24} {'limits':<10} {'policy':<26} {'safe succ.':>10} {'success':>8} {'clear [s]':>9} "
              f"{'collisions':>10} {'hard brake':>10}")
    print(header)
    print("-" * len(header))
    for r in rows:
        clear = format_value(r["time_to_clear_s"], "{:.1f}")
        safe, hard = (format_value(r[k], "{:.0%}") for k in ("safe_success_rate", "hard_braking_rate"))
        print(f"{r['condition']:<24} {r['limits']:<10} {r['policy']:<26} {safe:>10} {r['success_rate']:>8.0%} "
              f"{clear:>9} {r['collision_rate']:>10.0%} {hard:>10}")


def plot_comparison(rows: list[dict[str, Any]], out: Path) -> None:
    """Grouped bars of success and collision rate [%] per demo cell."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    policies = list(dict.fromkeys(r["policy"] for r in rows))
    cells = list(dict.fromkeys((r["condition"], r["limits"]) for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
    width = 0.8 / len(policies)
    for ax, metric in zip(axes, ("success_rate", "collision_rate"), strict=True):
        for k, pol in enumerate(policies):
            vals = [next((100 * r[metric] for r in rows if (r["condition"], r["limits"]) == c and r["policy"] == pol),
                         np.nan) for c in cells]
            ax.bar(np.arange(len(cells)) + k * width, vals, width, label=pol)
        ax.set_xticks(np.arange(len(cells)) + 0.4 - width / 2, [f"{c}\n{lim}" for c, lim in cells], fontsize=7)
        ax.set_ylabel(f"{metric.replace('_', ' ')} [%]")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def gif_stage(out: Path) -> None:
    """One departure episode of the realistic-trained policy (or the physics-aware rule) as a GIF."""
    import imageio.v2 as imageio

    from agents.baselines import BASELINE_PREFIX, ENV_ID
    from agents.evaluate import make_env, resolve_actor
    from agents.policies import shipped_names

    spec = "shipped:realistic-ppo" if "realistic-ppo" in shipped_names() else BASELINE_PREFIX + "physics_aware"
    config = {"acceleration_limits": "realistic", "action_type": "continuous", **CONDITIONS["loaded V3, +6 % upgrade"]}
    actor, _, kwargs = resolve_actor(spec, ENV_ID, {"config": config})  # merged over a policy's training config
    env = make_env(ENV_ID, {**kwargs, "render_mode": "rgb_array"})
    obs, info = env.reset(seed=EVAL_SEED)
    frames: list[Any] = [env.render()]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(actor(obs, info))
        frames.append(env.render())
        done = terminated or truncated
    env.close()
    imageio.mimsave(out, frames, duration=0.25, loop=0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=100, help="evaluation episodes per cell")
    args = parser.parse_args(argv)
    OUT.mkdir(exist_ok=True)
    t0 = time.perf_counter()
    simulate_stage()
    limits_stage()
    rows = evaluate_stage(args.episodes)
    print_comparison(rows)
    plot_comparison(rows, OUT / "departure_comparison.png")
    gif_stage(OUT / "departure_episode.gif")
    print(f"\nplots and departure_episode.gif in {OUT}/; demo took {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
