"""The one episode runner and summary of every evaluation (``maxaccel evaluate``, ``maxaccel baselines``,
``maxaccel experiment`` and the demo).

An *actor* maps ``(observation, info)`` to an action of the env's action space; ``info`` is the
env's info dict of the previous step (of the reset at the first step). An actor with a ``reset()``
method is reset before every episode. Trained policies (:class:`agents.policies.LoadedPolicy`) and
the rule baselines (:mod:`agents.baselines`) are actors; :func:`evaluate_policy` accepts either by
name. Episode ``i`` of evaluation seed ``s`` is reset with seed ``s + i``, so the same seeds give
the same episodes for every actor.

Metrics of :func:`summarize`, read from ``info`` at each episode's last step (and ``accel_at_bound``
at every step). This table is the only definition; every command and report uses these names. The
summary reports **safety** and **efficiency** apart (:func:`format_table` prints them in two blocks,
efficiency first with ``safe_success_rate`` at its head):
a policy that arrives quickly by forcing priority traffic to brake scores well on efficiency's
``success_rate`` but not on safety, nor on ``safe_success_rate``. Thresholds: 3.4 m/s² (AASHTO's
comfortable deceleration) and 6 m/s² (emergency braking), :mod:`envs.departure.metrics`.

============================== ====== ==============================================================
key                            unit   definition
============================== ====== ==============================================================
``episodes``                   \\-     number of episodes
**safety**
``collision_rate``             [0, 1] share of episodes with ``crashed`` (ego crash)
``collision_ci95``             [0, 1] 95 % Wilson score interval of ``collision_rate``, ``[low, high]``
``red_violation_rate``         [0, 1] share of episodes with ``red_light_violation``
``hard_braking_rate``          [0, 1] share of episodes whose ``max_decel_imposed_mps2`` > 3.4 m/s²
                                      (some priority vehicle braked harder than that for the ego)
``hard_braking_ci95``          [0, 1] its 95 % Wilson score interval
``severe_braking_rate``        [0, 1] share of episodes whose ``max_decel_imposed_mps2`` >= 6 m/s²
``severe_braking_ci95``        [0, 1] its 95 % Wilson score interval
``short_lag_rate``             [0, 1] share of the episodes in which the ego ``committed`` that have
                                      ``short_lag_accepted`` (a lag shorter than its own full-throttle
                                      clearing time ``ego_clear_time_s``)
``short_lag_ci95``             [0, 1] its 95 % Wilson score interval
``committed_episodes``         \\-     episodes in which the ego committed (the denominator above)
``lag_margin_s``               s      mean over those episodes of ``lag_margin_s`` (accepted lag minus
                                      the ego's own clearing time, the smallest over the lanes; episodes
                                      with no priority vehicle coming left out)
``pet_p5_s``                   s      5th percentile of ``pet_s`` (post-encroachment time) over the
                                      episodes where it is finite (numpy's linear interpolation)
``pet_p5_ci95``                s      distribution-free 95 % CI of ``pet_p5_s`` from order statistics
                                      (:func:`agents.stats.quantile_interval`)
``pet_episodes``               \\-     episodes with a finite ``pet_s`` (the sample of ``pet_p5_s``)
``max_decel_imposed_mps2``     m/s²   mean over episodes of ``max_decel_imposed_mps2`` (largest
                                      deceleration of a priority vehicle attributable to the ego, 0 if none)
**efficiency**
``safe_success_rate``          [0, 1] share of episodes with ``safe_success``: arrived without a crash,
                                      a red-light violation or an imposed deceleration above 3.4 m/s²
``safe_success_ci95``          [0, 1] its 95 % Wilson score interval
``success_rate``               [0, 1] share of episodes with ``is_success`` (arrived at the configured exit)
``success_ci95``               [0, 1] 95 % Wilson score interval of ``success_rate``
``timeout_rate``               [0, 1] share of episodes that ended truncated (time limit reached)
``time_to_clear_s``            s      mean over the *successful* episodes of the time from the start
                                      until the ego's rear passes the end of the junction area (the env's
                                      ``clear_or_elapsed_s`` where ``cleared``; a successful episode has
                                      always cleared, so no value is censored)
**comfort and learning**
``jerk_rms``                   m/s³   mean over episodes of the ego's RMS jerk ``jerk_rms``
``pct_steps_at_bound``         %      100 × policy steps with ``accel_at_bound`` / all policy steps,
                                      pooled over the episodes
``mean_return``                \\-     mean over episodes of the undiscounted sum of rewards
============================== ====== ==============================================================

Per episode (:class:`EpisodeResult`, ``--per-episode``) the same info values: also
``hard_braking_events`` / ``severe_braking_events`` (runs of frames above the thresholds), ``pet_s``,
``short_lag_accepted`` and ``lag_margin_s`` (the accepted lag's margin over the ego's own clearing time,
the smallest over the lanes: negative where ``short_lag_accepted``).

**Missing values** are NaN: a metric the env does not report (e.g. ``jerk_rms``, ``pet_s`` or
``safe_success`` of a highway env; a rate is then NaN too), a mean or quantile with no episode to
average (``time_to_clear_s`` without a success, ``pet_p5_s`` without a finite PET), and per episode
``time_to_clear_s`` of an ego that never cleared (the env's censored ``clear_or_elapsed_s`` holds the
elapsed time there, flagged by ``cleared``) and ``pet_s`` where the env reports inf (no priority
vehicle before or after the ego). :func:`to_json` writes NaN as ``null``.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
from scipy import stats

Actor = Callable[[Any, Mapping[str, Any]], Any]


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluation episode, from ``info`` at its last step (see the module docstring; NaN / None: not
    reported)."""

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
    safe_success: bool | None  #: ``safe_success``
    hard_braking_events: int | None  #: ``hard_braking_events`` (runs of frames with an imposed decel. > 3.4 m/s²)
    severe_braking_events: int | None  #: ``severe_braking_events`` (>= 6 m/s²)
    pet_s: float  #: [s] ``pet_s``; NaN where the env reports inf (no priority vehicle before or after the ego)
    committed: bool | None  #: ``committed``
    short_lag_accepted: bool | None  #: ``short_lag_accepted``
    #: [s] the smallest over the lanes of ``accepted_lag_s`` − ``ego_clear_time_s`` (negative: a short lag
    #: accepted); NaN if the ego never committed, no priority vehicle was coming, or the env does not report it
    lag_margin_s: float = math.nan


