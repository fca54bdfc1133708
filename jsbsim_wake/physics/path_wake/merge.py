"""Path wake: one generator's whole wake on one receiver, with merging and culling.

Stretches of the wake are merged into chords no longer than ``merge_ratio`` times
their distance to the receiver, chords beyond ``cull_distance_m`` are dropped and far
chords take the 2-point rule; the rest goes through the segment kernel
(:mod:`.segment`).  The chords are laid first; the vortex age at the receiver is then
searched in those that can hold the nearest native segment, and the chords' fields summed.  The filaments close through the bound vortex or continue ahead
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
def _nearest_native(verts, centre, f, a0, a1, best):
    """The native segment of filament f between vertices a0 and a1 nearest the centre, searched
    in order, the first strictly nearer than ``best`` (m^2) winning: (its squared distance,
    its start index, the parameter of the nearest point on it); (best, -1, 0) if none is."""
    a_min = -1
    t_min = 0.0
    for a in range(a0, a1):
        dx, dy, dz = (verts[a + 1, f, 0] - verts[a, f, 0], verts[a + 1, f, 1] - verts[a, f, 1],
                      verts[a + 1, f, 2] - verts[a, f, 2])
        wx, wy, wz = centre[0] - verts[a, f, 0], centre[1] - verts[a, f, 1], centre[2] - verts[a, f, 2]
        L2 = dx * dx + dy * dy + dz * dz
        t = 0.0 if L2 <= 0.0 else _clamp01((wx * dx + wy * dy + wz * dz) / L2)
        ex, ey, ez = wx - t * dx, wy - t * dy, wz - t * dz
        d2 = ex * ex + ey * ey + ez * ez
        if d2 < best:
            best = d2
            a_min = a
            t_min = t
    return best, a_min, t_min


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
    merge2 = merge_ratio * merge_ratio
    cull2 = cull_distance_m * cull_distance_m
    # 1. the chords, filament by filament, newest first: native segment a -> a+1, extended while
    # the chord stays short against its distance.  Each keeps its Gamma (length-averaged), its
    # squared distance to the centre and a bound on how far its native segments stray from it
    # (they lie in the ellipsoid of foci A, B and major axis their length: semi-minor axis)
    n_max = 2 * max(nv - 1, 1)
    ch_f = np.empty(n_max, dtype=np.int64)
    ch_a = np.empty(n_max, dtype=np.int64)
    ch_j = np.empty(n_max, dtype=np.int64)
    ch_g = np.empty(n_max)
    ch_d2 = np.empty(n_max)
    ch_lb2 = np.empty(n_max)
    n_ch = 0
    for f in range(2):
        a = 0
        while a < nv - 1:
            j = a + 1
            seg_len = math.sqrt((verts[j, f, 0] - verts[a, f, 0]) ** 2 + (verts[j, f, 1] - verts[a, f, 1]) ** 2
                                + (verts[j, f, 2] - verts[a, f, 2]) ** 2)
            L_acc = seg_len
            g_acc = seg_len * 0.5 * (gamma[a] + gamma[j])
            ax, ay, az = verts[a, f, 0], verts[a, f, 1], verts[a, f, 2]
            wx, wy, wz = centre[0] - ax, centre[1] - ay, centre[2] - az
            while j + 1 < nv:
                # the squared distance of the centre to the chord a -> j+1 (_point_segment_distance2)
                dx, dy, dz = verts[j + 1, f, 0] - ax, verts[j + 1, f, 1] - ay, verts[j + 1, f, 2] - az
                chord2 = dx * dx + dy * dy + dz * dz
                t = 0.0 if chord2 <= 0.0 else _clamp01((wx * dx + wy * dy + wz * dz) / chord2)
                ex, ey, ez = wx - t * dx, wy - t * dy, wz - t * dz
                if chord2 > merge2 * (ex * ex + ey * ey + ez * ez):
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
            ch_f[n_ch] = f
            ch_a[n_ch] = a
            ch_j[n_ch] = j
            ch_g[n_ch] = g_acc / L_acc if L_acc > 0.0 else gamma[a]
            d2 = _point_segment_distance2(centre[0], centre[1], centre[2], A, B)
            ch_d2[n_ch] = d2
            if j == a + 1:
                ch_lb2[n_ch] = d2
            else:
                L2 = (B[0] - A[0]) ** 2 + (B[1] - A[1]) ** 2 + (B[2] - A[2]) ** 2
                # the semi-minor axis, widened against rounding
                stray = 0.5 * math.sqrt(max(L_acc * L_acc - L2, 0.0)) * (1.0 + 1e-9) + 1e-9 * L_acc
                lb = math.sqrt(d2) - stray
                ch_lb2[n_ch] = lb * lb if lb > 0.0 else 0.0
            n_ch += 1
            a = j
    # 2. the vortex age at the receiver: at the wake's point nearest its c.m.; every segment's
    # core uses it (the paper's convention, Sec. IV: the points of one receiver share one age),
    # while each segment keeps its own decayed Gamma.  Only the chords whose native segments
    # can come nearer than the nearest found so far are searched, in the order of the full
    # search (the first segment at the least distance wins): the same segment as searching all
    upper = np.inf
    if n_ch > 0:
        first = 0
        for q in range(1, n_ch):
            if ch_lb2[q] < ch_lb2[first]:
                first = q
        upper = _nearest_native(verts, centre, ch_f[first], ch_a[first], ch_j[first], np.inf)[0]
    best = np.inf
    best_a = 0
    best_t = 0.0
    for q in range(n_ch):
        if ch_lb2[q] > upper:
            continue
        d2, a_min, t_min = _nearest_native(verts, centre, ch_f[q], ch_a[q], ch_j[q], best)
        if d2 < best:
            best, best_a, best_t = d2, a_min, t_min
    a, t = best_a, best_t
    tau_rx = 0.0
    g0_rx = gamma0[0]
    if n_ch > 0:
        tau_rx = age_s[a] + t * (age_s[a + 1] - age_s[a])
        g0_rx = gamma0[a] + t * (gamma0[a + 1] - gamma0[a])
        diag[1] = gamma[a] + t * (gamma[a + 1] - gamma[a])
    fam, rc, c = core_parameters(model_code, core_coefficient, viscosity_m2_s, tau_rx, g0_rx)
    diag[0] = tau_rx
    diag[2] = rc
    diag[3] = math.sqrt(best)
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
    # 3. the chords' fields, culled beyond cull_distance_m
    for q in range(n_ch):
        g_seg = ch_g[q]
        dc2 = ch_d2[q]
        if g_seg == 0.0 or dc2 > cull2:
            continue
        f, a, j = ch_f[q], ch_a[q], ch_j[q]
        # right filament: vortex line aft (newer -> older); left: forward
        src, dst = (a, j) if f == 0 else (j, a)
        for k in range(3):
            A[k] = verts[src, f, k]
            B[k] = verts[dst, f, k]
        evals += chord_line_integrals(A, B, g_seg, fam, c, p0, e, I0, I1, dc2 >= far * far, stack)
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
