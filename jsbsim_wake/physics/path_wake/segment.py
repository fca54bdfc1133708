"""Path wake: the Biot-Savart kernel of one straight, core-regularised vortex segment.

The induced velocity of a segment A->B (and of a semi-infinite line) and its adaptive
Gauss-Legendre line integrals I0 = int W ds, I1 = int s W ds along one receiver
half-line (see :mod:`jsbsim_wake.physics.path_wake` for the formulas and tolerances);
:func:`chord_line_integrals` takes one segment on all six half-lines with the same rule.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


_GL_N = (2, 3, 5, 8)
_GL_X = np.zeros((4, 8))
_GL_W = np.zeros((4, 8))
for _i, _n in enumerate(_GL_N):
    _x, _w = np.polynomial.legendre.leggauss(_n)
    _GL_X[_i, :_n] = _x
    _GL_W[_i, :_n] = _w
#: a piece with (distance scale)/(length) below this is bisected
ACCEPT_RATIO = 0.5
#: ratio thresholds of the Gauss-Legendre rules of 2, 3, 5 points (below: 8)
_TIER_RATIO = (8.0, 3.0, 1.2)
#: fast-math flags of the field kernels: no NaN/inf assumptions (a hvm filament on a line is inf)
_FAST = {"nsz", "contract"}
#: deepest bisection (a filament exactly on an hvm line is singular anyway)
MAX_PIECES = 64


@njit(cache=True, inline="always", fastmath=_FAST)
def _segment_velocity(ax, ay, az, bx, by, bz, px, py, pz, gamma, family, c):
    """The regularised Biot-Savart velocity (ux, uy, uz) of A->B at P, m/s."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    cr2 = cx * cx + cy * cy + cz * cz
    r0x, r0y, r0z = bx - ax, by - ay, bz - az
    L2 = r0x * r0x + r0y * r0y + r0z * r0z
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    if n1 == 0.0 or n2 == 0.0 or L2 == 0.0:
        return 0.0, 0.0, 0.0
    if family == 0 or c <= 0.0:
        den = cr2 + c * L2 if c > 0.0 else cr2
        if den <= 0.0:
            return 0.0, 0.0, 0.0
        fac = 1.0 / den
    else:
        x = cr2 / (L2 * c)
        if x < 1e-12:
            fac = (1.0 - 0.5 * x) / (c * L2)
        elif x > 37.0:
            fac = 1.0 / cr2      # exp(-37) < 1e-16: outside the core to double precision
        else:
            fac = -math.expm1(-x) / cr2
    K = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2
    s = gamma / (4.0 * math.pi) * fac * K
    return s * cx, s * cy, s * cz


