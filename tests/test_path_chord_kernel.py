"""The path wake's evaluation against an independent reference, in physical units.

* The fused chord kernel (:func:`~jsbsim_wake.physics.path_wake.chord_line_integrals`: one
  chord on all six half-lines) takes the same Gauss-Legendre rule as the per-line
  quadrature (:func:`~jsbsim_wake.physics.path_wake.segment_line_integrals`): equal to
  rounding, for every core family, in and out of the core.
* The whole evaluation (merging, culling, the far rule) against the brute-force numpy
  reference of the bench (:func:`jsbsim_wake.bench.path.reference_outputs`: every native
  segment, 250 panels of 8 Gauss-Legendre points per half-line), on the geometries the
  project flies: the racetrack refuelling in contact (180 s of history in a turn), the
  approach encounter 2 and 3 NM behind a heavy (180 s, pair motion over the ground, weather
  decay), a receiver in a vortex core, and a receiver crossing the wake.
  Tolerance of each output: an absolute part (effective wind 1e-4 m/s, gradients 2e-5 1/s,
  effective rates 1e-5 rad/s) plus 3e-4 of the largest value of its group (wind, gradients,
  rates) at that point: in a vortex core the gradients reach 100 1/s.  What the merging
  (in turns and along the decaying 180 s wake) and the quadrature (beside a core) leave is
  1e-5 - 2e-4 of the group's largest value.  The singular hvm is not compared on the
  approach: there the lines pass metres from a vortex without a core, where the fixed
  panels of the reference are not the converged value.
* Mirror symmetry about the generator's plane of symmetry and the physical sign (downwash
  between the vortices, upwash outboard).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.bench.path import reference_outputs
from jsbsim_wake.physics.coupling import OUT, CouplingModel, ReceiverState, ReceiverTables
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geometry import Geometry, effective_tips_b
from jsbsim_wake.physics.path_wake import (MAX_PIECES, DecayLaw, NearField, NodeFrame, PathWakeConfig, Vertices,
                                           VortexMotion, WakeHistory, chord_line_integrals, effective_path_wake,
                                           gather_vertices, history_capacity, segment_line_integrals, still_air)
from jsbsim_wake.physics.vortex import VortexModel, VortexSpec

#: tolerances against the reference (module docstring): absolute parts and the relative part
WIND_TOL_MPS = 1e-4
GRADIENT_TOL_PER_S = 2e-5
RATE_TOL_RAD_S = 1e-5
REL_TOL = 3e-4

TANKER = Geometry(span_m=28.9, mean_chord_m=4.2, body_aft_m=8.5, body_fwd_m=25.5, body_half_height_m=1.4)
F16 = Geometry(span_m=9.45, mean_chord_m=3.45, body_aft_m=2.8, body_fwd_m=8.5, body_half_height_m=0.47)
HEAVY = Geometry(span_m=64.5, mean_chord_m=8.3, body_aft_m=17.5, body_fwd_m=52.5, body_half_height_m=3.1)
B737 = Geometry(span_m=28.9, mean_chord_m=4.2, body_aft_m=8.66, body_fwd_m=25.98, body_half_height_m=1.44)
NM_M = 1852.0

MODELS = [CouplingModel.paper_best(), CouplingModel(VortexSpec(VortexModel.BURNHAM, 0.52)),
          CouplingModel(VortexSpec(VortexModel.HVM))]
MODEL_IDS = ["modified_hvm", "burnham", "hvm"]


# ----------------------------------------------------------------------------- the chord kernel

@pytest.mark.parametrize("family, c", [(0, 0.0), (0, 4.0), (1, 0.5), (1, 18.0), (1, 5000.0)],
                         ids=["hvm", "rational", "gauss-thin", "gauss-contact", "gauss-heavy-core"])
def test_chord_kernel_is_the_per_line_quadrature(family, c):
    """Random chords near and far from random receiver lines: I0 and I1 equal to 1e-12 of
    their largest value, with the same number of field evaluations."""
    rng = np.random.default_rng(23)
    stack = np.empty((2, MAX_PIECES))
    for trial in range(300):
        p0 = rng.normal(scale=1.0, size=(6, 3))
        e = rng.normal(scale=4.0, size=(6, 3))
        scale = 10.0 ** rng.uniform(-0.5, 3.0)          # 0.3 m to 1 km away
        A = rng.normal(size=3) * scale
        B = A + rng.normal(size=3) * 10.0 ** rng.uniform(0.0, 3.0)
        got0, got1, ref0, ref1 = (np.zeros((6, 3)) for _ in range(4))
        n_got = chord_line_integrals(A, B, 300.0, family, c, p0, e, got0, got1, False, stack)
        n_ref = sum(segment_line_integrals(A, B, 300.0, family, c, p0, e, q, ref0, ref1, False, stack)
                    for q in range(6))
        assert n_got == n_ref, trial
        for got, ref in ((got0, ref0), (got1, ref1)):
            np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-12 * np.max(np.abs(ref)) + 1e-300)


def test_a_zero_length_chord_induces_nothing():
    stack = np.empty((2, MAX_PIECES))
    I0, I1 = np.zeros((6, 3)), np.zeros((6, 3))
    A = np.array([10.0, 2.0, 1.0])
    assert chord_line_integrals(A, A.copy(), 300.0, 1, 18.0, np.zeros((6, 3)), np.ones((6, 3)), I0, I1,
                                False, stack) == 0
    assert not I0.any() and not I1.any()


# ----------------------------------------------------------------------------- geometries

GROUPS = {"wind": (slice(OUT.WIND_BX_MPS, OUT.WIND_BZ_MPS + 1), WIND_TOL_MPS),
          "gradients": (slice(OUT.DWX_DY_PER_S, OUT.DWZ_DY_PER_S + 1), GRADIENT_TOL_PER_S),
          "rates": (slice(OUT.P_RAD_S, OUT.R_RAD_S + 1), RATE_TOL_RAD_S)}


def _excess(got: np.ndarray, ref: np.ndarray) -> dict[str, tuple[float, float]]:
    """Per group: (largest absolute error, its tolerance) in m/s, 1/s, rad/s."""
    return {name: (float(np.max(np.abs(got[sl] - ref[sl]))), tol + REL_TOL * float(np.max(np.abs(ref[sl]))))
            for name, (sl, tol) in GROUPS.items()}


def _check(rx: ReceiverState, hist: WakeHistory, tips_now: np.ndarray, gamma: float, model: CouplingModel,
           t_s: float = 0.0) -> np.ndarray:
    """The kernel's outputs on rx against the reference, within the tolerances; returns them."""
    got, _, _ = effective_path_wake(rx, hist, 0, t_s, tips_now, gamma, model)
    n = int(hist.count[0]) + 1
    v = Vertices.empty(n)
    gather_vertices(hist.nodes_arrays, 0, t_s, tips_now, gamma, np.eye(3), np.asarray(rx.position_ned_m, float), v)
    tables = ReceiverTables.build(rx.geometry, model)
    ref = reference_outputs(v, NearField.LIFTING_LINE, R_b_from_ned(*rx.euler_rad), tables.lines, tables.model,
                            panels=250)
    for name, (err, tol) in _excess(got, ref).items():
        assert err < tol, (name, err, tol, rx.position_ned_m)
    return got