def _float(info: Mapping[str, Any], key: str) -> float:
    """``info[key]`` as a float; ``math.nan`` when the env does not report it (or reports inf)."""
    value = info.get(key)
    return math.nan if value is None or math.isinf(float(value)) else float(value)


def _count(info: Mapping[str, Any], key: str) -> int | None:
    """``info[key]`` as an int (a count); None when the env does not report it."""
    value = info.get(key)
    return None if value is None else int(value)


def _flag(info: Mapping[str, Any], key: str) -> bool | None:
    """``info[key]`` as a bool; None when the env does not report it."""
    value = info.get(key)
    return None if value is None else bool(value)


def _episode_result(seed: int, info: Mapping[str, Any], truncated: bool, steps: int, steps_at_bound: int,
                    episode_return: float) -> EpisodeResult:
    """The :class:`EpisodeResult` of an episode whose last step returned ``info``."""
    return EpisodeResult(
        seed=seed, success=bool(info.get("is_success", False)), crashed=bool(info.get("crashed", False)),
        red_light_violation=bool(info.get("red_light_violation", False)), truncated=truncated,
        time_to_clear_s=_float(info, "clear_or_elapsed_s") if info.get("cleared", True) else math.nan,
        max_decel_imposed_mps2=_float(info, "max_decel_imposed_mps2"), jerk_rms=_float(info, "jerk_rms"),
        steps=steps, steps_at_bound=steps_at_bound, episode_return=episode_return,
        safe_success=_flag(info, "safe_success"), hard_braking_events=_count(info, "hard_braking_events"),
        severe_braking_events=_count(info, "severe_braking_events"), pet_s=_float(info, "pet_s"),
        committed=_flag(info, "committed"), short_lag_accepted=_flag(info, "short_lag_accepted"),
        lag_margin_s=_lag_margin(info),
    )


