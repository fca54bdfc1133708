"""The long-lived wake through the real history (pair motion: :func:`history_advance_pair`) and a real
JSBSim B747: descent, crosswind drift, the pair over the ground, weather decay, the drop rule and
thinning, and Gamma0 of a heavy on approach.

Known answers, transcribed here independently of the kernels:

* a vortex pair of circulation Gamma and spacing b0 descends at w0 = Gamma / (2 pi b0) and keeps
  its spacing (Kelvin; e.g. Saffman, *Vortex Dynamics*, 1992, Sec. 2.4);
* in a crosswind W each vortex drifts at W: lateral offset W x age;
* over a wall, an inviscid pair with its images follows 1/y^2 + 1/z^2 = const (y the half-spacing,
  z the height; Lamb, *Hydrodynamics*, 1932, Ch. VII; NOTES);
* P2P's two-phase law with Sarpkaya's onset (the transcription of tests/test_wake_decay.py);
* Gamma0 = L / (rho V b0) with L = M g in level flight (Kutta-Joukowski; the seed's Eq. 29 in
  flight form), b0 = (pi/4) b.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.physics.path_wake import (DecayLaw, DecayParameters, NodeFrame, PathWakeConfig, VortexMotion,
                                           WakeHistory, history_capacity, still_air)
from jsbsim_wake.physics.wind_profile import WindProfileConfig, WindProfileKind
from test_wake_decay import EPS_STARS, N_STARS, _gamma_ref, _onset_ref

GAMMA = 540.0                    # m^2/s, a B747-class generator at approach
B0 = math.pi / 4.0 * 64.5        # m
W0 = GAMMA / (2.0 * math.pi * B0)
T0 = B0 / W0
V = 75.0                         # m/s, flying north
DT = 0.1                         # s, one node per step


def _fly(cfg: PathWakeConfig, height_m: float, duration_s: float, ambient=None) -> tuple[WakeHistory, float]:
    """A generator flying north at V, height_m above flat ground (world: flat NED, ground at D = 0),
    a node every DT, the history moved by the pair motion at every step; returns (history, t)."""
    hist = WakeHistory(1, history_capacity(cfg, DT, True), np.array([B0]), cfg,
                       ambient if ambient is not None else still_air())
    assert hist.transport.pair
    x = np.array([1.0, 0.0, 0.0])
    steps = int(round(duration_s / DT))
    for i in range(steps + 1):
        t = i * DT
        cm = np.array([V * t, 0.0, -height_m])
        frame = NodeFrame(cm, np.eye(3), height_m, math.inf)
        if i:
            hist.advance_pair(0, t, frame)
        tips = np.array([cm + [0.0, B0 / 2, 0.0], cm + [0.0, -B0 / 2, 0.0]])
        hist.emit(0, t, tips, x, GAMMA)
    return hist, steps * DT


def _oldest(hist: WakeHistory, t: float):
    pos, t_emit, g0, g = hist.nodes(0, t)
    return pos[-1], t - t_emit[-1], g0[-1], g[-1]


def test_descent_out_of_ground_effect_is_w0_with_b0_constant():
    cfg = PathWakeConfig(history_s=60.0, decay=DecayLaw.NONE, motion=VortexMotion.PAIR)
    hist, t = _fly(cfg, 2000.0, 60.0)
    pos, t_emit, _, _ = hist.nodes(0, t)
    ages = t - t_emit
    for k in range(1, len(ages)):
        right, left = pos[k]
        descent = 0.5 * (right[2] + left[2]) - (-2000.0)
        assert descent / ages[k] == pytest.approx(W0, rel=0.02)
        assert np.linalg.norm(right - left) == pytest.approx(B0, rel=1e-9)
    assert ages[-1] >= 59.0


def test_crosswind_drift_is_wind_times_age():
    cross = 6.0    # m/s from the west (towards east), the generator flies north
    amb = still_air((0.0, cross, 0.0))
    cfg = PathWakeConfig(history_s=60.0, decay=DecayLaw.NONE, motion=VortexMotion.PAIR)
    hist, t = _fly(cfg, 2000.0, 60.0, amb)
    pos, t_emit, _, _ = hist.nodes(0, t)
    ages = t - t_emit
    for k in range(1, len(ages)):
        drift = 0.5 * (pos[k, 0, 1] + pos[k, 1, 1])
        assert drift == pytest.approx(cross * ages[k], rel=0.01)


def test_pair_over_the_ground_follows_the_image_vortex_invariant():
    """Inviscid (decay none), from z0 = b0: every node keeps 1/y^2 + 1/z^2 of its emission within 2 %,
    and the pair stops descending near the closed form's asymptote z -> (4/b0^2 + 1/z0^2)^(-1/2)."""
    z0 = B0
    cfg = PathWakeConfig(history_s=120.0, decay=DecayLaw.NONE, ground=True, motion=VortexMotion.PAIR)
    hist, t = _fly(cfg, z0, 120.0)
    pos, t_emit, _, _ = hist.nodes(0, t)
    invariant0 = 1.0 / (B0 / 2) ** 2 + 1.0 / z0 ** 2
    for k in range(1, len(t_emit)):
        right, left = pos[k]
        y = 0.5 * np.linalg.norm(right[:2] - left[:2])
        z = -0.5 * (right[2] + left[2])
        assert 1.0 / y ** 2 + 1.0 / z ** 2 == pytest.approx(invariant0, rel=0.02)
    right, left = pos[-1]
    z_end = -0.5 * (right[2] + left[2])
    assert (t - t_emit[-1]) / T0 > 3.0
    assert z_end == pytest.approx(invariant0 ** -0.5, rel=0.05)
    assert 0.5 * np.linalg.norm(right[:2] - left[:2]) > 2.0 * B0 / 2      # it spread


