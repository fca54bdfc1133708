"""Statistical validation of the shared field against MIL-F-8785C / MIL-HDBK-1797.

The aircraft are the refuelling pair, the 737 tanker (b = 28.86 m) and the
F-16 receiver (b = 9.144 m), at their bundled cruise condition (25,000 ft,
150 m/s true airspeed, severity 4: sigma = 2.01 m/s), in the field the run
builds for them (finest spacing b_F16 / 50: six levels of 128^3), von Karman
and Dryden.  Each aircraft flies a straight, level leg of 600 s through every
seed's field, on headings of its own; every figure is averaged over the
seeds 0..n-1 (none picked).

The references are my transcriptions of the handbook's formulas
(:mod:`jsbsim_wake.physics.turbulence.spectra` for u, v, w;
:mod:`jsbsim_wake.physics.turbulence.rotary` for p_g, q_g, r_g), whose
rms for the F-16 equal the figures of an independent check
(tests/test_turbulence_models.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from scipy import signal

from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.turbulence.milspec import Spectrum
from jsbsim_wake.physics.turbulence.rotary import handbook_p_psd, handbook_q_psd, handbook_r_psd
from jsbsim_wake.physics.turbulence.sample import TurbulenceOut, sample_points, turbulence_step
from jsbsim_wake.physics.turbulence.shared import SharedTurbulence, SharedTurbulenceConfig
from jsbsim_wake.physics.turbulence.spectra import (correlation_longitudinal, correlation_transverse,
                                                    psd_longitudinal, psd_per_hz, psd_transverse)

FT = 0.3048
ALTITUDE_M = 25000 * FT
V = 150.0                     # true airspeed, m/s
DT = 1.0 / 120.0
T_LEG = 600.0
SPANS = (28.86, 9.144)         # 737, F-16
NAMES = ("737", "F-16")
#: lateral spacings of the correlation test, in scale lengths, and 60, 200, 500 m
LATERAL = (0.02, 0.1, 0.3, 1.0, 2.0)
LATERAL_M = (60.0, 200.0, 500.0)
COMPONENTS = ("u", "v", "w", "p", "q", "r")


@njit(cache=True)
def _fly(field, rotary, starts, headings, n_steps, out_rec):
    """Every aircraft a straight, level leg at V from ``starts`` (n, 3) on ``headings`` (n,)."""
    n = starts.shape[0]
    pos = starts.copy()
    R = np.empty((n, 3, 3))
    for a in range(n):
        R[a] = R_b_from_ned(0.0, 0.0, headings[a])
    speed = np.full(n, V)
    out = np.zeros((n, 6))
    for i in range(n_steps):
        turbulence_step(field, rotary, i * DT, DT, pos, R, speed, out)
        for a in range(n):
            # body axes: u along the heading, v to the right, w down; p, q, r as they come
            c, s = math.cos(headings[a]), math.sin(headings[a])
            out_rec[i, a, 0] = c * out[a, 0] + s * out[a, 1]
            out_rec[i, a, 1] = -s * out[a, 0] + c * out[a, 1]
            out_rec[i, a, 2] = out[a, 2]
            out_rec[i, a, 3] = out[a, TurbulenceOut.P_RAD_S]
            out_rec[i, a, 4] = out[a, TurbulenceOut.Q_RAD_S]
            out_rec[i, a, 5] = out[a, TurbulenceOut.R_RAD_S]
            pos[a, 0] += V * c * DT
            pos[a, 1] += V * s * DT


def _legs(spectrum: Spectrum, seeds: range) -> dict:
    n = int(T_LEG / DT)
    rng = np.random.default_rng(12345)
    records, variances, cov, lat_var = [], [], [], []
    shared = None
    for seed in seeds:
        cfg = SharedTurbulenceConfig(spectrum=spectrum, severity=4, wind_20ft_mps=15.0, seed=seed)
        shared = SharedTurbulence.build(cfg, ALTITUDE_M, (0.0, 0.0, 0.0), SPANS, (V, V), DT)
        f = shared.field
        # headings of their own for every seed: cardinal, diagonal and others
        headings = np.radians([(37.0 * seed) % 360.0, (37.0 * seed + 90.0 + 17.0 * (seed % 3)) % 360.0])
        starts = np.array([[0.0, 0.0, -ALTITUDE_M], [2000.0, 9000.0, -ALTITUDE_M + 300.0]])
        rec = np.empty((n, 2, 6))
        _fly(shared.arrays, shared.rotary, starts, headings, n, rec)
        records.append(rec)
        pts = rng.uniform(-20_000.0, 20_000.0, (100_000, 3))
        w = np.empty_like(pts)
        sample_points(f.values, f.levels, f.tile_keys, shared.tile_cache, f.wind_ned_mps, 0.0, pts, w)
        variances.append(w.var(axis=0))
        if seed % 2 == 0:
            # a northbound track and partners abeam to the east, for the lateral correlation
            L = f.intensity.length_m[0]
            track = np.stack([np.arange(n) * V * DT, np.full(n, -5000.0), np.full(n, -ALTITUDE_M)], axis=1)
            here = np.empty_like(track)
            sample_points(f.values, f.levels, f.tile_keys, shared.tile_cache, f.wind_ned_mps, 0.0, track, here)
            row = []
            for dy in [x * L for x in LATERAL] + list(LATERAL_M):
                other = np.empty_like(track)
                sample_points(f.values, f.levels, f.tile_keys, shared.tile_cache, f.wind_ned_mps, 0.0,
                              track + [0.0, dy, 0.0], other)
                row.append(np.mean((here - here.mean(0)) * (other - other.mean(0)), axis=0))
            cov.append(row)
            lat_var.append(here.var(axis=0))
    recs = np.array(records)                                  # (seeds, n, aircraft, component)
    freqs, psd = signal.welch(recs, fs=1.0 / DT, nperseg=8192, axis=1)
    return {"spectrum": spectrum, "records": recs, "freqs": freqs, "psd": psd.mean(axis=0),
            "intensity": shared.field.intensity, "var": np.array(variances), "cov": np.mean(cov, axis=0),
            "lat_var": np.mean(lat_var, axis=0), "shared": shared}


@pytest.fixture(scope="module")
def von_karman():
    return _legs(Spectrum.VON_KARMAN, range(20))


@pytest.fixture(scope="module")
def dryden():
    return _legs(Spectrum.DRYDEN, range(8))


def _theory(st, component: str, span_m: float, f_hz: np.ndarray) -> np.ndarray:
    """The handbook's one-sided PSD of a component, (unit)^2 / Hz at V (Taylor)."""
    it, sp = st["intensity"], st["spectrum"]
    sw, L = it.sigma_mps[2], it.length_m[2]
    om = 2.0 * math.pi * np.maximum(f_hz, 1e-9) / V
    fn = {"u": lambda: psd_longitudinal(sp, it.sigma_mps[0], it.length_m[0], om),
          "v": lambda: psd_transverse(sp, it.sigma_mps[1], it.length_m[1], om),
          "w": lambda: psd_transverse(sp, sw, L, om),
          "p": lambda: handbook_p_psd(sw, L, span_m, om),
          "q": lambda: handbook_q_psd(sp, sw, L, span_m, om),
          "r": lambda: handbook_r_psd(sp, it.sigma_mps[1], it.length_m[1], span_m, om)}[component]
    return psd_per_hz(fn(), V)