def _lag_margin(info: Mapping[str, Any]) -> float:
    """min over lanes of ``accepted_lag_s`` − ``ego_clear_time_s`` [s] where both are finite; NaN otherwise."""
    lags, clears = info.get("accepted_lag_s"), info.get("ego_clear_time_s")
    if lags is None or clears is None or not info.get("committed", False):
        return math.nan
    margins = [float(lag) - float(c) for lag, c in zip(np.ravel(lags), np.ravel(clears), strict=True)
               if math.isfinite(float(lag)) and math.isfinite(float(c))]
    return min(margins) if margins else math.nan


#: the columns of a per-episode CSV after its writer's leading ones: the episode's reset seed, then the
#: :class:`EpisodeResult` fields
EPISODE_CSV_FIELDS = ("episode_seed", *(f.name for f in fields(EpisodeResult) if f.name != "seed"))


def write_episodes_csv(path: Path, lead: Sequence[str],
                       rows: Iterable[tuple[Sequence[Any], Mapping[str, Any]]]) -> None:
    """``path``: one CSV row per ``(lead values, EpisodeResult dict)`` of ``rows``, under the header ``lead`` +
    :data:`EPISODE_CSV_FIELDS` (missing values empty, NaN as ``nan``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow((*lead, *EPISODE_CSV_FIELDS))
        for values, episode in rows:
            writer.writerow((*values, episode["seed"],
                             *("" if episode[k] is None else episode[k] for k in EPISODE_CSV_FIELDS[1:])))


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


#: sub-envs of a batched evaluation (:func:`run_episodes_batched`): the vector env's speed is flat above ~64
EVAL_BATCH = 64


def batchable(actor: Actor, env_id: str) -> bool:
    """Whether ``actor`` can be evaluated on ``env_id`` in a batch: the actor acts on a batch of observations
    without per-episode state (its class sets ``batched = True``: the trained policies) and the id has a vector
    entry point (``maxaccel/IntersectionDeparture-v0``)."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ids)

    return bool(getattr(actor, "batched", False)) and gym.spec(env_id).vector_entry_point is not None


def run_episodes(actor: Actor, env_id: str, env_kwargs: Mapping[str, Any], seeds: Sequence[int], episodes: int,
                 progress: bool = False, batch: int | None = None) -> list[EpisodeResult]:
    """``episodes`` episodes for each evaluation seed (seed ``s`` → resets ``s, s + 1, …``), in that order.

    ``batch`` sub-envs step at once (:func:`run_episodes_batched`); default :data:`EVAL_BATCH` where
    :func:`batchable`, else 1: one env, one episode after the other. An actor with a ``check_env(env)``
    method (a trained policy) checks the env's spaces first.
    """
    from tqdm import tqdm

    from agents.checks import Integer

    episodes = Integer(1, 10**7)(episodes, "episodes")
    episode_seeds = [int(s) + i for s in seeds for i in range(episodes)]
    if batch is None:
        batch = EVAL_BATCH if batchable(actor, env_id) else 1
    batch = Integer(1, 4096)(batch, "batch")  # the vector env's MAX_NUM_ENVS
    if batch > 1:
        return run_episodes_batched(actor, env_id, env_kwargs, episode_seeds, batch, progress)
    env = make_env(env_id, env_kwargs)
    try:
        check = getattr(actor, "check_env", None)
        if callable(check):
            check(env)
        return [run_episode(env, actor, seed)
                for seed in tqdm(episode_seeds, desc="episodes", unit="ep", disable=not progress)]
    finally:
        env.close()


