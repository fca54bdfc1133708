"""Exact integrals of a filament's induced velocity along a straight sample line.

In the plane normal to a filament (the generator's wind-frame y-z plane,
Eqs. 17-18) a point of the sample line is ``d(s) = d0 + s e`` relative to the
filament, with s in [0, 1].  Every vortex model induces a velocity
``sigma Gamma/(2 pi) G(r^2) J d`` with ``J d = (d_z, -d_y)`` and
``G = g(r)/r^2`` (see :mod:`jsbsim_wake.physics.vortex`).  This module
computes the four moments

    M = [ int G d_y ds,  int G d_z ds,  int s G d_y ds,  int s G d_z ds ]

over s in [0, 1], from which the unweighted and the linearly weighted line
averages of Eqs. 36-43 follow.

Methods
-------
* **Rational family** (hvm, burnham): ``G = 1/(r^2 + c)`` and r^2 is quadratic
  in s, so the moments are closed forms in atan and log.  They are written
  around the point of closest approach s* (d = d_perp + (s - s*) e), where
  they are well conditioned when the complex pole s* +- i H/|e| lies near the
  line.  Far from the line (Bernstein-ellipse parameter of the pole > 8) the
  closed forms cancel catastrophically while the integrand is nearly
  polynomial, so Gauss-Legendre is used there instead, with as few points as
  keep its error bound rho^-2n below 4e-15: 8 points for rho > 8, 6 for
  rho > 16, 4 for rho > 64 (most lines of a formation are that far from a
  filament; the test is three ellipse inequalities, no square root).  For
  hvm with the filament exactly on the line the result is the Cauchy
  principal value; with the filament on a line's end point it is infinite,
  as the model is.
* **Gaussian family** (lamb_oseen, modified_hvm, kurylowich): outside the
  window ``r^2 < 36 R^2`` the core factor is 1 to within e^-36, so the exact
  hvm closed form applies.  Inside, the integrand is entire and varies on the
  scale R; the window is split at the closest approach and into pieces no
  longer than 2 R along the line, each integrated with Gauss-Legendre: 8
  points on pieces up to 2 R, 6 up to 1 R, 4 up to 0.2 R (a wide, aged core
  seen along a short line), each below 1.5e-9 relative error for every offset
  of the piece from the core.  A narrow core can therefore never be stepped
  over.  Where r^2 > R^2, 1 - e^-x is taken with exp, the cheaper call (no
  cancellation there).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_GL8_X, _GL8_W = np.polynomial.legendre.leggauss(8)
_GL6_X, _GL6_W = np.polynomial.legendre.leggauss(6)
_GL4_X, _GL4_W = np.polynomial.legendre.leggauss(4)
#: above this Bernstein parameter the pole is far: Gauss-Legendre, not closed form
RHO_FAR = 8.0
#: Bernstein parameters above which 6 and 4 Gauss-Legendre points keep rho^-2n below 4e-15
RHO_FAR_6 = 16.0
RHO_FAR_4 = 64.0
#: Gaussian pieces no longer than 2 lambda R take 6 (4) points for lambda up to these; longer
#: pieces (up to PIECE_LENGTH_R) take 8.  Each keeps a piece's relative error below 1.5e-9
#: (measured for every offset of the piece from the core, tests/test_physics_coupling.py)
PIECE_LAMBDA_6 = 0.5
PIECE_LAMBDA_4 = 0.1
#: half-width of the Gaussian window in core lengths R (exp(-36) ~ 2e-16)
WINDOW_KAPPA = 6.0
#: longest Gauss-Legendre piece inside the window, in core lengths R
PIECE_LENGTH_R = 2.0

#: an hvm filament closer to the line than this fraction of the line's length
#: counts as lying on it (principal value)
PV_TOLERANCE = 1e-10

RATIONAL = 0
GAUSSIAN = 1


@njit(cache=True, inline="always")
def _G(family: int, c: float, r2: float) -> float:
    if family == RATIONAL:
        return 1.0 / (r2 + c)
    x = r2 / c
    if x > 1.0:            # no cancellation in 1 - e^-x here, and exp is the cheaper call
        return (1.0 - math.exp(-x)) / r2
    if x < 1e-12:
        return (1.0 - 0.5 * x) / c
    return -math.expm1(-x) / r2


@njit(cache=True)
def _gauss_legendre(d0y, d0z, ey, ez, family, c, s0, s1, m, n=8):
    """Moments over [s0, s1] by ``n``-point Gauss-Legendre (n = 4, 6 or 8), added into m."""
    if n == 4:
        xs, ws = _GL4_X, _GL4_W
    elif n == 6:
        xs, ws = _GL6_X, _GL6_W
    else:
        xs, ws = _GL8_X, _GL8_W
    half = 0.5 * (s1 - s0)
    mid = 0.5 * (s1 + s0)
    for i in range(xs.shape[0]):
        s = mid + half * xs[i]
        w = half * ws[i]
        dy = d0y + s * ey
        dz = d0z + s * ez
        g = w * _G(family, c, dy * dy + dz * dz)
        m[0] += g * dy
        m[1] += g * dz
        m[2] += g * s * dy
        m[3] += g * s * dz


@njit(cache=True, inline="always")
def _outside_ellipse(x, y, rho):
    # (x, y) outside the Bernstein ellipse E_rho of [-1, 1] (foci +-1, semi-axes (rho +- 1/rho)/2)
    A = 0.5 * (rho + 1.0 / rho)
    B = 0.5 * (rho - 1.0 / rho)
    return (x / A) ** 2 + (y / B) ** 2 > 1.0


@njit(cache=True)
def _far_pole_points(s_star, pole_im, s0, s1):
    """Gauss-Legendre points for the pole s* + i pole_im on [s0, s1], or 0 when it is near.

    The pole mapped to [-1, 1] lies outside E_rho exactly when its Bernstein parameter
    |z + sqrt(z^2 - 1)| exceeds rho; the n-point rule's error then scales as rho^-2n,
    below 4e-15 for n = 8, 6, 4 at rho > 8, 16, 64.
    """
    x = (2.0 * s_star - s0 - s1) / (s1 - s0)
    y = 2.0 * pole_im / (s1 - s0)
    if not _outside_ellipse(x, y, RHO_FAR):
        return 0
    if not _outside_ellipse(x, y, RHO_FAR_6):
        return 8
    if not _outside_ellipse(x, y, RHO_FAR_4):
        return 6
    return 4


@njit(cache=True)
def _rational(d0y, d0z, ey, ez, c, s0, s1, m):
    """Moments over [s0, s1] of G = 1/(r^2 + c), added into m."""
    a = ey * ey + ez * ez
    if s1 <= s0:
        return
    if a == 0.0:
        _gauss_legendre(d0y, d0z, ey, ez, RATIONAL, c, s0, s1, m)
        return
    b = d0y * ey + d0z * ez
    s_star = -b / a
    cross = d0y * ez - d0z * ey
    H2 = cross * cross / a + c
    sa = math.sqrt(a)
    n_points = _far_pole_points(s_star, math.sqrt(H2) / sa, s0, s1)
    if n_points:
        _gauss_legendre(d0y, d0z, ey, ez, RATIONAL, c, s0, s1, m, n_points)
        return
    # closest-approach vector d_perp = d0 + s* e (perpendicular to e)
    py = d0y + s_star * ey
    pz = d0z + s_star * ez
    t0 = s0 - s_star
    t1 = s1 - s_star
    dt = s1 - s0
    if H2 > PV_TOLERANCE * PV_TOLERANCE * a * max(t0 * t0, t1 * t1):
        H = math.sqrt(H2)
        B0 = math.atan2(sa * dt * H, H2 + a * t0 * t1) / (sa * H)
    else:
        # hvm filament on the line to rounding: the one-sided limits differ by the
        # jump pi/|e| across the filament; exactly on it the integral is the
        # principal value, in which d_perp B0 vanishes
        B0 = 0.0
        py = 0.0
        pz = 0.0
    B1 = 0.5 / a * math.log((a * t1 * t1 + H2) / (a * t0 * t0 + H2))
    B2 = (dt - H2 * B0) / a
    m[0] += py * B0 + ey * B1
    m[1] += pz * B0 + ez * B1
    m[2] += py * (s_star * B0 + B1) + ey * (s_star * B1 + B2)
    m[3] += pz * (s_star * B0 + B1) + ez * (s_star * B1 + B2)


@njit(cache=True)
def _gaussian(d0y, d0z, ey, ez, c, m):
    """Moments over [0, 1] of G = (1 - exp(-r^2/c))/r^2, added into m."""
    a = ey * ey + ez * ez
    if a == 0.0:
        _gauss_legendre(d0y, d0z, ey, ez, GAUSSIAN, c, 0.0, 1.0, m)
        return
    b = d0y * ey + d0z * ez
    s_star = -b / a
    cross = d0y * ez - d0z * ey
    h2 = cross * cross / a
    reach2 = WINDOW_KAPPA * WINDOW_KAPPA * c - h2
    if reach2 <= 0.0:
        _rational(d0y, d0z, ey, ez, 0.0, 0.0, 1.0, m)
        return
    sa = math.sqrt(a)
    w = math.sqrt(reach2) / sa
    lo = max(0.0, s_star - w)
    hi = min(1.0, s_star + w)
    if lo >= hi:
        _rational(d0y, d0z, ey, ez, 0.0, 0.0, 1.0, m)
        return
    _rational(d0y, d0z, ey, ez, 0.0, 0.0, lo, m)
    _rational(d0y, d0z, ey, ez, 0.0, hi, 1.0, m)
    piece = PIECE_LENGTH_R * math.sqrt(c) / sa
    if lo < s_star < hi:
        _pieces(d0y, d0z, ey, ez, c, lo, s_star, piece, m)
        _pieces(d0y, d0z, ey, ez, c, s_star, hi, piece, m)
    else:
        _pieces(d0y, d0z, ey, ez, c, lo, hi, piece, m)


@njit(cache=True)
def _pieces(d0y, d0z, ey, ez, c, s0, s1, piece, m):
    n = int(math.ceil((s1 - s0) / piece))
    if n < 1:
        n = 1
    step = (s1 - s0) / n
    # half a piece in core lengths R (piece / PIECE_LENGTH_R is the full 2R piece in s)
    lam = step / piece * (0.5 * PIECE_LENGTH_R)
    n_points = 4 if lam <= PIECE_LAMBDA_4 else (6 if lam <= PIECE_LAMBDA_6 else 8)
    for j in range(n):
        _gauss_legendre(d0y, d0z, ey, ez, GAUSSIAN, c, s0 + j * step, s0 + (j + 1) * step, m, n_points)


@njit(cache=True)
def line_moments(d0y: float, d0z: float, ey: float, ez: float,
                 family: int, c_m2: float, m: np.ndarray) -> None:
    """Add the four moments of the module docstring into ``m`` (shape (4,)).

    d0 = (d0y, d0z): the line's start relative to the filament, in the plane
    normal to it (m); e = (ey, ez): the line's extent projected on that plane
    (m); ``family`` and ``c_m2`` as in :class:`~jsbsim_wake.physics.vortex.KernelFamily`.
    Moments have units of 1/m (G d integrated over the unit parameter s).
    """
    if family == GAUSSIAN and c_m2 > 0.0:
        _gaussian(d0y, d0z, ey, ez, c_m2, m)
    else:
        _rational(d0y, d0z, ey, ez, c_m2, 0.0, 1.0, m)
