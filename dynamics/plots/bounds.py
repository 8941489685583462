"""The figure of ``maxaccel table1 --plot``: Table 1's E against the lowest E attainable, per
vehicle, the per-slope floor, and one V1 run beside its own best degree-6 polynomial."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from dynamics.fit.table1_bounds import ExampleRun, SlopeFloors  # noqa: E402

_COLOURS = {"V1": "tab:red", "V2": "tab:blue", "V3": "tab:green", "V3-unloaded": "tab:green", "V3-loaded": "olive"}
TARGET_E_PCT = 5.0


def plot_table1_against_bounds(ax: plt.Axes, table: dict[str, Any], n2: int = 1) -> None:
    """E [%] against n1 at n2 = n3 = ``n2``: our least-squares E, the minimum for the degrees, the
    floor for n1, the paper's value, and the 5 % target."""
    rows = sorted((r for r in table["rows"] if r["n2"] == n2), key=lambda r: r["n1"])
    for label in ("V1", "V2", "V3"):
        cells = [(r["n1"], r[label]) for r in rows if r.get(label)]
        if not cells:
            continue
        n1 = [n for n, _ in cells]
        col = _COLOURS[label]
        ax.plot(n1, [c["E_pct"] for _, c in cells], "-o", color=col, label=f"{label} ours ({table['weighting']})")
        if "E_min_pct" in cells[0][1]:
            nan = float("nan")
            e_min = [nan if c["E_min_pct"] is None else c["E_min_pct"] for _, c in cells]
            e_floor = [nan if c["E_floor_pct"] is None else c["E_floor_pct"] for _, c in cells]
            ax.plot(n1, e_min, "--", color=col, lw=1.2, label=f"{label} minimum")
            ax.plot(n1, e_floor, ":", color=col, lw=1.8, label=f"{label} floor")
        ax.plot(n1, [c["paper_E_pct"] for _, c in cells], "x", color=col, ms=8, mew=2, label=f"{label} paper")
    ax.axhline(TARGET_E_PCT, color="k", lw=0.8, ls="-.")
    ax.text(4.05, TARGET_E_PCT + 0.15, "target 5 %", fontsize=7)
    ax.set_xticks([4, 6, 8])
    ax.set_xlabel("n1 (degree in v)")
    ax.set_ylabel("E of Eq. 4 [%]")
    ax.set_ylim(0.0, 1.35 * ax.get_ylim()[1])
    ax.set_title(f"Table 1, n2 = n3 = {n2}: ours, minimum, floor, paper", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6.5, ncol=3, loc="upper right")


def plot_slope_floors(ax: plt.Axes, floors: Sequence[SlopeFloors]) -> None:
    """Floor of E [%] per road slope at speed degree n1, one line per vehicle."""
    for f in floors:
        ax.plot(f.slope_deg, f.floor_pct, "-o", ms=3, color=_COLOURS.get(f.label, None), label=f.label)
    ax.axhline(TARGET_E_PCT, color="k", lw=0.8, ls="-.")
    n1 = floors[0].n1 if floors else 6
    ax.set_xlabel("road slope α [°] (uphill > 0)")
    ax.set_ylabel(f"floor of E at n1 = {n1} [%]")
    ax.set_ylim(bottom=0.0)
    ax.set_title(f"No Eq. 3 with n1 = {n1} gets below these, per slope", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def plot_example_run(ax: plt.Axes, run: ExampleRun) -> None:
    """Samples of one run coloured by gear, its own best degree-n1 polynomial and the global fit."""
    sc = ax.scatter(run.v_mps, run.a_mps2, c=run.gear, cmap="viridis", s=12, zorder=3, label="samples (colour: gear)")
    ax.plot(run.v_mps, run.a_best_mps2, "-", color="tab:orange", lw=1.6,
            label=f"best degree-{run.n1} polynomial of this run alone, E {run.E_best_pct:.1f} %")
    ax.plot(run.v_mps, run.a_eq3_mps2, "--", color="0.3", lw=1.2,
            label=f"Eq. 3 ({run.n1},1,1) over all runs, E here {run.E_eq3_pct:.1f} %")
    ax.set_xlabel("v [m/s]")
    ax.set_ylabel("a [m/s²]")
    ax.set_title(f"{run.label}, α = {run.slope_deg:g}°, load {run.load_kg:g} kg: jumps at the shifts", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    plt.colorbar(sc, ax=ax, label="gear", fraction=0.05, pad=0.02)


def figure_bounds(table: dict[str, Any], floors: Sequence[SlopeFloors], examples: Sequence[ExampleRun]) -> Figure:
    """Table 1 against its bounds and the per-slope floor (top row), the example runs (bottom row)."""
    rows = 1 if not examples else 2
    cols = max(2, len(examples))
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 4.8 * rows), squeeze=False)
    plot_table1_against_bounds(axes[0, 0], table)
    plot_slope_floors(axes[0, 1], floors)
    for ax in axes[0, 2:]:
        ax.set_visible(False)
    for k, ax in enumerate(axes[1] if rows == 2 else []):
        if k < len(examples):
            plot_example_run(ax, examples[k])
        else:
            ax.set_visible(False)
    fig.suptitle("How low can Eq. 3 go on our data? (maxaccel table1 --plot; docs/fitting.md)", fontsize=11)
    fig.tight_layout()
    return fig