def run_episodes_batched(actor: Actor, env_id: str, env_kwargs: Mapping[str, Any], episode_seeds: Sequence[int],
                         batch: int = EVAL_BATCH, progress: bool = False) -> list[EpisodeResult]:
    """The episodes reset with ``episode_seeds``, on ``batch`` sub-envs of the id's vector env at once; results in
    the order of ``episode_seeds``, each the :class:`EpisodeResult` that :func:`run_episode` gives.

    Sub-env j runs episode j first; whenever a sub-env's episode ends, it is reset (Gymnasium's
    ``reset_mask`` option) with the seed of the next episode not yet started, so every episode starts from
    ``reset(seed=its seed)`` as on the single env. The actor is called on the batch of observations (one
    forward pass per step): the actions equal the single env's up to float32 rounding of a batched matrix
    product, so an episode's values can differ from the one-at-a-time run's in their last digits
    (tests/agents/test_evaluate_batched.py measures how often an outcome differs).
    """
    import gymnasium as gym
    from tqdm import tqdm

    from agents.env_ids import check_env_id, check_env_kwargs
    from dynamics.errors import ConfigError

    if not episode_seeds:
        return []
    if not batchable(actor, env_id):
        raise ConfigError("batch", f"{env_id} with this actor runs one episode at a time (batch 1)")
    n = min(int(batch), len(episode_seeds))
    env: Any = gym.make_vec(check_env_id(env_id, "env_id"), num_envs=n, vectorization_mode="vector_entry_point",
                       **check_env_kwargs(env_kwargs, "env_kwargs"))
    try:
        check = getattr(actor, "check_env", None)
        if callable(check):
            check(SimpleNamespace(observation_space=env.single_observation_space,
                                  action_space=env.single_action_space))
        results: list[EpisodeResult | None] = [None] * len(episode_seeds)
        slot = np.arange(n)  # the episode each sub-env runs; -1: none left to start
        next_episode = n
        episode_return, steps, at_bound = np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        obs, infos = env.reset(seed=[int(episode_seeds[j]) for j in range(n)])
        with tqdm(total=len(episode_seeds), desc="episodes", unit="ep", disable=not progress) as bar:
            while (slot >= 0).any():
                obs, reward, terminated, truncated, infos = env.step(actor(obs, infos))
                done = terminated | truncated
                final = infos.get("final_info", {})
                bound_now = np.where(done, final.get("accel_at_bound", False), infos["accel_at_bound"])
                episode_return += reward
                steps += 1
                at_bound += bound_now.astype(np.int64)
                ended = np.nonzero(done & (slot >= 0))[0]
                if not ended.size:
                    continue
                mask = np.zeros(n, dtype=bool)
                seeds: list[int | None] = [None] * n
                for i in ended:
                    info = {k: v[i] for k, v in final.items() if not k.startswith("_")}
                    results[slot[i]] = _episode_result(int(episode_seeds[slot[i]]), info, bool(truncated[i]),
                                                       int(steps[i]), int(at_bound[i]), float(episode_return[i]))
                    episode_return[i], steps[i], at_bound[i] = 0.0, 0, 0
                    if next_episode < len(episode_seeds):
                        slot[i], seeds[i], mask[i] = next_episode, int(episode_seeds[next_episode]), True
                        next_episode += 1
                    else:
                        slot[i] = -1
                bar.update(int(ended.size))
                if mask.any():
                    obs, infos = env.reset(seed=seeds, options={"reset_mask": mask})
        assert all(r is not None for r in results)
        return [r for r in results if r is not None]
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


def _rate(flags: Sequence[bool | None]) -> float:
    """Share of true ``flags`` among the reported (not None) ones; NaN for none."""
    present = [f for f in flags if f is not None]
    return sum(present) / len(present) if present else math.nan


