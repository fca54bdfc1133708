"""Decay of the long-lived wake from the weather: the P2P onset of rapid decay against an
independent transcription of the published relations, the two-phase law, the core's growth,
the drop rule, and eps from the turbulence field's intensity.

References transcribed here, independently of the kernels:

* Sarpkaya, "New model for vortex decay in the atmosphere", J. Aircraft 37(1), 2000, 53-61:
  demise time T* = 0.804 eps*^(-3/4) for eps* > 0.2535, eps* = T*^(1/4) exp(-0.70 T*) below.
* Holzaepfel, J. Aircraft 40(2), 2003, 323-331 (P2P): T2* = (T* - 1) exp(-0.185 (T* - 1) N*),
  5 for eps* <= 0.0235; Gamma* = A - exp(-R*^2/(4 nu1* t*)) - exp(-R*^2/(4 nu2* (t* - T2*))).
* Lamb-Oseen: V(r) = Gamma/(2 pi r) (1 - exp(-r^2/(4 nu t))) peaks at r^2 = 4 (1.25643) nu t.
* Pope, Turbulent Flows (2000), Sec. 6.5: E(k) = C eps^(2/3) k^(-5/3), C = 1.5, C1 = 18/55 C.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from jsbsim_wake.physics.edr import (KOLMOGOROV_CONSTANT, VON_KARMAN_EDR_FACTOR, edr_from_intensity,
                                     edr_from_sigma_m2_s3)
from jsbsim_wake.physics.path_wake import DECAY_CODE, DecayLaw, DecayParameters, decay_factor
from jsbsim_wake.physics.path_wake.decay import (DROP_FRACTION_OF_GAMMA0, DecayColumn, core_radius_m,
                                                 is_negligible, normalised_brunt_vaisala, normalised_edr,
                                                 onset_time_star, sarpkaya_demise_time_star,
                                                 weather_decay_parameters)
from jsbsim_wake.physics.turbulence.milspec import Spectrum, milspec_intensity
from jsbsim_wake.physics.turbulence.spectra import energy_spectrum, psd_longitudinal, psd_transverse

EPS_STARS = (0.01, 0.1, 0.3)
N_STARS = (0.0, 0.5)


def _sarpkaya_ref(eps_star: float) -> float:
    """Sarpkaya (2000), transcribed: the power branch, or the exponential one solved by bracketing."""
    if eps_star > 0.2535:
        return 0.804 * eps_star ** -0.75
    return brentq(lambda t: t ** 0.25 * math.exp(-0.70 * t) - eps_star, 1.0 / 2.8, 200.0, xtol=1e-14)


def _onset_ref(eps_star: float, n_star: float) -> float:
    """P2P's T2* (Holzaepfel 2003), transcribed."""
    t20 = 5.0 if eps_star <= 0.0235 else _sarpkaya_ref(eps_star) - 1.0
    return t20 * math.exp(-0.185 * t20 * n_star)


def _gamma_ref(t_star: np.ndarray, a: float, r_star: float, nu1: float, nu2: float, t2: float) -> np.ndarray:
    """The two-phase law, transcribed (clipped to [0, 1])."""
    t = np.asarray(t_star, dtype=float)
    with np.errstate(divide="ignore"):
        f = a - np.exp(-r_star ** 2 / (4.0 * nu1 * t))
        late = t > t2
        f[late] -= np.exp(-r_star ** 2 / (4.0 * nu2 * (t[late] - t2)))
    f[t <= 0.0] = 1.0
    return np.clip(f, 0.0, 1.0)


def test_sarpkaya_branches_meet_at_the_published_branch_point():
    """Published anchor: the two branches of Sarpkaya's law join at eps* = 0.2535, T* = 2.250
    (2.2505 on the power branch, 2.2502 on the exponential one: the published constants' rounding)."""
    assert 0.804 * 0.2535 ** -0.75 == pytest.approx(2.250, abs=1e-3)
    assert _sarpkaya_ref(0.2535) == pytest.approx(2.250, abs=1e-3)
    below = sarpkaya_demise_time_star(0.2535 * (1 - 1e-9))
    above = sarpkaya_demise_time_star(0.2535 * (1 + 1e-9))
    assert below == pytest.approx(2.250, abs=1e-3) and above == pytest.approx(2.250, abs=1e-3)
    assert abs(above - below) < 5e-4
    # ... and the quiescent limit of P2P where T* - 1 reaches 5
    assert _sarpkaya_ref(0.0235) - 1.0 == pytest.approx(5.0, abs=5e-3)


@pytest.mark.parametrize("eps_star", [1e-4, 0.001, 0.0235, 0.05, 0.1, 0.2, 0.2535, 0.26, 0.3, 0.5, 0.7])
def test_sarpkaya_demise_time_against_the_transcription(eps_star):
    assert sarpkaya_demise_time_star(eps_star) == pytest.approx(_sarpkaya_ref(eps_star), rel=1e-11)


