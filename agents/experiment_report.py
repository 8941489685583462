"""Report of the train-limits × eval-limits experiment: tables (Markdown, JSON) and plots.

Reads the evaluation summaries of ``runs/experiments/<name>/eval/`` (metrics as defined in
:mod:`agents.evaluate`) and aggregates each metric over training seeds (:mod:`agents.stats`).
"""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any

from agents.experiment_config import ExperimentConfig, eval_cell_name
from agents.stats import Interval, iqm_interval, relative_pct
from dynamics.errors import ConfigError
from dynamics.files import load_json

#: the baseline every cell's success rate is compared with (same condition and limits)
REFERENCE_BASELINE = "physics_aware"
#: the metrics of :mod:`agents.evaluate` aggregated over seeds, in report column order
METRICS = ("success_rate", "collision_rate", "time_to_clear_s", "max_decel_imposed_mps2", "jerk_rms",
           "pct_steps_at_bound", "safe_success_rate", "hard_braking_rate")


def eval_columns(exp: ExperimentConfig) -> list[tuple[str, str, str]]:
    """(column key, eval limits, traffic limits) of every evaluation column: ``stock`` / ``realistic``
    (everyone's limits switched together) and, for a fixed traffic mode, ``realistic, traffic stock``
    (the ego's limits alone)."""
    return [(lim if traffic == "same" else f"{lim}, traffic {traffic}", lim, traffic)
            for traffic in exp.eval_traffic_limits for lim in exp.eval_limits]


def _summary(path: Path) -> dict[str, Any]:
    """One evaluation file: a JSON object whose report metrics are finite numbers or null."""
    data = load_json(path, "evaluation file")
    if not isinstance(data, dict):
        raise ConfigError(str(path), "must be a JSON object (an evaluation summary)")
    for m in METRICS:
        value = data.get(m)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise ConfigError(f"{path.name}: {m}", f"must be a number or null, got {str(value)[:40]!r}")
    return data


def collect(exp: ExperimentConfig) -> dict[str, Any]:
    """Read the evaluation JSON of every cell of the experiment that has one (other files in the folder are
    not read) into {policy label: {condition: {limits: [summary per seed]}}}."""
    ev = exp.runs_dir / "eval"
    out: dict[str, Any] = {}
    stems = [(label, f"{label}__seed{seed}") for label in exp.train for seed in exp.seeds]
    stems += [(f"baseline-{b}", f"baseline-{b}") for b in exp.baselines]
    for label, stem in stems:
        for cond in exp.conditions:
            for key, lim, traffic in eval_columns(exp):
                path = ev / f"{stem}__{eval_cell_name(cond, lim, traffic)}.json"
                if path.is_file():
                    out.setdefault(label, {}).setdefault(cond, {}).setdefault(key, []).append(_summary(path))
    return out


def aggregate(data: dict[str, Any], metrics: tuple[str, ...]) -> dict[str, Any]:
    """IQM and 95 % bootstrap CI over training seeds for every metric of every cell."""
    agg: dict[str, Any] = {}
    for label, conds in data.items():
        for cond, lims in conds.items():
            for lim, runs in lims.items():
                cell = {}
                for m in metrics:
                    values = [r.get(m) for r in runs if r.get(m) is not None]
                    iv = iqm_interval(values)
                    cell[m] = {"iqm": iv.estimate, "ci95": [iv.low, iv.high], "n_seeds": iv.n}
                cell["episodes_per_seed"] = runs[0].get("episodes")
                agg.setdefault(label, {}).setdefault(cond, {})[lim] = cell
    return agg


def _cell_text(cell: dict[str, Any], metric: str, pct: bool) -> str:
    c = cell[metric]
    iv = Interval(c["iqm"], c["ci95"][0], c["ci95"][1], c["n_seeds"])
    if iv.n == 0:
        return "-"
    return iv.fmt(100.0 if pct else 1.0, 1 if pct else 2)