def _bands(st, aircraft: int, component: str, lowest_hz: float):
    """Octave bands from ``lowest_hz`` up to V / b: (lo, hi, recorded / handbook) each."""
    f, span = st["freqs"], SPANS[aircraft]
    top = V / span
    edges = lowest_hz * 2.0 ** np.arange(0, math.floor(math.log2(top / lowest_hz)) + 1)
    if edges[-1] < top * 0.999:
        edges = np.append(edges, top)
    k = COMPONENTS.index(component)
    rec = st["psd"][:, aircraft, k]
    theory = _theory(st, component, span, f)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (f >= lo) & (f < hi)
        rows.append((round(float(lo), 3), round(float(hi), 3), float(rec[sel].sum() / theory[sel].sum())))
    return rows


# --- variance, lateral correlation (what was right stays right) -----------------------------------

def test_variance_of_each_component_is_sigma_squared(von_karman):
    sigma2 = np.array(von_karman["intensity"].sigma_mps) ** 2
    ratio = von_karman["var"].mean(axis=0) / sigma2
    print("von Karman 25 kft, variance / sigma^2 (N, E, D):", ratio.round(4),
          "per-seed spread:", (von_karman["var"].std(axis=0) / sigma2).round(3))
    assert np.all(np.abs(ratio - 1.0) < 0.06), ratio


def test_lateral_correlation_follows_the_correlation_functions(von_karman):
    st = von_karman
    L = st["intensity"].length_m[0]
    rho = st["cov"] / st["lat_var"][None, :]
    r = np.array([x * L for x in LATERAL] + list(LATERAL_M))
    f = correlation_longitudinal(Spectrum.VON_KARMAN, L, r)
    g = correlation_transverse(Spectrum.VON_KARMAN, L, r)
    # east spacing: east is longitudinal, north and down transverse
    expected = np.stack([g, f, g], axis=1)
    print("lateral spacing, m:", r.round(0).tolist())
    print("measured rho (N, E, D):", rho.round(3).tolist())
    print("analytic (g, f, g):", expected.round(3).tolist())
    assert np.max(np.abs(rho - expected)) < 0.05


