"""Aggregate statistics: training seeds × evaluation episodes with rliable's stratified bootstrap, and
quantiles with their distribution-free CI (the PET p5 of :mod:`agents.evaluate`).

**Seeds × episodes** (:func:`seed_episode_intervals`, :func:`improvement_probability`, :func:`mean_difference`):
a cell's scores are
a runs × episodes matrix, one row per training seed (one row for a deterministic baseline), one column per
evaluation episode (the same episode seeds in every row). The point estimates are rliable's
(Agarwal et al., "Deep RL at the edge of the statistical precipice", NeurIPS 2021): the interquartile
mean ``rliable.metrics.aggregate_iqm`` (the 25 %-trimmed mean over every score) and the mean, and the
probability of improvement ``rliable.metrics.probability_of_improvement``. Their 95 % CIs are
``rliable.library.get_interval_estimates`` percentile intervals of its stratified bootstrap, with the
matrix handed to rliable as episodes × seeds and ``task_bootstrap=True``: every replicate draws the
training seeds with replacement and, within each drawn seed, its episodes with replacement (a two-stage
bootstrap). A seed's episodes share one policy, so resampling them as independent draws (rliable's
default on a runs × episodes matrix, episodes as strata) understates the seed-to-seed spread; the
coverage of both, and of a percentile bootstrap over the per-seed means, on simulated experiments is in
docs/agents.md (Statistics).

NaN marks an episode where the metric is not defined (``time_to_clear_s`` of an unsuccessful episode,
a metric the env does not report, as in :mod:`agents.evaluate`); the statistics use the defined scores.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from dynamics.errors import ConfigError

#: bootstrap replicates of every CI: design choice, the number rliable's paper used for its probability
#: of improvement; the Monte-Carlo error of a 2.5 % percentile is then about 0.35 % of the replicates
BOOTSTRAP_REPS = 2000
#: seed of the bootstrap's random numbers (reports are reproducible)
BOOTSTRAP_SEED = 12345


@dataclass(frozen=True)
class Interval:
    """A point estimate with its 95 % confidence interval (same unit as the data)."""

    estimate: float
    low: float
    high: float
    n: int

    def fmt(self, scale: float = 1.0, digits: int = 1) -> str:
        return f"{self.estimate * scale:.{digits}f} [{self.low * scale:.{digits}f}, {self.high * scale:.{digits}f}]"


@dataclass(frozen=True)
class SeedEpisodeEstimate:
    """IQM and mean of one cell's runs × episodes scores with their 95 % CIs (``n`` of each: defined scores)."""

    iqm: Interval
    mean: Interval
    runs: int  #: rows of the matrix (training seeds)
    episodes: int  #: columns of the matrix (evaluation episodes per run)


