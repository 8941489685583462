"""Aggregate statistics: interquartile mean across training seeds with a 95 % bootstrap CI; quantiles with
their distribution-free CI (the PET p5 of :mod:`agents.evaluate`).

The interquartile mean (IQM) is the mean of the middle 50 % of the values (scipy's
``trim_mean(x, 0.25)``), as recommended by Agarwal et al., "Deep RL at the edge of the statistical
precipice" (NeurIPS 2021, the rliable package). The confidence interval is scipy's percentile
bootstrap of that statistic over the per-seed values, with a fixed random state so reports are
reproducible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

BOOTSTRAP_RESAMPLES = 2000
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


def iqm(values: Sequence[float] | np.ndarray) -> float:
    """Interquartile mean: the 25 %-trimmed mean."""
    return float(stats.trim_mean(np.asarray(values, dtype=float), 0.25))


def iqm_interval(values: Sequence[float], confidence: float = 0.95) -> Interval:
    """IQM of ``values`` with a percentile-bootstrap CI. With one value the CI collapses to it."""
    data = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if data.size == 0:
        return Interval(float("nan"), float("nan"), float("nan"), 0)
    point = iqm(data)
    if data.size < 2 or np.all(data == data[0]):
        return Interval(point, point, point, int(data.size))
    res = stats.bootstrap((data,), lambda x, axis: stats.trim_mean(x, 0.25, axis=axis), confidence_level=confidence,
                          n_resamples=BOOTSTRAP_RESAMPLES, method="percentile",
                          random_state=np.random.default_rng(BOOTSTRAP_SEED))
    return Interval(point, float(res.confidence_interval.low), float(res.confidence_interval.high), int(data.size))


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
