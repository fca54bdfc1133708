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
from jsbsim_wake.physics.path_wake.config import NEAR_FIELD_CODE
from jsbsim_wake.physics.path_wake.history import WakeHistory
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
def gather_vertices(pos_w, t_emit, gamma0, gamma, head, count, g, t_s, tips_now_w, gamma_now,
                    R_local_from_world, origin_w, verts, age_s, g0_out, g_out):
    """Generator g's wake as vertices in a local frame; returns their number nv.

    Vertex 0 is the tips now (tips_now_w (2, 3), age 0, Gamma gamma_now), then
    the stored nodes newest first.  Local = R_local_from_world (pos - origin_w).
    Output arrays need room for count[g] + 1 vertices.
    """
    cap = pos_w.shape[1]
    n = count[g]
    for f in range(2):
        for j in range(3):
            acc = 0.0
            for i in range(3):
                acc += R_local_from_world[j, i] * (tips_now_w[f, i] - origin_w[i])
            verts[0, f, j] = acc
    age_s[0] = 0.0
    g0_out[0] = gamma_now
    g_out[0] = gamma_now
    for k in range(n):
        s = (head[g] - k) % cap
        for f in range(2):
            for j in range(3):
                acc = 0.0
                for i in range(3):
                    acc += R_local_from_world[j, i] * (pos_w[g, s, f, i] - origin_w[i])
                verts[k + 1, f, j] = acc
        age_s[k + 1] = t_s - t_emit[g, s]
        g0_out[k + 1] = gamma0[g, s]
        g_out[k + 1] = gamma[g, s]
    return n + 1


@njit(cache=True)
def path_evaluate(rx_position, R_b_from_local, segments_b, w_alpha, w_beta, lengths_m, rate_terms,
                  model_code, core_coefficient, viscosity_m2_s, verts, age_s, gamma0, gamma, nv,
                  near_field, x_fwd, merge_ratio, cull_distance_m, out, diag):
    """Effective wind, gradients and rates (``out`` (12,), as ``coupling.evaluate``) on
    one receiver from one generator's path wake (first ``nv`` vertices).

    rx_position (3,) and the vertices are in one local Cartesian frame whose
    axes R_b_from_local rotates into the receiver's body axes.  ``diag`` (4,)
    as :func:`wake_line_integrals`.  Returns the number of field evaluations.
    """
    p0 = np.empty((6, 3))
    e = np.empty((6, 3))
    receiver_lines(rx_position, R_b_from_local, segments_b, p0, e)
    I0_l = np.zeros((6, 3))
    I1_l = np.zeros((6, 3))
    evals = wake_line_integrals(verts[:nv], age_s[:nv], gamma0[:nv], gamma[:nv], near_field,
                                x_fwd, merge_ratio, cull_distance_m, model_code, core_coefficient,
                                viscosity_m2_s, rx_position, p0, e, I0_l, I1_l, diag)
    I0_b = np.zeros((6, 3))
    I1_b = np.zeros((6, 3))
    to_body(R_b_from_local, I0_l, I0_b)
    to_body(R_b_from_local, I1_l, I1_b)
    combine(I0_b, I1_b, w_alpha, w_beta, lengths_m, rate_terms, out)
    return evals


def effective_path_wake(receiver: "ReceiverState", history: WakeHistory, g: int, t_s: float,
                        tips_now_w: np.ndarray, gamma_now_m2_s: float, model: "CouplingModel",
                        x_fwd_w: np.ndarray = np.array([1.0, 0.0, 0.0])
                        ) -> tuple[np.ndarray, np.ndarray, int]:
    """Outputs (12,) of one generator's path wake on ``receiver``, diagnostics (4,), evaluations.

    Here the world frame is a flat NED frame (the receiver's position and
    Euler angles refer to it); the co-simulation uses ECEF instead
    (:mod:`jsbsim_wake.sim.path_bridge`).  ``tips_now_w`` (2, 3): the
    generator's effective tips now.
    """
    from jsbsim_wake.physics.coupling import ReceiverTables
    from jsbsim_wake.physics.frames import R_b_from_ned
    cfg = history.config
    tables = ReceiverTables.build(receiver.geometry, model)
    n = int(history.count[g]) + 1
    verts = np.empty((n, 2, 3))
    age, g0, gam = np.empty(n), np.empty(n), np.empty(n)
    nv = gather_vertices(history.pos_w, history.t_emit, history.gamma0, history.gamma, history.head,
                         history.count, g, t_s, np.asarray(tips_now_w, float), gamma_now_m2_s,
                         np.eye(3), np.zeros(3), verts, age, g0, gam)
    R_bi = R_b_from_ned(*receiver.euler_rad)
    out, diag = np.empty(12), np.full(4, np.nan)
    evals = path_evaluate(np.asarray(receiver.position_ned_m, float), R_bi, tables.segments_b,
                          tables.w_alpha, tables.w_beta, tables.lengths_m, tables.rate_terms,
                          tables.model_code, tables.core_coefficient, tables.viscosity_m2_s,
                          verts, age, g0, gam, nv, NEAR_FIELD_CODE[cfg.near_field],
                          np.asarray(x_fwd_w, float), cfg.merge_ratio,
                          cfg.cull_distance_m, out, diag)
    return out, diag, int(evals)