def _turn(V: float, rate: float, t_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Right turn at ``rate`` rad/s from the origin, heading north at t = 0: c.m. (NED, m), Euler (rad)."""
    R = V / rate
    psi = rate * t_s
    phi = math.atan(V * rate / 9.80665)
    return np.array([R * math.sin(psi), R - R * math.cos(psi), 0.0]), np.array([phi, 0.0, psi])


def _turning_history(geom: Geometry, V: float, rate: float, gamma: float, cfg: PathWakeConfig
                     ) -> tuple[WakeHistory, np.ndarray]:
    hist = WakeHistory(1, cfg.capacity(1.0 / 120.0), np.array([geom.effective_span_m]), cfg)
    tips_b = effective_tips_b(geom)
    n = int(round(cfg.history_s / cfg.sample_interval_s))
    for k in range(n, -1, -1):
        t = -k * cfg.sample_interval_s
        pos, euler = _turn(V, rate, t)
        if k < n:
            hist.advance(0, t, cfg.sample_interval_s, np.zeros(3))
        hist.emit(0, t, pos + tips_b @ R_b_from_ned(*euler), np.array([math.cos(euler[2]), math.sin(euler[2]), 0.0]),
                  gamma)
    pos, euler = _turn(V, rate, 0.0)
    return hist, pos + tips_b @ R_b_from_ned(*euler)


@pytest.mark.parametrize("model, history_s", [(MODELS[0], 180.0)] + [(m, 3.0) for m in MODELS],
                         ids=["modified_hvm-180s"] + [f"{i}-3s" for i in MODEL_IDS])
def test_refuelling_contact_in_the_racetrack_turn(model, history_s):
    """A 737 tanker in the racetrack's 1.5 deg/s turn at 149 m/s, the receiver in contact
    (15-28 m behind, 8-12 m below, on and off the centreline); 3 s and 180 s of history
    (the old wake a half circle away), descending and decaying."""
    V, rate, gamma = 149.2, math.radians(1.5), 252.0
    # a node every 0.1 s as the scenario lays them (every 0.5 s over 180 s: the reference's cost)
    cfg = PathWakeConfig(history_s=history_s, motion=VortexMotion.RIGID,
                         sample_interval_s=0.1 if history_s <= 10.0 else 0.5)
    hist, tips_now = _turning_history(TANKER, V, rate, gamma, cfg)
    for behind_m, right_m, below_m in ((28.0, 0.0, 10.0), (20.0, 2.0, 8.0), (15.0, -3.0, 12.0)):
        pos, euler = _turn(V, rate, -behind_m / V)
        R = R_b_from_ned(*euler)
        rx = ReceiverState(F16, pos + R.T @ np.array([0.0, right_m, below_m]), euler)
        got = _check(rx, hist, tips_now, gamma, model)
        assert got[OUT.WIND_BZ_MPS] > 0.3          # downwash under the tanker


def _approach_history(gamma: float, V: float, height_m: float, crosswind_mps: float
                      ) -> tuple[WakeHistory, np.ndarray, PathWakeConfig]:
    """A heavy flying north at V, height_m over flat ground, 180 s of steady past (pair motion,
    the ground, weather decay in light turbulence), seeded as the co-simulation seeds it."""
    cfg = PathWakeConfig(history_s=180.0, ground=True, decay=DecayLaw.P2P_WEATHER)
    amb = still_air((0.0, crosswind_mps, 0.0), edr_m2_s3=1e-4, brunt_vaisala_per_s=0.01)
    b0 = HEAVY.effective_span_m
    hist = WakeHistory(1, history_capacity(cfg, 1.0 / 120.0, True), np.array([b0]), cfg, amb)
    cm = np.array([0.0, 0.0, -height_m])
    tips = cm + effective_tips_b(HEAVY)
    hist.seed_straight_pair(0, 0.0, tips, np.array([1.0, 0.0, 0.0]), V, gamma,
                            NodeFrame(cm, np.eye(3), height_m, math.inf))
    return hist, tips, cfg


@pytest.mark.parametrize("model, behind_nm", [(MODELS[0], 2.0), (MODELS[0], 3.0), (MODELS[1], 2.0)],
                         ids=["modified_hvm-2nm", "modified_hvm-3nm", "burnham-2nm"])
def test_approach_encounter_behind_a_heavy(model, behind_nm):
    """A 737 2 and 3 NM behind a B747 at 82 m/s and 2000 ft in a 3 m/s crosswind: the receiver
    10-25 m beside and at the height of the vortex it meets (the wake has drifted and sunk)."""
    V, gamma = 82.0, 508.0
    hist, tips, _ = _approach_history(gamma, V, 610.0, 3.0)
    pos, t_emit, _, _ = hist.nodes(0, 0.0)
    k = int(np.argmin(np.abs(pos[:, 0, 0] + behind_nm * NM_M)))      # the node that far behind
    right = pos[k, 0]
    for dy, dz in ((10.0, 0.0), (-25.0, 3.0), (0.0, -15.0)):
        rx = ReceiverState(B737, right + np.array([0.0, dy, dz]), np.zeros(3))
        _check(rx, hist, tips, gamma, model)


@pytest.mark.parametrize("model", MODELS, ids=MODEL_IDS)
def test_receiver_in_the_core(model):
    """The receiver's c.m. 0.3-2 m from the right filament of a frozen straight wake, 2 spans
    behind: the lines pass through the core and are bisected."""
    cfg = PathWakeConfig(history_s=3.0, descent=False, decay=DecayLaw.NONE)
    hist, tips = _straight(cfg, 252.0)
    y_right = tips[0, 1]
    for off in (0.3, 1.0, 2.0):
        rx = ReceiverState(F16, [-2 * TANKER.span_m, y_right + off, 0.3 * off], [0.0, 0.0, 0.0])
        _check(rx, hist, tips, 252.0, model)


def _straight(cfg: PathWakeConfig, gamma: float) -> tuple[WakeHistory, np.ndarray]:
    hist = WakeHistory(1, cfg.capacity(1.0 / 120.0), np.array([TANKER.effective_span_m]), cfg)
    tips = effective_tips_b(TANKER)          # heading north, level: body axes = NED
    hist.seed_straight(0, 0.0, tips, np.array([1.0, 0.0, 0.0]), 149.0, gamma)
    return hist, tips


@pytest.mark.parametrize("model", MODELS[:2], ids=MODEL_IDS[:2])
def test_receiver_crossing_the_wake_mirror_symmetric_and_signed(model):
    """A receiver crossing the frozen straight wake 3 spans behind, level with it: each point
    within the tolerances of the reference; mirrored across the centreline W_x, W_z and q keep
    their values and W_y, p, r change sign (to the tolerance); downwash between the vortices,
    upwash outboard, and p_eff pushes the receiver's wing away from the nearer vortex's
    downwash side (p_eff > 0 with the wing between the centreline and the right vortex)."""
    cfg = PathWakeConfig(history_s=3.0, descent=False, decay=DecayLaw.NONE)
    gamma = 252.0
    hist, tips = _straight(cfg, gamma)
    half = 0.5 * TANKER.effective_span_m
    ys = np.array([0.0, 0.3, 0.6, 0.9, 1.2, 1.6, 2.2]) * half
    got = {}
    for y in np.concatenate([ys, -ys[1:]]):
        rx = ReceiverState(F16, [-3 * TANKER.span_m, y, 0.0], [0.0, 0.0, 0.0])
        got[round(y, 9)] = _check(rx, hist, tips, gamma, model)
    even = [OUT.WIND_BX_MPS, OUT.WIND_BZ_MPS, OUT.Q_RAD_S]
    odd = [OUT.WIND_BY_MPS, OUT.P_RAD_S, OUT.R_RAD_S]
    for y in ys[1:]:
        a, b = got[round(y, 9)], got[round(-y, 9)]
        np.testing.assert_allclose(a[even], b[even], atol=2 * RATE_TOL_RAD_S)
        np.testing.assert_allclose(a[odd], -b[odd], atol=2 * RATE_TOL_RAD_S)
    centre = got[0.0]
    assert abs(centre[OUT.P_RAD_S]) < RATE_TOL_RAD_S and abs(centre[OUT.WIND_BY_MPS]) < WIND_TOL_MPS
    assert centre[OUT.WIND_BZ_MPS] > 0.5                              # downwash (z down) inboard
    assert got[round(ys[-1], 9)][OUT.WIND_BZ_MPS] < -0.1              # upwash outboard
    # the right vortex turns counterclockwise seen from behind, the left one clockwise: with the
    # whole wing inboard of the right vortex the downwash grows towards it, p_eff = dWz/dy > 0
    # (with Burnham's thin core; the modified HVM's core, 6.6 m at this age, reaches the wing)
    if model.vortex.model is VortexModel.BURNHAM:
        assert got[round(ys[1], 9)][OUT.P_RAD_S] > 0.0