# --- item 4: resolved to V / b ---------------------------------------------------------------------

@pytest.mark.parametrize("case", ["von_karman", "dryden"])
@pytest.mark.parametrize("aircraft", [0, 1])
def test_gusts_have_the_point_spectrum_up_to_v_over_b(case, aircraft, request):
    """The gusts are the field at the c.m. (averaging transfer function 1): their spectrum is the
    von Karman / Dryden point spectrum in every octave band from V/(64 b) to V/b, within 10 %."""
    st = request.getfixturevalue(case)
    lowest = V / SPANS[aircraft] / 64.0
    worst = 0.0
    for comp in ("u", "v", "w"):
        rows = _bands(st, aircraft, comp, lowest)
        print(f"{case} {NAMES[aircraft]} {comp}: " + " ".join(f"{lo}-{hi} Hz {r:.3f}" for lo, hi, r in rows))
        worst = max(worst, max(abs(r - 1.0) for _, _, r in rows))
    assert worst < 0.10


# --- item 2: rotary gusts of the handbook ----------------------------------------------------------

@pytest.mark.parametrize("case", ["von_karman", "dryden"])
@pytest.mark.parametrize("aircraft", [0, 1])
def test_rotary_gusts_have_the_handbooks_rms_and_spectra(case, aircraft, request):
    """p, q, r: rms within 15 % of MIL-F-8785C's, spectra within 20 % in every octave band to V/b."""
    st = request.getfixturevalue(case)
    span = SPANS[aircraft]
    f = st["freqs"]
    om = np.concatenate([[0.0], np.geomspace(1e-7, 500.0, 40000)])
    lowest = V / span / 64.0
    for comp in ("p", "q", "r"):
        k = COMPONENTS.index(comp)
        recorded = float(np.sqrt(np.mean(st["records"][:, :, aircraft, k] ** 2)))
        handbook = math.sqrt(np.trapezoid(_theory(st, comp, span, om * V / (2 * math.pi)), om * V / (2 * math.pi)))
        rows = _bands(st, aircraft, comp, lowest)
        print(f"{case} {NAMES[aircraft]} sigma_{comp} {recorded:.4f} rad/s, handbook {handbook:.4f} "
              f"({recorded / handbook:.3f}); bands " + " ".join(f"{lo}-{hi} {r:.2f}" for lo, hi, r in rows))
        assert recorded == pytest.approx(handbook, rel=0.15)
        assert all(abs(r - 1.0) < 0.20 for _, _, r in rows), rows
    del f


# --- item 3: no repeats ----------------------------------------------------------------------------

def _band_pass_whitened(x: np.ndarray, theory: np.ndarray, f: np.ndarray) -> np.ndarray:
    """0.5-20 Hz with raised-cosine edges an octave wide, divided by sqrt(theory): a flat band."""
    X = np.fft.rfft(x - x.mean())
    g = np.zeros_like(f)
    lo1, lo2, hi1, hi2 = 0.5 / math.sqrt(2), 0.5 * math.sqrt(2), 20.0 / math.sqrt(2), 20.0 * math.sqrt(2)
    rise = (f >= lo1) & (f < lo2)
    g[rise] = np.sin(0.5 * math.pi * np.log(f[rise] / lo1) / math.log(lo2 / lo1)) ** 2
    g[(f >= lo2) & (f <= hi1)] = 1.0
    fall = (f > hi1) & (f <= hi2)
    g[fall] = np.cos(0.5 * math.pi * np.log(f[fall] / hi1) / math.log(hi2 / hi1)) ** 2
    return np.fft.irfft(X * g / np.sqrt(np.maximum(theory, 1e-300)), n=x.size)


def _autocorrelation(x: np.ndarray) -> np.ndarray:
    """The biased estimate (divided by N) normalised to 1 at lag 0."""
    n = x.size
    X = np.fft.rfft(x, 2 * n)
    r = np.fft.irfft(X * np.conj(X))[:n]
    return r / r[0]


