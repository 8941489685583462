"""Report of the train-limits × eval-limits experiment: tables (Markdown, JSON), its data (CSV per training
seed and per episode) and plots.

Reads the evaluation files of ``runs/experiments/<name>/eval/`` (summaries with their per-episode results,
:mod:`agents.evaluate`). A metric's score in one episode is :func:`episode_scores` (the metric of
:mod:`agents.evaluate` over that episode alone, NaN where undefined), so a cell (policy, condition, eval
limits) is a training seeds × episodes matrix per metric, one row for a baseline. Every cell and metric is
aggregated by :func:`agents.stats.seed_episode_intervals` (IQM and mean with two-stage stratified-bootstrap
95 % CIs); the table shows the mean of a 0/1 score (a rate: the share of the cell's seeds × episodes; its
IQM is 0 or 1 unless the rate lies between 25 and 75 %) and the IQM of the others (:data:`METRICS`). The
policy of every other training file is compared with that of the first on every evaluation condition by
:func:`agents.stats.improvement_probability` (:data:`IMPROVEMENT`).
"""

from __future__ import annotations

import datetime
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluate import EpisodeResult
from agents.experiment_config import (
    ExperimentConfig,
    condition_seeds,
    eval_file,
    eval_stems,
    planned_eval_files,
)
from agents.stats import (
    BOOTSTRAP_REPS,
    BOOTSTRAP_SEED,
    Interval,
    improvement_probability,
    mean_difference,
    quantile_interval,
    relative_pct,
    seed_episode_intervals,
)
from dynamics.errors import ConfigError
from dynamics.files import load_json

#: the baseline every cell's success rate is compared with (same condition and limits)
REFERENCE_BASELINE = "physics_aware"
#: the metrics of :mod:`agents.evaluate` in report column order, each with the statistic its cells show:
#: the mean of a 0/1 per-episode score (a rate), the IQM of a continuous one
METRICS: dict[str, str] = {
    "success_rate": "mean", "collision_rate": "mean", "time_to_clear_s": "iqm", "max_decel_imposed_mps2": "iqm",
    "jerk_rms": "iqm", "pct_steps_at_bound": "iqm", "safe_success_rate": "mean", "hard_braking_rate": "mean",
    "short_lag_rate": "mean", "lag_margin_s": "iqm",
}
#: the probabilities of improvement of the report: name → (metric, higher is better); a score where lower is
#: better is negated first
IMPROVEMENT: dict[str, tuple[str, bool]] = {"safe_success": ("safe_success_rate", True),
                                            "no_collision": ("collision_rate", False)}
#: the differences of means of the report (:func:`differences`): the design's primary contrast (safe success,
#: collisions) and its secondary metrics, each in its cell's unit (rates as shares, time in s)
DIFFERENCES = ("safe_success_rate", "collision_rate", "hard_braking_rate", "time_to_clear_s")
#: the quantile of the post-encroachment time the report shows (``pet_p5_s`` of agents.evaluate)
PET_QUANTILE = 0.05
_EPISODE_FIELDS = {f.name: str(f.type) for f in fields(EpisodeResult)}


