"""Path wake: the effective wind, gradients and rates of a receiver (the paper's averaging).

Gathers a generator's vertices from its history (:mod:`.history`), integrates its wake
along the receiver's six half-lines (:mod:`.merge`), rotates the integrals into body
axes and combines them as the paper does (:func:`~jsbsim_wake.physics.averaging.combine`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from jsbsim_wake.physics.averaging import combine
from jsbsim_wake.physics.geometry import receiver_lines
from jsbsim_wake.physics.path_wake.history import Vertices, WakeHistory
from jsbsim_wake.physics.path_wake.merge import wake_line_integrals

if TYPE_CHECKING:
    from jsbsim_wake.physics.coupling import CouplingModel, ReceiverState


@njit(cache=True)
def to_body(R_b_from_frame, I_frame, I_b):
    """Rotate (6, 3) integrals from the frame into the receiver's body axes (added into I_b)."""
    for k in range(6):
        for i in range(3):
            I_b[k, i] += (R_b_from_frame[i, 0] * I_frame[k, 0] + R_b_from_frame[i, 1] * I_frame[k, 1]
                          + R_b_from_frame[i, 2] * I_frame[k, 2])


@njit(cache=True)
def gather_vertices(nodes, g, t_s, tips_now_w, gamma_now, R_local_from_world, origin_w, out):
    """Generator g's wake as vertices in a local frame; returns their number nv.

    nodes: the :class:`~jsbsim_wake.physics.path_wake.history.Nodes` (world frame);
    vertex 0 is the tips now (tips_now_w (2, 3), age 0, Gamma gamma_now), then
    the stored nodes newest first.  Local = R_local_from_world (pos - origin_w).
    ``out``: :class:`~jsbsim_wake.physics.path_wake.history.Vertices` with room for
    count[g] + 1 vertices.
    """
    pos_w, t_emit, gamma0, gamma, head, count = (nodes.pos_w, nodes.t_emit, nodes.gamma0, nodes.gamma,
                                                 nodes.head, nodes.count)
    vel_w, t_moved = nodes.vel_w, nodes.t_moved
    verts, age_s, g0_out, g_out = out
    cap = pos_w.shape[1]
    n = count[g]
    R = R_local_from_world
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2],
                                                   R[2, 0], R[2, 1], R[2, 2])
    ox, oy, oz = origin_w[0], origin_w[1], origin_w[2]
    for f in range(2):
        x, y, z = tips_now_w[f, 0] - ox, tips_now_w[f, 1] - oy, tips_now_w[f, 2] - oz
        verts[0, f, 0] = r00 * x + r01 * y + r02 * z
        verts[0, f, 1] = r10 * x + r11 * y + r12 * z
        verts[0, f, 2] = r20 * x + r21 * y + r22 * z
    age_s[0] = 0.0
    g0_out[0] = gamma_now
    g_out[0] = gamma_now
    pos, vel, tm, te, g0g, gg = pos_w[g], vel_w[g], t_moved[g], t_emit[g], gamma0[g], gamma[g]
    # the ring newest first: slots head, head - 1, ..., 0, then cap - 1, ... (no modulo per node)
    s = head[g]
    for k in range(n):
        lag = t_s - tm[s]      # pair motion: the node moved on by its last velocity (rigid: 0 velocity)
        for f in range(2):
            x = pos[s, f, 0] + vel[s, f, 0] * lag - ox
            y = pos[s, f, 1] + vel[s, f, 1] * lag - oy
            z = pos[s, f, 2] + vel[s, f, 2] * lag - oz
            verts[k + 1, f, 0] = r00 * x + r01 * y + r02 * z
            verts[k + 1, f, 1] = r10 * x + r11 * y + r12 * z
            verts[k + 1, f, 2] = r20 * x + r21 * y + r22 * z
        age_s[k + 1] = t_s - te[s]
        g0_out[k + 1] = g0g[s]
        g_out[k + 1] = gg[s]
        s = s - 1 if s > 0 else cap - 1
    return n + 1


@njit(cache=True)
def path_evaluate(rx_position, R_b_from_local, lines, model, vertices, nv, options, x_fwd, out, diag):
    """Effective wind, gradients and rates (``out`` (12,), as ``coupling.evaluate``) on
    one receiver from one generator's path wake (the first ``nv`` of ``vertices``).

    rx_position (3,) and the vertices are in one local Cartesian frame whose
    axes R_b_from_local rotates into the receiver's body axes; lines: the receiver's
    :class:`~jsbsim_wake.physics.coupling.Lines`, model its
    :class:`~jsbsim_wake.physics.coupling.Model`; options:
    :class:`~jsbsim_wake.physics.path_wake.config.WakeOptions`; x_fwd (3,): the generator's
    unit flight direction now, local frame.  ``diag`` (4,) as :func:`wake_line_integrals`.
    Returns the number of field evaluations.
    """
    segments_b, w_alpha, w_beta, lengths_m = lines
    p0 = np.empty((6, 3))
    e = np.empty((6, 3))
    receiver_lines(rx_position, R_b_from_local, segments_b, p0, e)
    I0_l = np.zeros((6, 3))
    I1_l = np.zeros((6, 3))
    used = Vertices(vertices.verts[:nv], vertices.age_s[:nv], vertices.gamma0[:nv], vertices.gamma[:nv])
    evals = wake_line_integrals(used, options, x_fwd, model, rx_position, p0, e, I0_l, I1_l, diag)
    I0_b = np.zeros((6, 3))
    I1_b = np.zeros((6, 3))
    to_body(R_b_from_local, I0_l, I0_b)
    to_body(R_b_from_local, I1_l, I1_b)
    combine(I0_b, I1_b, w_alpha, w_beta, lengths_m, model.rate_terms, out)
    return evals


def effective_path_wake(receiver: "ReceiverState", history: WakeHistory, g: int, t_s: float,
                        tips_now_w: np.ndarray, gamma_now_m2_s: float, model: "CouplingModel",
                        x_fwd_w: np.ndarray = np.array([1.0, 0.0, 0.0])
                        ) -> tuple[np.ndarray, np.ndarray, int]:
    """Outputs (12,) of one generator's path wake on ``receiver``, diagnostics (4,), evaluations.

    Here the world frame is a flat NED frame (the receiver's position and
    Euler angles refer to it); the co-simulation uses ECEF instead
    (:mod:`jsbsim_wake.sim.couple`).  ``tips_now_w`` (2, 3): the
    generator's effective tips now.
    """
    from jsbsim_wake.physics.coupling import ReceiverTables
    from jsbsim_wake.physics.frames import R_b_from_ned
    tables = ReceiverTables.build(receiver.geometry, model)
    vertices = Vertices.empty(int(history.count[g]) + 1)
    nv = gather_vertices(history.nodes_arrays, g, t_s, np.asarray(tips_now_w, float), gamma_now_m2_s,
                         np.eye(3), np.zeros(3), vertices)
    R_bi = R_b_from_ned(*receiver.euler_rad)
    out, diag = np.empty(12), np.full(4, np.nan)
    evals = path_evaluate(np.asarray(receiver.position_ned_m, float), R_bi, tables.lines, tables.model,
                          vertices, nv, history.config.options(), np.asarray(x_fwd_w, float), out, diag)
    return out, diag, int(evals)