@pytest.mark.parametrize("n_star", N_STARS)
@pytest.mark.parametrize("eps_star", EPS_STARS)
def test_onset_and_circulation_against_the_p2p_equations(eps_star, n_star):
    """T2* and Gamma(t*) for eps* in {0.01, 0.1, 0.3}, N* in {0, 0.5} against the transcription."""
    t2 = onset_time_star(eps_star, n_star)
    assert t2 == pytest.approx(_onset_ref(eps_star, n_star), rel=1e-11)
    base = DecayParameters().as_array()
    params = base.copy()
    params[DecayColumn.T2_STAR] = t2
    t_star = np.linspace(0.0, 12.0, 241)
    got = np.array([decay_factor(DECAY_CODE[DecayLaw.P2P_WEATHER], params, t) for t in t_star])
    dp = DecayParameters()
    ref = _gamma_ref(t_star, dp.a, dp.radius_star, dp.nu1_star, dp.nu2_star, t2)
    assert np.max(np.abs(got - ref)) < 1e-12


def test_onset_values_by_hand():
    """Hand values: eps* = 0.1 -> T* = 3.7627 (T^(1/4) e^(-0.7 T) = 1.39276 * 0.07180 = 0.1000),
    T2* = 2.7627; N* = 0.5 -> 2.7627 exp(-0.185 * 2.7627 * 0.5) = 2.1397; eps* = 0.3 -> T* =
    0.804 * 0.3^(-3/4) = 1.9834, T2* = 0.9834; eps* = 0.01 -> the quiescent 5 (3.1485 with N* = 0.5)."""
    assert onset_time_star(0.1, 0.0) == pytest.approx(2.7627, abs=1e-4)
    assert onset_time_star(0.1, 0.5) == pytest.approx(2.1397, abs=1e-4)
    assert onset_time_star(0.3, 0.0) == pytest.approx(0.9834, abs=1e-4)
    assert onset_time_star(0.01, 0.0) == 5.0
    assert onset_time_star(0.01, 0.5) == pytest.approx(3.1485, abs=1e-4)


def test_more_turbulence_or_stratification_decays_earlier():
    base = DecayParameters().as_array()
    gam3 = []
    for eps_star in (0.01, 0.05, 0.1, 0.2, 0.3, 0.5):
        p = base.copy()
        p[DecayColumn.T2_STAR] = onset_time_star(eps_star, 0.0)
        gam3.append(decay_factor(2, p, 3.0))
    assert all(a >= b for a, b in zip(gam3, gam3[1:])) and gam3[0] > gam3[-1]
    t2 = [onset_time_star(0.1, n) for n in (0.0, 0.25, 0.5, 1.0)]
    assert all(a > b for a, b in zip(t2, t2[1:]))
    # strong turbulence: T* < 1 holds the onset at emission, never before
    assert onset_time_star(1.0, 0.0) == 0.0 and decay_factor(2, base, 0.0) == 1.0


def test_normalisation_by_hand():
    """Gamma0 = 500 m^2/s, b0 = 50 m: w0 = 500/(2 pi 50) = 1.591549 m/s, t0 = 31.41593 s;
    eps = 1e-4 -> eps* = (5e-3)^(1/3) / 1.591549 = 0.170998 / 1.591549 = 0.107441; N = 0.01 -> N* = 0.314159."""
    assert normalised_edr(1e-4, 500.0, 50.0) == pytest.approx(0.107441, abs=1e-6)
    assert normalised_brunt_vaisala(0.01, 500.0, 50.0) == pytest.approx(0.314159, abs=1e-6)
    out = np.empty(5)
    t2 = weather_decay_parameters(DecayParameters().as_array(), 1e-4, 0.01, 500.0, 50.0, out)
    assert t2 == pytest.approx(_onset_ref(0.107441, 0.314159), rel=1e-5)
    assert out[DecayColumn.T2_STAR] == t2
    assert np.array_equal(out[:4], DecayParameters().as_array()[:4])


def test_fixed_law_is_unchanged():
    """decay = "p2p" with the default keys: A = 1, R* = 0.25, nu1* = 0.001, nu2* = 0.02, T2* = 3."""
    t_star = np.linspace(0.0, 8.0, 161)
    got = np.array([decay_factor(DECAY_CODE[DecayLaw.P2P], DecayParameters().as_array(), t) for t in t_star])
    assert np.max(np.abs(got - _gamma_ref(t_star, 1.0, 0.25, 0.001, 0.02, 3.0))) < 1e-12
    assert decay_factor(DECAY_CODE[DecayLaw.NONE], DecayParameters().as_array(), 5.0) == 1.0


