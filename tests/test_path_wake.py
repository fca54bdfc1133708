"""Path-following wake (pure physics, no JSBSim): straight-flight limit, turns,
descent, decay and the accuracy of the half-line integrals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.bench.path import reference_integrals, reference_outputs, relative_error
from jsbsim_wake.physics.geometry import receiver_lines
from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.coupling import (CouplingModel, GeneratorState, ReceiverState,
                                          ReceiverTables, effective_wake)
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geometry import Geometry, effective_tips_b
from jsbsim_wake.physics.path_wake import (DecayLaw, DecayParameters, NearField, PathWakeConfig, Vertices,
                                           WakeHistory, WakeOptions, decay_factor, effective_path_wake,
                                           gather_vertices, initial_descent_speed_mps,
                                           reference_time_s, to_body,
                                           wake_line_integrals)
from jsbsim_wake.physics.vortex import VortexModel, VortexSpec

# a 737-like generator and an F-16-like receiver (SI), 25 kft cruise
GEN = Geometry(span_m=28.9, mean_chord_m=4.2, body_aft_m=8.5, body_fwd_m=25.5, body_half_height_m=1.4)
RX = Geometry(span_m=9.45, mean_chord_m=3.45, body_aft_m=2.8, body_fwd_m=8.5, body_half_height_m=0.47)
V_MPS = 149.0
GAMMA = 317.0
B = GEN.span_m
DT = 1.0 / 120.0
FROZEN = dict(descent=False, decay=DecayLaw.NONE)


def _outputs(r) -> np.ndarray:
    return np.concatenate([r.wind_b_mps, r.gradients_per_s, r.rates_rad_s])


def _wind_error(got: np.ndarray, ref: np.ndarray) -> float:
    """Relative error of the wind against its largest component."""
    return float(np.max(np.abs(got[:3] - ref[:3])) / np.max(np.abs(ref[:3])))


def _straight_history(cfg: PathWakeConfig) -> tuple[WakeHistory, np.ndarray]:
    hist = WakeHistory(1, cfg.capacity(DT), np.array([GEN.effective_span_m]), cfg)
    tips = effective_tips_b(GEN)          # heading north, level: body axes = NED
    hist.seed_straight(0, 0.0, tips, np.array([1.0, 0.0, 0.0]), V_MPS, GAMMA)
    return hist, tips


@pytest.mark.parametrize("model", [CouplingModel.paper_best(),
                                   CouplingModel(VortexSpec(VortexModel.BURNHAM, 0.52)),
                                   CouplingModel(VortexSpec(VortexModel.LAMB_OSEEN, viscosity_m2_s=1.5e-5))],
                         ids=["modified_hvm", "burnham", "lamb_oseen"])
def test_straight_level_path_mode_equals_straight_mode_2_to_5_spans_behind(model):
    """Frozen wake, the paper's near field: the wind and rates match straight mode within 1%."""
    hist, tips = _straight_history(PathWakeConfig(near_field=NearField.PAPER, **FROZEN))
    gen = GeneratorState(GEN, [0, 0, 0], [0, 0, 0], 0.0, 0.0, V_MPS, GAMMA)
    for spans in (2, 3, 5):
        refs, gots = [], []
        for y, z in ((0.0, 0.3), (0.4, 0.1), (0.8, 0.0), (0.3, -0.2), (1.2, 0.2)):
            rx = ReceiverState(RX, [-spans * B, y * B, z * B], [0, 0, 0])
            refs.append(_outputs(effective_wake(rx, [gen], model)))
            got, diag, _ = effective_path_wake(rx, hist, 0, 0.0, tips, GAMMA, model)
            gots.append(got)
            # the age where the wake passes the receiver is the straight mode's tau
            assert diag[0] == pytest.approx(spans * B / V_MPS, rel=0.02)
        refs, gots = np.array(refs), np.array(gots)
        # each wind component and rate against its largest magnitude over the sweep
        # (on the centreline the rates vanish by symmetry in both modes)
        for sl in (slice(0, 3), slice(9, 12)):
            scale = np.max(np.abs(refs[:, sl]), axis=0)
            keep = scale > 1e-6
            err = np.max(np.abs(gots[:, sl] - refs[:, sl]), axis=0)[keep] / scale[keep]
            assert np.all(err < 0.01), (spans, err)


