"""The one episode runner and summary of every evaluation (``maxaccel evaluate``, ``maxaccel baselines``,
``maxaccel experiment`` and the demo).

An *actor* maps ``(observation, info)`` to an action of the env's action space; ``info`` is the
env's info dict of the previous step (of the reset at the first step). An actor with a ``reset()``
method is reset before every episode. Trained policies (:class:`agents.policies.LoadedPolicy`) and
the rule baselines (:mod:`agents.baselines`) are actors; :func:`evaluate_policy` accepts either by
name. Episode ``i`` of evaluation seed ``s`` is reset with seed ``s + i``, so the same seeds give
the same episodes for every actor.

Metrics of :func:`summarize`, read from ``info`` at each episode's last step (and ``accel_at_bound``
at every step). This table is the only definition; every command and report uses these names.

========================== ====== ==================================================================
key                        unit   definition
========================== ====== ==================================================================
``episodes``               \\-     number of episodes
``success_rate``           [0, 1] share of episodes with ``is_success`` (arrived at the configured exit)
``success_ci95``           [0, 1] 95 % Wilson score interval of ``success_rate``, ``[low, high]``
``collision_rate``         [0, 1] share of episodes with ``crashed`` (ego crash)
``collision_ci95``         [0, 1] 95 % Wilson score interval of ``collision_rate``
``red_violation_rate``     [0, 1] share of episodes with ``red_light_violation``
``timeout_rate``           [0, 1] share of episodes that ended truncated (time limit reached)
``time_to_clear_s``        s      mean over the *successful* episodes of the time from the start
                                  until the ego's rear passes the end of the junction area (the env's
                                  ``clear_or_elapsed_s`` where ``cleared``; a successful episode has
                                  always cleared, so no value is censored)
``max_decel_imposed_mps2`` m/s²   mean over episodes of ``max_decel_imposed_mps2`` (largest
                                  deceleration of a priority vehicle attributable to the ego, 0 if none)
``jerk_rms``               m/s³   mean over episodes of the ego's RMS jerk ``jerk_rms``
``pct_steps_at_bound``     %      100 × policy steps with ``accel_at_bound`` / all policy steps,
                                  pooled over the episodes
``mean_return``            \\-     mean over episodes of the undiscounted sum of rewards
========================== ====== ==================================================================

**Missing values** are NaN: a metric the env does not report (e.g. ``jerk_rms`` of a highway env),
a mean with no episode to average (``time_to_clear_s`` without a success), and per episode
``time_to_clear_s`` of an ego that never cleared (the env's censored ``clear_or_elapsed_s`` holds the
elapsed time there, flagged by ``cleared``). :func:`to_json` writes NaN as ``null``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import stats

Actor = Callable[[Any, Mapping[str, Any]], Any]


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluation episode, from ``info`` at its last step (see the module docstring; NaN: not reported)."""

    seed: int  #: the episode's reset seed
    success: bool  #: ``is_success``
    crashed: bool  #: ``crashed``
    red_light_violation: bool  #: ``red_light_violation``
    truncated: bool  #: ended by the time limit
    time_to_clear_s: float  #: [s] ``time_to_clear_s``; NaN if the ego never cleared
    max_decel_imposed_mps2: float  #: [m/s²] ``max_decel_imposed_mps2``
    jerk_rms: float  #: [m/s³] ``jerk_rms``
    steps: int  #: policy steps
    steps_at_bound: int  #: policy steps with ``accel_at_bound``
    episode_return: float  #: undiscounted sum of rewards


def _float(info: Mapping[str, Any], key: str) -> float:
    """``info[key]`` as a float; ``math.nan`` when the env does not report it."""
    value = info.get(key)
    return math.nan if value is None else float(value)


