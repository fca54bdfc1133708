"""Shared turbulence field: MIL-spec parameters, spectra, design, tiles, and the gusts on an aircraft.

Known answers: JSBSim's MIL-F-8785C table and altitude logic worked by hand,
the spectra against scipy quadrature and Bessel functions, the handbook's
rotary-gust rms against the figures an independent check computed, the gusts
and rotary gusts of linear fields against their exact values, and the tiles'
weights and continuity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, special

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.turbulence.design import (BLEND_WIDE_ABOVE_M, LEVEL, TILE_BLEND, TILE_BLEND_FINE,
                                                   TILE_PERIODS, TILE_PERIODS_COARSE, FieldDesign, window)
from jsbsim_wake.physics.turbulence.field import TurbulenceField, generate, pack_box, unpack_box
from jsbsim_wake.physics.turbulence.milspec import Spectrum, TurbulenceIntensity, milspec_intensity
from jsbsim_wake.physics.turbulence.rotary import (design_p_filter, handbook_p_psd, handbook_q_psd,
                                                   handbook_r_psd, spanwise_difference_psd)
from jsbsim_wake.physics.turbulence.sample import (N_STATE, PSTATE, Field, Rotary, TurbulenceOut, blend_weights,
                                                   new_step_work, new_tile_cache, sample_points, tip_level_count,
                                                   turbulence_step)
from jsbsim_wake.physics.turbulence.shared import SharedTurbulence, SharedTurbulenceConfig
from jsbsim_wake.physics.turbulence.spectra import (VON_KARMAN_A_OVER_L, correlation_longitudinal,
                                                    correlation_transverse, energy_spectrum,
                                                    psd_longitudinal, psd_transverse)

FT = 0.3048
F16_SPAN_M = 9.144
V_MPS = 150.0
DT_S = 1.0 / 120.0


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
        FieldDesign.for_scales(762.0, 0.001)
    # tiles: one period a side, blended over TILE_BLEND of it, their corners where the draws put them
    table = d.level_table()
    wide = table[:, LEVEL.PERIOD_M] >= BLEND_WIDE_ABOVE_M
    assert table[:, LEVEL.PERIOD_M] == pytest.approx(128 * np.array(d.spacing_m))
    assert table[wide, LEVEL.TILE_M] == pytest.approx(TILE_PERIODS_COARSE * table[wide, LEVEL.PERIOD_M])
    assert table[~wide, LEVEL.TILE_M] == pytest.approx(TILE_PERIODS * table[~wide, LEVEL.PERIOD_M])
    assert table[wide, LEVEL.BLEND_M] == pytest.approx(TILE_BLEND * table[wide, LEVEL.TILE_M])
    assert table[~wide, LEVEL.BLEND_M] == pytest.approx(TILE_BLEND_FINE * table[~wide, LEVEL.TILE_M])
    assert wide.any() and (~wide).any()
    assert np.all(table[:, LEVEL.TILE_ORIGIN_X_M] == 0.0)
    shifted = d.level_table(np.full((d.n_levels, 2), 0.5))
    assert shifted[:, LEVEL.TILE_ORIGIN_Y_M] == pytest.approx(0.5 * table[:, LEVEL.TILE_M])
    assert table[:, LEVEL.INV_SPACING] * table[:, LEVEL.SPACING_M] == pytest.approx(np.ones(d.n_levels))


# --- the handbook's rotary gusts: my transcription against an independent computation ------------

@pytest.mark.parametrize("spectrum,length_ft,expected", [
    (Spectrum.VON_KARMAN, 2500.0, (0.048, 0.042, 0.051)),
    (Spectrum.DRYDEN, 1750.0, (0.054, 0.031, 0.036)),
])
def test_handbook_rotary_gust_rms_for_the_f16_are_the_independent_figures(spectrum, length_ft, expected):
    """MIL-F-8785C p_g, q_g, r_g for the F-16 (b = 9.144 m), sigma_w = 2.01 m/s at 150 m/s:
    the figures the independent check computed with its own code (issue 20)."""
    L, sigma = length_ft * FT, 2.01
    om = np.concatenate([[0.0], np.geomspace(1e-6, 200.0, 40000)])
    rms = [math.sqrt(np.trapezoid(fn, om)) for fn in (
        handbook_p_psd(sigma, L, F16_SPAN_M, om), handbook_q_psd(spectrum, sigma, L, F16_SPAN_M, om),
        handbook_r_psd(spectrum, sigma, L, F16_SPAN_M, om))]
    assert rms == pytest.approx(expected, abs=1.5e-3)
    # p_g in closed form: the Lorentzian integrates to level * pi^2 / (8 b)
    level = sigma**2 / L * 0.8 * (math.pi * L / (4 * F16_SPAN_M)) ** (1 / 3)
    assert rms[0] == pytest.approx(math.sqrt(level * math.pi**2 / (8 * F16_SPAN_M)), rel=1e-3)


@pytest.mark.parametrize("spectrum", list(Spectrum))
def test_spanwise_difference_spectrum_against_direct_quadrature(spectrum):
    """Phi_D from the polar quadrature against scipy's dblquad of the tensor, and its two limits."""
    L, b, sigma = 762.0, F16_SPAN_M, 2.0

    def direct(k1):
        def f(k3, k2):
            k = math.sqrt(k1 * k1 + k2 * k2 + k3 * k3)
            e = float(energy_spectrum(spectrum, sigma, L, np.array(k)))
            return e / (4 * math.pi * k**4) * (k1 * k1 + k2 * k2) * (2 / b**2) * (1 - math.cos(k2 * b))
        total = 0.0
        for lo, hi in ((1e-7, 2 * math.pi / b), (2 * math.pi / b, 40.0)):
            total += integrate.dblquad(f, lo, hi, 0.0, 60.0, epsabs=0, epsrel=1e-7)[0]
        return 8.0 * total
    for k1 in (1e-4, 0.3 / b, 2.0 / b, 2 * math.pi / b):
        assert float(spanwise_difference_psd(spectrum, sigma, L, b, k1)) == pytest.approx(direct(k1), rel=5e-3)
    # far apart, the two points are independent: Phi_D -> 2 Phi_w / d^2
    d = 20 * L
    k1 = 0.02
    assert float(spanwise_difference_psd(spectrum, sigma, L, d, k1)) * d**2 / 2 == pytest.approx(
        float(psd_transverse(spectrum, sigma, L, k1)), rel=0.03)


