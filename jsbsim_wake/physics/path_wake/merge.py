"""Path wake: one generator's whole wake on one receiver, with merging and culling.

Stretches of the wake are merged into chords no longer than ``merge_ratio`` times
their distance to the receiver, chords beyond ``cull_distance_m`` are dropped and far
chords take the 2-point rule; the rest goes through the segment kernel
(:mod:`.segment`).  The filaments close through the bound vortex or continue ahead
(:class:`~jsbsim_wake.physics.path_wake.config.NearField`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jsbsim_wake.physics.path_wake.segment import (MAX_PIECES, _clamp01, chord_line_integrals,
                                                   segment_line_integrals)
from jsbsim_wake.physics.vortex import core_parameters


#: a segment this many (longest) half-line lengths beyond the receiver's reach takes the 2-point rule
FAR_RATIO = 8.0


@njit(cache=True, inline="always")
def _point_segment_distance2(px, py, pz, A, B):
    dx, dy, dz = B[0] - A[0], B[1] - A[1], B[2] - A[2]
    wx, wy, wz = px - A[0], py - A[1], pz - A[2]
    L2 = dx * dx + dy * dy + dz * dz
    t = 0.0 if L2 <= 0.0 else _clamp01((wx * dx + wy * dy + wz * dz) / L2)
    ex, ey, ez = wx - t * dx, wy - t * dy, wz - t * dz
    return ex * ex + ey * ey + ez * ez


@njit(cache=True)
def wake_line_integrals(vertices, options, x_fwd, model, centre, p0, e, I0, I1, diag):
    """Add one generator's path wake to the half-line integrals of one receiver.

    vertices: the wake's :class:`~jsbsim_wake.physics.path_wake.history.Vertices`, every
             row used: verts (nv, 2, 3) right/left vertices in a local Cartesian frame (m),
             index 0 the tips now, then the nodes newest first; age_s, gamma0, gamma (nv,)
             age (s), Gamma at emission and now (m^2/s) per vertex.
    options: :class:`~jsbsim_wake.physics.path_wake.config.WakeOptions`: near_field 0
             closes the pair through the bound vortex (verts[0]), 1 continues each filament
             from its tip to infinity along x_fwd (3,), the unit flight direction now;
             merge_ratio and cull_distance_m as in :class:`PathWakeConfig`.
    model:   the :class:`~jsbsim_wake.physics.coupling.Model` (its vortex model: ``core_parameters``).
    centre:  (3,) the receiver's c.m. in the same frame (merging and culling distances).
    p0, e:   (6, 3) half-line starts and extents in the same frame.
    I0, I1:  (6, 3) accumulate int W ds and int s W ds (frame of verts), m/s.
    diag:    (4,) receives the age (s), Gamma (m^2/s), core radius (m) at the
             point of the wake nearest the centre, and its distance (m).
    Returns the number of field evaluations.
    """
    verts, age_s, gamma0, gamma = vertices
    near_field, merge_ratio, cull_distance_m = options
    _rate_terms, model_code, core_coefficient, viscosity_m2_s = model
    nv = verts.shape[0]
    evals = 0
    A = np.empty(3)
    B = np.empty(3)
    stack = np.empty((2, MAX_PIECES))
    # the vortex age at the receiver: at the wake's point nearest its c.m.; every
    # segment's core uses it (the paper's convention, Sec. IV: the points of one
    # receiver share one age), while each segment keeps its own decayed Gamma
    best = np.inf
    tau_rx = 0.0
    g0_rx = gamma0[0]
    for f in range(2):
        for a in range(nv - 1):
            dx, dy, dz = (verts[a + 1, f, 0] - verts[a, f, 0], verts[a + 1, f, 1] - verts[a, f, 1],
                          verts[a + 1, f, 2] - verts[a, f, 2])
            wx, wy, wz = centre[0] - verts[a, f, 0], centre[1] - verts[a, f, 1], centre[2] - verts[a, f, 2]
            L2 = dx * dx + dy * dy + dz * dz
            t = 0.0 if L2 <= 0.0 else _clamp01((wx * dx + wy * dy + wz * dz) / L2)
            ex, ey, ez = wx - t * dx, wy - t * dy, wz - t * dz
            d2 = ex * ex + ey * ey + ez * ez
            if d2 < best:
                best = d2
                tau_rx = age_s[a] + t * (age_s[a + 1] - age_s[a])
                g0_rx = gamma0[a] + t * (gamma0[a + 1] - gamma0[a])
                diag[1] = gamma[a] + t * (gamma[a + 1] - gamma[a])
    fam, rc, c = core_parameters(model_code, core_coefficient, viscosity_m2_s, tau_rx, g0_rx)
    diag[0] = tau_rx
    diag[2] = rc
    diag[3] = math.sqrt(best)
    merge2 = merge_ratio * merge_ratio
    cull2 = cull_distance_m * cull_distance_m
    # reach of the receiver's lines from its centre, and their longest length
    reach = 0.0
    longest = 0.0
    for k in range(6):
        l2 = e[k, 0] ** 2 + e[k, 1] ** 2 + e[k, 2] ** 2
        longest = max(longest, math.sqrt(l2))
        for end in range(2):
            r2 = ((p0[k, 0] + end * e[k, 0] - centre[0]) ** 2 + (p0[k, 1] + end * e[k, 1] - centre[1]) ** 2
                  + (p0[k, 2] + end * e[k, 2] - centre[2]) ** 2)
            reach = max(reach, math.sqrt(r2))
    far = reach + FAR_RATIO * longest
    for f in range(2):
        a = 0
        while a < nv - 1:
            # native segment a -> a+1, then extend the chord while it stays short against its distance
            j = a + 1
            seg_len = math.sqrt((verts[j, f, 0] - verts[a, f, 0]) ** 2 + (verts[j, f, 1] - verts[a, f, 1]) ** 2
                                + (verts[j, f, 2] - verts[a, f, 2]) ** 2)
            L_acc = seg_len
            g_acc = seg_len * 0.5 * (gamma[a] + gamma[j])
            while j + 1 < nv:
                for k in range(3):
                    A[k] = verts[a, f, k]
                    B[k] = verts[j + 1, f, k]
                chord2 = (B[0] - A[0]) ** 2 + (B[1] - A[1]) ** 2 + (B[2] - A[2]) ** 2
                if chord2 > merge2 * _point_segment_distance2(centre[0], centre[1], centre[2], A, B):
                    break
                sl = math.sqrt((verts[j + 1, f, 0] - verts[j, f, 0]) ** 2
                               + (verts[j + 1, f, 1] - verts[j, f, 1]) ** 2
                               + (verts[j + 1, f, 2] - verts[j, f, 2]) ** 2)
                L_acc += sl
                g_acc += sl * 0.5 * (gamma[j] + gamma[j + 1])
                j += 1
            for k in range(3):
                A[k] = verts[a, f, k]
                B[k] = verts[j, f, k]
            if L_acc > 0.0:
                g_seg = g_acc / L_acc
            else:
                g_seg = gamma[a]
            dc2 = _point_segment_distance2(centre[0], centre[1], centre[2], A, B)
            if g_seg != 0.0 and dc2 <= cull2:
                # right filament: vortex line aft (newer -> older); left: forward
                if f == 0:
                    src, dst = A, B
                else:
                    src, dst = B, A
                evals += chord_line_integrals(src, dst, g_seg, fam, c, p0, e, I0, I1, dc2 >= far * far, stack)
            a = j
    if gamma[0] != 0.0 and near_field == 0:
        for k in range(3):
            A[k] = verts[0, 1, k]
            B[k] = verts[0, 0, k]
        evals += chord_line_integrals(A, B, gamma[0], fam, c, p0, e, I0, I1, False, stack)
    elif gamma[0] != 0.0:
        for f in range(2):
            for k in range(3):
                A[k] = verts[0, f, k]
            # the right filament's vortex line runs aft, so its forward extension
            # (tip -> infinity ahead) carries -Gamma; the left one's +Gamma
            sg = -gamma[0] if f == 0 else gamma[0]
            for k in range(6):
                evals += segment_line_integrals(A, x_fwd, sg, fam, c, p0, e, k, I0, I1,
                                                True, stack)
    return evals