def _episode_result(seed: int, info: Mapping[str, Any], truncated: bool, steps: int, steps_at_bound: int,
                    episode_return: float) -> EpisodeResult:
    """The :class:`EpisodeResult` of an episode whose last step returned ``info``."""
    return EpisodeResult(
        seed=seed, success=bool(info.get("is_success", False)), crashed=bool(info.get("crashed", False)),
        red_light_violation=bool(info.get("red_light_violation", False)), truncated=truncated,
        time_to_clear_s=_float(info, "clear_or_elapsed_s") if info.get("cleared", True) else math.nan,
        max_decel_imposed_mps2=_float(info, "max_decel_imposed_mps2"), jerk_rms=_float(info, "jerk_rms"),
        steps=steps, steps_at_bound=steps_at_bound, episode_return=episode_return,
    )


def run_episode(env: Any, actor: Actor, seed: int) -> EpisodeResult:
    """Run one episode of ``env`` with ``actor`` from ``env.reset(seed=seed)`` until it terminates or truncates."""
    reset = getattr(actor, "reset", None)
    if callable(reset):
        reset()
    obs, info = env.reset(seed=seed)
    episode_return, steps, at_bound = 0.0, 0, 0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(actor(obs, info))
        episode_return += float(reward)
        steps += 1
        at_bound += int(bool(info.get("accel_at_bound", False)))
    return _episode_result(seed, info, bool(truncated), steps, at_bound, episode_return)


def make_env(env_id: str, env_kwargs: Mapping[str, Any]) -> Any:
    """``gym.make(env_id, **env_kwargs)`` for an allowed id and kwargs (:mod:`agents.env_ids`)."""
    import gymnasium as gym

    from agents.env_ids import check_env_id, check_env_kwargs

    return gym.make(check_env_id(env_id, "env_id"), **check_env_kwargs(env_kwargs, "env_kwargs"))