@pytest.mark.parametrize("spectrum", list(Spectrum))
@pytest.mark.parametrize("span_m", [F16_SPAN_M, 28.86])
def test_the_p_filter_turns_the_spanwise_difference_into_the_handbooks_p(spectrum, span_m):
    L = 762.0 if spectrum is Spectrum.VON_KARMAN else 533.4
    d = FieldDesign.for_scales(L, F16_SPAN_M / 50)
    n_tip = tip_level_count(d.spacing_m, span_m)
    f = design_p_filter(spectrum, 2.01, L, span_m, V_MPS, DT_S, (d.period_m, d.spacing_m, n_tip))
    assert f.max_error_below_v_over_b < 0.05
    # stable sections (|a1| < 1), each of unit DC gain
    for b0, b1, a1 in f.sections:
        assert abs(a1) < 1.0 and (b0 + b1) / (1.0 + a1) == pytest.approx(1.0, rel=1e-12)
    # the DC gain is the square root of the two spectra's ratio at zero frequency: below one
    def weight(k):
        return sum(window(d, lvl, k) for lvl in range(n_tip))
    om0 = 1e-3 * V_MPS / (span_m * V_MPS)
    ratio0 = handbook_p_psd(2.01, L, span_m, om0) / spanwise_difference_psd(spectrum, 2.01, L, span_m, om0, weight)
    assert f.gain == pytest.approx(math.sqrt(float(ratio0)), rel=0.01)
    assert 0.5 < f.gain < 0.9


# --- tiles ----------------------------------------------------------------------------------------