def test_no_component_repeats_itself_on_any_straight_leg(von_karman):
    """20 seeds x two aircraft x 600 s: the band-passed (0.5-20 Hz), whitened autocorrelation of
    every recorded component stays at noise level, |rho| <= 0.05, at every lag from 2 s to 600 s.

    Whitened, because a band-passed 600 s record of a -5/3 spectrum is dominated by its lowest
    frequencies: an ideal, never-repeating Gaussian process gives max |rho| 0.05-0.10 over those
    lags without whitening, 0.022-0.030 with it (tests/test_turbulence_statistics.py:
    test_the_noise_level_of_the_estimator).  A repeat shows in both.
    """
    st = von_karman
    n = st["records"].shape[1]
    f = np.fft.rfftfreq(n, DT)
    lag0 = int(round(2.0 / DT))
    worst = np.zeros((2, 6))
    plain = np.zeros((2, 6))
    for rec in st["records"]:
        for a in range(2):
            for k, comp in enumerate(COMPONENTS):
                y = _band_pass_whitened(rec[:, a, k], _theory(st, comp, SPANS[a], f), f)
                worst[a, k] = max(worst[a, k], np.abs(_autocorrelation(y)[lag0:]).max())
                y = _band_pass_whitened(rec[:, a, k], np.ones_like(f), f)
                plain[a, k] = max(plain[a, k], np.abs(_autocorrelation(y)[lag0:]).max())
    print("max |rho| over 20 seeds, lags 2-600 s (737, F-16 x u v w p q r), whitened:", worst.round(3).tolist())
    print("  not whitened:", plain.round(3).tolist())
    assert np.all(worst <= 0.05), worst
    # unwhitened, within what the ideal process itself gives over 20 records (0.048-0.097)
    assert np.all(plain <= 0.12), plain


def test_the_noise_level_of_the_estimator():
    """An ideal Gaussian process with the von Karman spectrum (FFT synthesis of a record eight times
    longer, cut): the same estimator's max |rho| at lags of 2-600 s, plain and whitened."""
    n = int(T_LEG / DT)
    N = 8 * n
    f = np.fft.rfftfreq(N, DT)
    S = psd_per_hz(psd_transverse(Spectrum.VON_KARMAN, 2.0, 762.0, 2 * math.pi * np.maximum(f, 1e-9) / V), V)
    fn = np.fft.rfftfreq(n, DT)
    Sn = psd_per_hz(psd_transverse(Spectrum.VON_KARMAN, 2.0, 762.0, 2 * math.pi * np.maximum(fn, 1e-9) / V), V)
    rng = np.random.default_rng(0)
    plain, white = [], []
    for _ in range(6):
        Z = (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) * np.sqrt(S * N / (4 * DT))
        x = np.fft.irfft(Z, n=N)[:n]
        white.append(np.abs(_autocorrelation(_band_pass_whitened(x, Sn, fn))[240:]).max())
        plain.append(np.abs(_autocorrelation(_band_pass_whitened(x, np.ones_like(fn), fn))[240:]).max())
    print("ideal process, max |rho| at 2-600 s: plain", np.round(plain, 3), "whitened", np.round(white, 3))
    assert max(white) < 0.035 and min(plain) > 0.04


# --- the trail: the same air dx / V later ------------------------------------------------------------

def test_two_aircraft_in_trail_feel_the_same_gust_dx_over_v_later():
    """An F-16 30 m behind another in an 8 m/s tailwind: both fly at V = 150 m/s through the air
    (158 m/s over the ground), so the trailer meets the leader's air dx / V = 24 steps later."""
    dx = 30.0
    wind = np.array([8.0, 0.0, 0.0])
    lag_expected = dx / V / DT                  # 24.0 steps
    n = int(60.0 / DT)
    peaks, coefs = [], []
    R = np.stack([R_b_from_ned(0.0, 0.03, 0.0)] * 2)
    for seed in range(4):
        cfg = SharedTurbulenceConfig(severity=4, wind_20ft_mps=15.0, seed=seed)
        shared = SharedTurbulence.build(cfg, ALTITUDE_M, wind, [9.144, 9.144], [V, V], DT)
        out = shared.new_output()
        w = np.empty((n, 2))
        pos = np.zeros((2, 3))
        for i in range(n):
            pos[0, 0] = (V + wind[0]) * i * DT
            pos[1, 0] = (V + wind[0]) * i * DT - dx
            shared.step(i * DT, pos, R, np.array([V, V]), out)
            w[i] = out[:, TurbulenceOut.D_MPS]
        a = w[:, 0] - w[:, 0].mean()
        b = w[:, 1] - w[:, 1].mean()
        lags = np.arange(0, 60)
        cc = np.array([np.sum(a[: n - k] * b[k:]) / math.sqrt(np.sum(a[: n - k] ** 2) * np.sum(b[k:] ** 2))
                       for k in lags])
        peaks.append(lags[np.argmax(cc)])
        coefs.append(cc.max())
    print(f"cross-correlation peaks at {peaks} steps (expected {lag_expected:.2f}), coefficients {np.round(coefs, 4)}")
    assert all(abs(p - lag_expected) <= 0.5 for p in peaks)
    assert min(coefs) >= 0.99
