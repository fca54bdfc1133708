"""Transport of each vortex of a pair on its own (cross plane, RK4): descent out of ground effect,
drift in a crosswind, the inviscid pair over the ground against its closed-form path, the stalling
upwind vortex, shear, unequal circulations.

Closed forms transcribed here, independently of the kernels:

* a pair of spacing b and circulations +-Gamma descends at w = Gamma/(2 pi b) with b constant;
* a uniform wind adds its velocity to both vortices (Galilean invariance): lateral drift = V t;
* over a wall (images), a vortex of the pair follows 1/y^2 + 1/z^2 = 4/b0^2 + 1/z0^2, y its
  distance from the mid-plane (the vortex in a right-angled corner; Lamb, Hydrodynamics, Ch. VII);
* two vortices Gamma_1 + Gamma_2 != 0 at distance d orbit their centre of vorticity at
  Omega = (Gamma_1 + Gamma_2) / (2 pi d^2), d constant.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.physics.path_wake.transport import (GroundEffect, PairColumn, integrate_pair,
                                                     lateral_axis_ned, node_velocities_ned, pair_rates,
                                                     pair_state)
from jsbsim_wake.physics.wind_profile import WindProfileConfig, WindProfileKind

# a B747-class generator at approach: Gamma0 ~ 540 m^2/s, b0 = pi/4 * 64.5 m
GAMMA = 540.0
B0 = math.pi / 4.0 * 64.5
W0 = GAMMA / (2.0 * math.pi * B0)
T0 = B0 / W0
NORTH = np.array([1.0, 0.0, 0.0])
CALM = WindProfileConfig().kernel()
FREE = GroundEffect(False, 0.0)
GROUND = GroundEffect(True, 0.0)


def _run(state0, ground, profile, t_end_s, dt_s=0.05, gamma_right=GAMMA, gamma_left=-GAMMA, along=NORTH):
    n = int(round(t_end_s / dt_s))
    out = np.empty((n + 1, 4))
    integrate_pair(state0, np.full(n, gamma_right), np.full(n, gamma_left), ground, profile,
                   lateral_axis_ned(np.asarray(along, float)), dt_s, out)
    return out, np.arange(n + 1) * dt_s


def test_lateral_axis_is_to_the_right_of_the_flight_direction():
    assert np.allclose(lateral_axis_ned(np.array([1.0, 0.0, 0.0])), [0.0, 1.0, 0.0])
    assert np.allclose(lateral_axis_ned(np.array([0.0, 1.0, 0.0])), [-1.0, 0.0, 0.0])
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    assert np.allclose(lateral_axis_ned(np.array([c, s, -0.1])), [-s, c, 0.0])


@pytest.mark.parametrize("ground", [FREE, GroundEffect(True, 0.0)], ids=["no_ground", "ground_50_b0_below"])
def test_out_of_ground_effect_descent_is_w0_and_the_spacing_constant(ground):
    """No wind, no turbulence: descent speed within 2 % of w0 = Gamma/(2 pi b0), b0 constant."""
    z0 = 50.0 * B0
    out, t = _run(pair_state(B0 / 2, z0, -B0 / 2, z0), ground, CALM, 60.0)
    w = (z0 - out[-1, PairColumn.Z_RIGHT]) / t[-1]
    err = abs(w / W0 - 1.0)
    tol = 1e-9 if ground is FREE else 2e-3   # the images 50 b0 below: (b0 / 2 z)^2 ~ 1e-4
    assert err < 0.02 and err < tol, err
    spacing = out[:, PairColumn.Y_RIGHT] - out[:, PairColumn.Y_LEFT]
    assert np.max(np.abs(spacing - B0)) < (1e-9 if ground is FREE else 2e-3 * B0)
    assert np.allclose(out[:, PairColumn.Z_RIGHT], out[:, PairColumn.Z_LEFT], atol=1e-9)


def test_core_regularisation_slows_the_descent_as_its_kernel_says():
    """With the rational core r_c the mutual speed is Gamma b0 / (2 pi (b0^2 + r_c^2))."""
    rc = 0.1 * B0
    out, t = _run(pair_state(B0 / 2, 1e4, -B0 / 2, 1e4), GroundEffect(False, rc), CALM, 30.0)
    w = (1e4 - out[-1, PairColumn.Z_RIGHT]) / t[-1]
    assert w == pytest.approx(GAMMA * B0 / (2.0 * math.pi * (B0 ** 2 + rc ** 2)), rel=1e-9)
    assert abs(w / W0 - 1.0) < 0.02


def test_crosswind_drift_is_the_crosswind_times_the_age():
    """Heading 030, wind (3, -5, 0) m/s: crosswind V = 3 (-sin 30) - 5 cos 30 = -5.830 m/s along the
    lateral axis; both vortices drift V t within 1 % while they descend at w0."""
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    along = np.array([c, s, 0.0])
    wind = WindProfileConfig(wind_ned_mps=(3.0, -5.0, 0.0)).kernel()
    v_cross = 3.0 * -s + -5.0 * c
    assert v_cross == pytest.approx(-5.830127, abs=1e-6)
    z0 = 3000.0
    out, t = _run(pair_state(B0 / 2, z0, -B0 / 2, z0), FREE, wind, 120.0, along=along)
    for col, y0 in ((PairColumn.Y_RIGHT, B0 / 2), (PairColumn.Y_LEFT, -B0 / 2)):
        drift = out[-1, col] - y0
        assert abs(drift / (v_cross * t[-1]) - 1.0) < 0.01
    assert (z0 - out[-1, PairColumn.Z_LEFT]) / t[-1] == pytest.approx(W0, rel=1e-9)
    # the 3-D velocities of a node: the whole wind plus the descent (NED down = +w0)
    vel = np.empty((2, 3))
    node_velocities_ned(out[-1], GAMMA, -GAMMA, FREE, wind, lateral_axis_ned(along), vel)
    assert np.allclose(vel[0], [3.0, -5.0, W0], atol=1e-9) and np.allclose(vel[1], [3.0, -5.0, W0], atol=1e-9)


@pytest.mark.parametrize("z0_b0", [1.0, 2.0, 4.0])
def test_inviscid_pair_over_the_ground_follows_the_closed_form(z0_b0):
    """1/y^2 + 1/z^2 = const within 2 % (measured: 1e-12), the descent stops at
    z_inf = (4/b0^2 + 1/z0^2)^(-1/2) (about b0/2) and the pair spreads."""
    z0 = z0_b0 * B0
    out, t = _run(pair_state(B0 / 2, z0, -B0 / 2, z0), GROUND, CALM, 30.0 * T0, dt_s=0.1)
    y = out[:, PairColumn.Y_RIGHT]
    z = out[:, PairColumn.Z_RIGHT]
    c = 4.0 / B0 ** 2 + 1.0 / z0 ** 2
    z_analytic = 1.0 / np.sqrt(c - 1.0 / y ** 2)          # z on the closed-form path at the computed y
    assert np.max(np.abs(z / z_analytic - 1.0)) < 0.02
    assert np.max(np.abs(z / z_analytic - 1.0)) < 1e-9
    z_inf = c ** -0.5
    assert z.min() >= z_inf * (1.0 - 1e-9)
    assert z[-1] == pytest.approx(z_inf, rel=0.01)
    assert 0.44 * B0 < z_inf <= 0.5 * B0
    assert y[-1] > 5.0 * B0                                # spreading
    # mirror symmetry of the two vortices in calm air
    assert np.allclose(out[:, PairColumn.Y_LEFT], -y, atol=1e-9)
    assert np.allclose(out[:, PairColumn.Z_LEFT], z, atol=1e-9)
    # the vertical speed at the end is nearly zero (stopped descending)
    vz_end = (z[-1] - z[-11]) / (t[-1] - t[-11])
    assert abs(vz_end) < 0.01 * W0


def test_upwind_vortex_stalls_in_a_crosswind_near_the_ground():
    """Its image drives the upwind vortex upwind at Gamma/(4 pi z): in the crosswind V = Gamma /
    (4 pi z_inf) it hangs over the same ground (the runway-stall hazard) while the downwind one runs
    off at 2 V; in half that wind it creeps upwind, in twice that wind it is blown downwind."""
    z0 = 2.0 * B0
    z_inf = (4.0 / B0 ** 2 + 1.0 / z0 ** 2) ** -0.5
    v_stall = GAMMA / (4.0 * math.pi * z_inf)
    speeds = {}
    for factor in (0.5, 1.0, 2.0):
        # wind from the west (towards east = +lateral for a northbound filament): the left vortex is upwind
        wind = WindProfileConfig(wind_ned_mps=(0.0, factor * v_stall, 0.0)).kernel()
        out, t = _run(pair_state(B0 / 2, z0, -B0 / 2, z0), GROUND, wind, 40.0 * T0, dt_s=0.1)
        k = int(round(2.0 * T0 / 0.1))
        v_up = (out[-1, PairColumn.Y_LEFT] - out[-1 - k, PairColumn.Y_LEFT]) / (k * 0.1)
        v_down = (out[-1, PairColumn.Y_RIGHT] - out[-1 - k, PairColumn.Y_RIGHT]) / (k * 0.1)
        speeds[factor] = (v_up, v_down)
    v_up, v_down = speeds[1.0]
    assert abs(v_up) < 0.05 * v_stall, v_up
    assert v_down == pytest.approx(2.0 * v_stall, rel=0.05)
    assert speeds[0.5][0] < -0.4 * v_stall        # creeps upwind
    assert speeds[2.0][0] > 0.9 * v_stall         # blown downwind


def test_each_vortex_moves_with_the_wind_at_its_own_height():
    """Log-law crosswind, no circulation: each vortex drifts at W(z) of its own height; with
    circulation the lower (slower) vortex falls behind and the pair tilts."""
    wind = WindProfileConfig(kind=WindProfileKind.LOG, wind_ned_mps=(0.0, 6.0, 0.0),
                             roughness_length_m=0.05).kernel()
    hand = {30.0: 6.0 * math.log(30.0 / 0.05) / math.log(10.0 / 0.05),
            80.0: 6.0 * math.log(80.0 / 0.05) / math.log(10.0 / 0.05)}
    out, t = _run(pair_state(0.0, 80.0, 0.0, 30.0), FREE, wind, 20.0, gamma_right=0.0, gamma_left=0.0)
    assert out[-1, PairColumn.Y_RIGHT] == pytest.approx(hand[80.0] * t[-1], rel=1e-12)
    assert out[-1, PairColumn.Y_LEFT] == pytest.approx(hand[30.0] * t[-1], rel=1e-12)
    rates = np.empty(4)
    pair_rates(pair_state(B0 / 2, 60.0, -B0 / 2, 40.0), GAMMA, -GAMMA, FREE, wind,
               lateral_axis_ned(NORTH), rates)
    # the lower (left) vortex is carried more slowly than the upper one
    assert rates[PairColumn.Y_LEFT] < rates[PairColumn.Y_RIGHT]


def test_unequal_circulations_orbit_the_centre_of_vorticity():
    """Gamma_R = 540, Gamma_L = -270 m^2/s (P2P lets the two differ): d constant, the centre of
    vorticity fixed, angular rate (Gamma_R + Gamma_L) / (2 pi d^2) counterclockwise."""
    gr, gl = GAMMA, -0.5 * GAMMA
    z0 = 5000.0
    out, t = _run(pair_state(B0 / 2, z0, -B0 / 2, z0), FREE, CALM, 200.0, gamma_right=gr, gamma_left=gl)
    yr, zr, yl, zl = (out[:, c] for c in PairColumn)
    d = np.hypot(yr - yl, zr - zl)
    assert np.max(np.abs(d - B0)) < 1e-8
    yc = (gr * yr + gl * yl) / (gr + gl)
    zc = (gr * zr + gl * zl) / (gr + gl)
    assert np.max(np.abs(yc - yc[0])) < 1e-7 and np.max(np.abs(zc - zc[0])) < 1e-7
    omega = (gr + gl) / (2.0 * math.pi * B0 ** 2)
    angle = np.unwrap(np.arctan2(zr - zl, yr - yl))
    assert (angle[-1] - angle[0]) / t[-1] == pytest.approx(omega, rel=1e-8)