def test_the_packed_layout_is_a_permutation_of_the_box():
    rng = np.random.default_rng(1)
    box = rng.normal(size=(8, 8, 8, 3)).astype(np.float32)
    packed = pack_box(box)
    assert packed.shape == (4, 4, 8, 2, 2, 3)
    assert np.array_equal(unpack_box(packed), box)
    assert packed[1, 2, 5, 1, 0, 2] == box[3, 4, 5, 2]


def test_blend_weights_square_to_one_and_pick_the_neighbouring_tiles():
    tile, blend = 100.0, 25.0
    for x in np.linspace(-350.0, 350.0, 7001):
        i, n, w0, w1 = blend_weights(x, tile, blend)
        assert w0 * w0 + (w1 * w1 if n == 2 else 0.0) == pytest.approx(1.0, abs=1e-12)
        f = x - math.floor(x / tile) * tile
        if 12.5 <= f <= 87.5:
            assert n == 1 and i == math.floor(x / tile) and w0 == 1.0
        else:
            assert n == 2 and i <= x / tile <= i + 2
    # at an edge the two tiles weigh the same
    i, n, w0, w1 = blend_weights(200.0, tile, blend)
    assert (i, n) == (1, 2) and w0 == pytest.approx(w1)


def _tiled_field(seed=3):
    it = milspec_intensity(7620.0, 4, 15.0)
    return generate(it, Spectrum.VON_KARMAN, FieldDesign.for_scales(max(it.length_m), 6.0), seed=seed)


def test_the_tiled_field_is_deterministic_and_smooth_across_tile_edges():
    field = _tiled_field()
    finest_tile = field.levels[-1, LEVEL.TILE_M]
    # a line across the finest level's tile edges, every 1 cm
    x = np.arange(-1.5 * finest_tile, 1.5 * finest_tile, 0.01)
    pts = np.stack([x, np.full_like(x, 0.37 * finest_tile), np.full_like(x, -7620.0)], axis=1)
    a, b = np.empty_like(pts), np.empty_like(pts)
    for out in (a, b):
        sample_points(field.values, field.levels, field.tile_keys, new_tile_cache(field.design.n_levels),
                      field.wind_ned_mps, 0.0, pts, out)
    assert np.array_equal(a, b)
    # the largest step between neighbouring samples is the field's own: no jump at an edge
    step = np.abs(np.diff(a, axis=0)).max(axis=0)
    away = np.abs(((x[1:] + 0.5 * finest_tile) % finest_tile) - 0.5 * finest_tile) > 0.15 * finest_tile
    inner = np.abs(np.diff(a, axis=0))[away].max(axis=0)
    assert np.all(step < 2.0 * inner), (step, inner)
    # another seed is another field
    other = _tiled_field(seed=4)
    sample_points(other.values, other.levels, other.tile_keys, new_tile_cache(other.design.n_levels),
                  other.wind_ned_mps, 0.0, pts, b)
    assert not np.allclose(a, b)


def test_two_tiles_are_independent_windows_of_the_box():
    """The finest level alone: the same points of four tiles hold four uncorrelated patterns."""
    field = _tiled_field()
    tile = field.levels[-1, LEVEL.TILE_M]
    only_finest = field.values.copy()
    only_finest[:-1] = 0.0
    g = np.linspace(0.25 * tile, 0.75 * tile, 20)
    X, Y, Z = np.meshgrid(g, g, g - 0.5 * tile, indexing="ij")
    base = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    rows = []
    for shift in ((0, 0), (1, 0), (0, 1), (3, -2)):
        pts = base + [shift[0] * tile, shift[1] * tile, 0.0]
        out = np.empty_like(pts)
        sample_points(only_finest, field.levels, field.tile_keys, new_tile_cache(field.design.n_levels),
                      field.wind_ned_mps, 0.0, pts, out)
        rows.append(out.ravel())
    c = np.corrcoef(np.array(rows))
    assert np.all(np.abs(c[np.triu_indices(4, 1)]) < 0.15), c
    # and the same tile twice is the same pattern
    again = np.empty_like(base)
    sample_points(only_finest, field.levels, field.tile_keys, new_tile_cache(field.design.n_levels),
                  field.wind_ned_mps, 0.0, base, again)
    assert np.array_equal(again.ravel(), rows[0])