def test_lamb_oseen_constant_and_core_growth():
    """The peak of (1 - exp(-r^2/(4 nu t)))/r lies at r^2 = 4 * 1.25643 nu t (solved numerically);
    the core then grows as r_c^2 = r_c0^2 + 4 alpha b0^2 (nu1* t* + nu2* (t* - T2*)+)."""
    res = minimize_scalar(lambda x: -(1.0 - math.exp(-x * x)) / x, bounds=(0.5, 2.0), method="bounded",
                          options={"xatol": 1e-10})
    alpha = res.x ** 2   # x = r / sqrt(4 nu t)
    assert alpha == pytest.approx(1.25643, abs=1e-5)
    p = DecayParameters().as_array()
    b0, rc0 = 50.0, 2.0
    assert core_radius_m(rc0, b0, p, 0.0) == rc0
    for t_star in (1.0, 3.0, 6.0):
        acc = 0.001 * t_star + 0.02 * max(t_star - 3.0, 0.0)
        assert core_radius_m(rc0, b0, p, t_star) == pytest.approx(math.sqrt(rc0 ** 2 + 4 * alpha * b0 ** 2 * acc),
                                                                  rel=1e-5)


def test_drop_rule():
    assert DROP_FRACTION_OF_GAMMA0 == 0.01
    assert is_negligible(4.9, 500.0) and not is_negligible(5.1, 500.0) and not is_negligible(-5.1, -500.0)
    # the two-phase law falls from 1 % to 0 within a fraction of t0: little is cut
    p = DecayParameters().as_array()
    t = np.linspace(3.0, 10.0, 70001)
    f = np.array([decay_factor(1, p, x) for x in t])
    below = t[f < DROP_FRACTION_OF_GAMMA0][0]
    zero = t[f == 0.0][0]
    assert 0.0 < zero - below < 0.3


# ----------------------------------------------------------------------------- eps from sigma and L

def test_von_karman_eps_against_the_3d_spectrum_asymptote():
    """E(k) of the package's von Karman form at a k = 1e5 against C eps^(2/3) k^(-5/3)."""
    sigma, L = 1.7, 530.0
    a = 1.33914 * L
    k = np.array([1e4, 1e5]) / a
    E = energy_spectrum(Spectrum.VON_KARMAN, sigma, L, k)
    eps_num = (E * k ** (5.0 / 3.0) / KOLMOGOROV_CONSTANT) ** 1.5
    eps = edr_from_sigma_m2_s3(sigma, L)
    assert eps_num[-1] == pytest.approx(eps, rel=1e-6)
    assert eps == pytest.approx(0.71183 * sigma ** 3 / L, rel=1e-5)   # the factor by hand, module docstring
    assert VON_KARMAN_EDR_FACTOR == pytest.approx(0.71183, abs=1e-5)


def test_von_karman_eps_against_the_1d_spectra_asymptotes():
    """Longitudinal Phi_u -> C1 eps^(2/3) Omega^(-5/3), transverse -> (4/3) C1 ..., C1 = 18/55 C."""
    sigma, L = 0.9, 240.0
    om = 1e5 / (1.33914 * L)
    c1 = 18.0 / 55.0 * KOLMOGOROV_CONSTANT
    eps_u = (psd_longitudinal(Spectrum.VON_KARMAN, sigma, L, om) * om ** (5 / 3) / c1) ** 1.5
    eps_v = (psd_transverse(Spectrum.VON_KARMAN, sigma, L, om) * om ** (5 / 3) / (4 / 3 * c1)) ** 1.5
    eps = edr_from_sigma_m2_s3(sigma, L)
    assert float(eps_u) == pytest.approx(eps, rel=1e-4)
    assert float(eps_v) == pytest.approx(eps, rel=1e-4)


def test_milspec_low_altitude_components_share_one_eps():
    """sigma_u = sigma_w / d^0.4, L_u = h / d^1.2, L_w = h: sigma^3 / L is the same for all components."""
    for alt in (30.0, 150.0, 290.0):
        ti = milspec_intensity(alt, 3, 10.0, Spectrum.VON_KARMAN)
        each = [edr_from_sigma_m2_s3(s, L) for s, L in zip(ti.sigma_mps, ti.length_m)]
        assert max(each) == pytest.approx(min(each), rel=1e-9)
        assert edr_from_intensity(ti) == pytest.approx(each[0], rel=1e-12)
    # a light-turbulence number by hand: sigma_w = 0.1 W20 = 1 m/s at h = L_w = 91.44 m (300 ft)
    ti = milspec_intensity(91.44, 3, 10.0, Spectrum.VON_KARMAN)
    assert edr_from_intensity(ti) == pytest.approx(0.71183 * 1.0 / 91.44, rel=1e-4)
