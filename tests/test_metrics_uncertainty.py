"""The standard error of an autocorrelated mean (metrics.uncertainty) against AR(1) processes, whose answer is known.

An AR(1) process x_t = phi x_{t-1} + e_t (e white, unit variance) has
var(x) = 1 / (1 - phi^2), autocorrelation rho(k) = phi^|k|, integrated
autocorrelation time tau = (1 + phi) / (1 - phi) (samples, the 1 + 2 sum
convention), and the variance of the mean of n samples

    var(xbar) = var(x) / n [1 + 2 sum_{k=1}^{n-1} (1 - k/n) phi^k]   (exact).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from jsbsim_wake.metrics.solo import change_against
from jsbsim_wake.metrics.uncertainty import autocovariance, mean_error


def ar1(rng: np.random.Generator, phi: float, shape: tuple[int, ...]) -> np.ndarray:
    """AR(1) series along the last axis, started in its stationary state."""
    e = rng.standard_normal(shape)
    e[..., 0] /= math.sqrt(1.0 - phi * phi)       # x_0 drawn from the stationary distribution
    return lfilter([1.0], [1.0, -phi], e, axis=-1)


def var_of_mean(phi: float, n: int) -> float:
    k = np.arange(1, n)
    return (1.0 / (1.0 - phi * phi)) / n * (1.0 + 2.0 * np.sum((1.0 - k / n) * phi ** k))


def test_the_autocovariance_is_the_direct_sum() -> None:
    x = np.random.default_rng(0).standard_normal(37)
    d = x - x.mean()
    direct = np.array([np.sum(d[: x.size - k] * d[k:]) / x.size for k in range(x.size)])
    np.testing.assert_allclose(autocovariance(x), direct, atol=1e-13)


def test_a_long_series_gives_tau_and_the_error_of_its_mean() -> None:
    phi = 0.9                                     # tau = 19 samples
    x = ar1(np.random.default_rng(1), phi, (1_000_000,))
    err = mean_error(x)
    # the window's own noise: relative sd of tau about sqrt(2 (2M + 1) / n) = 2 %
    assert err.tau == pytest.approx((1 + phi) / (1 - phi), rel=0.07)
    assert err.se == pytest.approx(math.sqrt(var_of_mean(phi, x.size)), rel=0.04)
    assert not err.capped and err.window >= 5 * err.tau
    white = mean_error(np.random.default_rng(2).standard_normal(100_000))
    assert white.tau == pytest.approx(1.0, abs=0.05)
    assert white.se == pytest.approx(1.0 / math.sqrt(100_000), rel=0.05)


@pytest.mark.parametrize("tau, n", [(40, 400), (40, 2000), (40, 20000), (4, 100)])
def test_one_standard_error_covers_the_true_mean_as_often_as_it_should(tau: int, n: int) -> None:
    """Over 400 series: the interval mean ± se holds the true mean (0) about 68 % of the time,
    and the mean estimated variance is the exact variance of the mean, from 10 tau up (a phase of a
    run is often 10-50 autocorrelation times long; the uncorrected window estimate covers 47-56 % there)."""
    phi = (tau - 1) / (tau + 1)
    x = ar1(np.random.default_rng(tau * 1000 + n), phi, (400, n))
    se = np.array([mean_error(row).se for row in x])
    covered = float(np.mean(np.abs(x.mean(axis=1)) < se))
    assert 0.59 <= covered <= 0.76, covered
    assert 0.8 <= float(np.mean(se ** 2)) / var_of_mean(phi, n) <= 1.45
    assert 0.85 <= float(np.median(se)) / math.sqrt(var_of_mean(phi, n)) <= 1.1


def test_a_constant_series_has_no_error_and_a_short_one_no_estimate() -> None:
    assert mean_error(np.full(1000, 3.25)).se == 0.0
    assert math.isnan(mean_error(np.array([1.0, 2.0, 3.0])).se)
    with_nan = np.array([1.0, np.nan, 2.0, 1.5, np.nan, 0.5, 2.5, 1.0])
    assert mean_error(with_nan).n == 6
    # an alternating series: the mean of n samples is known to 1/n; the estimate is not negative
    alternating = mean_error(np.tile([1.0, -1.0], 500))
    assert 0.0 < alternating.se <= 1.0 / 1000 * 1.01


def test_the_change_against_solo_and_its_error() -> None:
    rng = np.random.default_rng(5)
    solo = 1000.0 + 50.0 * ar1(rng, 0.95, (20000,))
    # the same series: exactly 0 +- 0
    same = change_against(solo, solo, 0.01)
    assert same.change_pct == 0.0 and same.pm_pct == 0.0 and same.samples == 20000
    # 3 % less, plus an independent AR(1) difference: the delta method on the ratio of means
    noise = 10.0 * ar1(rng, 0.9, (20000,))
    run = 0.97 * solo + noise
    c = change_against(run, solo, 0.01)
    expected_pm = 100.0 * math.sqrt(var_of_mean(0.9, 20000)) * 10.0 / solo.mean()
    assert c.pm_pct == pytest.approx(expected_pm, rel=0.15)
    assert abs(c.change_pct - 100.0 * (run.mean() / solo.mean() - 1.0)) < 1e-12
    assert abs(c.change_pct + 3.0) < 4 * c.pm_pct
    assert c.tau_s == pytest.approx(0.01 * 19.0, rel=0.2)
    # against a constant: the error of the run's own mean (samples where the run is not finite left out)
    run[:10] = np.nan
    constant = change_against(run, 1000.0, 0.01)
    own = mean_error(run)
    assert constant.samples == 19990 and constant.pm_pct == pytest.approx(100.0 * own.se / 1000.0, rel=1e-12)
