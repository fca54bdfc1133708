"""The standard error of the mean of an autocorrelated series (one estimator, used for every "±").

A run's thrust or fuel flow, sampled every step, is strongly autocorrelated
(the autopilot and the gusts have time scales of seconds, the step is 1/120
s), so ``std / sqrt(n)`` would understate the error of a phase mean tens of
times.  :func:`mean_error` estimates

    var(mean) = V / n,   V = sum over all lags k of C(k)   (the long-run variance),

with C the autocovariance, by the integrated autocorrelation time with
Sokal's automatic window (Madras & Sokal, J. Stat. Phys. 50, 109, 1988;
Sokal, *Monte Carlo Methods in Statistical Mechanics*, Cargese lectures,
1996, Sec. 3):

* C^(k) = (1/n) sum_{t < n-k} (x_t - xbar)(x_{t+k} - xbar), by FFT;
* tau(M) = 1 + 2 sum_{k=1..M} C^(k) / C^(0), in samples (n / tau is the
  number of effective samples; tau = 1 for white noise);
* the window M is the smallest M with M >= :data:`WINDOW_C` tau(M), where the
  noise of the summed lags has not yet swamped them; M is at most
  :data:`MAX_WINDOW_FRACTION` n (a series shorter than about 20 tau never
  meets the condition and takes that M);
* V^ = tau(M) C^(0), and var(mean) = V^ / (n - 2M - 1).

The last divisor is the first-order correction for the mean that C^ removes
(Priestley, *Spectral Analysis and Time Series*, 1981, Sec. 5.3):
E[C^(k)] = (1 - |k|/n) (C(k) - V/n) + O(1/n^2), so the window's 2M + 1 lags
lose (2M + 1) V / n together.  A phase of the runs is often only 10-50
correlation times long, where the uncorrected sum is low by a factor 0.5-0.9
in variance; with the correction the one-sigma interval of an AR(1) process
holds the true mean 60-68 % of the time from 10 tau up, 68 % for long series
(``tests/test_metrics_uncertainty.py``).

The estimate assumes a stationary series.  Over a phase that moves (a ramp
into the wake), it measures the spread of what the phase went through, not
the error of a repeatable quantity: read it as a scale, not a confidence
interval.  A constant series (a wake-free aircraft against its own solo run,
bit for bit) has an error of exactly 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Sokal's window constant: M >= WINDOW_C tau(M) (tau in the 1 + 2 sum convention).
WINDOW_C = 5.0
#: The window is at most this fraction of the series (the correction divisor then stays >= n / 2).
MAX_WINDOW_FRACTION = 0.25
#: Fewest samples with an error estimate (a window of one lag needs four).
MIN_SAMPLES = 4


@dataclass(frozen=True)
class MeanError:
    """The standard error of a series' mean and how it was found (NaN where undefined).

    se: standard error of the mean, in the series' unit; tau: integrated
    autocorrelation time, samples (NaN for a constant series); window: the
    summation window M, samples; n: the samples; capped: the window reached
    :data:`MAX_WINDOW_FRACTION` n (the series is shorter than about 20 tau:
    the estimate is rough).
    """

    se: float
    tau: float
    window: int
    n: int
    capped: bool = False


def autocovariance(x: np.ndarray) -> np.ndarray:
    """C^(k), k = 0..n-1, of ``x`` (1-D, finite), mean removed, normalised by 1/n (FFT, zero-padded)."""
    n = x.size
    d = x - x.mean()
    size = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(d, size)
    return np.fft.irfft(f * np.conj(f), size)[:n] / n


def mean_error(x: np.ndarray) -> MeanError:
    """The standard error of the mean of ``x`` (1-D; its non-finite samples left out), see the module docstring."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n and np.all(x == x[0]):
        return MeanError(0.0, math.nan, 0, n)
    if n < MIN_SAMPLES:
        return MeanError(math.nan, math.nan, 0, n)
    c = autocovariance(x)
    if not c[0] > 0.0:          # constant to rounding
        return MeanError(0.0, math.nan, 0, n)
    m_max = max(1, int(MAX_WINDOW_FRACTION * n))
    tau = 1.0 + 2.0 * np.cumsum(c[1:m_max + 1]) / c[0]      # tau(M), M = 1..m_max
    meets = np.arange(1, m_max + 1) >= WINDOW_C * tau
    capped = not bool(meets.any())
    window = m_max if capped else int(np.argmax(meets)) + 1
    # anticorrelated series can sum below zero; the variance of a mean is never below that of 1/n of a sample
    t = max(float(tau[window - 1]), 1.0 / n)
    return MeanError(math.sqrt(t * float(c[0]) / (n - 2 * window - 1)), t, window, n, capped)