@pytest.mark.parametrize("eps_star", EPS_STARS)
@pytest.mark.parametrize("n_star", N_STARS)
def test_weather_decay_through_the_history_matches_the_two_phase_law(eps_star, n_star):
    eps = (eps_star * W0) ** 3 / B0
    n = n_star / T0
    p = DecayParameters()
    cfg = PathWakeConfig(history_s=180.0, decay=DecayLaw.P2P_WEATHER, decay_parameters=p,
                         motion=VortexMotion.PAIR)
    hist, t = _fly(cfg, 2000.0, 180.0, still_air(edr_m2_s3=eps, brunt_vaisala_per_s=n))
    t2 = _onset_ref(eps_star, n_star)
    _, t_emit, g0, g = hist.nodes(0, t)
    idx = [(int(hist.head[0]) - k) % hist.capacity for k in range(int(hist.count[0]))]
    # a node's circulation is that of its last move (every 0.1 s young, every 1 s old)
    ages = hist.t_moved[0, idx] - t_emit
    ref = GAMMA * _gamma_ref(ages / T0, p.a, p.radius_star, p.nu1_star, p.nu2_star, t2)
    live = ref >= 0.01 * GAMMA
    np.testing.assert_allclose(g[live], ref[live], rtol=1e-9, atol=1e-9 * GAMMA)
    # the drop rule: nothing older than the first node below 1 % of Gamma0 is kept
    below = np.nonzero(ref < 0.01 * GAMMA)[0]
    if below.size:
        assert len(g) <= below[-1] + 1
        assert np.all(g[:-1] >= 0.0)


def test_old_nodes_are_thinned_to_the_coarse_interval():
    cfg = PathWakeConfig(history_s=180.0, decay=DecayLaw.NONE, motion=VortexMotion.PAIR)
    hist, t = _fly(cfg, 2000.0, 180.0)
    _, t_emit, _, _ = hist.nodes(0, t)
    ages = t - t_emit
    young = ages < cfg.fine_age_s
    assert np.allclose(np.diff(ages[young]), DT)
    old_gaps = np.diff(ages[~young])
    assert np.all(old_gaps > cfg.coarse_interval_s - 1e-6) and np.all(old_gaps < cfg.coarse_interval_s + 1e-6)
    assert ages[-1] > 179.0 and len(ages) <= hist.capacity


