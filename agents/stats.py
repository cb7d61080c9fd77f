"""Aggregates over episodes: the mean with a stratified bootstrap confidence interval (Agarwal et al. 2021).

Stratified over the suite's cases (scenario x direction): each bootstrap replicate resamples the episodes
(seeds) *within* every case with replacement and recomputes the statistic over all of them, so the interval
reflects the spread between seeds, not the (fixed, deliberately chosen) mix of cases. Percentile interval.

Why not the ``rliable`` package (the reference implementation): rliable 1.2.0, its latest release, requires
arch < 8, and arch 7.2 fails to import under pandas 3 (``TypeError: deprecate_kwarg() missing ... new_arg_name``,
checked on this machine); making it work would pin pandas < 3 and bring pandas, statsmodels, arch and
seaborn into the benchmark's dependencies for a resampling loop of a few lines. This module implements the
same estimator (rliable's ``get_interval_estimates`` with ``StratifiedBootstrap``, percentile method) on numpy,
seeded, so the intervals are reproducible bit for bit. ``iqm`` is rliable's interquartile mean.
"""
from __future__ import annotations

import math
import warnings
from typing import Callable, Sequence

import numpy as np


def mean(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Mean ignoring NaN (an undefined metric of one episode does not void the others)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(x, axis=axis)


def iqm(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50 % (rliable's IQM: scipy.stats.trim_mean(x, 0.25))."""
    from scipy.stats import trim_mean

    return trim_mean(x, 0.25, axis=axis)


def stratified_bootstrap(strata: Sequence[np.ndarray], statistic: Callable[..., np.ndarray] = mean, reps: int = 2000,
                         confidence: float = 0.95, seed: int = 0) -> tuple[float, float, float]:
    """(point estimate, low, high) of ``statistic`` over all values of ``strata`` (one 1-D array per case), with a
    ``confidence`` percentile interval from ``reps`` replicates that resample within each stratum.

    The point is ``statistic`` of all values pooled: for the mean, each episode weighs the same, so a stratum weighs
    its share n_h / N (the stratified mean with proportional weights). The replicates' spread is the plug-in one:
    for the mean, sd* = sqrt(sum_h (n_h/N)^2 s_h^2 / n_h) with s_h^2 the stratum variance with divisor n_h (not
    n_h - 1), so the interval is about point +- z sd*. With few episodes per stratum it covers less often than
    ``confidence`` (tests/test_stats_values.py: about 0.76 at a nominal 0.95 for 4 strata of 2 episodes, 0.92 for
    4 of 8; the nominal level at large strata).

    Degenerate inputs: empty strata are left out; no values at all gives (nan, nan, nan); with ``mean``, NaN
    values are ignored (all NaN: nan); a single value, or strata of constant values, give low = point = high.
    ``confidence`` outside (0, 1) or ``reps`` < 1 raise ValueError."""
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if reps < 1:
        raise ValueError(f"reps must be positive, got {reps}")
    arrays = [np.asarray(s, dtype=np.float64).reshape(-1) for s in strata if np.size(s) > 0]
    if not arrays:
        return math.nan, math.nan, math.nan
    point = float(statistic(np.concatenate(arrays)[None, :], axis=1)[0])
    rng = np.random.default_rng(seed)
    samples = np.concatenate([a[rng.integers(0, a.size, size=(reps, a.size))] for a in arrays], axis=1)
    values = statistic(samples, axis=1)
    if np.all(np.isnan(values)):
        return point, math.nan, math.nan
    alpha = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.nanpercentile(values, [alpha, 100.0 - alpha])
    return point, float(low), float(high)