@dataclass(frozen=True)
class Run:
    """One evaluation file of the experiment: a trained policy's (``train_seed``) or a baseline's (None)."""

    train_seed: int | None
    path: Path
    summary: dict[str, Any]
    #: the condition's evaluation seeds (:func:`agents.experiment_config.condition_seeds`)
    eval_seeds: tuple[int, ...]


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
    not read) into {policy label: {condition: {column: [Run per training seed]}}}."""
    out: dict[str, Any] = {}
    for label, seed, stem in eval_stems(exp):
        for cond, overrides in exp.conditions.items():
            for key, lim, traffic in eval_columns(exp):
                path = eval_file(exp, stem, cond, lim, traffic)
                if path.is_file():
                    out.setdefault(label, {}).setdefault(cond, {}).setdefault(key, []).append(
                        Run(seed, path, _summary(path), condition_seeds(exp, overrides)))
    return out


# ---- per-episode scores -------------------------------------------------------------------------

def _field_value(value: Any, kind: str, field: str) -> Any:
    """One value of an episode record of type ``kind`` (an :class:`EpisodeResult` annotation): a null or
    missing float is NaN, a null or missing optional flag or count None, an integral float of an int its int."""
    if kind == "float":
        if value is None:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(field, f"must be a number or null, got {str(value)[:40]!r}")
        return float(value)
    if value is None and "None" in kind:
        return None
    expected = bool if kind.startswith("bool") else int
    if expected is int and isinstance(value, float) and value.is_integer():
        return int(value)  # a count written as a float (the braking events of older evaluation files)
    if not isinstance(value, expected) or (expected is int and isinstance(value, bool)):
        raise ConfigError(field, f"must be {'true or false' if expected is bool else 'an integer'}, got "
                                 f"{str(value)[:40]!r}")
    return value


def _episode(record: Any, field: str) -> EpisodeResult:
    """An :class:`agents.evaluate.EpisodeResult` from its JSON record (:func:`_field_value`)."""
    if not isinstance(record, dict) or not set(record) <= set(_EPISODE_FIELDS):
        extra = sorted(set(record) - set(_EPISODE_FIELDS)) if isinstance(record, dict) else []
        raise ConfigError(field, f"must be an episode record of agents.evaluate (unknown keys {extra[:5]})")
    return EpisodeResult(**{name: _field_value(record.get(name), kind, f"{field}.{name}")
                            for name, kind in _EPISODE_FIELDS.items()})


def episode_scores(r: EpisodeResult) -> dict[str, float]:
    """Every report metric of one episode: :func:`agents.evaluate.summarize` of that episode alone (NaN where
    undefined: time to clear of an unsuccessful episode, a value the env does not report), so a seed's mean
    over its episodes is its summary's value; steps at bound is the episode's share of its steps (its mean
    weighs episodes equally, the summary pools the steps)."""
    from envs.departure.metrics import HARD_BRAKING_MPS2

    decel = r.max_decel_imposed_mps2
    return {
        "success_rate": float(r.success), "collision_rate": float(r.crashed),
        "time_to_clear_s": r.time_to_clear_s if r.success else math.nan,
        "max_decel_imposed_mps2": decel, "jerk_rms": r.jerk_rms,
        "pct_steps_at_bound": 100.0 * r.steps_at_bound / r.steps if r.steps else math.nan,
        "safe_success_rate": math.nan if r.safe_success is None else float(r.safe_success),
        "hard_braking_rate": math.nan if math.isnan(decel) else float(decel > HARD_BRAKING_MPS2),
        "short_lag_rate": (float(r.short_lag_accepted) if r.committed and r.short_lag_accepted is not None
                           else math.nan),
        "lag_margin_s": r.lag_margin_s if r.committed else math.nan,
    }


def evaluated_episodes(exp: ExperimentConfig, run: Run) -> list[tuple[int, EpisodeResult]]:
    """(evaluation seed, episode) of every per-episode result of ``run``: ConfigError unless they are the
    experiment's episodes in order (evaluation seed s → episodes s, s + 1, …)."""
    records = run.summary.get("per_episode")
    if not isinstance(records, list):
        raise ConfigError(str(run.path), "has no per_episode results (evaluated by an older maxaccel): run "
                                         "`--stage eval` again, it re-evaluates such files")
    expected = [(s, s + i) for s in run.eval_seeds for i in range(exp.eval_episodes)]
    if len(records) != len(expected):
        raise ConfigError(f"{run.path.name}: per_episode", f"has {len(records)} episodes, the experiment "
                                                           f"evaluates {len(expected)}")
    out = []
    for k, ((eval_seed, seed), record) in enumerate(zip(expected, records, strict=True)):
        episode = _episode(record, f"{run.path.name}: per_episode[{k}]")
        if episode.seed != seed:
            raise ConfigError(f"{run.path.name}: per_episode[{k}].seed", f"is {episode.seed}, the experiment's "
                                                                         f"episode {k} has seed {seed}")
        out.append((eval_seed, episode))
    return out


