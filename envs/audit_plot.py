"""The figure of ``maxaccel audit-limits --plot``: the env's bound against the simulator, per category.

One column per category. For every audited limits model two rows:

* (a) the bound against the truth [m/s²], coloured by surface, with the line y = x and the ±10 %
  lines (points past top speed sit at truth 0);
* (b) the relative error [%] against the speed [m/s] (symmetric log scale, linear within ±20 %),
  the launch (v < :data:`envs.audit.LAUNCH_SPEED_MPS`) shaded;

and a last row (c): the launch of :data:`envs.audit.LAUNCH_CASES`, the simulator's envelope
(solid) and the bound of every model (one line style per model) from standstill to 8 m/s.

matplotlib (Agg backend) is imported inside the functions, so importing ``envs`` never loads it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from envs.audit import A_EPS_MPS2, LAUNCH_SPEED_MPS, SURFACES, AuditPoint, LaunchCurve

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: marker colour per surface
SURFACE_COLOURS = {"dry_asphalt": "dimgray", "wet_asphalt": "tab:blue", "snow": "tab:orange", "ice": "tab:purple"}
#: line colour per launch case, in the order of envs.audit.LAUNCH_CASES
CASE_COLOURS = ("tab:red", "tab:green", "tab:blue")
#: line style of the bound per audited model, in the order given
MODEL_STYLES = ("--", ":", "-.")
#: the symmetric-log scale of panel (b) is linear within this relative error [%]
LINEAR_WITHIN_PCT = 20.0


def plot_bound_vs_truth(ax: Axes, points: Sequence[AuditPoint], title: str) -> None:
    """(a): bound [m/s²] against truth [m/s²] per surface, y = x and ±10 % lines."""
    pts = [p for p in points if np.isfinite(p.truth_mps2)]
    for surface in SURFACES:
        sel = [p for p in pts if p.condition.surface == surface]
        ax.scatter([p.truth_mps2 for p in sel], [p.bound_mps2 for p in sel], s=6, alpha=0.6,
                   color=SURFACE_COLOURS[surface], label=f"{surface} ({len(sel)})")
    values = [0.0, *(p.truth_mps2 for p in pts), *(p.bound_mps2 for p in pts)]
    lo, hi = min(values), 1.05 * max(max(values), 0.1)
    diag = np.array([0.0, hi])
    ax.plot(diag, diag, "k-", lw=0.8, label="y = x")
    ax.plot(diag, 1.1 * diag, "k--", lw=0.6, label="±10 %")
    ax.plot(diag, 0.9 * diag, "k--", lw=0.6)
    ax.set_xlim(min(lo, 0.0), hi)
    ax.set_ylim(min(lo, 0.0), hi)
    ax.set_xlabel("truth: simulator a [m/s²]")
    ax.set_ylabel("env bound a_max [m/s²]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, loc="lower right", markerscale=2)


def plot_error_vs_speed(ax: Axes, points: Sequence[AuditPoint], title: str) -> None:
    """(b): relative error (bound - truth) / truth [%] against speed [m/s] per surface, over the
    points with truth >= A_EPS_MPS2; the launch shaded, ±10 % lines."""
    from matplotlib.ticker import FuncFormatter

    pts = [p for p in points if not p.past_top_speed and np.isfinite(p.truth_mps2) and p.truth_mps2 >= A_EPS_MPS2]
    ax.axvspan(0.0, LAUNCH_SPEED_MPS, color="0.9", label=f"launch (v < {LAUNCH_SPEED_MPS:g} m/s)")
    for surface in SURFACES:
        sel = [p for p in pts if p.condition.surface == surface]
        ax.scatter([p.condition.v_mps for p in sel], [100 * (p.bound_mps2 - p.truth_mps2) / p.truth_mps2 for p in sel],
                   s=6, alpha=0.6, color=SURFACE_COLOURS[surface])
    ax.axhline(0.0, color="k", lw=0.8)
    for level in (10.0, -10.0):
        ax.axhline(level, color="k", ls="--", lw=0.6)
    ax.set_yscale("symlog", linthresh=LINEAR_WITHIN_PCT)
    bottom, top = ax.get_ylim()
    ax.set_ylim(min(bottom, -2 * LINEAR_WITHIN_PCT), max(top, 2 * LINEAR_WITHIN_PCT))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _pos: f"{y:g}"))
    ax.set_xlim(left=0.0)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("(bound − truth) / truth [%]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, loc="upper right")


def _styles(models: Sequence[str]) -> list[str]:
    """One line style per model, cycling through :data:`MODEL_STYLES`."""
    return [MODEL_STYLES[i % len(MODEL_STYLES)] for i in range(len(models))]


def plot_launch(ax: Axes, curves: Sequence[LaunchCurve], models: Sequence[str], title: str) -> None:
    """(c): the simulator's envelope (solid) and each model's bound (one style per model) [m/s²]
    against speed [m/s] for every launch case (one colour per case)."""
    from matplotlib.lines import Line2D

    for curve, colour in zip(curves, CASE_COLOURS, strict=True):
        ax.plot(curve.v_mps, curve.truth_mps2, "-", color=colour, lw=2.0, alpha=0.7)
        for model, style in zip(models, _styles(models), strict=True):
            ax.plot(curve.v_mps, curve.bounds_mps2[model], style, color=colour, lw=1.2)
    ax.axvspan(0.0, LAUNCH_SPEED_MPS, color="0.93")
    handles = [Line2D([], [], color=colour, lw=2.0, label=curve.case.label)
               for curve, colour in zip(curves, CASE_COLOURS, strict=True)]
    handles.append(Line2D([], [], color="k", lw=2.0, alpha=0.7, label="simulator (truth)"))
    handles += [Line2D([], [], color="k", ls=style, lw=1.2, label=f"env bound, {model}")
                for model, style in zip(models, _styles(models), strict=True)]
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.set_xlim(left=0.0)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("a [m/s²]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(handles=handles, fontsize=6, loc="lower right")


def plot_audit(points: Mapping[str, Mapping[str, Sequence[AuditPoint]]],
               curves: Mapping[str, Sequence[LaunchCurve]], out: Path, dpi: int = 110) -> Path:
    """Write the audit figure (module docstring) as PNG to ``out`` and return ``out``.

    ``points``: model -> category -> audited points; ``curves``: category -> its launch curves.
    OSError if ``out`` cannot be written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = list(points)
    categories = list(points[models[0]])
    n_rows = 2 * len(models) + 1
    fig, axes = plt.subplots(n_rows, len(categories), figsize=(4.8 * len(categories), 3.4 * n_rows),
                             squeeze=False, layout="constrained")
    for col, cat in enumerate(categories):
        for k, model in enumerate(models):
            pts = points[model][cat]
            plot_bound_vs_truth(axes[2 * k, col], pts, f"(a) {cat}, {model}: bound vs truth (N = {len(pts)})")
            plot_error_vs_speed(axes[2 * k + 1, col], pts, f"(b) {cat}, {model}: relative error vs speed")
        plot_launch(axes[-1, col], curves[cat], models, f"(c) {cat}: the launch from standstill")
    fig.suptitle("audit-limits: the env's bound against the simulator", fontsize=10)
    try:
        fig.savefig(out, dpi=dpi, format="png", metadata={"Software": "maxaccel audit-limits (matplotlib)"})
    finally:
        plt.close(fig)
    return out
