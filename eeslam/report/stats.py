"""Small-sample statistics for tables and claims: t-based 95 % intervals and a seeded bootstrap.

The intervals are scipy's (``scipy.stats.t.interval``, ``scipy.stats.ttest_ind(...,
equal_var=False).confidence_interval``, ``scipy.stats.bootstrap(method="percentile")``); what
stays here is the harness's policy around them: ``nan`` for fewer than two samples or any
non-finite one, and a statistic written over the *group means*.

>>> m, h = mean_ci95([1.0, 2.0, 3.0])
>>> round(m, 3), round(h, 3)
(2.0, 2.484)
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np
from scipy import stats


def mean_ci95(x: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Mean and the half-width of its 95 % t interval (``nan`` half-width for n < 2).

    Non-finite samples (e.g. PSNR = inf of a perfect map) make the mean ``inf`` and the
    half-width ``nan``.
    """
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        return float("nan"), float("nan")
    if not np.all(np.isfinite(a)):
        return float(np.mean(a)), float("nan")
    m = float(np.mean(a))
    if a.size < 2:
        return m, float("nan")
    sem = float(stats.sem(a))
    if sem == 0.0:
        return m, 0.0
    _, hi = stats.t.interval(0.95, a.size - 1, loc=m, scale=sem)
    return m, float(hi) - m


def welch_diff_ci95(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """``mean(a) - mean(b)`` and its 95 % Welch interval ``(diff, lo, hi)``; nan bounds if n < 2."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    d = float(np.mean(a) - np.mean(b))
    if a.size < 2 or b.size < 2 or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return d, float("nan"), float("nan")
    if np.var(a) == 0.0 and np.var(b) == 0.0:
        return d, d, d
    with warnings.catch_warnings():  # scipy's "catastrophic cancellation" for a constant sample
        warnings.simplefilter("ignore", RuntimeWarning)
        ci = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    return d, float(ci.low), float(ci.high)


def bootstrap_ci95(
    statistic: Callable[[list[np.ndarray]], np.ndarray | float],
    groups: list[np.ndarray],
    rng: np.random.Generator,
    n_resamples: int = 4000,
) -> tuple[float, float, float]:
    """Point value and percentile 95 % interval of a statistic of the *group means*.

    ``statistic(means)`` gets one array per group (the group means, shape ``()`` for the point
    value and ``(n_resamples,)`` for the bootstrap) and must be vectorised over them. Every
    group (the seeds of one table row) is resampled independently with replacement
    (``scipy.stats.bootstrap``, ``paired=False``, drawing from ``rng``). Bounds are ``nan`` when
    any group has fewer than two samples.
    """
    groups = [np.asarray(g, dtype=np.float64) for g in groups]
    point = float(statistic([np.asarray(g.mean()) for g in groups]))
    if any(g.size < 2 for g in groups):
        return point, float("nan"), float("nan")

    def of_means(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.asarray(statistic([s.mean(axis=axis) for s in samples]))

    res = stats.bootstrap(groups, of_means, n_resamples=n_resamples, vectorized=True,
                          paired=False, confidence_level=0.95, method="percentile", rng=rng)
    return point, float(res.confidence_interval.low), float(res.confidence_interval.high)