def run_episodes(actor: Actor, env_id: str, env_kwargs: Mapping[str, Any], seeds: Sequence[int], episodes: int,
                 progress: bool = False) -> list[EpisodeResult]:
    """``episodes`` episodes for each evaluation seed (seed ``s`` → resets ``s, s + 1, …``) on one env.

    An actor with a ``check_env(env)`` method (a trained policy) checks the env's spaces first.
    """
    from tqdm import tqdm

    episode_seeds = [int(s) + i for s in seeds for i in range(episodes)]
    env = make_env(env_id, env_kwargs)
    try:
        check = getattr(actor, "check_env", None)
        if callable(check):
            check(env)
        return [run_episode(env, actor, seed)
                for seed in tqdm(episode_seeds, desc="episodes", unit="ep", disable=not progress)]
    finally:
        env.close()


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of the proportion ``k / n`` (NaN, NaN without trials)."""
    if n == 0:
        return (math.nan, math.nan)
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def _mean(values: Sequence[float]) -> float:
    """Mean of the non-NaN ``values``; NaN if there are none."""
    present = [v for v in values if not math.isnan(v)]
    return float(np.mean(present)) if present else math.nan


def _rate(flags: Sequence[bool]) -> float:
    """Share of true ``flags``; NaN for no flags."""
    return sum(flags) / len(flags) if flags else math.nan


def summarize(results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """The metrics of the module docstring over ``results``."""
    n = len(results)
    successes = [r.success for r in results]
    crashes = [r.crashed for r in results]
    steps = sum(r.steps for r in results)
    return {
        "episodes": n,
        "success_rate": _rate(successes),
        "success_ci95": wilson_interval(sum(successes), n),
        "collision_rate": _rate(crashes),
        "collision_ci95": wilson_interval(sum(crashes), n),
        "red_violation_rate": _rate([r.red_light_violation for r in results]),
        "timeout_rate": _rate([r.truncated for r in results]),
        "time_to_clear_s": _mean([r.time_to_clear_s for r in results if r.success]),
        "max_decel_imposed_mps2": _mean([r.max_decel_imposed_mps2 for r in results]),
        "jerk_rms": _mean([r.jerk_rms for r in results]),
        "pct_steps_at_bound": 100.0 * sum(r.steps_at_bound for r in results) / steps if steps else math.nan,
        "mean_return": _mean([r.episode_return for r in results]),
    }


def resolve_actor(spec: str, env_id: str | None, env_kwargs: Mapping[str, Any] | None,
                  allow_pickle: bool = False) -> tuple[Actor, str, dict[str, Any]]:
    """The actor of ``spec`` and the env it is evaluated on.

    ``baseline:NAME`` is a rule of :mod:`agents.baselines` (default env: the departure env with its
    default config); ``shipped:NAME``, a run folder or a model file is a trained policy (default env:
    its training env id and kwargs). ``env_id`` / ``env_kwargs`` replace the defaults.
    ``allow_pickle`` lets an SB3 zip and pickle load (:mod:`agents.legacy`; they can run code).
    """
    from agents.baselines import BASELINE_PREFIX, ENV_ID, make_baseline
    from agents.policies import load_policy

    if spec.startswith(BASELINE_PREFIX):
        kwargs = dict(env_kwargs or {})
        return make_baseline(spec[len(BASELINE_PREFIX):], kwargs.get("config")), env_id or ENV_ID, kwargs
    policy = load_policy(spec, allow_pickle=allow_pickle)
    kwargs = dict(env_kwargs) if env_kwargs is not None else policy.files.env_kwargs
    return policy, env_id or policy.files.env_id, kwargs


def evaluate_policy(spec: str, env_id: str | None = None, env_kwargs: Mapping[str, Any] | None = None,
                    seeds: Sequence[int] = (1000,), episodes: int = 100, progress: bool = False,
                    per_episode: bool = False, allow_pickle: bool = False) -> dict[str, Any]:
    """Summary of ``spec`` (see :func:`resolve_actor`) on seeded episodes, with what was evaluated.

    Keys: the metrics of :func:`summarize`, ``policy``, ``env_id``, ``env_kwargs``, ``seeds``,
    ``episodes_per_seed`` and, with ``per_episode``, ``per_episode`` (one :class:`EpisodeResult` dict each).
    """
    actor, env_id, kwargs = resolve_actor(spec, env_id, env_kwargs, allow_pickle)
    results = run_episodes(actor, env_id, kwargs, seeds, episodes, progress)
    out = {**summarize(results), "policy": spec, "env_id": env_id, "env_kwargs": kwargs, "seeds": list(seeds),
           "episodes_per_seed": episodes}
    if per_episode:
        out["per_episode"] = [asdict(r) for r in results]
    return out


def _json_ready(value: Any) -> Any:
    """``value`` with NaN as None, numpy numbers as Python numbers and tuples as lists (recursively)."""
    if isinstance(value, Mapping):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def to_json(value: Any, indent: int | None = None) -> str:
    """JSON text of a summary (or any structure of them): NaN becomes ``null``."""
    return json.dumps(_json_ready(value), indent=indent, allow_nan=False)


def format_value(value: Any, fmt: str) -> str:
    """``fmt.format(value)``, or ``-`` for a missing (NaN or None) value."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return fmt.format(value)


METRIC_ROWS = (
    ("episodes", "episodes", "{:d}"),
    ("success_rate", "success rate [%]", "{:.1%}"),
    ("collision_rate", "collision rate [%]", "{:.1%}"),
    ("time_to_clear_s", "time to clear [s]", "{:.2f}"),
    ("max_decel_imposed_mps2", "imposed deceleration [m/s²]", "{:.2f}"),
    ("jerk_rms", "jerk RMS [m/s³]", "{:.2f}"),
    ("pct_steps_at_bound", "steps at the acceleration bound [%]", "{:.1f}"),
    ("mean_return", "mean return", "{:.2f}"),
)


def format_table(summary: Mapping[str, Any]) -> str:
    """Two-column text table of a summary."""
    return "\n".join(f"{label:<38} {format_value(summary.get(key), fmt)}" for key, label, fmt in METRIC_ROWS)