def _rate_with_ci(name: str, flags: Sequence[bool | None]) -> dict[str, Any]:
    """``{name}_rate`` and ``{name}_ci95`` (Wilson) of the reported ``flags``."""
    present = [f for f in flags if f is not None]
    return {f"{name}_rate": _rate(present), f"{name}_ci95": wilson_interval(sum(present), len(present))}


def _above(values: Sequence[float], threshold: float, strict: bool) -> list[bool | None]:
    """Per value: above ``threshold`` (``strict``: >, else >=); None for NaN (not reported)."""
    return [None if math.isnan(v) else (v > threshold if strict else v >= threshold) for v in values]


def _safety(results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """The safety block of :func:`summarize`."""
    from agents.stats import quantile_interval
    from envs.departure.metrics import HARD_BRAKING_MPS2, SEVERE_BRAKING_MPS2

    decel = [r.max_decel_imposed_mps2 for r in results]
    committed = [r for r in results if r.committed]
    pet = quantile_interval([r.pet_s for r in results], 0.05)
    return {
        **_rate_with_ci("collision", [r.crashed for r in results]),
        "red_violation_rate": _rate([r.red_light_violation for r in results]),
        **_rate_with_ci("hard_braking", _above(decel, HARD_BRAKING_MPS2, strict=True)),
        **_rate_with_ci("severe_braking", _above(decel, SEVERE_BRAKING_MPS2, strict=False)),
        **_rate_with_ci("short_lag", [r.short_lag_accepted for r in committed]),
        "committed_episodes": len(committed),
        "lag_margin_s": _mean([r.lag_margin_s for r in committed]),
        "pet_p5_s": pet.estimate, "pet_p5_ci95": (pet.low, pet.high), "pet_episodes": pet.n,
        "max_decel_imposed_mps2": _mean(decel),
    }


def summarize(results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """The metrics of the module docstring over ``results``: safety, efficiency, comfort and learning."""
    steps = sum(r.steps for r in results)
    return {
        "episodes": len(results),
        **_safety(results),
        **_rate_with_ci("safe_success", [r.safe_success for r in results]),
        **_rate_with_ci("success", [r.success for r in results]),
        "timeout_rate": _rate([r.truncated for r in results]),
        "time_to_clear_s": _mean([r.time_to_clear_s for r in results if r.success]),
        "jerk_rms": _mean([r.jerk_rms for r in results]),
        "pct_steps_at_bound": 100.0 * sum(r.steps_at_bound for r in results) / steps if steps else math.nan,
        "mean_return": _mean([r.episode_return for r in results]),
    }


def resolve_actor(spec: str, env_id: str | None, env_kwargs: Mapping[str, Any] | None,
                  allow_pickle: bool = False) -> tuple[Actor, str, dict[str, Any]]:
    """The actor of ``spec`` and the env it is evaluated on.

    ``baseline:NAME`` is a rule of :mod:`agents.baselines` (default env: the departure env with its
    default config); ``shipped:NAME``, a run folder or a model file is a trained policy (default env:
    its training env id and kwargs). ``env_kwargs`` given for a trained policy on its own env id are
    merged over its training kwargs (their ``config`` key by key), so a partial config changes only
    what it names; a config naming a ``split`` keeps of the training config only the policy's interface
    (:data:`envs.departure.splits.POLICY_KEYS`), so the split's scenario is the official one; on another env
    id, and for a baseline, they replace the defaults.
    ``allow_pickle`` lets an SB3 zip and pickle load (:mod:`agents.legacy`; they can run code).
    """
    from agents.baselines import BASELINE_PREFIX, BASELINES, ENV_ID, make_baseline
    from agents.policies import load_policy
    from dynamics.errors import ConfigError

    if spec.startswith(BASELINE_PREFIX):
        name = spec[len(BASELINE_PREFIX):]
        if name not in BASELINES:
            raise ConfigError("--model", f"unknown baseline {name[:40]!r}; one of "
                              f"{', '.join(BASELINE_PREFIX + b for b in BASELINES)}")
        kwargs = dict(env_kwargs or {})
        return make_baseline(name, kwargs.get("config")), env_id or ENV_ID, kwargs
    policy = load_policy(spec, allow_pickle=allow_pickle)
    trained = dict(policy.files.env_kwargs)
    if env_kwargs is None:
        kwargs = trained
    elif env_id in (None, policy.files.env_id):
        base, user = dict(trained.get("config") or {}), dict(env_kwargs.get("config") or {})
        if "split" in user:  # a split is a whole scenario: of the training config only the policy's interface stays
            from envs.departure.splits import policy_interface

            base = policy_interface(base)
        kwargs = {**trained, **dict(env_kwargs), "config": {**base, **user}}
    else:
        kwargs = dict(env_kwargs)
    return policy, env_id or policy.files.env_id, kwargs


def evaluate_policy(spec: str, env_id: str | None = None, env_kwargs: Mapping[str, Any] | None = None,
                    seeds: Sequence[int] | None = None, episodes: int = 100, progress: bool = False,
                    per_episode: bool = False, allow_pickle: bool = False, batch: int | None = None) -> dict[str, Any]:
    """Summary of ``spec`` (see :func:`resolve_actor`) on seeded episodes, with what was evaluated.

    Keys: the metrics of :func:`summarize`, ``policy``, ``env_id``, ``env_kwargs``, ``seeds``,
    ``episodes_per_seed`` and, with ``per_episode``, ``per_episode`` (one :class:`EpisodeResult` dict each).
    ``batch``: sub-envs stepped at once (:func:`run_episodes`' default: batched where the actor and env allow).
    ``seeds`` default: the first seed of the ad-hoc evaluation block
    (:data:`envs.departure.splits.AD_HOC_EVAL_SEEDS`), which neither training nor a benchmark split uses.
    """
    from envs.departure.splits import AD_HOC_EVAL_SEEDS

    seeds = [AD_HOC_EVAL_SEEDS.start] if seeds is None else seeds
    actor, env_id, kwargs = resolve_actor(spec, env_id, env_kwargs, allow_pickle)
    results = run_episodes(actor, env_id, kwargs, seeds, episodes, progress, batch)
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


def format_rate(summary: Mapping[str, Any], name: str) -> str:
    """``{name}_rate`` with its ``{name}_ci95`` in %, e.g. ``12.0 [7.5, 18.6]`` (``-`` when missing)."""
    low, high = summary.get(f"{name}_ci95") or (None, None)
    pct = [None if v is None or math.isnan(v) else 100.0 * v for v in (summary.get(f"{name}_rate"), low, high)]
    if pct[0] is None:
        return "-"
    return f"{pct[0]:.1f} [{format_value(pct[1], '{:.1f}')}, {format_value(pct[2], '{:.1f}')}]"


def format_pet(summary: Mapping[str, Any]) -> str:
    """``pet_p5_s`` with its CI and sample size, e.g. ``0.85 [0.40, 1.10] (n = 180)``."""
    low, high = summary.get("pet_p5_ci95") or (None, None)
    if format_value(summary.get("pet_p5_s"), "") == "-":
        return "-"
    return (f"{summary['pet_p5_s']:.2f} [{format_value(low, '{:.2f}')}, {format_value(high, '{:.2f}')}] "
            f"(n = {summary.get('pet_episodes', 0)})")


#: the rows of :func:`format_table`: (block, label, text of a summary)
METRIC_ROWS: tuple[tuple[str, str, Callable[[Mapping[str, Any]], str]], ...] = (
    ("", "episodes", lambda s: format_value(s.get("episodes"), "{:d}")),
    ("efficiency", "safe success rate [%, 95 % CI]", lambda s: format_rate(s, "safe_success")),
    ("efficiency", "success rate [%, 95 % CI]", lambda s: format_rate(s, "success")),
    ("efficiency", "timeouts [%]", lambda s: format_value(_pct(s.get("timeout_rate")), "{:.1f}")),
    ("efficiency", "time to clear [s]", lambda s: format_value(s.get("time_to_clear_s"), "{:.2f}")),
    ("safety", "collision rate [%, 95 % CI]", lambda s: format_rate(s, "collision")),
    ("safety", "red-light violations [%]", lambda s: format_value(_pct(s.get("red_violation_rate")), "{:.1f}")),
    ("safety", "hard braking > 3.4 m/s² [%, 95 % CI]", lambda s: format_rate(s, "hard_braking")),
    ("safety", "braking >= 6 m/s² [%, 95 % CI]", lambda s: format_rate(s, "severe_braking")),
    ("safety", "lag < own clearing time [% of commits]", lambda s: format_rate(s, "short_lag")),
    ("safety", "PET p5 [s, 95 % CI]", format_pet),
    ("safety", "mean imposed deceleration [m/s²]", lambda s: format_value(s.get("max_decel_imposed_mps2"), "{:.2f}")),
    ("comfort", "jerk RMS [m/s³]", lambda s: format_value(s.get("jerk_rms"), "{:.2f}")),
    ("comfort", "steps at the acceleration bound [%]", lambda s: format_value(s.get("pct_steps_at_bound"), "{:.1f}")),
    ("learning", "mean return", lambda s: format_value(s.get("mean_return"), "{:.2f}")),
)


def _pct(value: Any) -> Any:
    """A share as % (None and NaN pass through)."""
    return value if value is None or math.isnan(value) else 100.0 * value


def format_table(summary: Mapping[str, Any]) -> str:
    """Text table of a summary, in blocks: efficiency, then safety, then comfort and learning."""
    lines, block = [], None
    for name, label, text in METRIC_ROWS:
        if name != block and name:
            lines.append(f"-- {name}")
        block = name
        lines.append(f"{label:<42} {text(summary)}")
    return "\n".join(lines)


#: the columns of :func:`format_markdown` after a row's leading columns: (header, text of a summary)
MARKDOWN_COLUMNS: tuple[tuple[str, Callable[[Mapping[str, Any]], str]], ...] = (
    ("episodes", lambda s: format_value(s.get("episodes"), "{:d}")),
    ("**efficiency**: safe success % [95 % CI]", lambda s: format_rate(s, "safe_success")),
    ("success %", lambda s: format_rate(s, "success")),
    ("timeout %", lambda s: format_value(_pct(s.get("timeout_rate")), "{:.1f}")),
    ("time to clear s", lambda s: format_value(s.get("time_to_clear_s"), "{:.2f}")),
    ("**safety**: collision % [95 % CI]", lambda s: format_rate(s, "collision")),
    ("red %", lambda s: format_value(_pct(s.get("red_violation_rate")), "{:.1f}")),
    ("hard braking > 3.4 m/s² %", lambda s: format_rate(s, "hard_braking")),
    ("braking ≥ 6 m/s² %", lambda s: format_rate(s, "severe_braking")),
    ("lag < own clearing time % of commits", lambda s: format_rate(s, "short_lag")),
    ("PET p5 s", format_pet),
    ("imposed decel m/s²", lambda s: format_value(s.get("max_decel_imposed_mps2"), "{:.2f}")),
    ("jerk RMS m/s³", lambda s: format_value(s.get("jerk_rms"), "{:.2f}")),
    ("at bound %", lambda s: format_value(s.get("pct_steps_at_bound"), "{:.1f}")),
    ("return", lambda s: format_value(s.get("mean_return"), "{:.2f}")),
)


def format_markdown(rows: Sequence[Mapping[str, Any]], lead: Sequence[tuple[str, str]]) -> str:
    """A markdown table of summaries: the ``lead`` columns ``(header, row key)`` then :data:`MARKDOWN_COLUMNS`."""
    headers = [h for h, _ in lead] + [h for h, _ in MARKDOWN_COLUMNS]
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for r in rows:
        cells = [str(r[key]) for _, key in lead] + [text(r) for _, text in MARKDOWN_COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
