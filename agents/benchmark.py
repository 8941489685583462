"""``maxaccel benchmark``: a policy on the official splits' published evaluation scenarios, with a score card.

A *cell* is one policy on one split (:mod:`envs.departure.splits`): episode ``i`` runs the split's
``i``-th published scenario seed, ``split.eval_seeds[i]`` (``env.reset(seed=...)``, the runner of
:mod:`agents.evaluate`). The env of a cell is the departure env with ``config = {split: NAME}`` plus,
for a trained policy, only the keys of its interface taken from its training config
(:data:`envs.departure.splits.POLICY_KEYS`: observation features, action type and map, observed
vehicles, policy frequency), so every policy meets the same scenarios; a policy whose spaces still
differ from the split's env (trained on another env or another observation) is refused with one line.

Per cell, ``<out>/<label>_<split>_episodes.csv`` holds one row per episode (its episode seed and the
fields of :class:`agents.evaluate.EpisodeResult`), ``<out>/<label>_<split>_scorecard.json`` the score
card: :func:`agents.evaluate.summarize` (rates with 95 % Wilson intervals — safe success, success,
collisions, hard and severe braking, short lags — and the PET p5 with its distribution-free interval,
:func:`agents.stats.quantile_interval`), plus ``time_to_clear_ci95``, the 95 % percentile-bootstrap interval of
the mean time to clear over the successful episodes, and what was run (policy, split and its version,
env kwargs, first and last seed). ``label`` is the policy spec with every run of characters other than
letters, digits, ``.``, ``+`` and ``-`` replaced by ``-`` (``baseline:random`` → ``baseline-random``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from agents.evaluate import (
    Actor,
    EpisodeResult,
    format_pet,
    format_rate,
    format_value,
    run_episode,
    summarize,
    write_episodes_csv,
)
from dynamics.errors import ConfigError

#: ``--split`` value of every split
ALL = "all"
#: engineering bound on the characters of a file label
LABEL_MAX = 80
#: the envs of the departure task (``--env``): the fast env (default) and its highway-env version
ENV_IDS = ("maxaccel/IntersectionDeparture-v0", "maxaccel/HighwayDeparture-v0")


@dataclass(frozen=True, eq=False)
class Cell:
    """One policy on one split, checked and ready to run."""

    spec: str  #: the ``--model`` value
    label: str  #: the file-name form of ``spec``
    actor: Actor
    split: Any  #: :class:`envs.departure.splits.Split`
    env_kwargs: dict[str, Any]
    seeds: tuple[int, ...]  #: the episode seeds, the split's first published ones
    env_id: str = "maxaccel/IntersectionDeparture-v0"  #: one of :data:`ENV_IDS`

    def path(self, out: Path, kind: str) -> Path:
        """``<out>/<label>_<split>_<kind>``."""
        return out / f"{self.label}_{self.split.name}_{kind}"


def label(spec: str) -> str:
    """The file-name form of a policy spec (see the module docstring)."""
    text = re.sub(r"[^A-Za-z0-9.+-]+", "-", spec).strip("-.")[:LABEL_MAX]
    return text or "policy"


def check_splits(name: Any) -> list[Any]:
    """The splits of ``--split``: one name or ``all``; ConfigError naming ``--split`` otherwise."""
    from envs.departure.splits import SPLITS

    if name == ALL:
        return list(SPLITS.values())
    if isinstance(name, str) and name in SPLITS:
        return [SPLITS[name]]
    raise ConfigError("--split", f"unknown split {str(name)[:40]!r}; one of {', '.join(SPLITS)}, {ALL}")


def check_episodes(episodes: Any, splits: Sequence[Any]) -> int:
    """``--episodes``: an integer from 1 to the number of seeds every split in ``splits`` publishes."""
    top = min(len(s.eval_seeds) for s in splits)
    ok = isinstance(episodes, int) and not isinstance(episodes, bool) and 1 <= episodes <= top
    if not ok:
        raise ConfigError("--episodes", f"must be an integer in [1, {top}] (the evaluation seeds a split publishes), "
                          f"got {str(episodes)[:40]}")
    return int(episodes)


def check_env_id(value: Any) -> str:
    """``--env``: one of :data:`ENV_IDS`; ConfigError naming ``--env`` otherwise."""
    if value not in ENV_IDS:
        raise ConfigError("--env", f"{str(value)[:80]!r} is not an env of the departure splits; one of "
                          f"{', '.join(ENV_IDS)}")
    return str(value)


def _interface(spec: str, allow_pickle: bool, env_id: str) -> tuple[Actor, dict[str, Any]]:
    """The actor of ``spec`` and the config keys of its interface (none for a baseline): the split module's
    :data:`~envs.departure.splits.POLICY_KEYS`, highway-env's ``observation`` and ``action`` type configs among
    them."""
    from agents.baselines import BASELINE_PREFIX
    from agents.evaluate import resolve_actor
    from envs.departure.splits import policy_interface

    actor, trained_on, kwargs = resolve_actor(spec, None, None, allow_pickle)
    if not spec.startswith(BASELINE_PREFIX) and trained_on != env_id:
        raise ConfigError("--model", f"{spec[:80]} was trained on {trained_on}; these splits run on {env_id} (--env)")
    return actor, policy_interface(kwargs.get("config") or {})


def _check_fits(actor: Actor, env: Any, spec: str, split_name: str, interface: Mapping[str, Any]) -> None:
    """ConfigError naming ``--model`` unless the spaces ``actor`` acts on (its ``observation_space`` and
    ``action_space``, where it has them) are those of the split's ``env``."""
    for what in ("observation", "action"):
        mine, theirs = getattr(actor, f"{what}_space", None), getattr(env, f"{what}_space")
        if mine is not None and mine != theirs:
            raise ConfigError("--model", f"{spec[:80]} acts on the {what} space {mine}, split {split_name!r} gives it "
                              f"{theirs}: it was trained on another config (the benchmark keeps of its training "
                              f"config only {dict(interface) or 'nothing'})")


