"""Experiment files (``configs/experiments/*.yaml``) of the train-limits × eval-limits experiment.

Example::

    name: departure_limits                 # default: the file name
    train: {stock: configs/train/departure_ppo_stock.yaml, realistic: configs/train/departure_ppo_realistic.yaml}
    seeds: [0, 1, 2, 3, 4]                 # training seeds of every training file
    eval:
      episodes: 100                        # episodes per evaluation seed
      seeds: [3221225472]                  # evaluation seed s → episodes reset with s, s + 1, …: in the
                                           # evaluation seed space [2**31, 2**32), outside the splits' blocks
                                           # (default: 2**31 + 2**30, the ad-hoc evaluation block's first)
      limits: [stock, realistic]           # acceleration_limits modes evaluated (the ego's limits)
      traffic_limits: [same, realistic]    # traffic_acceleration_limits of each evaluation (default [same]):
                                           # same = everyone's limits switched together, stock|realistic =
                                           # the traffic's fixed, so eval.limits switches the ego's alone
      conditions: {flat_car: {ego_category: V1, grade_pct: 0.0}}   # name → env config overrides; a condition
                                           # naming a benchmark split ({split: hard, ...}) runs that split's
                                           # published seeds instead of eval.seeds, and keeps of the training
                                           # config only the policy's interface keys
    baselines: [physics_aware, critical_gap, full_throttle]
    runs_dir: runs/experiments/departure_limits        # default: runs/experiments/<name>
    results_dir: docs/results

Relative paths are relative to the working directory (run from the repository root for the shipped configs).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.checks import SEED_MAX, Choice, Integer, Name, check_keys
from dynamics.errors import ConfigError
from dynamics.files import load_yaml

LIMITS = ("stock", "realistic")
#: values of ``eval.traffic_limits`` (the env's ``traffic_acceleration_limits``); "same" is the default contrast
TRAFFIC_LIMITS = ("same", *LIMITS)
_KEYS = ("name", "train", "seeds", "eval", "baselines", "runs_dir", "results_dir")
_EVAL_KEYS = ("episodes", "seeds", "limits", "traffic_limits", "conditions")
#: engineering bounds: training seeds (the experiment uses 5), evaluation seeds and episodes per seed
#: (it uses 1 × 100), test conditions (it uses 5)
SEEDS_MAX, EVAL_SEEDS_MAX, EVAL_EPISODES_MAX, CONDITIONS_MAX = 100, 1000, 1_000_000, 100


@dataclass(frozen=True)
class ExperimentConfig:
    """A validated experiment file (see the module docstring)."""

    name: str
    train: dict[str, Path]
    seeds: tuple[int, ...]
    eval_episodes: int
    eval_seeds: tuple[int, ...]
    eval_limits: tuple[str, ...]
    #: ``traffic_acceleration_limits`` of the evaluations: "same" (everyone's limits together) and/or a fixed mode
    eval_traffic_limits: tuple[str, ...]
    conditions: dict[str, dict[str, Any]]
    baselines: tuple[str, ...]
    runs_dir: Path
    results_dir: Path


def _path(value: Any, field: str) -> Path:
    """A path from the file: relative to the working directory unless absolute."""
    if not isinstance(value, str) or not value or "\0" in value:
        raise ConfigError(field, f"must be a path, got {str(value)[:60]!r}")
    return Path(value)


def _train_paths(data: dict[str, Any]) -> dict[str, Path]:
    """``train``: label → training file, each read and validated now (not hours later in a worker)."""
    from agents.train_config import load_train_config

    train = data.get("train")
    if not isinstance(train, dict) or not train:
        raise ConfigError("train", "must map a label (e.g. stock, realistic) to a configs/train/*.yaml file")
    paths = {}
    for label, value in train.items():
        Name()(label, "train (label)")
        path = _path(value, f"train.{label}")
        try:
            found = path.is_file()
        except OSError:  # a name the OS refuses (too long, …)
            found = False
        if not found:
            raise ConfigError(f"train.{label}", f"no such file {str(path)[:120]!r}")
        try:
            load_train_config(path)
        except ConfigError as err:
            raise ConfigError(f"train.{label} ({path.name}) {err.field}", err.problem) from None
        paths[label] = path
    return paths


def _seeds(value: Any, field: str, max_len: int) -> tuple[int, ...]:
    """A list of at most ``max_len`` seeds in ``[0, SEED_MAX]``."""
    if not isinstance(value, list | tuple) or len(value) > max_len:
        raise ConfigError(field, f"must be a list of at most {max_len} seeds")
    return tuple(Integer(0, SEED_MAX)(s, field) for s in value)


def _split_overlap(first: int, last: int) -> str | None:
    """The name of a benchmark split whose published seeds meet ``first … last``, or None."""
    from envs.departure.splits import SPLITS

    return next((name for name, split in SPLITS.items()
                 if first <= split.eval_seeds[-1] and split.eval_seeds[0] <= last), None)


def _eval_seeds(value: Any, episodes: int) -> tuple[int, ...]:
    """``eval.seeds``: at most :data:`EVAL_SEEDS_MAX` seeds ``s`` whose episode seeds ``s … s + episodes − 1``
    lie in the evaluation seed space of :mod:`envs.departure.splits`, outside every split's published block."""
    from envs.departure.splits import AD_HOC_EVAL_SEEDS, EVALUATION_SEEDS, TRAINING_SEEDS

    field = "eval.seeds"
    if not isinstance(value, list | tuple) or len(value) > EVAL_SEEDS_MAX:
        raise ConfigError(field, f"must be a list of at most {EVAL_SEEDS_MAX} seeds")
    hint = f"use the ad-hoc evaluation block [{AD_HOC_EVAL_SEEDS.start}, {AD_HOC_EVAL_SEEDS.stop})"
    out = []
    for s in value:
        if isinstance(s, int) and not isinstance(s, bool) and s in TRAINING_SEEDS:
            raise ConfigError(field, f"{s} is in the training seed space [{TRAINING_SEEDS.start}, "
                              f"{TRAINING_SEEDS.stop}) (envs.departure.splits); {hint}")
        seed = Integer(EVALUATION_SEEDS.start, EVALUATION_SEEDS.stop - episodes)(s, field)
        split = _split_overlap(seed, seed + episodes - 1)
        if split is not None:
            raise ConfigError(field, f"{seed} … {seed + episodes - 1} meet the published seeds of split {split}; "
                              f"{hint}")
        out.append(seed)
    return tuple(out)