def test_a_profile_carries_each_vortex_with_the_wind_at_its_own_height():
    """A table with the wind growing with height: the higher (right) vortex of a banked pair drifts
    faster than the lower one, each at its own wind (decay none, descent off)."""
    prof = WindProfileConfig(WindProfileKind.TABLE, table=((0.0, 0.0, 0.0, 0.0), (4000.0, 0.0, 40.0, 0.0)))
    amb = still_air(profile=prof)
    cfg = PathWakeConfig(history_s=20.0, decay=DecayLaw.NONE, descent=False, motion=VortexMotion.PAIR)
    hist = WakeHistory(1, history_capacity(cfg, DT, True), np.array([B0]), cfg, amb)
    x = np.array([1.0, 0.0, 0.0])
    for i in range(201):
        t = i * DT
        cm = np.array([V * t, 0.0, -2000.0])
        frame = NodeFrame(cm, np.eye(3), 2000.0, math.inf)
        if i:
            hist.advance_pair(0, t, frame)
        hist.emit(0, t, np.array([cm + [0, B0 / 2, -10.0], cm + [0, -B0 / 2, 10.0]]), x, GAMMA)
    pos, t_emit, _, _ = hist.nodes(0, 20.0)
    age = 20.0 - t_emit[-1]
    assert pos[-1, 0, 1] - B0 / 2 == pytest.approx(40.0 * 2010.0 / 4000.0 * age, rel=1e-9)
    assert pos[-1, 1, 1] + B0 / 2 == pytest.approx(40.0 * 1990.0 / 4000.0 * age, rel=1e-9)


def test_the_seeded_past_descends_and_drifts_as_the_flown_one():
    """A straight, steady past of 180 s laid at once (the run's start): every node w0 x age lower,
    crosswind x age aside, with the fine-then-coarse spacing of the thinned history."""
    cross = 4.0
    cfg = PathWakeConfig(history_s=180.0, decay=DecayLaw.NONE, motion=VortexMotion.PAIR)
    hist = WakeHistory(1, history_capacity(cfg, DT, True), np.array([B0]), cfg, still_air((0.0, cross, 0.0)))
    cm = np.array([0.0, 0.0, -2000.0])
    tips = np.array([cm + [0.0, B0 / 2, 0.0], cm + [0.0, -B0 / 2, 0.0]])
    hist.seed_straight_pair(0, 0.0, tips, np.array([1.0, 0.0, 0.0]), V, GAMMA,
                            NodeFrame(cm, np.eye(3), 2000.0, math.inf))
    pos, t_emit, _, _ = hist.nodes(0, 0.0)
    ages = -t_emit
    assert ages[-1] == pytest.approx(180.0)
    for k in range(1, len(ages)):
        mid = 0.5 * (pos[k, 0] + pos[k, 1])
        assert mid[2] + 2000.0 == pytest.approx(W0 * ages[k], rel=1e-6)
        assert mid[1] == pytest.approx(0.0, abs=1e-6)    # the aircraft drifted with the same wind
        assert mid[0] == pytest.approx(-V * ages[k], rel=1e-9)
    # and the thinning of the run keeps that past: a few seconds on, every coarse node is still there
    n_seeded = int(hist.count[0])
    x = np.array([1.0, 0.0, 0.0])
    for i in range(1, 31):
        t = i * DT
        c = cm + np.array([V * t, 0.0, 0.0])
        hist.advance_pair(0, t, NodeFrame(c, np.eye(3), 2000.0, math.inf))
        hist.emit(0, t, np.array([c + [0.0, B0 / 2, 0.0], c + [0.0, -B0 / 2, 0.0]]), x, GAMMA)
    _, t_emit, _, _ = hist.nodes(0, 3.0)
    ages = 3.0 - t_emit
    assert int(hist.count[0]) >= n_seeded - 4
    assert ages[-1] > 179.0
    # one per coarse interval (up to two at the seam, where a bin's newest node is still young)
    assert np.all(np.diff(ages[ages >= cfg.fine_age_s]) <= 2.0 * cfg.coarse_interval_s + 1e-6)