# --- gusts and rotary gusts of known fields (untiled boxes) ---------------------------------------

N = 128
DX = 8.0
P = N * DX


def linear_field(component: int, axis: int, gradient_per_s: float, constant=(0.0, 0.0, 0.0)) -> TurbulenceField:
    """One untiled level, box = NED: W_component = constant + gradient (x_axis - P/2), exact inside the box."""
    idx = np.arange(N)
    shape = [1, 1, 1]
    shape[axis] = N
    box = np.zeros((N, N, N, 3), dtype=np.float32)
    box[..., :] = np.asarray(constant, dtype=np.float32)
    box[..., component] += (gradient_per_s * (idx * DX - P / 2)).reshape(shape).astype(np.float32)
    values = pack_box(box)[None]
    design = FieldDesign(P, (DX,), N)
    levels = design.level_table()
    levels[:, LEVEL.TILE_M] = 0.0
    return TurbulenceField(values, levels, np.zeros(1, dtype=np.uint64), np.zeros(3), design,
                           Spectrum.VON_KARMAN, TurbulenceIntensity((1.0,) * 3, (100.0,) * 3), 0,
                           np.ones(3), np.ones(3))


def fly(field: TurbulenceField, heading_rad: float, seconds: float, span_m: float = F16_SPAN_M,
        start=(P / 2, P / 2, P / 2), wind=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The gusts (n, 6) of one aircraft flying level and straight through ``field`` at V_MPS."""
    wind = np.asarray(wind, dtype=float)
    f = TurbulenceField(field.values, field.levels, field.tile_keys, wind, field.design, field.spectrum,
                        field.intensity, 0, field.lattice_variance_m2_s2, field.band_variance_m2_s2)
    d = field.design
    filt = design_p_filter(Spectrum.VON_KARMAN, 2.0, 762.0, span_m, V_MPS, DT_S, None)
    n = int(round(seconds / DT_S))
    pos = np.array([start], dtype=float)
    R = np.stack([R_b_from_ned(0.0, 0.0, heading_rad)])
    ground = V_MPS * np.array([math.cos(heading_rad), math.sin(heading_rad), 0.0]) + wind
    out = np.zeros((1, 6))
    rec = np.empty((n, 6))
    state = np.zeros((1, N_STATE))
    p_state = np.zeros((1, filt.sections.shape[0], len(PSTATE)))
    field_arrays = Field(f.values, f.levels, f.tile_keys, new_tile_cache(d.n_levels), f.wind_ned_mps)
    rotary = Rotary(np.array([span_m]), np.array([1], dtype=np.int64), np.array([filt.gain]), filt.sections[None],
                    p_state, state, new_step_work(d.n_levels))
    for i in range(n):
        turbulence_step(field_arrays, rotary, i * DT_S, DT_S, pos, R, np.array([V_MPS]), out)
        rec[i] = out[0]
        pos[0] += ground * DT_S
    return rec


def test_a_uniform_field_gives_its_wind_and_no_rates():
    rec = fly(linear_field(2, 0, 0.0, constant=(3.0, -2.0, 1.5)), 0.3, 1.0)
    assert rec[:, TurbulenceOut.N_MPS:TurbulenceOut.D_MPS + 1] == pytest.approx(
        np.tile([3.0, -2.0, 1.5], (rec.shape[0], 1)), abs=1e-6)
    assert np.abs(rec[:, TurbulenceOut.P_RAD_S:]).max() < 1e-9


def test_a_vertical_gust_growing_to_the_right_is_read_back_and_rolls_the_air_right():
    """W_z = G y_east, flying north: the spanwise slope is G exactly, p_eff = F_p(0) G > 0 (dWz/dy)."""
    G = 0.02
    rec = fly(linear_field(2, 1, G), 0.0, 2.0)
    filt = design_p_filter(Spectrum.VON_KARMAN, 2.0, 762.0, F16_SPAN_M, V_MPS, DT_S, None)
    assert rec[:, TurbulenceOut.P_RAD_S] == pytest.approx(filt.gain * G, rel=1e-6)
    assert np.abs(rec[:, TurbulenceOut.Q_RAD_S]).max() < 1e-9
    assert np.abs(rec[:, TurbulenceOut.R_RAD_S]).max() < 1e-9
    # the gust itself is the field at the c.m.
    assert np.abs(rec[:, TurbulenceOut.D_MPS]).max() < 1e-6


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 210.0])
def test_a_gust_growing_along_the_path_is_read_back_as_pitch_and_a_sidewash_as_yaw(heading_deg):
    """W_z growing along the track: q_eff = -dWz/dx; W_y (body) growing along it: r_eff = dWy/dx,
    exact once the handbook filters' lag (4b/(pi V), 3b/(pi V): 0.08, 0.06 s) has passed (the
    start-up transient decays by 0.9 a step)."""
    G = 0.01
    psi = math.radians(heading_deg)
    along = np.array([math.cos(psi), math.sin(psi)])
    # a linear field along the heading from two axis fields: W = G (cos psi x + sin psi y)
    f = linear_field(2, 0, G * along[0])
    f.values[..., 2] += linear_field(2, 1, G * along[1]).values[..., 2]
    rec = fly(f, psi, 2.0)
    # (the field is stored in float32: differences of samples 1.25 m apart carry 1e-5 of G)
    settled = slice(int(1.2 / DT_S), None)
    assert rec[settled, TurbulenceOut.Q_RAD_S] == pytest.approx(-G, rel=1e-4)
    assert np.abs(rec[settled, TurbulenceOut.P_RAD_S]).max() < 1e-7
    # the body-y gust: W_ned = G s (-sin psi, cos psi) grows along the track, s the distance
    g = linear_field(0, 0, -math.sin(psi) * G * along[0])
    g.values[..., 0] += linear_field(0, 1, -math.sin(psi) * G * along[1]).values[..., 0]
    g.values[..., 1] += (linear_field(1, 0, math.cos(psi) * G * along[0]).values[..., 1]
                         + linear_field(1, 1, math.cos(psi) * G * along[1]).values[..., 1])
    rec = fly(g, psi, 2.0)
    assert rec[settled, TurbulenceOut.R_RAD_S] == pytest.approx(G, rel=1e-4)
    assert np.abs(rec[settled, TurbulenceOut.Q_RAD_S]).max() < 1e-7


def test_the_field_is_advected_with_the_mean_wind_and_the_gust_rates_follow_the_airspeed():
    """In a 10 m/s headwind the aircraft meets the air at V = 150 m/s relative to it: the gust it
    feels at t is the field at p - W t, and q_eff of W_z = G x is still -G."""
    G = 0.01
    field = linear_field(2, 0, G)
    rec = fly(field, 0.0, 2.0, wind=(-10.0, 0.0, 0.0))
    t = np.arange(rec.shape[0]) * DT_S
    x_air = P / 2 + V_MPS * t                      # ground speed 140 m/s, the air comes at -10 m/s
    assert rec[:, TurbulenceOut.D_MPS] == pytest.approx(G * (x_air - P / 2), abs=1e-4)
    assert rec[int(1.2 / DT_S):, TurbulenceOut.Q_RAD_S] == pytest.approx(-G, rel=1e-4)


def test_shared_turbulence_build_checks_its_inputs():
    cfg = SharedTurbulenceConfig(severity=4, seed=1)
    with pytest.raises(InputError, match="span"):
        SharedTurbulence.build(cfg, 7620.0, (0.0, 0.0, 0.0), [9.0, -1.0], [150.0, 150.0], DT_S)
    with pytest.raises(InputError, match="dt_s"):
        SharedTurbulence.build(cfg, 7620.0, (0.0, 0.0, 0.0), [9.0], [150.0], 0.0)