def _eval_limits(ev: dict[str, Any], key: str = "limits", options: tuple[str, ...] = LIMITS,
                 default: tuple[str, ...] = LIMITS) -> tuple[str, ...]:
    """``eval.limits`` (acceleration_limits modes, each one of :data:`LIMITS`) or ``eval.traffic_limits``
    (``key``, ``options`` :data:`TRAFFIC_LIMITS`, ``default`` ("same",)): a non-empty list without repeats."""
    field = f"eval.{key}"
    limits = ev.get(key, default)
    if not isinstance(limits, list | tuple) or not limits:
        raise ConfigError(field, f"must be a list of {', '.join(options)}")
    out = tuple(Choice(options)(lim, field) for lim in limits)
    if len(set(out)) < len(out):
        raise ConfigError(field, f"lists a mode twice: {list(out)}")
    return out


def _conditions(ev: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """``eval.conditions``: name → env config overrides (default: the training distribution only)."""
    conditions = ev.get("conditions") or {"training_distribution": {}}
    if not isinstance(conditions, dict) or len(conditions) > CONDITIONS_MAX:
        raise ConfigError("eval.conditions", f"must map at most {CONDITIONS_MAX} names to config overrides")
    out = {}
    for name, overrides in conditions.items():
        Name()(name, "eval.conditions (name)")
        if overrides is not None and not (isinstance(overrides, dict) and all(isinstance(k, str) for k in overrides)):
            raise ConfigError(f"eval.conditions.{name}", "must be a mapping of env config keys to values")
        out[name] = dict(overrides or {})
        _check_condition_split(name, out[name])
    return out


def _check_condition_split(name: str, overrides: dict[str, Any]) -> None:
    """A condition's ``split`` must be an official split (its published seeds are the condition's seeds)."""
    from envs.departure.splits import SPLITS

    if "split" in overrides and overrides["split"] not in SPLITS:
        raise ConfigError(f"eval.conditions.{name}.split",
                          f"must be one of {', '.join(SPLITS)}, got {str(overrides['split'])[:40]!r}")


def _baselines(value: Any) -> tuple[str, ...]:
    """``baselines``: names of :data:`agents.baselines.BASELINES`."""
    from agents.baselines import BASELINES

    if not isinstance(value, list | tuple):
        raise ConfigError("baselines", f"must be a list of {', '.join(BASELINES)}")
    return tuple(Choice(tuple(BASELINES))(b, "baselines") for b in value)


def load_experiment(path: str | Path) -> ExperimentConfig:
    """Read (``dynamics.files``) and validate ``configs/experiments/NAME.yaml``; every problem is a one-line
    ConfigError, and every training file it names is validated too."""
    from envs.departure.splits import AD_HOC_EVAL_SEEDS

    p = Path(path)
    raw = load_yaml(p, "--config")
    if not isinstance(raw, dict):
        raise ConfigError(str(p), "must be a YAML mapping")
    data = check_keys(raw, _KEYS, "")
    ev = check_keys(data.get("eval") if data.get("eval") is not None else {}, _EVAL_KEYS, "eval")
    name = Name()(data.get("name", p.stem), "name" if "name" in data else "name (default: the file name)")
    episodes = Integer(1, EVAL_EPISODES_MAX)(ev.get("episodes", 100), "eval.episodes")
    conditions = _conditions(ev)
    if any("split" in c for c in conditions.values()):
        from envs.departure.splits import EVAL_EPISODES

        Integer(1, EVAL_EPISODES)(episodes, "eval.episodes (a condition names a split, which publishes "
                                  f"{EVAL_EPISODES} seeds)")
    return ExperimentConfig(
        name=name, train=_train_paths(data), seeds=_seeds(data.get("seeds", [0]), "seeds", SEEDS_MAX),
        eval_episodes=episodes, eval_seeds=_eval_seeds(ev.get("seeds", [AD_HOC_EVAL_SEEDS.start]), episodes),
        eval_limits=_eval_limits(ev), eval_traffic_limits=_eval_limits(ev, "traffic_limits", TRAFFIC_LIMITS, ("same",)),
        conditions=conditions, baselines=_baselines(data.get("baselines", [])),
        runs_dir=_path(data.get("runs_dir", f"runs/experiments/{name}"), "runs_dir"),
        results_dir=_path(data.get("results_dir", "docs/results"), "results_dir"),
    )


def eval_cell_name(cond: str, limits: str, traffic_limits: str = "same") -> str:
    """The file-name part of one evaluation cell: ``COND__LIMITS``, plus ``__traffic-MODE`` when the traffic's
    limits are fixed (so the "same" cells keep the names of the experiment before ``eval.traffic_limits``)."""
    return f"{cond}__{limits}" + ("" if traffic_limits == "same" else f"__traffic-{traffic_limits}")


def condition_seeds(exp: ExperimentConfig, overrides: dict[str, Any]) -> tuple[int, ...]:
    """The evaluation seeds of a condition: a condition naming a benchmark ``split`` runs that split's published
    scenario seeds (episode i: ``split.eval_seeds[i]``, as ``maxaccel benchmark``), any other ``eval.seeds``."""
    split = overrides.get("split")
    if split is None:
        return exp.eval_seeds
    from envs.departure.splits import SPLITS

    return (SPLITS[split].eval_seeds.start,)


def eval_stems(exp: ExperimentConfig) -> list[tuple[str, int | None, str]]:
    """(policy label, training seed or None for a baseline, file-name stem) of every evaluated policy."""
    stems: list[tuple[str, int | None, str]] = [(label, seed, f"{label}__seed{seed}")
                                                for label in exp.train for seed in exp.seeds]
    return stems + [(f"baseline-{b}", None, f"baseline-{b}") for b in exp.baselines]


def eval_file(exp: ExperimentConfig, stem: str, cond: str, limits: str, traffic_limits: str = "same") -> Path:
    """The evaluation file of policy ``stem`` on one cell, in ``runs_dir/eval/``."""
    return exp.runs_dir / "eval" / f"{stem}__{eval_cell_name(cond, limits, traffic_limits)}.json"


def planned_eval_files(exp: ExperimentConfig) -> list[Path]:
    """Every evaluation file of the experiment: each policy on each condition × traffic limits × limits."""
    return [eval_file(exp, stem, cond, lim, traffic) for _, _, stem in eval_stems(exp) for cond in exp.conditions
            for traffic in exp.eval_traffic_limits for lim in exp.eval_limits]