def score_matrix(scores: Any, field: str) -> np.ndarray:
    """``scores`` as a float runs × episodes matrix: ConfigError (naming ``field``) unless it is rectangular,
    non-empty and finite or NaN."""
    try:
        matrix = np.asarray(scores, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(field, "must be a runs × episodes matrix of numbers with as many episodes in every "
                                 "run (ragged or not numeric)") from None
    if matrix.ndim != 2:
        raise ConfigError(field, f"must be a runs × episodes matrix, got {matrix.ndim} dimension(s)")
    if matrix.size == 0:
        raise ConfigError(field, f"is empty ({matrix.shape[0]} runs × {matrix.shape[1]} episodes)")
    if np.isinf(matrix).any():
        raise ConfigError(field, "has an infinite score (NaN marks an undefined one)")
    return matrix


@contextmanager
def _seeded(seed: int) -> Iterator[None]:
    """numpy's global random state seeded with ``seed`` inside, restored after: rliable 1.2's stratified
    bootstrap draws its indices with ``np.random.choice``, not from the ``random_state`` it is given."""
    state = np.random.get_state()  # noqa: NPY002 (rliable draws from the legacy global state)
    np.random.seed(seed)  # noqa: NPY002 (rliable draws from the legacy global state)
    try:
        yield
    finally:
        np.random.set_state(state)  # noqa: NPY002 (rliable draws from the legacy global state)


def _iqm_and_mean(scores: np.ndarray) -> np.ndarray:
    """[IQM, mean] of the defined (non-NaN) scores; NaN, NaN if none."""
    defined = scores[~np.isnan(scores)]
    if defined.size == 0:
        return np.array([np.nan, np.nan])
    from rliable import metrics

    return np.array([metrics.aggregate_iqm(defined), np.mean(defined)])


def seed_episode_intervals(cells: Mapping[str, Any], reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED,
                           confidence: float = 0.95) -> dict[str, SeedEpisodeEstimate]:
    """IQM and mean with their two-stage stratified-bootstrap CIs (module docstring) of every cell's
    runs × episodes scores (``cells``: name → matrix). A cell with one defined score has a CI of that score;
    one without, NaN."""
    from rliable import library

    matrices = {name: score_matrix(scores, name) for name, scores in cells.items()}
    out: dict[str, SeedEpisodeEstimate] = {}
    for name, m in matrices.items():
        n = int(np.count_nonzero(~np.isnan(m)))
        point = _iqm_and_mean(m)
        low, high = point, point
        if n > 1:
            with _seeded(seed):
                _, ci = library.get_interval_estimates({name: m.T}, _iqm_and_mean, task_bootstrap=True, reps=reps,
                                                       confidence_interval_size=confidence)
            low, high = ci[name][0], ci[name][1]
        out[name] = SeedEpisodeEstimate(
            iqm=Interval(float(point[0]), float(low[0]), float(high[0]), n),
            mean=Interval(float(point[1]), float(low[1]), float(high[1]), n), runs=m.shape[0], episodes=m.shape[1])
    return out


def _improvement(scores: np.ndarray) -> np.ndarray:
    """rliable's probability of improvement of ``scores[..., 0]`` over ``scores[..., 1]`` (episodes × seeds
    each), every (seed, episode) score of one against every one of the other."""
    from rliable import metrics

    x, y = scores[..., 0].reshape(-1, 1), scores[..., 1].reshape(-1, 1)
    return np.array([metrics.probability_of_improvement(x, y)])


def improvement_probability(x: Any, y: Any, reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED,
                            confidence: float = 0.95) -> Interval:
    """P(X > Y) + P(X = Y) / 2 of a random episode score of cell ``x`` against one of cell ``y`` (rliable's
    probability of improvement; higher scores are better, 0/1 scores give 0.5 + (mean x − mean y) / 2) with
    its two-stage stratified-bootstrap CI (module docstring; the seeds of both drawn with the same indices).
    Both cells are runs × episodes matrices of one shape, without NaN."""
    from rliable import library

    mx, my = score_matrix(x, "x"), score_matrix(y, "y")
    if mx.shape != my.shape:
        raise ConfigError("y", f"must have the runs × episodes shape of x {mx.shape}, got {my.shape}")
    for field, m in (("x", mx), ("y", my)):
        if np.isnan(m).any():
            raise ConfigError(field, "has an undefined (NaN) score: the probability of improvement needs every one")
    stacked = np.stack([mx.T, my.T], axis=-1)
    with _seeded(seed):
        point, ci = library.get_interval_estimates({"p": stacked}, _improvement, task_bootstrap=True, reps=reps,
                                                   confidence_interval_size=confidence)
    return Interval(float(point["p"][0]), float(ci["p"][0, 0]), float(ci["p"][1, 0]), int(mx.size))


def _mean_difference(scores: np.ndarray) -> np.ndarray:
    """Mean of the defined real parts of ``scores`` minus the mean of the defined imaginary parts (NaN if either
    has none): a pair of cells as one complex matrix, so that the bootstrap draws the same indices for both."""
    x, y = scores.real, scores.imag
    if np.isnan(x).all() or np.isnan(y).all():
        return np.array([np.nan])
    return np.array([np.nanmean(x) - np.nanmean(y)])


def mean_difference(x: Any, y: Any, reps: int = BOOTSTRAP_REPS, seed: int = BOOTSTRAP_SEED,
                    confidence: float = 0.95) -> Interval:
    """Mean of cell ``x`` minus mean of cell ``y`` over their defined (non-NaN) scores, with its two-stage
    stratified-bootstrap CI (module docstring) in which both cells are drawn with the same seed and episode
    indices: the shared evaluation episodes (the same scenario seeds) cancel out of the spread. rliable's
    bootstrap draws its episode indices independently for every element of a trailing axis, so the pair goes
    to it as one complex matrix ``x + 1j·y``. Both cells are runs × episodes matrices of one shape; ``n``
    counts the defined scores of ``x``."""
    from rliable import library

    mx, my = score_matrix(x, "x"), score_matrix(y, "y")
    if mx.shape != my.shape:
        raise ConfigError("y", f"must have the runs × episodes shape of x {mx.shape}, got {my.shape}")
    pair = np.empty(mx.shape, dtype=complex)  # assigned part by part: 1j · NaN would make the real part NaN too
    pair.real, pair.imag = mx, my
    pair = pair.T  # episodes × seeds, as rliable's runs × tasks
    n = int(np.count_nonzero(~np.isnan(mx)))
    point = _mean_difference(pair)
    if np.isnan(point[0]) or mx.size < 2:
        return Interval(float(point[0]), float(point[0]), float(point[0]), n)
    with _seeded(seed):
        _, ci = library.get_interval_estimates({"d": pair}, _mean_difference, task_bootstrap=True, reps=reps,
                                               confidence_interval_size=confidence)
    return Interval(float(point[0]), float(ci["d"][0, 0]), float(ci["d"][1, 0]), n)


def relative_pct(value: float, reference: float) -> float | None:
    """``value`` as % change against ``reference`` (None when the reference is 0)."""
    if reference == 0 or not np.isfinite(reference):
        return None
    return 100.0 * (value - reference) / abs(reference)


def quantile_interval(values: Sequence[float], q: float, confidence: float = 0.95) -> Interval:
    """The ``q``-quantile of the finite ``values`` (numpy's linear interpolation) with a distribution-free CI.

    The CI is [x_(r), x_(s)] of the sorted values, r and s from the α/2 and 1 − α/2 quantiles of
    Binomial(n, q), so that it covers the true quantile with at least ``confidence`` whatever the
    distribution (Conover, *Practical Nonparametric Statistics*, 3rd ed., 1999, §3.2); an end beyond
    the sample is NaN: the sample is too small to bound the quantile on that side (for the 5th
    percentile the lower end needs n >= 72)."""
    data = np.sort(np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float))
    n = int(data.size)
    if n == 0:
        return Interval(float("nan"), float("nan"), float("nan"), 0)
    alpha = 1.0 - confidence
    low_index = int(stats.binom.ppf(alpha / 2, n, q)) - 1
    high_index = int(stats.binom.ppf(1.0 - alpha / 2, n, q))
    low = float(data[low_index]) if low_index >= 0 else float("nan")
    high = float(data[high_index]) if high_index < n else float("nan")
    return Interval(float(np.quantile(data, q)), low, high, n)
