"""Experiment files (``configs/experiments/*.yaml``) of the train-limits × eval-limits experiment.

Example::

    name: departure_limits                 # default: the file name
    train: {stock: configs/train/departure_ppo_stock.yaml, realistic: configs/train/departure_ppo_realistic.yaml}
    seeds: [0, 1, 2, 3, 4]                 # training seeds of every training file
    eval:
      episodes: 100                        # episodes per evaluation seed
      seeds: [100000]                      # evaluation seed s → episodes reset with s, s + 1, …
      limits: [stock, realistic]           # acceleration_limits modes evaluated
      conditions: {flat_car: {ego_category: V1, grade_pct: 0.0}}   # name → env config overrides
    baselines: [physics_aware, critical_gap, full_throttle]
    runs_dir: runs/experiments/departure_limits        # default: runs/experiments/<name>
    results_dir: docs/results

Relative paths are relative to the repository root.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from dynamics.errors import ConfigError

REPO = Path(__file__).resolve().parent.parent
LIMITS = ("stock", "realistic")


@dataclass(frozen=True)
class ExperimentConfig:
    """A validated experiment file (see the module docstring)."""

    name: str
    train: dict[str, Path]
    seeds: tuple[int, ...]
    eval_episodes: int
    eval_seeds: tuple[int, ...]
    eval_limits: tuple[str, ...]
    conditions: dict[str, dict[str, Any]]
    baselines: tuple[str, ...]
    runs_dir: Path
    results_dir: Path


def _train_paths(data: dict[str, Any]) -> dict[str, Path]:
    """``train``: label → existing training file."""
    train = data.get("train")
    if not isinstance(train, dict) or not train:
        raise ConfigError("train", "must map a label (e.g. stock, realistic) to a configs/train/*.yaml file")
    paths = {str(k): (REPO / v if not Path(v).is_absolute() else Path(v)) for k, v in train.items()}
    for label, path in paths.items():
        if not path.is_file():
            raise ConfigError(f"train.{label}", f"no such file {str(path)!r}")
    return paths


def _eval_limits(ev: dict[str, Any]) -> tuple[str, ...]:
    """``eval.limits``: acceleration_limits modes, each one of :data:`LIMITS`."""
    limits = tuple(ev.get("limits", LIMITS))
    for lim in limits:
        if lim not in LIMITS:
            raise ConfigError("eval.limits", f"{lim!r} is not one of {LIMITS}")
    return limits


def _conditions(ev: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """``eval.conditions``: name → env config overrides (default: the training distribution only)."""
    conditions = ev.get("conditions") or {"training_distribution": {}}
    if not isinstance(conditions, dict):
        raise ConfigError("eval.conditions", "must map a name to config overrides")
    return {str(k): dict(v or {}) for k, v in conditions.items()}


def load_experiment(path: str | Path) -> ExperimentConfig:
    """Read ``configs/experiments/NAME.yaml``; every problem is a one-line ConfigError."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError("--config", f"no such file {str(p)!r}")
    data = yaml.safe_load(p.read_text())
    if not isinstance(data, dict):
        raise ConfigError(str(p), "must be a YAML mapping")
    ev = data.get("eval") or {}
    name = str(data.get("name", p.stem))
    return ExperimentConfig(
        name=name, train=_train_paths(data), seeds=tuple(int(s) for s in data.get("seeds", [0])),
        eval_episodes=int(ev.get("episodes", 100)), eval_seeds=tuple(int(s) for s in ev.get("seeds", [100_000])),
        eval_limits=_eval_limits(ev), conditions=_conditions(ev), baselines=tuple(data.get("baselines", ())),
        runs_dir=REPO / str(data.get("runs_dir", f"runs/experiments/{name}")),
        results_dir=REPO / str(data.get("results_dir", "docs/results")),
    )
