"""Value tests of the benchmark's interval (agents.stats.stratified_bootstrap) against independent calculations.

The estimator: the point is ``statistic`` over all episodes pooled (for the mean: each episode weighs the same, so
stratum h weighs w_h = n_h / N, the stratified mean with proportional weights); the interval resamples n_h episodes
with replacement within each stratum and takes percentiles of the replicates. Its standard error is therefore the
plug-in one, sqrt(sum_h w_h^2 sigma_h^2 / n_h) with sigma_h^2 the stratum's variance *with divisor n_h* (ddof 0:
the variance of drawing one value of the stratum at random), and the interval is about point +- z sd* with
z = Phi^-1(1/2 + confidence/2).

Coverage, worked out independently of the code: for normal episodes, (mean - mu) / SE_hat is t-distributed with
Welch-Satterthwaite degrees of freedom nu = (sum a_h s_h^2)^2 / sum (a_h s_h^2)^2 / (n_h - 1), a_h = w_h^2 / n_h
(exact, nu = H (n - 1), for equal sizes and variances); the bootstrap's SE is the ddof-1 one shrunk by
f = sqrt(sum a_h sigma_h^2 (n_h - 1) / n_h / sum a_h sigma_h^2). So the interval covers the true mean
mu = sum w_h mu_h with probability about 2 F_t(z f; nu) - 1 (``predicted_coverage``). At large strata that is the
nominal level; at the benchmark's small strata it is well below it (the percentile bootstrap's known small-sample
undercoverage: 0.76 for 4 strata of 2 episodes, the default suite's 4 directions x 2 seeds per BF; 0.92 for 4
strata of 8).

The observed number of covering intervals among R replicates is binomial(R, p); a test accepts
p_hat in p +- (3 sqrt(p (1 - p) / R) + allowance): three binomial standard deviations (a 99.7 % band) plus an
allowance for what the prediction leaves out (the Monte Carlo error of the percentile endpoints at the small
``reps`` used here costs about 0.2-0.4 points of coverage; the discrete bootstrap distribution of 2-episode strata
up to 2-3 points). Every sample is drawn from a seeded generator, so each test's outcome is fixed.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from agents.stats import iqm, stratified_bootstrap


def plug_in_se(strata: list[np.ndarray], ddof: int = 0) -> float:
    """sqrt(sum_h w_h^2 s_h^2 / n_h), w_h = n_h / N, s_h^2 the stratum variance with divisor n_h - ddof."""
    n = np.array([s.size for s in strata], dtype=float)
    w = n / n.sum()
    var = np.array([np.var(s, ddof=ddof) for s in strata])
    return float(math.sqrt(np.sum(w ** 2 * var / n)))


def predicted_coverage(sizes, sigmas, confidence: float) -> float:
    """2 F_t(z f; nu) - 1 (module docstring): the coverage of point +- z x (plug-in ddof-0 SE) for normal strata."""
    n, s2 = np.asarray(sizes, dtype=float), np.asarray(sigmas, dtype=float) ** 2
    w = n / n.sum()
    a = w ** 2 / n
    nu = np.sum(a * s2) ** 2 / np.sum((a * s2) ** 2 / (n - 1))
    f = math.sqrt(np.sum(a * s2 * (n - 1) / n) / np.sum(a * s2))
    z = sps.norm.ppf(0.5 + confidence / 2)
    return float(2 * sps.t.cdf(z * f, nu) - 1)


def band(p: float, replicates: int, allowance: float) -> tuple[float, float]:
    half = 3 * math.sqrt(p * (1 - p) / replicates) + allowance
    return p - half, p + half


def covering_fraction(sizes, means, sigmas, replicates: int, reps: int, confidences=(0.95,), seed: int = 0) -> list[float]:
    """The fraction of ``replicates`` synthetic benchmarks (stratum h: n_h normal episodes of mean mu_h and sd sigma_h)
    whose interval at each confidence covers the true pooled mean sum w_h mu_h."""
    rng = np.random.default_rng(seed)
    n = np.asarray(sizes, dtype=float)
    truth = float(np.sum(n / n.sum() * np.asarray(means)))
    hits = np.zeros(len(confidences))
    for r in range(replicates):
        strata = [rng.normal(m, s, k) for k, m, s in zip(sizes, means, sigmas)]
        for j, confidence in enumerate(confidences):
            _, low, high = stratified_bootstrap(strata, reps=reps, confidence=confidence, seed=r)
            hits[j] += low <= truth <= high
    return list(hits / replicates)


# ------------------------------------------------------------------------------------------- (a) coverage
def test_the_prediction_is_the_exact_t_formula_for_equal_strata():
    # the independent calculation itself: equal sizes and variances give nu = H (n - 1) and f = sqrt((n - 1) / n)
    assert predicted_coverage([8] * 4, [1.0] * 4, 0.95) == pytest.approx(2 * sps.t.cdf(1.959964 * math.sqrt(7 / 8), 28) - 1)
    # large strata: the nominal level (the t and ddof corrections vanish)
    assert predicted_coverage([5000] * 3, [1.0, 2.0, 3.0], 0.95) == pytest.approx(0.95, abs=5e-4)


def test_coverage_at_large_strata_is_the_nominal_level():
    """3 strata of 30 / 50 / 80 episodes of different means and spreads: the 95 % interval covers the true mean in a
    fraction consistent with 0.95 (predicted 0.943 with the small t and ddof corrections), the 50 % interval in one
    consistent with 0.50 (predicted 0.49). R = 500: binomial sd 0.010 at 0.95, 0.022 at 0.5."""
    sizes, means, sigmas = (30, 50, 80), (0.0, 4.0, -3.0), (1.0, 2.5, 0.5)
    replicates = 500
    c95, c50 = covering_fraction(sizes, means, sigmas, replicates, reps=300, confidences=(0.95, 0.5), seed=11)
    p95, p50 = predicted_coverage(sizes, sigmas, 0.95), predicted_coverage(sizes, sigmas, 0.5)
    assert 0.94 < p95 < 0.95 and 0.48 < p50 < 0.5
    low, high = band(p95, replicates, 0.01)
    assert low <= c95 <= high, (c95, p95)
    assert band(0.95, replicates, 0.01)[0] <= c95  # also consistent with the nominal 0.95 itself
    low, high = band(p50, replicates, 0.01)
    assert low <= c50 <= high, (c50, p50)


def test_coverage_with_eight_episodes_per_stratum():
    """4 strata of 8 (means 0, 3, 6, 9 m, sd 1: the strata differ far more than the episodes within them, so an
    unstratified resampling would widen the interval to cover nearly always). Predicted 95 % coverage
    2 F_t28(1.96 sqrt(7/8)) - 1 = 0.923, 50 %: 0.467. A percentile slip to 5 / 95 % would give 0.865."""
    sizes, means, sigmas = (8, 8, 8, 8), (0.0, 3.0, 6.0, 9.0), (1.0, 1.0, 1.0, 1.0)
    replicates = 800
    c95, c50 = covering_fraction(sizes, means, sigmas, replicates, reps=400, confidences=(0.95, 0.5), seed=3)
    p95, p50 = predicted_coverage(sizes, sigmas, 0.95), predicted_coverage(sizes, sigmas, 0.5)
    assert p95 == pytest.approx(0.9226, abs=1e-3) and p50 == pytest.approx(0.4668, abs=1e-3)
    low, high = band(p95, replicates, 0.01)  # [0.884, 0.961]
    assert low <= c95 <= high, (c95, p95)
    low, high = band(p50, replicates, 0.01)  # [0.404, 0.530]
    assert low <= c50 <= high, (c50, p50)


def test_coverage_at_the_benchmark_layout_is_well_below_nominal():
    """The default suite's layout per BF: 8 episodes in 4 strata of 2 (4 directions x 2 seeds). The plug-in SE of a
    2-episode stratum is sqrt(1/2) of the ddof-1 one and there are 4 degrees of freedom, so the nominal 95 % interval
    covers only about 2 F_t4(1.96 sqrt(1/2)) - 1 = 0.76 of the time (this pins the behaviour, it is no fault of the
    code: the estimator is rliable's). Allowance 0.03 for the discrete bootstrap distribution of 2-episode strata."""
    sizes, means, sigmas = (2, 2, 2, 2), (0.0, 3.0, 6.0, 9.0), (1.0, 1.0, 1.0, 1.0)
    replicates = 600
    (c95,) = covering_fraction(sizes, means, sigmas, replicates, reps=400, seed=5)
    p95 = predicted_coverage(sizes, sigmas, 0.95)
    assert p95 == pytest.approx(0.762, abs=1e-3)
    low, high = band(p95, replicates, 0.03)  # [0.70, 0.83]
    assert low <= c95 <= high, (c95, p95)


# ------------------------------------------------------------------------------------------- (b) width
def test_width_matches_the_plug_in_standard_error_of_a_large_stratified_sample():
    """3 strata of 100 / 150 / 250 episodes with means 0, 5, -2 and sds 1, 3, 0.5: the bootstrap distribution of the
    pooled mean is normal to well below the tolerance, so high - low = 2 x 1.96 x sqrt(sum w_h^2 s_h^2 / n_h).
    Tolerance 2 %: with 20,000 replicates each percentile's Monte Carlo sd is sqrt(0.025 x 0.975 / 20000) / phi(1.96)
    = 0.019 SE, the width's 0.027 SE = 0.7 % of 3.92 SE (3 sd = 2 %). The interval is centred on the point (within
    3 x 0.019 SE). ddof 0 and 1 differ by 0.2-0.5 % at these sizes: the convention is tested on small strata below."""
    rng = np.random.default_rng(42)
    strata = [rng.normal(0.0, 1.0, 100), rng.normal(5.0, 3.0, 150), rng.normal(-2.0, 0.5, 250)]
    point, low, high = stratified_bootstrap(strata, reps=20000, seed=1)
    se = plug_in_se(strata, ddof=0)
    assert (high - low) == pytest.approx(2 * 1.959964 * se, rel=0.02)
    assert abs(0.5 * (low + high) - point) < 3 * 0.019 * se
    # the interval of the stratified mean is far narrower than one that ignores the strata: the pooled sample's
    # SE sqrt(var_pooled / N) includes the spread between the strata' means (0, 5, -2)
    pooled = np.concatenate(strata)
    assert (high - low) < 0.75 * 2 * 1.959964 * np.std(pooled) / math.sqrt(pooled.size)


def test_width_uses_the_plug_in_variance_with_divisor_n():
    """4 strata of 8 (the case of a suite with 8 seeds): the bootstrap's SE is the ddof-0 one, sqrt(7/8) = 0.935 of
    the ddof-1 one, a 6.9 % difference the test resolves: 40,000 replicates put the width's Monte Carlo sd at 0.5 %,
    and the bootstrap distribution of a mean of 32 resampled values is near normal (its excess kurtosis, the
    strata's over 8^3, moves the 2.5 / 97.5 % points by a few tenths of a percent): tolerance 2 %."""
    rng = np.random.default_rng(7)
    strata = [rng.normal(m, s, 8) for m, s in ((0.0, 1.0), (2.0, 2.0), (4.0, 0.5), (1.0, 1.5))]
    _, low, high = stratified_bootstrap(strata, reps=40000, seed=2)
    width0 = 2 * 1.959964 * plug_in_se(strata, ddof=0)
    width1 = 2 * 1.959964 * plug_in_se(strata, ddof=1)
    assert (high - low) == pytest.approx(width0, rel=0.02)
    assert abs((high - low) / width1 - 1) > 0.045  # and is told apart from the ddof-1 width


def test_the_50_percent_interval_is_the_quartiles_of_the_bootstrap_distribution():
    # the large sample above: the 25 / 75 % points of a normal are +- 0.6745 SE, width 1.349 SE (tolerance 3 %: the
    # quartiles' Monte Carlo sd is sqrt(0.25 x 0.75 / 20000) / phi(0.6745) = 0.0097 SE, 0.7 % of the width per end)
    rng = np.random.default_rng(42)
    strata = [rng.normal(0.0, 1.0, 100), rng.normal(5.0, 3.0, 150), rng.normal(-2.0, 0.5, 250)]
    _, low, high = stratified_bootstrap(strata, reps=20000, confidence=0.5, seed=1)
    assert (high - low) == pytest.approx(2 * 0.674490 * plug_in_se(strata), rel=0.03)


# ------------------------------------------------------------------------------------------- (c) point estimate
def test_point_is_the_mean_of_all_episodes_pooled():
    # strata [1, 2, 3], [10], [4, 6]: pooled mean 26 / 6 (each episode weighs the same: w = 3/6, 1/6, 2/6), not the
    # mean of the stratum means (2 + 10 + 5) / 3 = 17 / 3
    point, low, high = stratified_bootstrap([np.array([1.0, 2, 3]), np.array([10.0]), np.array([4.0, 6])], reps=200)
    assert point == pytest.approx(26.0 / 6.0)
    assert low <= point <= high


def test_point_of_the_iqm_is_the_pooled_interquartile_mean():
    # pooled values 0, 1, ..., 6, 100 (8 of them): trimming 25 % (2) each end leaves 2, 3, 4, 5, mean 3.5
    strata = [np.array([0.0, 100, 2, 3]), np.array([4.0, 5, 6, 1])]
    assert stratified_bootstrap(strata, statistic=iqm, reps=200)[0] == pytest.approx(3.5)
    assert iqm(np.array([[0.0, 1, 2, 3, 4, 5, 6, 100]]), axis=1)[0] == pytest.approx(3.5)


# ------------------------------------------------------------------------------------------- (d) degenerate inputs
def test_one_episode_has_a_zero_width_interval():
    assert stratified_bootstrap([np.array([7.25])], reps=100) == (7.25, 7.25, 7.25)
    # one episode in each of three strata: every replicate is the sample itself, (1 + 2 + 4) / 3
    point, low, high = stratified_bootstrap([np.array([1.0]), np.array([2.0]), np.array([4.0])], reps=100)
    assert point == pytest.approx(7.0 / 3.0) and low == point == high


def test_constant_values_have_a_zero_width_interval():
    # every replicate averages the same eight values in the same order as the point: bit-identical
    point, low, high = stratified_bootstrap([np.full(4, 0.1), np.full(4, 0.1)], reps=300, seed=9)
    assert point == pytest.approx(0.1, rel=1e-15) and low == point == high


def test_no_values_give_nan():
    for strata in ([], [np.array([])], [np.array([]), np.zeros(0)], [np.array([np.nan, np.nan])]):
        assert all(math.isnan(v) for v in stratified_bootstrap(strata, reps=50)), strata


def test_nan_episodes_are_left_out():
    # a stratum of undefined values next to [1, 3]: the point is nanmean = 2, the replicates average resamples of
    # [1, 3] alone: 1, 2, 3 with probabilities 1/4, 1/2, 1/4, so the 95 % interval is [1, 3]
    assert stratified_bootstrap([np.array([np.nan, np.nan]), np.array([1.0, 3.0])], reps=4000, seed=1) == (2.0, 1.0, 3.0)
    # one NaN among finite values: the point is the mean of the finite ones, the interval finite and around it
    point, low, high = stratified_bootstrap([np.array([1.0, np.nan, 3.0]), np.array([10.0, 12.0])], reps=500)
    assert point == pytest.approx(26.0 / 4.0)
    assert math.isfinite(low) and math.isfinite(high) and 1.0 <= low <= point <= high <= 12.0


@pytest.mark.parametrize("kwargs, message", [({"confidence": 0.0}, "confidence"), ({"confidence": 1.0}, "confidence"),
                                             ({"confidence": -0.5}, "confidence"), ({"reps": 0}, "reps")])
def test_bad_arguments_are_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        stratified_bootstrap([np.array([1.0, 2.0])], **kwargs)
