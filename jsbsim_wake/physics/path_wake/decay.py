"""Path wake: circulation decay driven by the weather, the growth of the core, and the drop rule.

Normalisation (Holzaepfel, "Probabilistic two-phase wake vortex decay and
transport model", J. Aircraft 40(2), 2003, 323-331; the P2P model)::

    w0 = Gamma0 / (2 pi b0),   t0 = b0 / w0,   t* = age / t0,
    eps* = (eps b0)^(1/3) / w0,   N* = N t0,   nu* = nu / (w0 b0)

with b0 the initial vortex spacing (this package's effective span b'), eps the
eddy dissipation rate (m^2/s^3) and N the Brunt-Vaisala frequency (1/s).

**Two-phase law.**  The circulation of a node is Gamma0 f(t*), the form of P2P
that :func:`~jsbsim_wake.physics.path_wake.config.decay_factor` evaluates::

    f = A - exp(-R*^2 / (4 nu1* t*)) - [t* >= T2*] exp(-R*^2 / (4 nu2* (t* - T2*))),   clipped to [0, 1]

Each exponential is the circulation outside radius R of a Lamb-Oseen vortex
that diffuses with the effective viscosity nu1 from t = 0 (phase 1) or nu2 from
T2 on (phase 2): ``1 - exp(-R^2/(4 nu t))`` is ``1 - exp(-R*^2/(4 nu* t*))``
with the normalisation above.

**Onset of rapid decay** (:func:`onset_time_star`).  P2P takes the onset of
phase 2 from Sarpkaya's vortex demise time T_S* (Sarpkaya, "New model for
vortex decay in the atmosphere", J. Aircraft 37(1), 2000, 53-61), one t0
earlier, and shortens it in stable stratification::

    T_S* = 0.804 eps*^(-3/4)                        eps* >  0.2535
    eps* = T_S*^(1/4) exp(-0.70 T_S*)               eps* <= 0.2535   (solved for T_S* > 1/2.8)
    T20* = T_S* - 1,   T20* = T_QUIESCENT* = 5      for eps* <= 0.0235 (where T_S* - 1 reaches 5)
    T2*  = T20* exp(-0.185 T20* N*)                 (T20* held at 0 where T_S* < 1, eps* > 0.748)

Sarpkaya's two branches meet at eps* = 0.2535, T_S* = 2.250 (tested).  Where
these constants come from, plainly: the corpus at hand holds Sarpkaya's
relation and the P2P onset (the shift by one t0, the quiescent limit 5 at
eps* <= 0.0235 and the stratification factor exp(-0.185 T20* N*)) only as an
independent public restatement of Holzaepfel 2003 (a contrail code that cites
it), not the paper's page; they are transcribed here from that restatement and
are consistent with it at every branch point.  The effective viscosities nu1*,
nu2* and the constants A, R* of the P2P fits (Holzaepfel 2003; Holzaepfel
2006) could not be retrieved: the weather law keeps the scenario's
``decay_a``, ``decay_radius_star``, ``decay_nu1_star``, ``decay_nu2_star``
(:class:`~jsbsim_wake.physics.path_wake.config.DecayParameters`, whose defaults
are this project's representative values, not P2P's fitted ones) and replaces
only T2* by :func:`onset_time_star`.  Ground proximity changes the decay
(Holzaepfel & Steen, AIAA J. 45(1), 2007, doi:10.2514/1.23917: in ground
effect the rapid decay progresses more slowly); its parameters could not be
retrieved either, so the out-of-ground-effect law applies everywhere.

**Core growth** (:func:`core_radius_m`).  The same two Lamb-Oseen vortices give
the radius of peak tangential speed, r_c^2 = r_c0^2 + 4 alpha nu t with
alpha = 1.25643 (the Lamb-Oseen constant: V_theta peaks at r^2 = 4 alpha nu t)::

    r_c^2 = r_c0^2 + 4 alpha b0^2 (nu1* t* + nu2* max(t* - T2*, 0))

**Drop rule.**  A node whose circulation has fallen below
:data:`DROP_FRACTION_OF_GAMMA0` of its Gamma0 is dropped (:func:`is_negligible`).

Which keys give today's behaviour: ``[wake_path] decay = "p2p"`` (the default)
with the ``decay_*`` keys evaluates the fixed-parameter law exactly as before
and ignores ``edr_m2_s3`` and ``brunt_vaisala_per_s``; ``decay = "none"`` keeps
Gamma0.  ``decay = "p2p_weather"`` is the law of this module.

**Defaults and their sources** (README-ready).  The long-lived wake is carried
by the mean wind at each vortex's own height (``[atmosphere.wind_profile]``:
by default the constant ``wind_ned_mps``; ``power`` and ``log`` need their
``exponent`` or ``roughness_length_m``, which depend on terrain and stability
and have no default, and take ``wind_ned_mps`` at ``reference_height_m``,
default 10 m, the standard exposure of surface wind, WMO-No. 8; ``table`` rows
of height, north, east, down are interpolated linearly).  Each vortex also
moves under the other's induction, descending at w0 = Gamma0 / (2 pi b0) out of
ground effect, and, with ``[wake_path] ground = true`` (default false: the
ground far away, as before), under the images of both over flat ground at
``[atmosphere] ground_height_m`` (default 0 m, JSBSim's default terrain): an
inviscid pair stops descending at (4/b0^2 + 1/z0^2)^(-1/2), about b0/2, and
spreads, and an upwind vortex stalls where the crosswind equals Gamma/(4 pi z).
``decay = "p2p"`` (default) keeps the fixed two-phase law and today's numbers;
``decay = "p2p_weather"`` takes the onset of rapid decay from eps* = (eps b0)^(1/3)
/ w0 and N* = N t0 (P2P, Holzaepfel 2003: Sarpkaya's 2000 demise time less one
t0, 5 t0 in quiescent air, times exp(-0.185 T20* N*)).  eps is
``[atmosphere] edr_m2_s3``, else the shared turbulence field's, eps = 0.712
sigma^3 / L (the von Karman inertial subrange with Kolmogorov's C = 1.5, Pope
2000), else 0; N is ``brunt_vaisala_per_s`` (default 0, neutral).  The other
decay constants (A = 1, R* = 0.25, nu1* = 0.001, nu2* = 0.02) are this
project's representative values, not P2P's fitted ones, which this work could
not retrieve.  Not modelled: rebound from secondary vorticity, P2P's
in-ground-effect decay and shear tilting beyond the advection of each vortex
at its own height.  A node below 1 % of its Gamma0 is dropped.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

#: Sarpkaya (2000): above this eps* the demise time is the power law, below it the exponential form.
SARPKAYA_BRANCH_EPS_STAR = 0.2535
#: Sarpkaya (2000): T_S* = SARPKAYA_POWER_COEFFICIENT eps*^(-3/4) above the branch point.
SARPKAYA_POWER_COEFFICIENT = 0.804
#: Sarpkaya (2000): eps* = T_S*^(1/4) exp(-SARPKAYA_EXP_RATE T_S*) below the branch point.
SARPKAYA_EXP_RATE = 0.70
#: P2P: phase 2 starts this many t0 before Sarpkaya's demise time.
P2P_ONSET_LEAD_STAR = 1.0
#: P2P: onset of rapid decay in (nearly) quiescent air, t0 (used for eps* <= P2P_QUIESCENT_EPS_STAR).
P2P_QUIESCENT_ONSET_STAR = 5.0
#: P2P: eps* below which the onset is P2P_QUIESCENT_ONSET_STAR (there T_S* - 1 = 5).
P2P_QUIESCENT_EPS_STAR = 0.0235
#: P2P: stratification shortens the onset, T2* = T20* exp(-P2P_STRATIFICATION_RATE T20* N*).
P2P_STRATIFICATION_RATE = 0.185
#: Lamb-Oseen: the tangential speed peaks at r^2 = 4 LAMB_OSEEN_ALPHA nu t.
LAMB_OSEEN_ALPHA = 1.25643
#: A node below this fraction of its Gamma0 is dropped.  Rationale: at 1 % a vortex
#: induces at most 0.01 w0 (2 b0 / r) a distance r away, under 0.01 m/s one span from
#: a heavy's vortex at approach (w0 ~ 1.5-2 m/s), far below the rms of light
#: turbulence (~0.5 m/s) that the same receiver flies in; and both decay laws fall
#: from a few percent to 0 within a fraction of t0, so nothing that matters is cut.
DROP_FRACTION_OF_GAMMA0 = 0.01


class DecayColumn(IntEnum):
    """Columns of the decay-parameter array (the layout of ``DecayParameters.as_array``)."""

    A = 0
    RADIUS_STAR2 = 1   #: R*^2
    NU1_STAR = 2
    NU2_STAR = 3
    T2_STAR = 4


# ----------------------------------------------------------------------------- normalisation

@njit(cache=True)
def normalised_edr(edr_m2_s3, gamma0_m2_s, b0_m):
    """eps* = (eps b0)^(1/3) / w0 (dimensionless) for eps in m^2/s^3, Gamma0 in m^2/s, b0 in m."""
    if gamma0_m2_s <= 0.0:
        return np.inf
    w0 = gamma0_m2_s / (2.0 * math.pi * b0_m)
    return (max(edr_m2_s3, 0.0) * b0_m) ** (1.0 / 3.0) / w0


@njit(cache=True)
def normalised_brunt_vaisala(n_per_s, gamma0_m2_s, b0_m):
    """N* = N t0 (dimensionless), t0 = 2 pi b0^2 / Gamma0."""
    if gamma0_m2_s <= 0.0:
        return np.inf
    return max(n_per_s, 0.0) * 2.0 * math.pi * b0_m * b0_m / gamma0_m2_s


# ----------------------------------------------------------------------------- onset of rapid decay

@njit(cache=True)
def sarpkaya_demise_time_star(eps_star):
    """Sarpkaya's (2000) demise time T_S* (t0) at normalised dissipation eps* (module docstring).

    Below the branch point it solves eps* = T^(1/4) exp(-0.70 T) on the
    decreasing side, T > 1/(4 0.70), by Newton's method; eps* <= 0 gives inf.
    """
    if eps_star <= 0.0:
        return np.inf
    if eps_star > SARPKAYA_BRANCH_EPS_STAR:
        return SARPKAYA_POWER_COEFFICIENT * eps_star ** (-0.75)
    k = SARPKAYA_EXP_RATE
    # g(T) = ln T / 4 - k T - ln eps*, decreasing and concave for T > 1/(4k): started right
    # of the root (g < 0 there: ln T / 4 < ln(1/eps*) + 4 at this T), Newton decreases
    # monotonically onto it and never leaves the branch
    target = math.log(eps_star)
    t = 2.0 * (2.0 - target) / k
    for _ in range(60):
        g = 0.25 * math.log(t) - k * t - target
        dg = 0.25 / t - k
        step = g / dg
        t -= step
        if abs(step) < 1e-13 * t:
            break
    return t


@njit(cache=True)
def onset_time_star(eps_star, n_star):
    """T2*, the onset of rapid decay in t0, from eps* and N* (P2P; module docstring)."""
    if eps_star <= P2P_QUIESCENT_EPS_STAR:
        t20 = P2P_QUIESCENT_ONSET_STAR
    else:
        t20 = sarpkaya_demise_time_star(eps_star) - P2P_ONSET_LEAD_STAR
    if t20 < 0.0:
        # strong turbulence (eps* > 0.748: T_S* < 1): the rapid decay starts at emission, not before
        t20 = 0.0
    if n_star > 0.0 and t20 > 0.0:
        t20 *= math.exp(-P2P_STRATIFICATION_RATE * t20 * n_star)
    return t20


@njit(cache=True)
def weather_decay_parameters(base, edr_m2_s3, n_per_s, gamma0_m2_s, b0_m, out):
    """The decay parameters of one node under the weather law, into ``out`` (5,).

    ``base`` (5,) is ``DecayParameters.as_array()`` (columns :class:`DecayColumn`):
    A, R*^2, nu1*, nu2* are kept, T2* is :func:`onset_time_star` of this node's
    eps* and N* (from its Gamma0 and b0, m^2/s and m).  Feed ``out`` to
    :func:`~jsbsim_wake.physics.path_wake.config.decay_factor` with the P2P code.
    Returns T2*.
    """
    for j in range(5):
        out[j] = base[j]
    t2 = onset_time_star(normalised_edr(edr_m2_s3, gamma0_m2_s, b0_m),
                         normalised_brunt_vaisala(n_per_s, gamma0_m2_s, b0_m))
    out[DecayColumn.T2_STAR] = t2
    return t2


# ----------------------------------------------------------------------------- core and drop rule

@njit(cache=True)
def core_radius_m(rc0_m, b0_m, params, t_star):
    """Core radius r_c (m) at normalised age t* of the two diffusing Lamb-Oseen vortices.

    r_c^2 = r_c0^2 + 4 alpha b0^2 (nu1* t* + nu2* max(t* - T2*, 0)) (module
    docstring); ``params`` (5,) by :class:`DecayColumn`; r_c0, b0 in m.
    """
    if t_star <= 0.0:
        return rc0_m
    acc = params[DecayColumn.NU1_STAR] * t_star
    t2 = params[DecayColumn.T2_STAR]
    if t_star > t2:
        acc += params[DecayColumn.NU2_STAR] * (t_star - t2)
    return math.sqrt(rc0_m * rc0_m + 4.0 * LAMB_OSEEN_ALPHA * b0_m * b0_m * acc)


@njit(cache=True)
def is_negligible(gamma_m2_s, gamma0_m2_s):
    """True when |Gamma| < DROP_FRACTION_OF_GAMMA0 |Gamma0|: the node may be dropped."""
    return abs(gamma_m2_s) < DROP_FRACTION_OF_GAMMA0 * abs(gamma0_m2_s)