def write_report(exp: ExperimentConfig) -> Path:
    """docs/results/<name>.md and .json, and a plot of success and collision rates."""
    from agents.evaluate import to_json

    data = collect(exp)
    agg = aggregate(data, METRICS)
    exp.results_dir.mkdir(parents=True, exist_ok=True)
    (exp.results_dir / f"{exp.name}.json").write_text(to_json(agg, indent=1))
    ref_key = f"baseline-{REFERENCE_BASELINE}"
    lines = [
        f"# Experiment `{exp.name}`: what realistic acceleration limits change",
        "",
        f"Generated {datetime.date.today().isoformat()} by `maxaccel experiment --config "
        f"configs/experiments/{exp.name}.yaml --stage report`.",
        f"Training seeds {list(exp.seeds)}; {exp.eval_episodes} evaluation episodes per seed on fixed "
        f"evaluation seeds {list(exp.eval_seeds)} (never used for training). Cells: IQM over training seeds "
        "[95 % percentile-bootstrap CI]; baselines are deterministic rules, one value.",
        "",
        "| policy (trained under) | condition | eval limits | success [%] | collisions [%] | time to clear [s] "
        "| imposed decel [m/s²] | jerk RMS [m/s³] | steps at bound [%] | success vs physics-aware [%] "
        "| safe success [%] | hard braking [%] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label in sorted(agg, key=lambda s: (s.startswith("baseline"), s)):
        for cond in exp.conditions:
            for lim, _, _ in eval_columns(exp):
                cell = agg[label].get(cond, {}).get(lim)
                if cell is None:
                    continue
                ref = agg.get(ref_key, {}).get(cond, {}).get(lim)
                rel = None
                if ref is not None:
                    rel = relative_pct(cell["success_rate"]["iqm"], ref["success_rate"]["iqm"])
                lines.append(
                    f"| {label} | {cond} | {lim} | {_cell_text(cell, 'success_rate', True)} | "
                    f"{_cell_text(cell, 'collision_rate', True)} | {_cell_text(cell, 'time_to_clear_s', False)} | "
                    f"{_cell_text(cell, 'max_decel_imposed_mps2', False)} | {_cell_text(cell, 'jerk_rms', False)} | "
                    f"{_cell_text(cell, 'pct_steps_at_bound', False)} | {'-' if rel is None else f'{rel:+.1f}'} | "
                    f"{_cell_text(cell, 'safe_success_rate', True)} | {_cell_text(cell, 'hard_braking_rate', True)} |"
                )
    md = exp.results_dir / f"{exp.name}.md"
    md.write_text("\n".join(lines) + "\n\n![success and collision rates](" + f"{exp.name}.png)\n")
    plot_rates(agg, exp, exp.results_dir / f"{exp.name}.png")
    return md


def plot_rates(agg: dict[str, Any], exp: ExperimentConfig, out: Path) -> None:
    """Grouped bars of success and collision rate per condition, with CIs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    labels = [lbl for lbl in sorted(agg) if not lbl.startswith("baseline")] + [
        lbl for lbl in sorted(agg) if lbl.startswith("baseline")]
    conds = list(exp.conditions)
    columns = [key for key, _, _ in eval_columns(exp)]
    fig, axes = plt.subplots(len(columns), 2, figsize=(13, 3.6 * len(columns)), squeeze=False)
    width = 0.8 / max(len(labels), 1)
    for row, lim in enumerate(columns):
        for col, metric in enumerate(("success_rate", "collision_rate")):
            ax = axes[row, col]
            for k, label in enumerate(labels):
                est, lo, hi = [], [], []
                for cond in conds:
                    cell = agg[label].get(cond, {}).get(lim)
                    c: dict[str, Any] = cell[metric] if cell else {"iqm": np.nan, "ci95": [np.nan, np.nan]}
                    est.append(100 * c["iqm"])
                    lo.append(100 * (c["iqm"] - c["ci95"][0]))
                    hi.append(100 * (c["ci95"][1] - c["iqm"]))
                x = np.arange(len(conds)) + k * width
                name = label.replace("baseline-", "baseline: ") if label.startswith("baseline") else (
                    f"PPO trained {label}")
                ax.bar(x, est, width, yerr=[lo, hi], capsize=2, label=name)
            ax.set_xticks(np.arange(len(conds)) + 0.4 - width / 2, conds, rotation=15, fontsize=8)
            ax.set_ylabel(f"{metric.replace('_', ' ')} [%]")
            ax.set_title(f"evaluated under {lim} limits")
            ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