@njit(cache=True, inline="always", fastmath=_FAST)
def _semi_infinite_velocity(ax, ay, az, dx, dy, dz, px, py, pz, gamma, family, c):
    """The velocity (ux, uy, uz) at P of a vortex line from A to infinity along the unit d."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    if n1 == 0.0:
        return 0.0, 0.0, 0.0
    cx = dy * r1z - dz * r1y
    cy = dz * r1x - dx * r1z
    cz = dx * r1y - dy * r1x
    h2 = cx * cx + cy * cy + cz * cz
    if family == 0 or c <= 0.0:
        den = h2 + c if c > 0.0 else h2
        if den <= 0.0:
            return 0.0, 0.0, 0.0
        fac = 1.0 / den
    else:
        x = h2 / c
        fac = (1.0 - 0.5 * x) / c if x < 1e-12 else -math.expm1(-x) / h2
    s = gamma / (4.0 * math.pi) * fac * (1.0 + (dx * r1x + dy * r1y + dz * r1z) / n1)
    return s * cx, s * cy, s * cz


#: length of the finite stand-in of a semi-infinite line in the quadrature's distance test, m
SEMI_INFINITE_PROXY_M = 1.0e5


@njit(cache=True, inline="always")
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@njit(cache=True, inline="always", fastmath=_FAST)
def _segment_distance(px, py, pz, ux, uy, uz, qx, qy, qz, vx, vy, vz):
    # shortest distance between p + s u and q + t v, s, t in [0, 1]
    rx, ry, rz = px - qx, py - qy, pz - qz
    a = ux * ux + uy * uy + uz * uz
    e = vx * vx + vy * vy + vz * vz
    f = vx * rx + vy * ry + vz * rz
    if a <= 0.0 and e <= 0.0:
        return math.sqrt(rx * rx + ry * ry + rz * rz)
    if a <= 0.0:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = ux * rx + uy * ry + uz * rz
        if e <= 0.0:
            t = 0.0
            s = _clamp01(-c / a)
        else:
            b = ux * vx + uy * vy + uz * vz
            den = a * e - b * b
            s = _clamp01((b * f - c * e) / den) if den > 1e-14 * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    dx = rx + s * ux - t * vx
    dy = ry + s * uy - t * vy
    dz = rz + s * uz - t * vz
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def segment_distance_m(p0: np.ndarray, d1: np.ndarray, q0: np.ndarray, d2: np.ndarray) -> float:
    """Shortest distance between segments p0 + s d1 and q0 + t d2, s, t in [0, 1], m."""
    return _segment_distance(p0[0], p0[1], p0[2], d1[0], d1[1], d1[2],
                             q0[0], q0[1], q0[2], d2[0], d2[1], d2[2])


@njit(cache=True, fastmath=_FAST)
def segment_line_integrals(A, B, gamma, family, c, p0, e, q, I0, I1, semi_infinite, stack):
    """Add int_0^1 u(p0[q] + s e[q]) ds and int_0^1 s u ds of segment A->B into I0[q], I1[q].

    With ``semi_infinite`` the vortex line runs from A to infinity along the
    unit vector B instead.  Adaptive Gauss-Legendre over s (module
    docstring); ``stack`` (2, MAX_PIECES) is scratch.  Returns the number of
    field evaluations (for the benchmark).
    """
    ex, ey, ez = e[q, 0], e[q, 1], e[q, 2]
    px0, py0, pz0 = p0[q, 0], p0[q, 1], p0[q, 2]
    L = math.sqrt(ex * ex + ey * ey + ez * ez)
    ax, ay, az = A[0], A[1], A[2]
    if semi_infinite:
        abx, aby, abz = SEMI_INFINITE_PROXY_M * B[0], SEMI_INFINITE_PROXY_M * B[1], SEMI_INFINITE_PROXY_M * B[2]
    else:
        abx, aby, abz = B[0] - ax, B[1] - ay, B[2] - az
    bx, by, bz = B[0], B[1], B[2]
    stack[0, 0] = 0.0
    stack[1, 0] = 1.0
    top = 1
    evals = 0
    j0x = j0y = j0z = j1x = j1y = j1z = 0.0
    while top > 0:
        top -= 1
        s0 = stack[0, top]
        s1 = stack[1, top]
        ds = s1 - s0
        d = _segment_distance(px0 + s0 * ex, py0 + s0 * ey, pz0 + s0 * ez, ds * ex, ds * ey,
                              ds * ez, ax, ay, az, abx, aby, abz)
        scale = math.sqrt(d * d + c)
        length = ds * L
        ratio = scale / length if length > 0.0 else np.inf
        if ratio < ACCEPT_RATIO and top + 2 <= MAX_PIECES and length > 1e-9 * L:
            mid = 0.5 * (s0 + s1)
            stack[0, top] = s0
            stack[1, top] = mid
            stack[0, top + 1] = mid
            stack[1, top + 1] = s1
            top += 2
            continue
        tier = _tier(ratio)
        npts = _GL_N[tier]
        half = 0.5 * ds
        midp = 0.5 * (s1 + s0)
        for i in range(npts):
            s = midp + half * _GL_X[tier, i]
            w = half * _GL_W[tier, i]
            if semi_infinite:
                ux, uy, uz = _semi_infinite_velocity(ax, ay, az, bx, by, bz, px0 + s * ex,
                                                     py0 + s * ey, pz0 + s * ez, gamma, family, c)
            else:
                ux, uy, uz = _segment_velocity(ax, ay, az, bx, by, bz, px0 + s * ex,
                                               py0 + s * ey, pz0 + s * ez, gamma, family, c)
            ws = w * s
            j0x += w * ux
            j0y += w * uy
            j0z += w * uz
            j1x += ws * ux
            j1y += ws * uy
            j1z += ws * uz
        evals += npts
    I0[q, 0] += j0x
    I0[q, 1] += j0y
    I0[q, 2] += j0z
    I1[q, 0] += j1x
    I1[q, 1] += j1y
    I1[q, 2] += j1z
    return evals


@njit(cache=True, inline="always")
def _tier(ratio):
    """The Gauss-Legendre tier (index into _GL_N) for a piece whose distance scale over length is ``ratio``."""
    if ratio >= _TIER_RATIO[0]:
        return 0
    if ratio >= _TIER_RATIO[1]:
        return 1
    if ratio >= _TIER_RATIO[2]:
        return 2
    return 3


#: below this x = h^2 / c the Gaussian core's 1 - exp(-x) is taken as -expm1(-x) (relative
#: rounding of 1 - exp(-x) is at most 2.2e-16 / x: 4.4e-15 here)
_EXPM1_BELOW = 0.05


@njit(cache=True, inline="always", fastmath=_FAST)
def _line_rule(A, B, p0, e, q, gamma, family, c, tier, I0, I1):
    """Gauss-Legendre rule ``tier`` of the segment A -> B (r0 = B - A) over the whole half-line
    p + s e, s in [0, 1] (p = p0[q], e = e[q]), added into I0[q], I1[q]; returns the number
    of points.  Inlined: the caller's A, r0 and L2 arithmetic is repeated here, the same bits.

    The velocity of :func:`_segment_velocity`, arranged for one line: r1 = w1 + s e and
    r2 = w2 + s e (w1 = p - A, w2 = p - B), so r1 x r2 = w1 x w2 + s (r0 x e) and
    r0.r1 = r0.w1 + s r0.e are set up once per line, and K g/(h^2 L^2) is one division:
    (r0.r1 n2 - r0.r2 n1) g / (n1 n2 den), with den = |r1 x r2|^2 (+ c L^2 in the
    rational family) and g = 1 - exp(-x) in the Gaussian one (x = h^2 / c)."""
    ax, ay, az = A[0], A[1], A[2]
    r0x, r0y, r0z = B[0] - ax, B[1] - ay, B[2] - az
    L2 = r0x * r0x + r0y * r0y + r0z * r0z
    px, py, pz = p0[q, 0], p0[q, 1], p0[q, 2]
    ex, ey, ez = e[q, 0], e[q, 1], e[q, 2]
    w1x, w1y, w1z = px - ax, py - ay, pz - az
    w2x, w2y, w2z = w1x - r0x, w1y - r0y, w1z - r0z
    c0x = w1y * w2z - w1z * w2y
    c0y = w1z * w2x - w1x * w2z
    c0z = w1x * w2y - w1y * w2x
    c1x = r0y * ez - r0z * ey
    c1y = r0z * ex - r0x * ez
    c1z = r0x * ey - r0y * ex
    k1 = r0x * w1x + r0y * w1y + r0z * w1z
    k2 = r0x * w2x + r0y * w2y + r0z * w2z
    ke = r0x * ex + r0y * ey + r0z * ez
    gaussian = family != 0 and c > 0.0
    cL2 = c * L2 if c > 0.0 else 0.0
    inv_cL2 = 1.0 / cL2 if gaussian else 0.0
    npts = _GL_N[tier]
    j0x = j0y = j0z = j1x = j1y = j1z = 0.0
    g4pi = gamma / (4.0 * math.pi)
    for i in range(npts):
        s = 0.5 + 0.5 * _GL_X[tier, i]
        w = 0.5 * _GL_W[tier, i]
        r1x, r1y, r1z = w1x + s * ex, w1y + s * ey, w1z + s * ez
        r2x, r2y, r2z = w2x + s * ex, w2y + s * ey, w2z + s * ez
        cx, cy, cz = c0x + s * c1x, c0y + s * c1y, c0z + s * c1z
        cr2 = cx * cx + cy * cy + cz * cz
        n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
        n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
        num = (k1 + s * ke) * n2 - (k2 + s * ke) * n1
        if gaussian:
            x = cr2 * inv_cL2
            if x < 1e-12:
                num *= 1.0 - 0.5 * x
                den = cL2
            else:
                if x > 37.0:
                    pass              # exp(-37) < 1e-16: outside the core to double precision
                elif x < _EXPM1_BELOW:
                    num *= -math.expm1(-x)
                else:
                    num *= 1.0 - math.exp(-x)
                den = cr2
        else:
            den = cr2 + cL2
        den *= n1 * n2
        if den <= 0.0:
            continue
        f = g4pi * num / den
        fx, fy, fz = f * cx, f * cy, f * cz
        ws = w * s
        j0x += w * fx
        j0y += w * fy
        j0z += w * fz
        j1x += ws * fx
        j1y += ws * fy
        j1z += ws * fz
    I0[q, 0] += j0x
    I0[q, 1] += j0y
    I0[q, 2] += j0z
    I1[q, 0] += j1x
    I1[q, 1] += j1y
    I1[q, 2] += j1z
    return npts


@njit(cache=True, fastmath=_FAST)
def chord_line_integrals(A, B, gamma, family, c, p0, e, I0, I1, far, stack):
    """:func:`segment_line_integrals` of segment A->B on all six half-lines at once; the same rule.

    Each half-line whose whole length passes the acceptance test (distance scale over length
    >= ACCEPT_RATIO) takes its tier's Gauss-Legendre rule in one piece, set up once per line
    (:func:`_line_rule`); a line that does not is bisected by :func:`segment_line_integrals`.
    ``far``: the segment is at least ``FAR_RATIO`` half-line lengths from every point of
    the lines, so every line takes the 2-point rule without the distance tests
    (the 2-point tier of every line).  A, B (3,), m; gamma m^2/s; family, c as
    :func:`~jsbsim_wake.physics.vortex.core_parameters`; p0, e (6, 3) m; I0, I1 (6, 3)
    accumulate, m/s (the frame of A, B, p0 and e); ``stack`` (2, MAX_PIECES) scratch.
    Returns the number of field evaluations.

    Error: the rule of :func:`segment_line_integrals` (the Bernstein-ellipse bound of each
    accepted piece's tier below 1e-6 of the segment's field there, module docstring of
    :mod:`jsbsim_wake.physics.path_wake`); the two agree to 1e-12 of the largest integral
    (tests/test_path_chord_kernel.py).
    """
    ax, ay, az = A[0], A[1], A[2]
    r0x, r0y, r0z = B[0] - ax, B[1] - ay, B[2] - az
    L2 = r0x * r0x + r0y * r0y + r0z * r0z
    if L2 == 0.0:
        return 0
    evals = 0
    for q in range(6):
        px, py, pz = p0[q, 0], p0[q, 1], p0[q, 2]
        ex, ey, ez = e[q, 0], e[q, 1], e[q, 2]
        if far:
            tier = 0
        else:
            d = _segment_distance(px, py, pz, ex, ey, ez, ax, ay, az, r0x, r0y, r0z)
            length = math.sqrt(ex * ex + ey * ey + ez * ez)
            ratio = math.sqrt(d * d + c) / length if length > 0.0 else np.inf
            if ratio < ACCEPT_RATIO:
                evals += segment_line_integrals(A, B, gamma, family, c, p0, e, q, I0, I1, False, stack)
                continue
            tier = _tier(ratio)
        evals += _line_rule(A, B, p0, e, q, gamma, family, c, tier, I0, I1)
    return evals