def test_lifting_line_differs_from_the_infinite_filaments_by_the_finite_start():
    """With the bound vortex (the default) the wake starts at the generator: the
    difference from the 2-D filaments is the end effect and shrinks behind."""
    model = CouplingModel.paper_best()
    hist, tips = _straight_history(PathWakeConfig(**FROZEN))
    gen = GeneratorState(GEN, [0, 0, 0], [0, 0, 0], 0.0, 0.0, V_MPS, GAMMA)
    errors = []
    for spans in (2, 5, 10):
        rx = ReceiverState(RX, [-spans * B, 0.4 * B, 0.1 * B], [0, 0, 0])
        ref = _outputs(effective_wake(rx, [gen], model))
        got, _, _ = effective_path_wake(rx, hist, 0, 0.0, tips, GAMMA, model)
        errors.append(_wind_error(got, ref))
        assert np.sign(got[2]) == np.sign(ref[2])
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] < 0.05 and errors[2] < 0.005


def _turn(turn_rate_rad_s: float, t_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Right turn from the origin, heading north at t = 0: c.m. (NED, m), Euler (rad), radius."""
    R = V_MPS / turn_rate_rad_s
    psi = turn_rate_rad_s * t_s
    phi = math.atan(V_MPS * turn_rate_rad_s / 9.80665)
    pos = np.array([R * math.sin(psi), R - R * math.cos(psi), 0.0])
    return pos, np.array([phi, 0.0, psi]), R


def _turn_history(turn_rate_rad_s: float, cfg: PathWakeConfig) -> tuple[WakeHistory, np.ndarray]:
    hist = WakeHistory(1, cfg.capacity(DT), np.array([GEN.effective_span_m]), cfg)
    tips_b = effective_tips_b(GEN)
    n = int(round(cfg.history_s / cfg.sample_interval_s))
    for k in range(n, -1, -1):
        t = -k * cfg.sample_interval_s
        pos, euler, _ = _turn(turn_rate_rad_s, t)
        tips = pos + tips_b @ R_b_from_ned(*euler)
        hist.emit(0, t, tips, np.array([math.cos(euler[2]), math.sin(euler[2]), 0.0]), GAMMA)
    pos, euler, _ = _turn(turn_rate_rad_s, 0.0)
    return hist, pos + tips_b @ R_b_from_ned(*euler)


def test_steady_turn_wake_lies_on_the_arc_and_a_receiver_on_the_path_sees_no_net_roll():
    rate = math.radians(2.0)
    cfg = PathWakeConfig(**FROZEN)
    hist, tips_now = _turn_history(rate, cfg)
    _, euler0, R = _turn(rate, 0.0)
    centre = np.array([0.0, R, 0.0])
    half = 0.5 * GEN.effective_span_m * math.cos(euler0[0])
    nodes, _, _, _ = hist.nodes(0)
    # every node on the leader's arc: in a right turn the right tip flies the inner circle
    np.testing.assert_allclose(np.hypot(*(nodes[:, 0, :2] - centre[:2]).T), R - half, rtol=1e-12)
    np.testing.assert_allclose(np.hypot(*(nodes[:, 1, :2] - centre[:2]).T), R + half, rtol=1e-12)

    model = CouplingModel.paper_best()
    gen = GeneratorState(GEN, [0, 0, 0], euler0, 0.0, 0.0, V_MPS, GAMMA)
    behind_s = 4 * B / V_MPS
    pos_rx, euler_rx, _ = _turn(rate, -behind_s)
    # on the path, 0.1 b below it along its own (banked) z axis, like the pair's normal
    rx = ReceiverState(RX, pos_rx + R_b_from_ned(*euler_rx).T @ np.array([0.0, 0.0, 0.1 * B]), euler_rx)
    path, _, _ = effective_path_wake(rx, hist, 0, 0.0, tips_now, GAMMA, model)
    straight = _outputs(effective_wake(rx, [gen], model))
    # straight filaments run along the leader's tangent, 1.6 m off the arc here
    assert abs(straight[9]) > 0.02
    assert abs(path[9]) < 0.05 * abs(straight[9])
    # the downwash itself is of the same size in both
    assert path[2] == pytest.approx(straight[2], rel=0.1)


def test_descent_rate_matches_w0():
    cfg = PathWakeConfig(decay=DecayLaw.NONE)
    hist = WakeHistory(1, cfg.capacity(DT), np.array([GEN.effective_span_m]), cfg)
    tips = effective_tips_b(GEN)
    x = np.array([1.0, 0.0, 0.0])
    hist.emit(0, 0.0, tips, x, GAMMA)
    steps = 240
    for i in range(1, steps + 1):
        hist.advance(0, i * DT, DT, np.zeros(3))
    nodes, t_emit, _, _ = hist.nodes(0)
    w0 = initial_descent_speed_mps(GAMMA, GEN.effective_span_m)
    assert w0 == pytest.approx(GAMMA / (2 * math.pi * 0.25 * math.pi * B))
    np.testing.assert_allclose(nodes[0, :, 2] - tips[:, 2], w0 * steps * DT, rtol=1e-12)
    np.testing.assert_allclose(nodes[0, :, :2], tips[:, :2], atol=1e-12)   # straight down
    # the P2P law in its first phase: the descent is w0 to far better than 1e-6
    cfg2 = PathWakeConfig()
    hist2 = WakeHistory(1, cfg2.capacity(DT), np.array([GEN.effective_span_m]), cfg2)
    hist2.emit(0, 0.0, tips, x, GAMMA)
    for i in range(1, steps + 1):
        hist2.advance(0, i * DT, DT, np.zeros(3))
    assert hist2.nodes(0)[0][0, 0, 2] - tips[0, 2] == pytest.approx(w0 * steps * DT, rel=1e-6)


def test_a_banked_pair_descends_normal_to_its_plane_and_drifts_with_the_wind():
    cfg = PathWakeConfig(decay=DecayLaw.NONE)
    hist = WakeHistory(1, cfg.capacity(DT), np.array([GEN.effective_span_m]), cfg)
    phi = math.radians(30.0)
    tips = effective_tips_b(GEN) @ R_b_from_ned(phi, 0.0, 0.0)
    hist.emit(0, 0.0, tips, np.array([1.0, 0.0, 0.0]), GAMMA)
    wind = np.array([3.0, -4.0, 0.0])
    hist.advance(0, 1.0, 1.0, wind)
    moved = hist.nodes(0)[0][0, 0] - tips[0]
    w0 = initial_descent_speed_mps(GAMMA, GEN.effective_span_m)
    np.testing.assert_allclose(moved, wind + w0 * np.array([0.0, -math.sin(phi), math.cos(phi)]),
                               rtol=1e-12, atol=1e-12)


def test_circulation_against_age_matches_the_decay_law():
    params = DecayParameters(t2_star=0.1, nu2_star=0.05)
    cfg = PathWakeConfig(decay_parameters=params, history_s=3.0)
    hist = WakeHistory(1, cfg.capacity(DT), np.array([GEN.effective_span_m]), cfg)
    tips = effective_tips_b(GEN)
    x = np.array([1.0, 0.0, 0.0])
    steps = 300
    for i in range(steps + 1):
        t = i * DT
        if i:
            hist.advance(0, t, DT, np.zeros(3))
        if i % 12 == 0:
            hist.emit(0, t, tips, x, GAMMA)
    _, t_emit, gamma0, gamma = hist.nodes(0)
    age = steps * DT - t_emit
    t0 = 2 * math.pi * GEN.effective_span_m ** 2 / GAMMA
    assert reference_time_s(GAMMA, GEN.effective_span_m) == pytest.approx(t0)
    ts = age / t0
    r2 = params.radius_star ** 2
    expected = params.a - np.exp(-r2 / (4 * params.nu1_star * np.maximum(ts, 1e-300)))
    late = ts > params.t2_star
    expected[late] -= np.exp(-r2 / (4 * params.nu2_star * (ts[late] - params.t2_star)))
    expected = np.clip(np.where(ts > 0, expected, 1.0), 0.0, 1.0)
    np.testing.assert_allclose(gamma / gamma0, expected, rtol=1e-12, atol=1e-15)
    assert late.any() and (~late).any()
    assert gamma[-1] < 0.9 * GAMMA and np.all(np.diff(gamma) <= 0)     # older is weaker
    assert decay_factor(1, params.as_array(), 0.0) == 1.0
    assert decay_factor(0, params.as_array(), 50.0) == 1.0


@pytest.mark.parametrize("model", [CouplingModel.paper_best(),
                                   CouplingModel(VortexSpec(VortexModel.BURNHAM, 0.52)),
                                   CouplingModel(VortexSpec(VortexModel.KURYLOWICH, 0.52))],
                         ids=["modified_hvm", "burnham", "kurylowich"])
def test_half_line_integrals_against_a_fine_reference(model):
    """I0 and I1 of the adaptive quadrature within 1e-4 of brute force on the same
    (unmerged) wake, in a turn and in close encounters; with the far wake merged
    into chords the outputs stay within 1e-2 of their group's largest value."""
    rate = math.radians(3.0)
    hist, tips_now = _turn_history(rate, PathWakeConfig(**FROZEN))
    tables = ReceiverTables.build(RX, model)
    cases = [(-4 * B / V_MPS, (0.0, 0.0, 0.1 * B)), (-2 * B / V_MPS, (0.0, 0.45 * B, 0.05 * B)),
             (-1.0, (0.0, -0.38 * B, -0.03 * B))]
    n = int(hist.count[0]) + 1
    verts, age, g0, gam = np.empty((n, 2, 3)), np.empty(n), np.empty(n), np.empty(n)
    p0, e = np.empty((6, 3)), np.empty((6, 3))
    for behind_s, offset in cases:
        pos_rx, euler_rx, _ = _turn(rate, behind_s)
        R_bi = R_b_from_ned(*euler_rx)
        rx = ReceiverState(RX, pos_rx + R_bi.T @ np.array(offset), euler_rx)
        # the wake in a frame centred on the receiver, as the bridge does it
        gather_vertices(hist.nodes_arrays, 0, 0.0, tips_now, GAMMA, np.eye(3), rx.position_ned_m,
                        Vertices(verts, age, g0, gam))
        receiver_lines(np.zeros(3), R_bi, tables.segments_b, p0, e)
        I0_l, I1_l, I0, I1 = (np.zeros((6, 3)) for _ in range(4))
        wake_line_integrals(Vertices(verts, age, g0, gam), WakeOptions(0, 1e-9, 1e9), np.zeros(3), tables.model,
                            np.zeros(3), p0, e, I0_l, I1_l, np.empty(4))
        to_body(R_bi, I0_l, I0)
        to_body(R_bi, I1_l, I1)
        ref0, ref1 = reference_integrals(Vertices(verts, age, g0, gam), NearField.LIFTING_LINE, R_bi,
                                         tables.segments_b, tables.model, panels=400)
        for got, ref in ((I0, ref0), (I1, ref1)):
            assert np.max(np.abs(got - ref)) < 1e-4 * np.max(np.abs(ref)), (behind_s, offset)
        merged, _, _ = effective_path_wake(rx, hist, 0, 0.0, tips_now, GAMMA, model)
        ref = reference_outputs(Vertices(verts, age, g0, gam), NearField.LIFTING_LINE, R_bi, tables.lines,
                                tables.model, panels=400)
        assert relative_error(merged, ref) < 1e-2, (behind_s, offset)


def test_bad_options_are_input_errors_naming_the_item():
    with pytest.raises(InputError, match="wake_path.history_s"):
        PathWakeConfig(history_s=0.05, sample_interval_s=0.1)
    with pytest.raises(InputError, match="wake_path.merge_ratio"):
        PathWakeConfig(merge_ratio=-1.0)
    with pytest.raises(InputError, match="wake_path.decay.t2_star"):
        DecayParameters(t2_star=0.0)
