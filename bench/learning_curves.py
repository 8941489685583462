"""Learning curves of the splits experiment's main runs, per training mode, from the runs' Monitor logs.

Usage::

    .venv/bin/python bench/learning_curves.py [--runs runs/experiments/departure_splits]
        [--plot docs/results/departure_splits_curves.png] [--total 750000] [--step 50000]

The curve of a run is the design's pilot curve (``bench/pilot_budget.py``'s :func:`curve`: the share of
``safe_success`` over the run's last 3 000 finished training episodes, stochastic policy, training seeds) at
every ``--step`` steps. Prints, per training mode, the mean over its seeds and the seeds' range at every
0.25 M steps as a Markdown table; the figure shows every seed and the mode means.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from pilot_budget import WINDOW, curve  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("runs/experiments/departure_splits"))
    parser.add_argument("--plot", type=Path, default=Path("docs/results/departure_splits_curves.png"))
    parser.add_argument("--total", type=int, default=750_000)
    parser.add_argument("--step", type=int, default=50_000)
    args = parser.parse_args()
    points = list(range(args.step, args.total + 1, args.step))
    modes: dict[str, dict[str, list[float]]] = {}
    for run in sorted(args.runs.glob("*/seed_*"), key=lambda p: (p.parent.name, int(p.name.split("_")[1]))):
        if not (run / "run.json").is_file():
            print(f"{run}: not finished, left out", file=sys.stderr)
            continue
        modes.setdefault(run.parent.name, {})[run.name] = curve(run, points)
    if not modes:
        print(f"no finished runs under {args.runs}", file=sys.stderr)
        return 2
    shown = [p for p in points if p % 250_000 == 0]
    print("| training | seeds | " + " | ".join(f"{p / 1e6:.2f} M" for p in shown) + " |")
    print("|---|---|" + "---|" * len(shown))
    for mode, curves in modes.items():
        c = 100 * np.array(list(curves.values()))
        cells = [f"{np.nanmean(c[:, points.index(p)]):.1f} ({np.nanmin(c[:, points.index(p)]):.1f}–"
                 f"{np.nanmax(c[:, points.index(p)]):.1f})" for p in shown]
        print(f"| {mode} | {len(curves)} | " + " | ".join(cells) + " |")
    print(f"\nsafe success % over the last {WINDOW} training episodes: mean over seeds (range)")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    x = np.array(points) / 1e6
    for (mode, curves), color in zip(modes.items(), ("tab:orange", "tab:blue"), strict=False):
        c = 100 * np.array(list(curves.values()))
        for row in c:
            ax.plot(x, row, color=color, alpha=0.25, lw=0.8)
        ax.plot(x, np.nanmean(c, axis=0), color=color, lw=2.2, label=f"{mode}: mean of {len(curves)} seeds")
    ax.set_xlabel("training steps [M]")
    ax.set_ylabel(f"safe success [%], last {WINDOW} episodes")
    ax.set_title("PPO on easy + standard + hard (training episodes, stochastic policy)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    args.plot.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.plot, dpi=120)
    print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
