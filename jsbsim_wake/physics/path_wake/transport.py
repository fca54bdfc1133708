"""Path wake: transport of each vortex of a pair on its own, in the plane across the filament.

**Cross plane.**  y is lateral (horizontal, positive to the right of the
filament's flight direction, m), z the height above the ground (m, up).
Seen from behind, looking along the flight direction, circulation is
counterclockwise positive: the right-tip vortex has Gamma_R = +Gamma and the
left-tip vortex Gamma_L = -Gamma (README, Conventions: air rises outboard of
each tip and sinks inboard).  The lateral axis in NED is
``lateral = normalize(along x up)`` (:func:`lateral_axis_ned`).  The cross plane
is the vertical plane normal to the filament's horizontal direction; for a
filament that climbs or descends at gamma the true normal plane differs by
that angle, and the induced speeds by a factor cos gamma (0.14 % on a 3 deg
glide path), which is neglected.

**Velocity of each vortex** (:func:`pair_rates`), the sum of

* the mean wind at its own height, W(z) of the profile
  (:mod:`jsbsim_wake.physics.wind_profile`), projected on the cross plane;
* the other vortex's induction: a point vortex j moves a point P at
  ``u_y = -Gamma_j (z - z_j) / (2 pi (r^2 + r_c^2))``,
  ``u_z = Gamma_j (y - y_j) / (2 pi (r^2 + r_c^2))``, r = |P - P_j|: the
  rational (Burnham-Hallock) core of :mod:`jsbsim_wake.physics.vortex` with
  the caller's r_c, which at r = b0 >> r_c is the potential vortex.  Out of
  ground effect the pair descends at w = Gamma / (2 pi b) and keeps its
  spacing;
* with the ground on, the images of all vortices (-Gamma_j at (y_j, -z_j)),
  each vortex feeling its own image too.  An inviscid pair then follows
  ``1/y^2 + 1/z^2 = const`` (y the half-spacing): it spreads and stops
  descending at z = b0/2 (the vortex in a right-angled corner, r sin 2theta =
  const: Lamb, *Hydrodynamics*, 6th ed. 1932, Ch. VII; NOTES, "A vortex pair
  over the ground").

In a crosswind the upwind vortex's image drives it upwind at Gamma/(4 pi z)
against the wind: it stalls over the ground where W(z) = Gamma/(4 pi z), the
hazard of a vortex hanging over a runway (tested); a sheared profile advects
the two vortices at their own heights, so a pair whose vortices are at
different heights tilts.

**Not modelled: rebound and shear tilting from secondary vorticity.**  P2P's
ground-proximity treatment (Holzaepfel 2006, J. Aircraft 43(3), 700-708;
Holzaepfel & Steen, AIAA J. 45(1), 2007, doi:10.2514/1.23917) puts secondary vortices,
shed by the ground's boundary layer, beside the primaries; they make a vortex
rebound and, with the crosswind's own shear layer, make the rebound
asymmetric.  Its parameters (the secondaries' strength, placement and onset)
could not be retrieved for this work, and a model built only from the wall's
vorticity flux (Morton, Geophys. Astrophys. Fluid Dyn. 28, 1984, 277-308), fed
into one lumped secondary per primary, was tried and rejected: with nothing to
stop the feed, its secondary grew to 10-18 Gamma0 over 20 t0.  The kernels
here are therefore the inviscid pair with its images: it stops at b0/2 and
spreads, with no rebound.

State (:class:`PairColumn`, shape (4,)): the two vortices' positions in the
cross plane.  :func:`pair_rates` gives its rate, :func:`pair_step_rk4` advances
it by one classical Runge-Kutta step and :func:`integrate_pair` over many;
:func:`node_velocities_ned` gives a node's right and left 3-D velocities (NED)
for a history that moves node positions itself.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.physics.wind_profile import wind_ned_at_height


class PairColumn(IntEnum):
    """Columns of the cross-plane state (4,), m."""

    Y_RIGHT = 0
    Z_RIGHT = 1
    Y_LEFT = 2
    Z_LEFT = 3


N_PAIR_STATE = 4


class GroundEffect(NamedTuple):
    """Options of the cross-plane kernels.

    ground:         the ground plane z = 0 and the images on.
    core_radius_m:  r_c of the rational core, m (0: point vortices).
    """

    ground: bool
    core_radius_m: float


def pair_state(y_right_m: float, z_right_m: float, y_left_m: float, z_left_m: float) -> np.ndarray:
    """A cross-plane state (4,), m (z: height above the ground)."""
    s = np.zeros(N_PAIR_STATE)
    s[PairColumn.Y_RIGHT] = y_right_m
    s[PairColumn.Z_RIGHT] = z_right_m
    s[PairColumn.Y_LEFT] = y_left_m
    s[PairColumn.Z_LEFT] = z_left_m
    return s


@njit(cache=True)
def lateral_axis_ned(along_ned):
    """Unit lateral axis (3,) in NED: horizontal, to the right of the flight direction ``along_ned`` (3,).

    ``along x up`` normalised, up = (0, 0, -1); a vertical ``along`` gives zeros.
    """
    out = np.zeros(3)
    # along x (0, 0, -1) = (-along_e, along_n, 0)
    x = -along_ned[1]
    y = along_ned[0]
    n = math.sqrt(x * x + y * y)
    if n > 0.0:
        out[0] = x / n
        out[1] = y / n
    return out


@njit(cache=True, inline="always")
def _kernel(py, pz, yj, zj, gj, c):
    """Velocity (u_y, u_z) at P of a regularised point vortex Gamma_j at (y_j, z_j), m/s."""
    dy = py - yj
    dz = pz - zj
    den = 2.0 * math.pi * (dy * dy + dz * dz + c)
    if den <= 0.0:
        return 0.0, 0.0
    return -gj * dz / den, gj * dy / den


@njit(cache=True, inline="always")
def induced_velocities(state, gamma_right, gamma_left, ground):
    """Induced (no wind) velocities (vy_R, vz_R, vy_L, vz_L), m/s, of the pair in ``state`` (4,).

    gamma_right > 0, gamma_left < 0 (m^2/s); ``ground`` a :class:`GroundEffect`:
    each vortex feels the other and, on the ground, both images (its own too).
    """
    c = ground.core_radius_m * ground.core_radius_m
    yr = state[PairColumn.Y_RIGHT]
    zr = state[PairColumn.Z_RIGHT]
    yl = state[PairColumn.Y_LEFT]
    zl = state[PairColumn.Z_LEFT]
    vyr, vzr = _kernel(yr, zr, yl, zl, gamma_left, c)
    vyl, vzl = _kernel(yl, zl, yr, zr, gamma_right, c)
    if ground.ground:
        a, b = _kernel(yr, zr, yr, -zr, -gamma_right, c)
        vyr += a
        vzr += b
        a, b = _kernel(yr, zr, yl, -zl, -gamma_left, c)
        vyr += a
        vzr += b
        a, b = _kernel(yl, zl, yl, -zl, -gamma_left, c)
        vyl += a
        vzl += b
        a, b = _kernel(yl, zl, yr, -zr, -gamma_right, c)
        vyl += a
        vzl += b
    return vyr, vzr, vyl, vzl


@njit(cache=True, inline="always")
def pair_rates(state, gamma_right, gamma_left, ground, profile, lateral_ned, rates):
    """d(state)/dt (4,), m/s, into ``rates`` for the cross-plane state ``state`` (4,).

    gamma_right > 0, gamma_left < 0: the vortices' circulations (m^2/s) over
    the step (they may differ); ground: :class:`GroundEffect`; profile: a
    :class:`~jsbsim_wake.physics.wind_profile.WindProfile` (its heights are z);
    lateral_ned (3,): the lateral axis in NED (:func:`lateral_axis_ned`).
    The wind enters with its component along the lateral axis and its upward one.
    """
    vyr, vzr, vyl, vzl = induced_velocities(state, gamma_right, gamma_left, ground)
    lx, ly, lz = lateral_ned[0], lateral_ned[1], lateral_ned[2]
    wn, we, wd = wind_ned_at_height(profile, state[PairColumn.Z_RIGHT])
    rates[PairColumn.Y_RIGHT] = vyr + wn * lx + we * ly + wd * lz
    rates[PairColumn.Z_RIGHT] = vzr - wd
    wn, we, wd = wind_ned_at_height(profile, state[PairColumn.Z_LEFT])
    rates[PairColumn.Y_LEFT] = vyl + wn * lx + we * ly + wd * lz
    rates[PairColumn.Z_LEFT] = vzl - wd


@njit(cache=True)
def pair_step_rk4(state, gamma_right, gamma_left, ground, profile, lateral_ned, dt_s, work):
    """Advance ``state`` (4,) in place by dt_s (classical RK4); ``work`` (5, 4) is scratch."""
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    tmp = work[4]
    pair_rates(state, gamma_right, gamma_left, ground, profile, lateral_ned, k1)
    for j in range(N_PAIR_STATE):
        tmp[j] = state[j] + 0.5 * dt_s * k1[j]
    pair_rates(tmp, gamma_right, gamma_left, ground, profile, lateral_ned, k2)
    for j in range(N_PAIR_STATE):
        tmp[j] = state[j] + 0.5 * dt_s * k2[j]
    pair_rates(tmp, gamma_right, gamma_left, ground, profile, lateral_ned, k3)
    for j in range(N_PAIR_STATE):
        tmp[j] = state[j] + dt_s * k3[j]
    pair_rates(tmp, gamma_right, gamma_left, ground, profile, lateral_ned, k4)
    for j in range(N_PAIR_STATE):
        state[j] += dt_s / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit(cache=True)
def integrate_pair(state0, gamma_right, gamma_left, ground, profile, lateral_ned, dt_s, out):
    """Integrate a pair: out[0] = state0, out[k + 1] = the state after step k of dt_s (RK4).

    gamma_right, gamma_left (n,): the circulations during each of the n steps
    (constant within a step: from a decay law, or constant); out (n + 1, 4), m.
    """
    n = gamma_right.shape[0]
    work = np.empty((5, N_PAIR_STATE))
    s = state0.copy()
    for j in range(N_PAIR_STATE):
        out[0, j] = s[j]
    for k in range(n):
        pair_step_rk4(s, gamma_right[k], gamma_left[k], ground, profile, lateral_ned, dt_s, work)
        for j in range(N_PAIR_STATE):
            out[k + 1, j] = s[j]


@njit(cache=True, inline="always")
def node_velocities_ned(state, gamma_right, gamma_left, ground, profile, lateral_ned, out):
    """A node's right (out[0]) and left (out[1]) velocities, NED, m/s: the full 3-D mean wind at
    each vortex's height plus its induced velocity along the lateral axis and up.

    For a history that moves node positions (the along-track wind also moves a
    node along its filament, which the cross plane does not show).  Arguments
    as :func:`pair_rates`; out (2, 3).
    """
    vyr, vzr, vyl, vzl = induced_velocities(state, gamma_right, gamma_left, ground)
    wn, we, wd = wind_ned_at_height(profile, state[PairColumn.Z_RIGHT])
    out[0, 0] = wn + vyr * lateral_ned[0]
    out[0, 1] = we + vyr * lateral_ned[1]
    out[0, 2] = wd + vyr * lateral_ned[2] - vzr
    wn, we, wd = wind_ned_at_height(profile, state[PairColumn.Z_LEFT])
    out[1, 0] = wn + vyl * lateral_ned[0]
    out[1, 1] = we + vyl * lateral_ned[1]
    out[1, 2] = wd + vyl * lateral_ned[2] - vzl
