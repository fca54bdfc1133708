"""Shared turbulence field: MIL-spec parameters, spectra, design and the paper's averaging.

Known answers: JSBSim's MIL-F-8785C table and altitude logic worked by hand,
the spectra against scipy quadrature and Bessel functions, and the effective
wind and rates of sinusoidal fields against their closed forms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, special

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.averaging import Weighting, combine, combine_about, weight_coefficients
from jsbsim_wake.physics.coupling import CouplingModel
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geometry import Geometry, gradient_lengths_m, receiver_lines, sample_segments_b
from jsbsim_wake.physics.turbulence.design import FieldDesign, window
from jsbsim_wake.physics.turbulence.field import TurbulenceField, generate
from jsbsim_wake.physics.turbulence.milspec import Spectrum, TurbulenceIntensity, milspec_intensity
from jsbsim_wake.physics.turbulence.sample import (WORK_ROWS, TurbulenceOut, effective_turbulence,
                                                   gauss_legendre_tables, sample_points)
from jsbsim_wake.physics.turbulence.spectra import (VON_KARMAN_A_OVER_L, correlation_longitudinal,
                                                    correlation_transverse, energy_spectrum,
                                                    psd_longitudinal, psd_transverse)
from jsbsim_wake.physics.vortex import VortexModel, VortexSpec

FT = 0.3048
F16 = Geometry(span_m=9.45, mean_chord_m=3.45, body_aft_m=4.0, body_fwd_m=11.0, body_half_height_m=1.0)


# --- MIL-spec intensities: JSBSim's FGWinds logic, worked by hand -------------------------------

def test_high_altitude_sigma_is_the_fig7_table_and_the_scale_depends_on_the_form():
    vk = milspec_intensity(25000 * FT, 4, 15.0, Spectrum.VON_KARMAN)
    dr = milspec_intensity(25000 * FT, 4, 15.0, Spectrum.DRYDEN)
    assert vk.sigma_mps == pytest.approx((6.6 * FT,) * 3, abs=1e-9)      # row 4 at 25 kft: 6.6 ft/s
    assert vk.length_m == pytest.approx((2500 * FT,) * 3)
    assert dr.length_m == pytest.approx((1750 * FT,) * 3)                # JSBSim's value
    # between table columns: 30 kft, severity 6 -> (20.0 + 16.0) / 2 ft/s
    assert milspec_intensity(30000 * FT, 6, 0.0).sigma_mps[2] == pytest.approx(18.0 * FT)
    # clamped above the table: 90 kft takes the 80 kft column
    assert milspec_intensity(90000 * FT, 7, 0.0).sigma_mps[0] == pytest.approx(7.2 * FT)


def test_low_altitude_follows_the_20ft_wind_with_separate_vertical_scales():
    w20 = 15.0
    it = milspec_intensity(500 * FT, 4, w20)
    d = 0.177 + 0.000823 * 500.0
    sig_w = 0.1 * w20
    assert it.sigma_mps[2] == pytest.approx(sig_w)
    assert it.sigma_mps[0] == it.sigma_mps[1] == pytest.approx(sig_w / d**0.4)   # 1.8544 m/s
    assert it.sigma_mps[0] == pytest.approx(1.8544, abs=1e-3)
    assert it.length_m[2] == pytest.approx(500 * FT)
    assert it.length_m[0] == pytest.approx(500 * FT / d**1.2)                   # 944.6 ft
    assert not it.isotropic
    # 10 ft clip
    assert milspec_intensity(0.5, 4, w20) == milspec_intensity(10 * FT, 4, w20)


def test_medium_altitude_interpolates_as_jsbsim_does():
    w20_fps = 15.0 / FT
    it = milspec_intensity(1500 * FT, 4, 15.0, Spectrum.DRYDEN)
    poe = 8.6 + (1500 - 500) / 1250 * (9.6 - 8.6)                      # Fig. 7 at h itself
    assert it.sigma_mps[0] == pytest.approx((0.1 * w20_fps + 0.5 * (poe - 0.1 * w20_fps)) * FT)
    assert it.length_m[0] == pytest.approx(1375 * FT)                   # 1000 + 0.5 * 750
    assert milspec_intensity(1500 * FT, 4, 15.0).length_m[0] == pytest.approx(1750 * FT)


@pytest.mark.parametrize("severity", [0, 8, -1])
def test_severity_outside_1_to_7_is_refused(severity):
    with pytest.raises(InputError, match="turbulence_severity"):
        milspec_intensity(7000.0, severity, 10.0)


# --- spectra --------------------------------------------------------------------------------------

@pytest.mark.parametrize("spectrum", list(Spectrum))
def test_energy_spectrum_gives_the_milspec_1d_spectra_and_the_variance(spectrum):
    sigma, L = 2.0, 500.0
    total = integrate.quad(lambda k: energy_spectrum(spectrum, sigma, L, k), 0, np.inf, limit=400)[0]
    assert total == pytest.approx(1.5 * sigma**2, rel=1e-8)
    for k1 in (1e-4, 1e-3, 4e-3, 3e-2):
        # isotropic turbulence: one-sided F11 and F22 from E (Batchelor 1953, Eqs. 3.4.15-16)
        f11 = integrate.quad(lambda k: energy_spectrum(spectrum, sigma, L, k) / k * (1 - k1**2 / k**2),
                             k1, np.inf, limit=400)[0]
        f22 = integrate.quad(lambda k: energy_spectrum(spectrum, sigma, L, k) / k * (1 + k1**2 / k**2) / 2,
                             k1, np.inf, limit=400)[0]
        assert f11 == pytest.approx(float(psd_longitudinal(spectrum, sigma, L, k1)), rel=1e-8)
        assert f22 == pytest.approx(float(psd_transverse(spectrum, sigma, L, k1)), rel=1e-8)


@pytest.mark.parametrize("spectrum", list(Spectrum))
def test_correlation_functions_are_the_cosine_transforms_of_the_psds(spectrum):
    L = 762.0
    r = np.array([5.0, 50.0, 300.0, 762.0, 2000.0])
    f = correlation_longitudinal(spectrum, L, r)
    g = correlation_transverse(spectrum, L, r)
    for i, ri in enumerate(r):
        fu = integrate.quad(lambda o: psd_longitudinal(spectrum, 1.0, L, o), 0, np.inf, weight="cos", wvar=ri)[0]
        fv = integrate.quad(lambda o: psd_transverse(spectrum, 1.0, L, o), 0, np.inf, weight="cos", wvar=ri)[0]
        assert f[i] == pytest.approx(fu, abs=2e-6)
        assert g[i] == pytest.approx(fv, abs=2e-6)
    if spectrum is Spectrum.VON_KARMAN:      # and the Bessel forms, with scipy's K_nu
        xi = r / (VON_KARMAN_A_OVER_L * L)
        c = 2 ** (2 / 3) / special.gamma(1 / 3)
        assert f == pytest.approx(c * xi ** (1 / 3) * special.kv(1 / 3, xi), abs=1e-7)
        assert g == pytest.approx(c * xi ** (1 / 3) * (special.kv(1 / 3, xi) - xi / 2 * special.kv(2 / 3, xi)),
                                  abs=1e-7)
    assert correlation_longitudinal(spectrum, L, np.array([0.0]))[0] == 1.0


# --- design ---------------------------------------------------------------------------------------

def test_design_period_levels_and_partition_of_unity():
    d = FieldDesign.for_scales(762.0, 1.5)
    assert d.period_m == pytest.approx(16 * 762.0)
    assert d.n_levels == 4 and d.finest_m <= 1.5 and d.finest_m == pytest.approx(d.period_m / 128 / 64)
    assert d.memory_bytes == 4 * 128**3 * 12
    k = np.geomspace(2 * math.pi / d.period_m, 2 * math.pi / (10 * d.finest_m), 2000)
    total = sum(window(d, lvl, k) for lvl in range(d.n_levels))
    assert np.max(np.abs(total - 1.0)) < 1e-12
    # each level is empty below half its period and above 6 of its cells (5 for the finest)
    for lvl, dx in enumerate(d.spacing_m):
        kk = np.array([2 * math.pi / (0.51 * 128 * dx), 2 * math.pi / (4.9 * dx)])
        w = window(d, lvl, kk)
        assert w[1] == 0.0 and (lvl == 0 or w[0] == 0.0)
    with pytest.raises(InputError, match="turbulence_resolution_m"):
        FieldDesign.for_scales(762.0, 0.01)


# --- the paper's averaging of a known field -------------------------------------------------------

N = 128
DX = 8.0
P = N * DX
K = 2 * math.pi / P


def sinusoid_field(component: int, axis: int, amplitude: float, constant=(0.0, 0.0, 0.0)) -> TurbulenceField:
    """One level, box = NED: W_component = constant + amplitude sin(K x_axis)."""
    idx = np.arange(N)
    wave = amplitude * np.sin(K * idx * DX)
    shape = [1, 1, 1]
    shape[axis] = N
    values = np.zeros((1, N, N, N, 3), dtype=np.float32)
    values[0, ..., :] = np.asarray(constant, dtype=np.float32)
    values[0, ..., component] += wave.reshape(shape).astype(np.float32)
    it = TurbulenceIntensity((1.0,) * 3, (100.0,) * 3)
    design = FieldDesign(P, (DX,), N)
    return TurbulenceField(values, np.array([DX]), np.eye(3)[None], np.zeros(3), design, Spectrum.VON_KARMAN,
                           it, 0, np.ones(3), np.ones(3))


def effective(field: TurbulenceField, geometry: Geometry, model: CouplingModel, position, euler,
              t_s: float = 0.0) -> np.ndarray:
    wa, wb = weight_coefficients(geometry, model.weighting)
    nodes, wts = gauss_legendre_tables()
    out = np.zeros(6)
    effective_turbulence(field.values, field.spacing_m, field.R_box_from_ned, field.wind_ned_mps, t_s,
                         np.asarray(position, float), R_b_from_ned(*euler), sample_segments_b(geometry),
                         wa, wb, gradient_lengths_m(geometry), model.rate_terms, nodes, wts, out,
                         np.empty((WORK_ROWS, 3)))
    return out


MODEL_NONE_2 = CouplingModel(VortexSpec(VortexModel.HVM), Weighting.NONE, 2)


def test_combine_about_equals_combine_without_weighting_and_removes_the_uniform_artefact():
    rng = np.random.default_rng(0)
    I0, I1 = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    ref = rng.normal(size=3)
    lengths = gradient_lengths_m(F16)
    a, b = np.empty(12), np.empty(12)
    wa, wb = weight_coefficients(F16, Weighting.NONE)
    combine(I0, I1, wa, wb, lengths, 2, a)
    combine_about(I0, I1, ref, wa, wb, lengths, 2, b)
    assert b == pytest.approx(a, abs=1e-12)
    # a uniform wind: the published weighting V.B.4 reads a pitch rate into it, combine_about does not
    wa, wb = weight_coefficients(F16, Weighting.SCALED_1)
    W = np.array([0.0, 0.0, 2.0])
    U0, U1 = np.tile(W, (6, 1)), np.tile(0.5 * W, (6, 1))
    combine(U0, U1, wa, wb, lengths, 1, a)
    combine_about(U0, U1, W, wa, wb, lengths, 1, b)
    assert abs(a[10]) > 0.05 and b[9:12] == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    assert b[0:3] == pytest.approx(W, abs=1e-12)


def test_uniform_field_gives_its_wind_and_no_rates():
    field = sinusoid_field(2, 0, 0.0, constant=(3.0, -2.0, 1.5))
    out = effective(field, F16, CouplingModel.paper_best(), [12.0, -40.0, -500.0], [0.2, 0.1, 1.0])
    assert out[TurbulenceOut.N_MPS:TurbulenceOut.D_MPS + 1] == pytest.approx([3.0, -2.0, 1.5], abs=1e-6)
    assert out[TurbulenceOut.P_RAD_S:] == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)


def test_vertical_gust_growing_to_the_right_rolls_the_air_right():
    A = 2.0
    field = sinusoid_field(2, 1, A)                  # W_down = A sin(K east)
    out = effective(field, F16, MODEL_NONE_2, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert out[TurbulenceOut.P_RAD_S] == pytest.approx(A * K, rel=2e-3)     # p = dWz/dy (Eq. 44)
    assert out[TurbulenceOut.Q_RAD_S] == pytest.approx(0.0, abs=1e-9)
    assert out[TurbulenceOut.D_MPS] == pytest.approx(0.0, abs=1e-6)
    # the paper's weighting V.B.4: the weighted half-averages of a linear field, closed form
    model = CouplingModel.paper_best()
    wa, wb = weight_coefficients(F16, model.weighting)
    out_w = effective(field, F16, model, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    # W = G y on the wing: weighted average over a half = G (b/2) (alpha/2 + beta/3); Eq. 26
    expected = A * K * (wa[1, 2] + 2.0 * wb[1, 2] / 3.0)
    assert out_w[TurbulenceOut.P_RAD_S] == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("heading_deg,axis", [(0.0, 0), (90.0, 1)])
def test_gust_along_the_path_gives_pitch_and_sidewash_gives_yaw(heading_deg, axis):
    A = 1.5
    euler = [0.0, 0.0, math.radians(heading_deg)]
    out = effective(sinusoid_field(2, axis, A), F16, MODEL_NONE_2, [0.0, 0.0, 0.0], euler)
    assert out[TurbulenceOut.Q_RAD_S] == pytest.approx(-A * K, rel=2e-3)    # q = -dWz/dx
    # a lateral gust that grows along the body x axis: r = dWy/dx (Eq. 46)
    lateral = 1 if heading_deg == 0.0 else 0
    # heading north, body y is east (W_e grows along x: r = +A K); heading east, body y is
    # south, so the north gust along body x is a sidewash of -W_n
    sign = 1.0 if heading_deg == 0.0 else -1.0
    out = effective(sinusoid_field(lateral, axis, A), F16, MODEL_NONE_2, [0.0, 0.0, 0.0], euler)
    assert out[TurbulenceOut.R_RAD_S] == pytest.approx(sign * A * K, rel=2e-3)


def test_the_field_is_advected_with_the_mean_wind():
    A = 1.0
    field = sinusoid_field(2, 0, A)
    wind = np.array([10.0, 0.0, 0.0])
    moved = TurbulenceField(field.values, field.spacing_m, field.R_box_from_ned, wind, field.design,
                            field.spectrum, field.intensity, 0, field.lattice_variance_m2_s2,
                            field.band_variance_m2_s2)
    pts = np.array([[100.0, 0.0, 0.0]])
    out = np.zeros((1, 3))
    sample_points(moved.values, moved.spacing_m, moved.R_box_from_ned, moved.wind_ned_mps, 3.0, pts, out)
    # the air from x - W t (trilinear error of a 128-cell sine: (K dx)^2 / 8 = 3e-4)
    assert out[0, 2] == pytest.approx(A * math.sin(K * 70.0), abs=5e-4)
    here = out.copy()
    sample_points(moved.values, moved.spacing_m, moved.R_box_from_ned, moved.wind_ned_mps, 3.0,
                  pts + [[P, -3 * P, 7 * P]], out)                           # periodic in every axis
    assert out[0] == pytest.approx(here[0], abs=1e-9)


def test_compiled_averaging_matches_dense_quadrature_of_the_sampled_field():
    """The kernel's Gauss-Legendre nodes and its linearised coarse levels against 400 points a line."""
    it = milspec_intensity(7620.0, 4, 15.0)
    field = generate(it, Spectrum.VON_KARMAN, FieldDesign.for_scales(max(it.length_m), 1.5), seed=7)
    model = CouplingModel.paper_best()
    wa, wb = weight_coefficients(F16, model.weighting)
    seg = sample_segments_b(F16)
    s = (np.arange(400) + 0.5) / 400
    rng = np.random.default_rng(3)
    errs, refs = [], []
    for _ in range(40):
        pos = rng.uniform(-5000, 5000, 3)
        euler = rng.uniform([-0.5, -0.2, -3.1], [0.5, 0.2, 3.1])
        R = R_b_from_ned(*euler)
        out = effective(field, F16, model, pos, euler)
        p0 = np.empty((6, 3))
        e = np.empty((6, 3))
        receiver_lines(pos, R, seg, p0, e)
        I0 = np.empty((6, 3))
        I1 = np.empty((6, 3))
        for k in range(6):
            pts = p0[k] + s[:, None] * e[k]
            w = np.empty_like(pts)
            sample_points(field.values, field.spacing_m, field.R_box_from_ned, field.wind_ned_mps, 0.0, pts, w)
            wb_body = w @ R.T
            I0[k] = wb_body.mean(axis=0)
            I1[k] = (s[:, None] * wb_body).mean(axis=0)
        wc = np.empty((1, 3))
        sample_points(field.values, field.spacing_m, field.R_box_from_ned, field.wind_ned_mps, 0.0,
                      pos[None, :], wc)
        res = np.empty(12)
        combine_about(I0, I1, R @ wc[0], wa, wb, gradient_lengths_m(F16), model.rate_terms, res)
        ref = np.concatenate([R.T @ res[0:3], res[9:12]])
        errs.append(out - ref)
        refs.append(ref)
    errs = np.array(errs)
    refs = np.array(refs)
    assert np.max(np.abs(errs[:, :3])) < 0.02                    # m/s, against sigma = 2 m/s
    rms_rates = np.sqrt(np.mean(refs[:, 3:] ** 2, axis=0))
    assert np.all(np.sqrt(np.mean(errs[:, 3:] ** 2, axis=0)) < 0.03 * rms_rates)