def plan(specs: Sequence[str], splits: Sequence[Any], episodes: int, out: Path,
         allow_pickle: bool = False, env_id: str = ENV_IDS[0]) -> list[Cell]:
    """Every cell of ``splits`` × ``specs`` (split by split) on ``env_id``, each policy loaded and fitted to each
    split's env, every output file checked writable; nothing is run or written."""
    from agents.evaluate import make_env
    from dynamics.files import check_output_path

    labels = [label(s) for s in specs]
    for i, name in enumerate(labels):
        if name in labels[:i]:
            raise ConfigError("--model", f"{specs[i][:80]} has the file label {name!r} of a policy before it; "
                              "give each policy once")
    env_id = check_env_id(env_id)
    policies = [(spec, name, *_interface(spec, allow_pickle, env_id)) for spec, name in zip(specs, labels, strict=True)]
    cells = []
    for split in splits:
        for spec, name, actor, interface in policies:
            kwargs = {"config": {**interface, "split": split.name}}
            env = make_env(env_id, kwargs)
            try:
                _check_fits(actor, env, spec, split.name, interface)
            finally:
                env.close()
            cell = Cell(spec, name, actor, split, kwargs, tuple(split.eval_seeds[:episodes]), env_id)
            for kind in ("episodes.csv", "scorecard.json"):
                check_output_path(cell.path(out, kind), "--out")
            cells.append(cell)
    return cells


def run_cell(cell: Cell, progress: bool = False) -> list[EpisodeResult]:
    """The episodes of ``cell``, one per seed, with a tqdm bar over them if ``progress``."""
    from tqdm import tqdm

    from agents.evaluate import make_env

    env = make_env(cell.env_id, cell.env_kwargs)
    try:
        return [run_episode(env, cell.actor, seed)
                for seed in tqdm(cell.seeds, desc=f"{cell.label} {cell.split.name}", unit="ep", disable=not progress)]
    finally:
        env.close()


