"""Known answers for the coupling core (Dogan et al. 2005)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.physics.averaging import GRADIENT_NAMES, Weighting, combine, weight_coefficients
from jsbsim_wake.physics.coupling import (CouplingModel, GeneratorState, ReceiverState,
                                          circulation_from_lift_coefficient, effective_wake)
from jsbsim_wake.physics.frames import R_b_from_ned, euler_from_R_b_from_ned
from jsbsim_wake.physics.geometry import Geometry, sample_segments_b
from jsbsim_wake.physics.vortex import VortexModel, VortexSpec

from reference_wake import half_line_averages

DEG = math.pi / 180.0
B = 0.8796                     # paper aircraft span, m (Appendix)
V = 19.8171                    # tunnel speed, m/s
PAPER = Geometry(span_m=B, mean_chord_m=0.6744, sweep_rad=30 * DEG, body_aft_m=0.25,
                 body_fwd_m=0.75, body_half_height_m=0.06)
GAMMA = circulation_from_lift_coefficient(0.062369 + 0.0365 * 8, V, 0.6744)

MODELS = {
    "hvm": VortexSpec(VortexModel.HVM),
    "lamb_oseen": VortexSpec(VortexModel.LAMB_OSEEN, viscosity_m2_s=1.4607e-5),
    "modified_hvm": VortexSpec(VortexModel.MODIFIED_HVM),
    "kurylowich": VortexSpec(VortexModel.KURYLOWICH, core_coefficient_m_per_sqrt_s=0.52),
    "burnham": VortexSpec(VortexModel.BURNHAM, core_coefficient_m_per_sqrt_s=0.52),
}


def tunnel_pair(y_over_b: float, z_over_b: float = 0.0, geometry: Geometry = PAPER,
                theta_deg: float = 8.0):
    """The wind-tunnel set-up of Sec. VI.B: trail model 2b behind, both at theta."""
    gen = GeneratorState(geometry, [0.0, 0.0, 0.0], [0.0, theta_deg * DEG, 0.0], theta_deg * DEG,
                         0.0, V, GAMMA)
    rx = ReceiverState(geometry, [-2 * B, y_over_b * B, z_over_b * B], [0.0, theta_deg * DEG, 0.0])
    return rx, gen


def all_outputs(res) -> np.ndarray:
    return np.concatenate([res.wind_b_mps, res.gradients_per_s, res.rates_rad_s])


# --- Sec. VI.A: the analytic check ------------------------------------------------

def _in_plane_vortex_p_eff(sign: float, Y: float, gamma: float, b: float) -> float:
    """One-term p_eff of one in-plane vortex at lateral position Y (Eqs. 51-55)."""
    w2 = sign * gamma / (math.pi * b) * math.log(abs(Y / (Y - b / 2)))
    w1 = sign * gamma / (math.pi * b) * math.log(abs((Y + b / 2) / Y))
    return (w2 - w1) / (b / 2)


def test_analytic_check_hvm_p_eff_0p183144():
    """A vortex one span right of an unswept wing: p_eff = 2G/(pi b^2)(2 ln2 - ln3)."""
    b, gamma = 1.0, 3.0
    rx_geo = Geometry(span_m=b, mean_chord_m=0.2, body_aft_m=0.5, body_fwd_m=0.5, body_half_height_m=0.05)
    # generator far ahead, its right filament at y = +b; its left filament at y = -3b
    gen_geo = Geometry(span_m=4 * b, mean_chord_m=0.5, body_aft_m=1, body_fwd_m=1,
                       body_half_height_m=0.1, span_factor=1.0)
    gen = GeneratorState(gen_geo, [10 * b, -b, 0.0], [0, 0, 0], 0.0, 0.0, 20.0, gamma)
    rx = ReceiverState(rx_geo, [0, 0, 0], [0, 0, 0])
    res = effective_wake(rx, [gen], CouplingModel(VortexSpec(VortexModel.HVM), rate_terms=1))
    p_left = _in_plane_vortex_p_eff(-1.0, -3 * b, gamma, b)
    p_right = res.rates_rad_s[0] - p_left
    exact = 2 * gamma / (math.pi * b**2) * (2 * math.log(2) - math.log(3))
    assert p_right == pytest.approx(exact, rel=1e-12)
    assert abs(p_right * b**2 / gamma - 0.183144) < 1e-6
    # the induced roll of Eq. 57 against strip theory, Eq. 50 (within 3%, as the paper says)
    cl_alpha = 2 * math.pi
    cl_ours = (-cl_alpha / 6) * (p_right * b / (2 * 20.0))
    cl_strip = (-gamma * cl_alpha / (2 * math.pi * 20.0 * b)) * (-1 + math.log(3))
    assert cl_ours == pytest.approx(-0.0153 * gamma * cl_alpha / (20.0 * b), rel=5e-3)
    assert cl_ours == pytest.approx(cl_strip, rel=0.03)


# --- accuracy: closed forms and core-resolving quadrature against adaptive quadrature --

CASES = [
    ("formation y=0.75b", 0.75, 0.0),
    ("tip behind tip y=0.39b", 0.39, 0.0),
    ("abreast of centre y=0", 0.0, 0.0),
    ("above y=0.5b z=-0.2b", 0.5, -0.2),
    ("filament crosses the body-z line", 0.5 * PAPER.effective_span_m * math.cos(30 * DEG) / B, 0.0),
]
#: cases in which a filament crosses a sample line exactly: hvm is then a principal value,
#: which adaptive quadrature cannot serve as a reference (see the dedicated test below)
CROSSING = {"abreast of centre y=0", "filament crosses the body-z line"}


@pytest.mark.parametrize("model_name", list(MODELS))
@pytest.mark.parametrize("label,y,z", CASES)
def test_line_integrals_match_adaptive_quadrature(model_name, label, y, z):
    if model_name == "hvm" and label in CROSSING:
        pytest.skip("hvm is singular on the filament: principal value tested separately")
    model = CouplingModel(MODELS[model_name], Weighting.SCALED_1, 2)
    rx, gen = tunnel_pair(y, z)
    I0_ref, I1_ref = half_line_averages(rx, [gen], model)
    ref = np.empty(12)
    a, bta = weight_coefficients(rx.geometry, model.weighting)
    from jsbsim_wake.physics.geometry import gradient_lengths_m
    combine(I0_ref, I1_ref, a, bta, gradient_lengths_m(rx.geometry), 2, ref)
    got = all_outputs(effective_wake(rx, [gen], model))
    # relative to the size of each group (wind, gradients, rates)
    for sl in (slice(0, 3), slice(3, 9), slice(9, 12)):
        scale = np.max(np.abs(ref[sl]))
        assert np.max(np.abs(got[sl] - ref[sl])) <= 1e-6 * scale, (label, sl, got[sl], ref[sl])


def test_narrow_lamb_oseen_core_on_the_wing_line_is_resolved():
    """Physical viscosity: a 3 mm core crossing the wing; quadrature must not step over it."""
    geo = Geometry(span_m=B, mean_chord_m=0.6744, body_aft_m=0.25, body_fwd_m=0.75,
                   body_half_height_m=0.06)
    model = CouplingModel(MODELS["lamb_oseen"], Weighting.NONE, 2)
    gen = GeneratorState(geo, [0, 0, 0], [0, 0, 0], 0.0, 0.0, V, GAMMA)
    # receiver wing passes 1 mm from the right filament at y = b'/2 - 0.2 m
    y_tip = 0.5 * geo.effective_span_m
    rx = ReceiverState(geo, [-2 * B, y_tip - 0.2, 0.001], [0, 0, 0])
    res = effective_wake(rx, [gen], model)
    assert res.core_radius_m[0] < 0.005
    I0_ref, I1_ref = half_line_averages(rx, [gen], model)
    ref = np.empty(12)
    a, bta = weight_coefficients(geo, model.weighting)
    from jsbsim_wake.physics.geometry import gradient_lengths_m
    combine(I0_ref, I1_ref, a, bta, gradient_lengths_m(geo), 2, ref)
    got = all_outputs(res)
    for sl in (slice(0, 3), slice(3, 9), slice(9, 12)):
        assert np.max(np.abs(got[sl] - ref[sl])) <= 1e-6 * np.max(np.abs(ref[sl]))


def test_hvm_principal_value_when_the_filament_lies_on_the_line():
    """d(s) = (s - 0.3, 0): int G d_y = PV int ds/(s - 0.3) = ln(0.7/0.3)."""
    from jsbsim_wake.physics.line_integrals import line_moments
    m = np.zeros(4)
    line_moments(-0.3, 0.0, 1.0, 0.0, 0, 0.0, m)
    L = math.log(0.7 / 0.3)
    assert m[0] == pytest.approx(L, rel=1e-13)
    assert m[2] == pytest.approx(1.0 + 0.3 * L, rel=1e-13)
    assert m[1] == 0.0 and m[3] == 0.0
    # the same through scipy's Cauchy-weighted quadrature, an independent PV
    from scipy.integrate import quad
    assert quad(lambda s: 1.0, 0, 1, weight="cauchy", wvar=0.3)[0] == pytest.approx(m[0], rel=1e-10)


def test_closed_forms_against_quadrature_over_random_lines():
    """hvm and burnham closed forms, and the Gaussian windows, on 400 random lines."""
    from scipy.integrate import quad
    from jsbsim_wake.physics.line_integrals import line_moments
    rng = np.random.default_rng(7)
    worst = {0: 0.0, 1: 0.0}
    for i in range(400):
        family = i % 2
        d0 = rng.normal(size=2) * 10 ** rng.uniform(-3, 1)
        e = rng.normal(size=2) * 10 ** rng.uniform(-4, 0.5)
        c = (10 ** rng.uniform(-6, 0)) ** 2 if (family == 1 or i % 3) else 0.0
        m = np.zeros(4)
        line_moments(d0[0], d0[1], e[0], e[1], family, c, m)

        def G(s):
            r2 = (d0[0] + s * e[0]) ** 2 + (d0[1] + s * e[1]) ** 2
            return 1 / (r2 + c) if family == 0 else -math.expm1(-r2 / c) / r2
        a = e @ e
        s_star = -(d0 @ e) / a
        R = math.sqrt(c / a) if c > 0 else 0.0
        pts = [p for p in (s_star, s_star - R, s_star + R, s_star - 3 * R, s_star + 3 * R) if 0 < p < 1]
        ref = [quad(f, 0, 1, points=pts or None, epsabs=0, epsrel=1e-13, limit=500)[0] for f in (
            lambda s: G(s) * (d0[0] + s * e[0]), lambda s: G(s) * (d0[1] + s * e[1]),
            lambda s: s * G(s) * (d0[0] + s * e[0]), lambda s: s * G(s) * (d0[1] + s * e[1]))]
        err = np.max(np.abs(m - ref)) / np.max(np.abs(ref))
        worst[family] = max(worst[family], err)
    assert worst[0] < 1e-11 and worst[1] < 1e-8, worst


def _quad_moments(d0, e, family, c):
    """The four moments of line_integrals by adaptive quadrature (the independent reference)."""
    from scipy.integrate import quad

    def G(s):
        r2 = (d0[0] + s * e[0]) ** 2 + (d0[1] + s * e[1]) ** 2
        return 1 / (r2 + c) if family == 0 else -math.expm1(-r2 / c) / r2
    a = e[0] ** 2 + e[1] ** 2
    s_star = -(d0[0] * e[0] + d0[1] * e[1]) / a
    pts = [s_star] if 0 < s_star < 1 else None
    return np.array([quad(f, 0, 1, points=pts, epsabs=0, epsrel=1e-13, limit=500)[0] for f in (
        lambda s: G(s) * (d0[0] + s * e[0]), lambda s: G(s) * (d0[1] + s * e[1]),
        lambda s: s * G(s) * (d0[0] + s * e[0]), lambda s: s * G(s) * (d0[1] + s * e[1]))])


@pytest.mark.parametrize("rho", [8.0, 16.0, 64.0])
def test_far_pole_rules_at_their_switch_points(rho):
    """hvm lines whose pole sits just outside each Bernstein ellipse where the rule drops to fewer points."""
    from jsbsim_wake.physics.line_integrals import RATIONAL, line_moments
    worst = 0.0
    for r in (rho * 1.0001, rho * 0.9999):
        A, Bm = 0.5 * (r + 1 / r), 0.5 * (r - 1 / r)
        for theta in np.linspace(0.05, math.pi - 0.05, 9):
            # pole z = A cos(theta) + i B sin(theta) on [-1, 1]  <->  s* = (1 + x)/2, height y/2 on [0, 1]
            s_star, h = 0.5 * (1 + A * math.cos(theta)), 0.5 * Bm * math.sin(theta)
            d0, e = (-s_star, h), (1.0, 0.0)
            m = np.zeros(4)
            line_moments(d0[0], d0[1], e[0], e[1], RATIONAL, 0.0, m)
            ref = _quad_moments(d0, e, RATIONAL, 0.0)
            worst = max(worst, np.max(np.abs(m - ref)) / np.max(np.abs(ref)))
    assert worst < 1e-12, worst


@pytest.mark.parametrize("half_piece_R", [0.1, 0.5, 1.0])
def test_gaussian_piece_rules_at_their_switch_points(half_piece_R):
    """Gaussian pieces of the longest length each rule takes, at every offset from the core."""
    from jsbsim_wake.physics.line_integrals import GAUSSIAN, line_moments
    c = 0.04                                   # R = 0.2 m
    R = math.sqrt(c)
    length = 2 * half_piece_R * R              # one piece: the line starts at or past the closest approach
    worst = 0.0
    for h in (0.0, 0.01 * R, 0.3 * R, R, 3 * R):
        for start in (0.0, 0.5 * R, 2 * R, 4 * R):
            d0, e = (h, start), (0.0, length)
            m = np.zeros(4)
            line_moments(d0[0], d0[1], e[0], e[1], GAUSSIAN, c, m)
            ref = _quad_moments(d0, e, GAUSSIAN, c)
            worst = max(worst, np.max(np.abs(m - ref)) / np.max(np.abs(ref)))
    assert worst < 2e-9, worst


# --- symmetry, invariance, superposition, decay -------------------------------------

@pytest.mark.parametrize("model_name", ["modified_hvm", "burnham", "lamb_oseen"])
def test_mirror_symmetry(model_name):
    """y -> -y flips W_y, p and r and keeps W_x, W_z and q."""
    model = CouplingModel(MODELS[model_name], Weighting.SCALED_1, 2)
    geo = Geometry(span_m=B, mean_chord_m=0.67, sweep_rad=30 * DEG, dihedral_rad=5 * DEG,
                   x_ac_m=0.05, z_ac_m=0.02, body_aft_m=0.25, body_fwd_m=0.75, body_half_height_m=0.06)

    def case(sy):
        gen = GeneratorState(geo, [0, 0, 0], [sy * 3 * DEG, 6 * DEG, sy * 2 * DEG], 7 * DEG,
                             sy * 1.5 * DEG, V, GAMMA)
        rx = ReceiverState(geo, [-2 * B, sy * 0.6 * B, 0.05], [sy * 4 * DEG, 8 * DEG, sy * -3 * DEG])
        return effective_wake(rx, [gen], model)

    a, m = case(1.0), case(-1.0)
    flip_w = np.array([1, -1, 1])
    # gradients: dWx/dy -, dWx/dz +, dWy/dx -, dWy/dz -, dWz/dx +, dWz/dy -
    flip_g = np.array([-1, 1, -1, -1, 1, -1])
    flip_r = np.array([-1, 1, -1])
    np.testing.assert_allclose(m.wind_b_mps, flip_w * a.wind_b_mps, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(m.gradients_per_s, flip_g * a.gradients_per_s, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(m.rates_rad_s, flip_r * a.rates_rad_s, rtol=1e-10, atol=1e-12)
    assert abs(a.rates_rad_s[0]) > 1e-3 and abs(a.wind_b_mps[1]) > 1e-4


def _rotate_formation(state, Q):
    R = R_b_from_ned(*state.euler_rad) @ Q.T
    return Q @ state.position_ned_m, np.array(euler_from_R_b_from_ned(R))


@pytest.mark.parametrize("axis_angle", [((0, 0, 1), 73.0), ((0.3, -0.5, 0.8), 25.0)])
def test_body_outputs_invariant_when_formation_rotates(axis_angle):
    axis, angle = np.array(axis_angle[0], float), axis_angle[1] * DEG
    axis /= np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Q = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    model = CouplingModel.paper_best()
    rx, gen = tunnel_pair(0.7, 0.1)
    base = effective_wake(rx, [gen], model)
    gp, ge = _rotate_formation(gen, Q)
    rp, re = _rotate_formation(rx, Q)
    gen2 = GeneratorState(gen.geometry, gp, ge, gen.alpha_rad, gen.beta_rad, V, GAMMA)
    rx2 = ReceiverState(rx.geometry, rp, re)
    rot = effective_wake(rx2, [gen2], model)
    np.testing.assert_allclose(all_outputs(rot), all_outputs(base), rtol=1e-9, atol=1e-12)


def test_superposition_over_generators():
    model = CouplingModel(MODELS["burnham"], Weighting.LINEAR_1_2, 2)
    rx, g1 = tunnel_pair(0.8)
    g2 = GeneratorState(PAPER, [1.5 * B, -1.1 * B, 0.1], [0.02, 7 * DEG, 0.05], 7.5 * DEG, 0.01, V, 1.7)
    both = effective_wake(rx, [g1, g2], model)
    one, two = effective_wake(rx, [g1], model), effective_wake(rx, [g2], model)
    np.testing.assert_allclose(all_outputs(both), all_outputs(one) + all_outputs(two), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(both.vortex_age_s, [one.vortex_age_s[0], two.vortex_age_s[0]])


@pytest.mark.parametrize("model_name", ["hvm", "modified_hvm", "burnham"])
def test_far_field_decay(model_name):
    """Far to the side the pair is a 2-D dipole: |W| ~ 1/Y^2, rates ~ 1/Y^3."""
    model = CouplingModel(MODELS[model_name], Weighting.NONE, 2)
    r1 = effective_wake(*_lateral(40.0), model)
    r2 = effective_wake(*_lateral(80.0), model)
    w1, w2 = np.linalg.norm(r1.wind_b_mps), np.linalg.norm(r2.wind_b_mps)
    p1, p2 = np.linalg.norm(r1.rates_rad_s), np.linalg.norm(r2.rates_rad_s)
    assert w1 / w2 == pytest.approx(4.0, rel=0.01)
    assert p1 / p2 == pytest.approx(8.0, rel=0.02)
    assert w2 < 1e-3 * GAMMA / B


def _lateral(y_over_b):
    rx, gen = tunnel_pair(y_over_b, theta_deg=0.0)
    return rx, [gen]


# --- vortex age, signs, and the core-radius laws ------------------------------------

def test_vortex_age_and_nothing_when_abreast_or_ahead():
    model = CouplingModel.paper_best()
    rx, gen = tunnel_pair(0.75)
    res = effective_wake(rx, [gen], model)
    assert res.vortex_age_s[0] == pytest.approx(2 * B / V, rel=1e-12)
    assert res.core_radius_m[0] / math.sqrt(res.vortex_age_s[0]) == pytest.approx(0.84, abs=0.005)
    for x in (0.0, 0.5 * B):
        ahead = ReceiverState(PAPER, [x, 0.75 * B, 0.0], [0, 8 * DEG, 0])
        r = effective_wake(ahead, [gen], model)
        assert r.vortex_age_s[0] <= 0.0
        assert np.all(all_outputs(r) == 0.0)
        assert r.core_radius_m[0] == 0.0


def test_kurylowich_core_radius_law():
    spec = MODELS["kurylowich"]
    assert spec.core_radius_m(0.09, GAMMA) == pytest.approx(0.52 * 0.3)
    spec_lo = MODELS["lamb_oseen"]
    assert spec_lo.core_radius_m(0.09, GAMMA) == pytest.approx(2.24 * math.sqrt(1.4607e-5 * 0.09))


def test_physical_signs_behind_and_beside_the_leader():
    """Downwash behind the leader, upwash at formation spacing, roll towards the leader."""
    model = CouplingModel.paper_best()
    behind = effective_wake(*tunnel_pair(0.0)[:1], [tunnel_pair(0.0)[1]], model)
    assert behind.wind_b_mps[2] > 0.1           # down (z down, air moving down)
    beside = effective_wake(*tunnel_pair(0.85)[:1], [tunnel_pair(0.85)[1]], model)
    assert beside.wind_b_mps[2] < -0.1          # upwash
    half = effective_wake(*tunnel_pair(0.5)[:1], [tunnel_pair(0.5)[1]], model)
    # right wing (outboard) in upwash, left in downwash: dWz/dy < 0, p_eff < 0, so
    # p_aero = -p_eff > 0 and C_lp < 0 give a rolling moment to the left, towards the leader
    assert half.gradient("dWz_dy") < 0 and half.rates_rad_s[0] < 0
    mirrored = effective_wake(*tunnel_pair(-0.5)[:1], [tunnel_pair(-0.5)[1]], model)
    assert mirrored.rates_rad_s[0] > 0


# --- weighting schemes against a hand-computed linear field ------------------------

def _linear_field_integrals(geometry: Geometry, G: np.ndarray):
    """I0 and I1 of W = G r (r the body-frame point) on each half-line, exactly."""
    segs = sample_segments_b(geometry)
    I0 = np.array([G @ (p0 + (p1 - p0) / 2) for p0, p1 in segs])
    I1 = np.array([G @ (p0 / 2 + (p1 - p0) / 3) for p0, p1 in segs])
    return I0, I1


@pytest.mark.parametrize("weighting", list(Weighting))
def test_weightings_on_a_linear_field(weighting):
    """Hand-computed weighted averages of W_i = c_ij x_j on an unswept aircraft.

    For a half-line of length L and scale S, int_0^L (alpha + beta' x/S) c x dx / L
    = c L (alpha/2 + beta' L/(3 S)); gradients divide the difference of the
    two halves by the stated lengths.
    """
    geo = Geometry(span_m=2.0, mean_chord_m=0.3, body_aft_m=0.5, body_fwd_m=1.5, body_half_height_m=0.2)
    c = {"xy": 0.3, "xz": -0.7, "yx": 0.11, "yz": 0.5, "zx": -0.2, "zy": 0.9}
    G = np.array([[0.0, c["xy"], c["xz"]], [c["yx"], 0.0, c["yz"]], [c["zx"], c["zy"], 0.0]])
    I0, I1 = _linear_field_integrals(geo, G)
    alpha, beta = weight_coefficients(geo, weighting)
    out = np.empty(12)
    from jsbsim_wake.physics.geometry import gradient_lengths_m
    combine(I0, I1, alpha, beta, gradient_lengths_m(geo), 2, out)

    hb, aft, fwd, hd = 1.0, 0.5, 1.5, 0.2
    a0 = 0.0 if weighting in (Weighting.LINEAR_0_1, Weighting.SCALED_0) else 1.0
    own = weighting in (Weighting.LINEAR_0_1, Weighting.LINEAR_1_2)
    w = weighting is not Weighting.NONE
    Sp, Sq, Sr = max(hb, hd), max(hd, aft, fwd), max(hb, aft, fwd)

    def avg(coef, L, S):  # average of coef * x over [0, L] with weight a0 + x/S
        return coef * L * (a0 / 2 + (L / (3 * S) if w else 0.0)) if w else coef * L / 2

    def grad(coef, L1, L2, S1, S2, den):  # half 2 on [0, L2], half 1 on [-L1, 0]
        return (avg(coef, L2, S2) - (-avg(coef, L1, S1))) / den

    exp = {
        "dWx_dy": grad(c["xy"], hb, hb, hb if own else Sr, hb if own else Sr, hb),
        "dWx_dz": grad(c["xz"], hd, hd, hd if own else Sq, hd if own else Sq, hd),
        "dWy_dx": grad(c["yx"], aft, fwd, aft if own else Sr, fwd if own else Sr, (aft + fwd) / 2),
        "dWy_dz": grad(c["yz"], hd, hd, hd if own else Sp, hd if own else Sp, hd),
        "dWz_dx": grad(c["zx"], aft, fwd, aft if own else Sq, fwd if own else Sq, (aft + fwd) / 2),
        "dWz_dy": grad(c["zy"], hb, hb, hb if own else Sp, hb if own else Sp, hb),
    }
    for i, name in enumerate(GRADIENT_NAMES):
        assert out[3 + i] == pytest.approx(exp[name], rel=1e-12), name
    if weighting is Weighting.NONE:   # unweighted averages recover a linear gradient exactly...
        np.testing.assert_allclose(out[3:9], [c[k] for k in ("xy", "xz", "yx", "yz", "zx", "zy")],
                                   rtol=1e-12)
    # ... and the wind itself is never weighted: a linear field averages to its value at the
    # centroid of the lines
    assert out[0] == pytest.approx(0.0, abs=1e-15)
    assert out[1] == pytest.approx(0.25 * c["yx"] * (fwd - aft) / 2, rel=1e-12)
    assert out[2] == pytest.approx(0.25 * c["zx"] * (fwd - aft) / 2, rel=1e-12)
    # rates: two-term and one-term forms, Eqs. 44-48
    g = dict(zip(GRADIENT_NAMES, out[3:9]))
    np.testing.assert_allclose(out[9:], [g["dWz_dy"] - g["dWy_dz"], g["dWx_dz"] - g["dWz_dx"],
                                         g["dWy_dx"] - g["dWx_dy"]], rtol=1e-12)
    combine(I0, I1, alpha, beta, gradient_lengths_m(geo), 1, out)
    np.testing.assert_allclose(out[9:], [g["dWz_dy"], -g["dWz_dx"], g["dWy_dx"] - g["dWx_dy"]], rtol=1e-12)


def test_paper_weight_tables_match_eqs_40_to_43():
    """The wind-tunnel model's weights: L_F = 1, body x from -L_F/4 to 3L_F/4."""
    cl = math.cos(30 * DEG)
    a, b = weight_coefficients(PAPER, Weighting.SCALED_1)
    # Eq. 43: f_xy = 1 + |a cos L| / (3L_F/4), f_zy = 1 + |a cos L|/(b/2)
    assert a[1, 0] == 1 and b[1, 0] == pytest.approx((B / 2) * cl / 0.75)
    assert b[1, 2] == pytest.approx(cl)
    # f_z1x = 1 + |x|/(3 L_F/4) on the aft line (length L_F/4): beta = 0.25/0.75
    assert b[2, 2] == pytest.approx(0.25 / 0.75) and b[3, 2] == pytest.approx(1.0)
    a1, b1 = weight_coefficients(PAPER, Weighting.LINEAR_0_1)
    assert a1[2, 2] == 0 and b1[2, 2] == pytest.approx(1.0)  # Eq. 40: f_z1x = |x|/(L_F/4)