def episode_rows(exp: ExperimentConfig, data: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per episode of every cell: policy, condition, eval limits, training seed (None for a baseline),
    evaluation seed, episode seed and :func:`episode_scores`."""
    rows = []
    for label, conds in data.items():
        for cond, cols in conds.items():
            for key, runs in cols.items():
                for run in runs:
                    for eval_seed, ep in evaluated_episodes(exp, run):
                        rows.append({"policy": label, "condition": cond, "eval_limits": key,
                                     "train_seed": run.train_seed, "eval_seed": eval_seed, "episode_seed": ep.seed,
                                     **episode_scores(ep)})
    return rows


# ---- aggregation --------------------------------------------------------------------------------

def _matrices(exp: ExperimentConfig, runs: list[Run]) -> dict[str, np.ndarray]:
    """metric → training seeds × episodes scores of one cell."""
    return _score_matrices([[ep for _, ep in evaluated_episodes(exp, run)] for run in runs])


def _score_matrices(episodes: list[list[EpisodeResult]]) -> dict[str, np.ndarray]:
    """metric → training seeds × episodes scores of one cell's episodes (one list per training seed)."""
    scores = [[episode_scores(ep) for ep in seed] for seed in episodes]
    return {m: np.array([[s[m] for s in seed] for seed in scores]) for m in METRICS}


def _interval_json(iv: Interval) -> dict[str, Any]:
    return {"estimate": iv.estimate, "ci95": [iv.low, iv.high]}


def _cell(exp: ExperimentConfig, runs: list[Run], reps: int) -> dict[str, Any]:
    """Every metric of one cell: the shown statistic (``estimate``, ``ci95``), IQM and mean with their CIs."""
    episodes = [[ep for _, ep in evaluated_episodes(exp, run)] for run in runs]
    estimates = seed_episode_intervals(_score_matrices(episodes), reps=reps)
    cell: dict[str, Any] = {}
    for m, statistic in METRICS.items():
        e = estimates[m]
        shown = e.mean if statistic == "mean" else e.iqm
        cell[m] = {"statistic": statistic, **_interval_json(shown), "iqm": e.iqm.estimate,
                   "iqm_ci95": [e.iqm.low, e.iqm.high], "mean": e.mean.estimate, "mean_ci95": [e.mean.low, e.mean.high],
                   "n_seeds": e.runs, "n_scores": e.mean.n}
    pets = [ep.pet_s for seed in episodes for ep in seed]
    pet = quantile_interval(pets, PET_QUANTILE)
    cell["pet_p5_s"] = {"statistic": "p5, seeds × episodes pooled", **_interval_json(pet), "n_scores": pet.n}
    cell["train_seeds"] = [r.train_seed for r in runs]
    cell["episodes_per_seed"] = len(runs[0].eval_seeds) * exp.eval_episodes
    return cell


def aggregate(exp: ExperimentConfig, data: dict[str, Any], reps: int = BOOTSTRAP_REPS) -> dict[str, Any]:
    """{policy: {condition: {column: cell}}} of :func:`_cell` for every cell of ``data`` (:func:`collect`)."""
    return {label: {cond: {key: _cell(exp, runs, reps) for key, runs in cols.items()} for cond, cols in conds.items()}
            for label, conds in data.items()}


def improvements(exp: ExperimentConfig, data: dict[str, Any], reps: int = BOOTSTRAP_REPS) -> dict[str, Any]:
    """{"X over REF": {condition: {column: {name: {estimate, ci95}}}}} of :data:`IMPROVEMENT` for every training
    label X after the first, REF; a cell whose two sides differ in seeds, or has an undefined score, is left out."""
    labels = [label for label in exp.train if label in data]
    out: dict[str, Any] = {}
    for label in labels[1:]:
        pair = out.setdefault(f"{label} over {labels[0]}", {})
        for cond, cols in data[label].items():
            for key, runs in cols.items():
                ref = data[labels[0]].get(cond, {}).get(key)
                if ref is None or [r.train_seed for r in ref] != [r.train_seed for r in runs]:
                    continue
                x, y = _matrices(exp, runs), _matrices(exp, ref)
                for name, (m, higher) in IMPROVEMENT.items():
                    if np.isnan(x[m]).any() or np.isnan(y[m]).any():
                        continue
                    sign = 1.0 if higher else -1.0
                    iv = improvement_probability(sign * x[m], sign * y[m], reps=reps)
                    pair.setdefault(cond, {}).setdefault(key, {})[name] = _interval_json(iv)
    return out


def differences(exp: ExperimentConfig, data: dict[str, Any], reps: int = BOOTSTRAP_REPS) -> dict[str, Any]:
    """{contrast: {condition: {column: {metric: {estimate, ci95}}}}} of the mean differences
    (:func:`agents.stats.mean_difference`) of :data:`DIFFERENCES`:

    * ``"X − REF"``: every training label X after the first, REF, in the same cell (the design's primary
      contrast; both sides' training seeds in order, the same evaluation episodes);
    * ``"X: realistic − stock eval"``: each label's change from the ``stock`` to the ``realistic`` evaluation
      column of a condition (the same seeds and episodes, so paired).

    A cell whose two sides differ in seeds is left out."""
    labels = [label for label in exp.train if label in data]
    out: dict[str, Any] = {}

    def add(name: str, cond: str, key: str, x_runs: list[Run], y_runs: list[Run]) -> None:
        if [r.train_seed for r in x_runs] != [r.train_seed for r in y_runs]:
            return
        x, y = _matrices(exp, x_runs), _matrices(exp, y_runs)
        out.setdefault(name, {}).setdefault(cond, {})[key] = {
            m: _interval_json(mean_difference(x[m], y[m], reps=reps)) for m in DIFFERENCES}

    for label in labels[1:]:
        for cond, cols in data[label].items():
            for key, runs in cols.items():
                ref = data[labels[0]].get(cond, {}).get(key)
                if ref is not None:
                    add(f"{label} − {labels[0]}", cond, key, runs, ref)
    for label in labels:
        for cond, cols in data[label].items():
            if "realistic" in cols and "stock" in cols:
                add(f"{label}: realistic − stock eval", cond, "realistic − stock", cols["realistic"], cols["stock"])
    return out


# ---- files --------------------------------------------------------------------------------------

def write_tables(rows: list[dict[str, Any]], per_seed: Path, per_episode: Path) -> None:
    """The per-episode rows as CSV, and their means per cell and training seed (NaN left out) as CSV; a
    baseline's training seed is empty, as is an undefined value."""
    import pandas as pd

    keys = ["policy", "condition", "eval_limits", "train_seed"]
    episodes = pd.DataFrame(rows, columns=[*keys, "eval_seed", "episode_seed", *METRICS])
    episodes["train_seed"] = episodes["train_seed"].astype("Int64")
    compression = {"method": "gzip", "mtime": 0} if per_episode.suffix == ".gz" else None  # mtime 0: reproducible
    episodes.to_csv(per_episode, index=False, float_format="%.6g", compression=compression)
    grouped = episodes.groupby(keys, sort=False, dropna=False)
    seeds = grouped[list(METRICS)].mean()
    seeds.insert(0, "episodes", grouped.size())
    seeds.reset_index().to_csv(per_seed, index=False, float_format="%.6g")


def _cell_text(cell: dict[str, Any], metric: str, pct: bool) -> str:
    c = cell[metric]
    iv = Interval(c["estimate"], c["ci95"][0], c["ci95"][1], c["n_scores"])
    if iv.n == 0:
        return "-"
    return iv.fmt(100.0 if pct else 1.0, 1 if pct else 2)


def _table(exp: ExperimentConfig, agg: dict[str, Any]) -> list[str]:
    """The Markdown rows of every cell."""
    ref_key = f"baseline-{REFERENCE_BASELINE}"
    lines = []
    for label in sorted(agg, key=lambda s: (s.startswith("baseline"), s)):
        for cond in exp.conditions:
            for lim, _, _ in eval_columns(exp):
                cell = agg[label].get(cond, {}).get(lim)
                if cell is None:
                    continue
                ref = agg.get(ref_key, {}).get(cond, {}).get(lim)
                rel = None if ref is None else relative_pct(cell["success_rate"]["estimate"],
                                                            ref["success_rate"]["estimate"])
                lines.append(
                    f"| {label} | {cond} | {lim} | {_cell_text(cell, 'success_rate', True)} | "
                    f"{_cell_text(cell, 'collision_rate', True)} | {_cell_text(cell, 'time_to_clear_s', False)} | "
                    f"{_cell_text(cell, 'max_decel_imposed_mps2', False)} | {_cell_text(cell, 'jerk_rms', False)} | "
                    f"{_cell_text(cell, 'pct_steps_at_bound', False)} | {'-' if rel is None else f'{rel:+.1f}'} | "
                    f"{_cell_text(cell, 'safe_success_rate', True)} | {_cell_text(cell, 'hard_braking_rate', True)} | "
                    f"{_cell_text(cell, 'pet_p5_s', False)} |"
                )
    return lines


def _improvement_table(exp: ExperimentConfig, poi: dict[str, Any]) -> list[str]:
    """The Markdown rows of the probabilities of improvement."""
    lines = []
    for pair, conds in poi.items():
        for cond in exp.conditions:
            for lim, _, _ in eval_columns(exp):
                cell = conds.get(cond, {}).get(lim)
                if cell is None:
                    continue
                texts = [Interval(c["estimate"], c["ci95"][0], c["ci95"][1], 0).fmt(1.0, 2) if (c := cell.get(name))
                         else "-" for name in IMPROVEMENT]
                lines.append(f"| {pair} | {cond} | {lim} | " + " | ".join(texts) + " |")
    return lines


def _difference_table(exp: ExperimentConfig, diff: dict[str, Any]) -> list[str]:
    """The Markdown rows of the differences of means (:func:`differences`)."""
    lines = []
    for contrast, conds in diff.items():
        for cond in exp.conditions:
            for key, cell in conds.get(cond, {}).items():
                texts = []
                for m in DIFFERENCES:
                    c = cell[m]
                    scale, digits = (1.0, 2) if m == "time_to_clear_s" else (100.0, 1)
                    iv = Interval(c["estimate"], c["ci95"][0], c["ci95"][1], 0)
                    texts.append("-" if math.isnan(iv.estimate) else iv.fmt(scale, digits))
                lines.append(f"| {contrast} | {cond} | {key} | " + " | ".join(texts) + " |")
    return lines


def _seeds_text(exp: ExperimentConfig) -> str:
    """Which evaluation seeds the conditions run."""
    parts = []
    for cond, overrides in exp.conditions.items():
        split = overrides.get("split")
        parts.append(f"`{cond}`: " + (f"split `{split}`'s first {exp.eval_episodes} published scenario seeds"
                                      if split else f"evaluation seeds {list(condition_seeds(exp, overrides))}"))
    return "; ".join(parts)


def _markdown(exp: ExperimentConfig, agg: dict[str, Any], poi: dict[str, Any], diff: dict[str, Any],
              data_links: str, reps: int = BOOTSTRAP_REPS) -> list[str]:
    lines = [
        f"# Experiment `{exp.name}`: what realistic acceleration limits change",
        "",
        f"Generated {datetime.date.today().isoformat()} by `maxaccel experiment --config "
        f"configs/experiments/{exp.name}.yaml --stage report`.",
        f"Training seeds {list(exp.seeds)}; {exp.eval_episodes} evaluation episodes per seed and cell on fixed "
        f"seeds of the evaluation seed space [2**31, 2**32), which training never draws ({_seeds_text(exp)}). "
        "Every cell aggregates its training "
        "seeds × episodes (a baseline, a deterministic rule, has one row): rates (success, collisions, safe "
        "success, hard braking) are the share of all its episodes, time to clear, imposed deceleration, jerk "
        "and steps at bound the IQM of the per-episode values, each [95 % CI] of rliable's stratified "
        f"bootstrap, seeds and their episodes resampled ({reps} replicates, seed {BOOTSTRAP_SEED}; "
        "agents/stats.py, docs/agents.md Statistics); PET p5 is the 5th percentile of the post-encroachment "
        "time over the cell's seeds × episodes pooled, with its distribution-free CI (order statistics, "
        "agents.stats.quantile_interval; it treats the episodes as independent).",
        "",
        f"Data: {data_links}.",
        "",
        "| policy (trained under) | condition | eval limits | success [%] | collisions [%] | time to clear [s] "
        "| imposed decel [m/s²] | jerk RMS [m/s³] | steps at bound [%] | success vs physics-aware [%] "
        "| safe success [%] | hard braking [%] | PET p5 [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *_table(exp, agg),
    ]
    if diff:
        lines += [
            "",
            "Differences of means, [95 % CI] of the same bootstrap with both sides' seeds and episodes drawn "
            "together (agents.stats.mean_difference): between training modes in the same cell (the design's "
            "primary contrast), and each policy's change from stock to realistic evaluation limits. Rates in "
            "percentage points, time to clear (successful episodes) in s. An effect is found where the CI "
            "excludes 0.",
            "",
            "| contrast | condition | eval limits | Δ safe success [pp] | Δ collisions [pp] | Δ hard braking [pp] "
            "| Δ time to clear [s] |",
            "|---|---|---|---|---|---|---|",
            *_difference_table(exp, diff),
        ]
    if poi:
        lines += [
            "",
            "Probability of improvement: P(X > Y) + P(X = Y) / 2 for an episode of policy X against one of Y, "
            "over all their seeds × episodes (rliable's, [95 % CI] of the same bootstrap); 0.5 is no difference. "
            f"Data: {data_links}.",
            "",
            "| policies | condition | eval limits | safe success | no collision |",
            "|---|---|---|---|---|",
            *_improvement_table(exp, poi),
        ]
    return lines


def write_report(exp: ExperimentConfig, reps: int = BOOTSTRAP_REPS) -> Path:
    """docs/results/<name>.md and .json, <name>_per_seed.csv and <name>_per_episode.csv.gz (gzip: one row per
    episode of every cell runs to ~10⁵ rows), and a plot of success
    and collision rates."""
    from agents.evaluate import to_json

    planned = planned_eval_files(exp)
    missing = [path for path in planned if not path.is_file()]
    if missing:
        raise ConfigError("--stage report", f"{len(missing)} of {len(planned)} evaluation files are missing "
                          f"under {missing[0].parent} (first: {missing[0].name}); run --stage eval first, nothing "
                          f"in {exp.results_dir} was changed")
    data = collect(exp)
    agg = aggregate(exp, data, reps)
    poi = improvements(exp, data, reps)
    diff = differences(exp, data, reps)
    exp.results_dir.mkdir(parents=True, exist_ok=True)
    per_seed = exp.results_dir / f"{exp.name}_per_seed.csv"
    per_episode = exp.results_dir / f"{exp.name}_per_episode.csv.gz"
    write_tables(episode_rows(exp, data), per_seed, per_episode)
    aggregation = {"statistics": METRICS, "bootstrap": "rliable stratified, training seeds and their episodes",
                   "bootstrap_reps": reps, "bootstrap_seed": BOOTSTRAP_SEED, "per_seed": per_seed.name,
                   "per_episode": per_episode.name}
    (exp.results_dir / f"{exp.name}.json").write_text(to_json(
        {"aggregation": aggregation, "cells": agg, "probability_of_improvement": poi, "differences": diff},
        indent=1))
    links = f"[per training seed]({per_seed.name}), [per episode]({per_episode.name})"
    md = exp.results_dir / f"{exp.name}.md"
    md.write_text("\n".join(_markdown(exp, agg, poi, diff, links, reps)) + "\n\n![success and collision rates]("
                  f"{exp.name}.png)\n")
    plot_rates(agg, exp, exp.results_dir / f"{exp.name}.png")
    return md


def plot_rates(agg: dict[str, Any], exp: ExperimentConfig, out: Path) -> None:
    """Grouped bars of success and collision rate per condition, with CIs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
                    c: dict[str, Any] = cell[metric] if cell else {"estimate": np.nan, "ci95": [np.nan, np.nan]}
                    est.append(100 * c["estimate"])
                    lo.append(100 * (c["estimate"] - c["ci95"][0]))
                    hi.append(100 * (c["ci95"][1] - c["estimate"]))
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