#: bootstrap of :func:`mean_interval`: replicates and seed — design choice (a fixed seed: the same
#: episodes give the same interval; 9999 replicates put the percentiles' Monte-Carlo error far below the CI width)
MEAN_BOOTSTRAP_REPS, MEAN_BOOTSTRAP_SEED = 9999, 0


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float]:
    """Percentile-bootstrap interval of the mean of the finite ``values`` (``scipy.stats.bootstrap``, seeded):
    inside the values' range, so never negative for times (NaN, NaN below two values)."""
    data = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if data.size < 2:
        return (math.nan, math.nan)
    if np.ptp(data) == 0.0:
        return (float(data[0]), float(data[0]))
    res = stats.bootstrap((data,), np.mean, confidence_level=confidence, n_resamples=MEAN_BOOTSTRAP_REPS,
                          method="percentile", random_state=np.random.default_rng(MEAN_BOOTSTRAP_SEED))
    return (float(res.confidence_interval.low), float(res.confidence_interval.high))


def score_card(cell: Cell, results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """The score card of ``cell``'s ``results`` (see the module docstring)."""
    summary = summarize(results)
    return {
        "policy": cell.spec, "split": cell.split.name, "split_version": cell.split.version, "env_id": cell.env_id,
        "env_kwargs": cell.env_kwargs, "first_seed": cell.seeds[0], "last_seed": cell.seeds[-1], **summary,
        "time_to_clear_ci95": mean_interval([r.time_to_clear_s for r in results if r.success]),
    }


def write_episodes(path: Path, cell: Cell, results: Sequence[EpisodeResult]) -> None:
    """``path``: one CSV row per episode of ``cell`` (:func:`agents.evaluate.write_episodes_csv`)."""
    write_episodes_csv(path, ("policy", "split", "split_version", "episode"),
                       (((cell.spec, cell.split.name, cell.split.version, i), asdict(r))
                        for i, r in enumerate(results)))


def run_benchmark(cells: Sequence[Cell], out: Path, progress: bool = False) -> list[dict[str, Any]]:
    """Run every cell, writing its episodes CSV and score card JSON under ``out``; returns the score cards."""
    from agents.evaluate import to_json

    cards = []
    for cell in cells:
        results = run_cell(cell, progress)
        card = score_card(cell, results)
        write_episodes(cell.path(out, "episodes.csv"), cell, results)
        cell.path(out, "scorecard.json").write_text(to_json(card, indent=2) + "\n")
        cards.append(card)
    return cards


def format_interval(card: Mapping[str, Any], key: str, ci_key: str, fmt: str = "{:.2f}") -> str:
    """``card[key]`` with its interval ``card[ci_key]``, e.g. ``4.21 [3.98, 4.44]`` (``-`` when missing)."""
    value = card.get(key)
    if format_value(value, "") == "-":
        return "-"
    low, high = card.get(ci_key) or (None, None)
    return f"{fmt.format(value)} [{format_value(low, fmt)}, {format_value(high, fmt)}]"


def _pct(card: Mapping[str, Any], key: str) -> str:
    value = card.get(key)
    return format_value(None if value is None else 100.0 * value, "{:.1f}")


#: the columns of :func:`format_cards`: (header, text of a score card)
COLUMNS: tuple[tuple[str, Any], ...] = (
    ("policy", lambda c: str(c["policy"])),
    ("split", lambda c: f"{c['split']} v{c['split_version']}"),
    ("episodes", lambda c: str(c["episodes"])),
    ("safe success % [95 % CI]", lambda c: format_rate(c, "safe_success")),
    ("success %", lambda c: format_rate(c, "success")),
    ("collision % [95 % CI]", lambda c: format_rate(c, "collision")),
    ("hard braking > 3.4 m/s² % [95 % CI]", lambda c: format_rate(c, "hard_braking")),
    ("PET p5 s [95 % CI]", format_pet),
    ("time to clear s [95 % CI]", lambda c: format_interval(c, "time_to_clear_s", "time_to_clear_ci95")),
    ("timeout %", lambda c: _pct(c, "timeout_rate")),
    ("red-light %", lambda c: _pct(c, "red_violation_rate")),
)


def format_cards(cards: Sequence[Mapping[str, Any]]) -> str:
    """A markdown table of score cards, one row per cell (readable as plain text too)."""
    lines = ["| " + " | ".join(h for h, _ in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for card in cards:
        lines.append("| " + " | ".join(text(card) for _, text in COLUMNS) + " |")
    return "\n".join(lines)
