"""Path wake: the history of wake nodes (ring buffers) and their transport.

Every ``sample_interval_s`` a node (right and left tip) is stored; nodes move and lose
circulation by the decay law (:mod:`.config`, :mod:`.decay`).  World frame: Cartesian
and fixed (ECEF in the co-simulation, a flat NED frame in tests).

Two motions (:class:`~jsbsim_wake.physics.path_wake.config.VortexMotion`):

* **rigid** (:func:`history_advance`, the short wake of before, kept bit for bit):
  every step each node drifts with the one ambient wind and descends as a pair at
  Gamma/(2 pi b') along its normal at emission;
* **pair** (:func:`history_advance_pair`, the long-lived wake): each vortex moves on its
  own with the mean wind at its own height (:mod:`~jsbsim_wake.physics.wind_profile`),
  the other vortex's induction and, with the ground on, the images of both
  (:mod:`.transport`).  Nodes younger than ``fine_age_s`` move at every sample
  interval after their emission, then every ``coarse_interval_s`` (midpoint rule,
  RK2, over the time since each node last moved; in between a node carries on at
  the velocity of its last move, which changes on the scale of t0, tens of
  seconds), and nodes older than ``fine_age_s`` are thinned to one per coarse
  interval (the newest of each interval of emission times).  The motion is computed
  in the generator's local NED frame (:class:`NodeFrame`): a node's height above the
  ground is the generator's less the node's down offset plus the earth's drop
  ``(dn^2 + de^2) / (2 R)`` (a sphere of the local mean radius: 13 m at 13 km, right
  to 0.2 m against the ellipsoid), and the few milliradians by which local vertical
  turns over that distance are neglected.

Both decay each node (the weather law with its own onset T2*, set at emission from its
Gamma0 and the :class:`Ambient` eps and N) and drop the oldest nodes once they are older
than ``history_s`` or below :data:`~jsbsim_wake.physics.path_wake.decay.DROP_FRACTION_OF_GAMMA0`
of their Gamma0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.path_wake.config import PathWakeConfig, Transport, decay_factor, reference_time_s
from jsbsim_wake.physics.path_wake.decay import (DecayColumn, is_negligible, onset_time_star,
                                                 normalised_brunt_vaisala, normalised_edr)
from jsbsim_wake.physics.path_wake.transport import GroundEffect, PairColumn, node_velocities_ned
from jsbsim_wake.physics.wind_profile import WindProfile, WindProfileConfig, wind_ned_at_height

#: decay code of the weather law (:data:`~jsbsim_wake.physics.path_wake.config.DECAY_CODE`)
_WEATHER = 2
#: decay code of the fixed two-phase law, with which a node's own parameters are evaluated
_P2P = 1


class Nodes(NamedTuple):
    """The ring buffers of :class:`WakeHistory` as the kernels take them (world frame, m; s).

    t2_star (n, cap): each node's onset of rapid decay (weather law; else the fixed T2*);
    t_moved (n, cap): when each node last moved, s (pair motion);
    vel_w (n, cap, 2, 3): the velocity of that move, world frame, m/s (0 in rigid motion): a node is
    used at pos_w + vel_w (t - t_moved) (:func:`~.evaluate.gather_vertices`);
    next_due (n,): the earliest time a node of the generator is due to move (pair motion; -inf: look).
    """

    pos_w: np.ndarray
    down_w: np.ndarray
    t_emit: np.ndarray
    gamma0: np.ndarray
    gamma: np.ndarray
    head: np.ndarray
    count: np.ndarray
    last_t: np.ndarray
    t2_star: np.ndarray
    t_moved: np.ndarray
    vel_w: np.ndarray
    next_due: np.ndarray


class Ambient(NamedTuple):
    """The air the wake lives in, as the kernels take it.

    profile: the mean wind against height (:class:`~jsbsim_wake.physics.wind_profile.WindProfile`,
    heights above the ground); ground_height_m: elevation of the flat ground (WGS-84 geodetic
    height, m); edr_m2_s3: eddy dissipation rate eps; brunt_vaisala_per_s: N.
    """

    profile: WindProfile
    ground_height_m: float
    edr_m2_s3: float
    brunt_vaisala_per_s: float


def still_air(wind_ned_mps=(0.0, 0.0, 0.0), ground_height_m: float = 0.0, edr_m2_s3: float = 0.0,
              brunt_vaisala_per_s: float = 0.0, profile: WindProfileConfig | None = None) -> Ambient:
    """An :class:`Ambient` (a constant wind ``wind_ned_mps`` unless ``profile`` is given)."""
    cfg = profile if profile is not None else WindProfileConfig(wind_ned_mps=tuple(float(w) for w in wind_ned_mps))
    return Ambient(cfg.kernel(), float(ground_height_m), float(edr_m2_s3), float(brunt_vaisala_per_s))


class NodeFrame(NamedTuple):
    """The local frame a generator's nodes move in (pair motion).

    origin_w (3,): its origin (the generator's c.m.), world frame, m; R_ned_from_world (3, 3);
    height_m: the origin's height above the ground, m; earth_radius_m: the local mean radius of
    the earth, m (inf: a flat world, as in the tests).
    """

    origin_w: np.ndarray
    R_ned_from_world: np.ndarray
    height_m: float
    earth_radius_m: float


class Vertices(NamedTuple):
    """One wake gathered for a receiver (:func:`~jsbsim_wake.physics.path_wake.evaluate.gather_vertices`):
    verts (nv, 2, 3) right/left vertices, local frame, m; age_s, gamma0, gamma (nv,): age (s),
    Gamma at emission and now (m^2/s).  Index 0 is the tips now, then the nodes newest first."""

    verts: np.ndarray
    age_s: np.ndarray
    gamma0: np.ndarray
    gamma: np.ndarray

    @classmethod
    def empty(cls, capacity: int) -> Vertices:
        """Room for ``capacity`` vertices."""
        return cls(np.empty((capacity, 2, 3)), np.empty(capacity), np.empty(capacity), np.empty(capacity))


class WakeHistory:
    """Ring buffers of the wake nodes of ``n_generators`` generators.

    Arrays (world frame, m; times s):

    pos_w    (n, cap, 2, 3) right (0) and left (1) node positions;
    down_w   (n, cap, 3)    unit descent direction of the pair at emission;
    t_emit   (n, cap)       emission time;   gamma0 (n, cap) Gamma at emission;
    gamma    (n, cap)       current Gamma;   head (n,) newest slot; count (n,) nodes;
    last_t   (n,)           time of the newest node; span_eff_m (n,) b';
    t2_star  (n, cap)       each node's onset of rapid decay, t0;
    t_moved  (n, cap)       when each node last moved (pair motion).

    The kernels of this module and :mod:`jsbsim_wake.sim.couple` work on
    the arrays directly; the methods are the Python entry points.  ``ambient``
    (:class:`Ambient`): the air (still air at height 0 by default).
    """

    def __init__(self, n_generators: int, capacity: int, span_eff_m: np.ndarray,
                 config: PathWakeConfig, ambient: Ambient | None = None, profile_varies: bool = False) -> None:
        if capacity < 2:
            raise InputError(f"wake_path: history capacity must be >= 2, got {capacity}")
        self.config = config
        self.capacity = capacity
        self.pos_w = np.zeros((n_generators, capacity, 2, 3))
        self.down_w = np.zeros((n_generators, capacity, 3))
        self.t_emit = np.zeros((n_generators, capacity))
        self.gamma0 = np.zeros((n_generators, capacity))
        self.gamma = np.zeros((n_generators, capacity))
        self.head = np.zeros(n_generators, dtype=np.int64)
        self.count = np.zeros(n_generators, dtype=np.int64)
        self.last_t = np.full(n_generators, -np.inf)
        self.t2_star = np.zeros((n_generators, capacity))
        self.t_moved = np.zeros((n_generators, capacity))
        self.vel_w = np.zeros((n_generators, capacity, 2, 3))
        self.next_due = np.full(n_generators, -np.inf)
        self.span_eff_m = np.asarray(span_eff_m, dtype=float).copy()
        self.transport = config.transport(profile_varies=profile_varies)
        self.ambient = ambient if ambient is not None else still_air()

    @property
    def nodes_arrays(self) -> Nodes:
        """The arrays as the kernels take them."""
        return Nodes(self.pos_w, self.down_w, self.t_emit, self.gamma0, self.gamma, self.head, self.count,
                     self.last_t, self.t2_star, self.t_moved, self.vel_w, self.next_due)

    def emit(self, g: int, t_s: float, tips_w: np.ndarray, x_w: np.ndarray, gamma_m2_s: float) -> None:
        """Store a node for generator g: tips_w (2, 3) right/left tips, x_w its flight direction."""
        t2 = node_onset_star(self.transport, self.ambient, gamma_m2_s, float(self.span_eff_m[g]))
        history_emit(self.nodes_arrays, g, t_s, tips_w, x_w, gamma_m2_s, t2)

    def advance(self, g: int, t_s: float, dt_s: float, wind_w: np.ndarray) -> None:
        """Move generator g's nodes over dt_s to time t_s, rigid motion (wind drift, descent, decay)."""
        history_advance(self.nodes_arrays, self.span_eff_m, g, t_s, dt_s, wind_w, self.transport)

    def advance_pair(self, g: int, t_s: float, frame: NodeFrame) -> None:
        """Move generator g's nodes to time t_s, pair motion (:func:`history_advance_pair`)."""
        history_advance_pair(self.nodes_arrays, self.span_eff_m, g, t_s, frame, self.transport, self.ambient)

    def seed_straight(self, g: int, t_s: float, tips_w: np.ndarray, x_air_w: np.ndarray,
                      airspeed_mps: float, gamma_m2_s: float) -> None:
        """Fill generator g's history as if it had flown straight and steady until t_s (rigid motion).

        Node of age a: emitted at tips - V a x_air (the air-relative path; the
        wind drift of the node cancels the wind part of the ground track),
        then descended and decayed for a.
        """
        history_seed_straight(self.nodes_arrays, self.span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps,
                              gamma_m2_s, self.transport, self.ambient)

    def seed_straight_pair(self, g: int, t_s: float, tips_w: np.ndarray, x_air_w: np.ndarray,
                           airspeed_mps: float, gamma_m2_s: float, frame: NodeFrame) -> None:
        """The same past for pair motion (:func:`history_seed_pair`)."""
        history_seed_pair(self.nodes_arrays, self.span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps,
                          gamma_m2_s, frame, self.transport, self.ambient)

    def nodes(self, g: int, t_s: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Newest first: positions (m, 2, 3), emission times (s), Gamma0, Gamma.

        With ``t_s`` the positions are those used at t_s (each moved on by its last velocity)."""
        n = int(self.count[g])
        idx = [(int(self.head[g]) - k) % self.capacity for k in range(n)]
        pos = self.pos_w[g, idx].copy()
        if t_s is not None:
            pos += self.vel_w[g, idx] * (t_s - self.t_moved[g, idx])[:, None, None]
        return pos, self.t_emit[g, idx].copy(), self.gamma0[g, idx].copy(), self.gamma[g, idx].copy()


def history_capacity(config: PathWakeConfig, dt_s: float, pair: bool) -> int:
    """Ring-buffer length (nodes) for a step of dt_s: every sample (rigid motion), or the fine
    nodes, the thinned old ones and the nodes that age past ``fine_age_s`` between two thinnings."""
    if not pair:
        return config.capacity(dt_s)
    interval = max(config.sample_interval_s, dt_s)
    fine = min(config.fine_age_s, config.history_s)
    coarse = max(config.history_s - fine, 0.0)
    return (int(math.ceil(fine / interval)) + int(math.ceil(coarse / config.coarse_interval_s))
            + int(math.ceil(config.coarse_interval_s / interval)) + 4)


# ----------------------------------------------------------------------------- decay of one node

@njit(cache=True)
def node_onset_star(transport, ambient, gamma0_m2_s, b_m):
    """T2* of a node emitted with Gamma0 (weather law: from eps*, N*; else the fixed T2*)."""
    if transport.decay_code != _WEATHER:
        return transport.decay_params[DecayColumn.T2_STAR]
    return onset_time_star(normalised_edr(ambient.edr_m2_s3, gamma0_m2_s, b_m),
                           normalised_brunt_vaisala(ambient.brunt_vaisala_per_s, gamma0_m2_s, b_m))


@njit(cache=True, inline="always")
def _node_decay(decay_code, decay_params, scratch, t2_star, t_star):
    """Gamma/Gamma0 of one node: the law as given, or the weather law with the node's own T2*."""
    if decay_code != _WEATHER:
        return decay_factor(decay_code, decay_params, t_star)
    scratch[DecayColumn.T2_STAR] = t2_star
    return decay_factor(_P2P, scratch, t_star)


@njit(cache=True)
def _descent_direction(tips_w, x_w, out):
    # x_w x (right - left): down in level flight, normal to the pair's plane when banked
    s0 = tips_w[0, 0] - tips_w[1, 0]
    s1 = tips_w[0, 1] - tips_w[1, 1]
    s2 = tips_w[0, 2] - tips_w[1, 2]
    dx = x_w[1] * s2 - x_w[2] * s1
    dy = x_w[2] * s0 - x_w[0] * s2
    dz = x_w[0] * s1 - x_w[1] * s0
    n = math.sqrt(dx * dx + dy * dy + dz * dz)
    if n > 0.0:
        out[0] = dx / n
        out[1] = dy / n
        out[2] = dz / n
    else:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0


@njit(cache=True)
def history_emit(nodes, g, t_s, tips_w, x_w, gamma_m2_s, t2_star):
    """Push a node (see :meth:`WakeHistory.emit`); ``nodes``: :class:`Nodes`; ``t2_star``: its
    onset of rapid decay (:func:`node_onset_star`)."""
    pos_w, down_w, t_emit, gamma0, gamma = nodes.pos_w, nodes.down_w, nodes.t_emit, nodes.gamma0, nodes.gamma
    head, count = nodes.head, nodes.count
    cap = pos_w.shape[1]
    h = (head[g] + 1) % cap
    head[g] = h
    if count[g] < cap:
        count[g] += 1
    for f in range(2):
        for j in range(3):
            pos_w[g, h, f, j] = tips_w[f, j]
    _descent_direction(tips_w, x_w, down_w[g, h])
    t_emit[g, h] = t_s
    gamma0[g, h] = gamma_m2_s
    gamma[g, h] = gamma_m2_s
    nodes.t2_star[g, h] = t2_star
    nodes.t_moved[g, h] = t_s
    for f in range(2):
        for j in range(3):
            nodes.vel_w[g, h, f, j] = 0.0
    nodes.next_due[g] = -np.inf       # pair motion: look at the nodes at the next advance
    nodes.last_t[g] = t_s


@njit(cache=True)
def history_advance(nodes, span_eff_m, g, t_s, dt_s, wind_w, transport):
    """Rigid motion: transport and decay generator g's nodes over dt_s, ending at t_s; drop old ones.

    nodes: :class:`Nodes`; span_eff_m (n,) b', m; wind_w (3,) the ambient wind in the
    world frame, m/s; transport: :class:`~jsbsim_wake.physics.path_wake.config.Transport`.
    Descent over the step uses the circulation at its end (first order in dt;
    the circulation changes on the scale of t0, seconds, against dt ~ 0.01 s).
    The oldest nodes go once older than ``history_s`` or negligible (:func:`~.decay.is_negligible`).
    """
    pos_w, down_w, t_emit, gamma0, gamma = nodes.pos_w, nodes.down_w, nodes.t_emit, nodes.gamma0, nodes.gamma
    head, count = nodes.head, nodes.count
    descent, decay_code, decay_params, history_s = (transport.descent, transport.decay_code,
                                                    transport.decay_params, transport.history_s)
    scratch = decay_params.copy()
    cap = pos_w.shape[1]
    b = span_eff_m[g]
    n = count[g]
    keep = n
    for k in range(n):
        s = (head[g] - k) % cap
        age = t_s - t_emit[g, s]
        if age > history_s:
            keep = k
            break
        t0 = reference_time_s(gamma0[g, s], b)
        gamma[g, s] = gamma0[g, s] * _node_decay(decay_code, decay_params, scratch, nodes.t2_star[g, s], age / t0)
        w = gamma[g, s] / (2.0 * math.pi * b) if descent else 0.0
        for j in range(3):
            dj = (wind_w[j] + w * down_w[g, s, j]) * dt_s
            pos_w[g, s, 0, j] += dj
            pos_w[g, s, 1, j] += dj
    count[g] = _drop_negligible(nodes, g, keep)


@njit(cache=True)
def _drop_negligible(nodes, g, keep):
    """The count once the oldest of the first ``keep`` nodes below the drop fraction are gone."""
    cap = nodes.pos_w.shape[1]
    while keep > 0:
        s = (nodes.head[g] - (keep - 1)) % cap
        if not is_negligible(nodes.gamma[g, s], nodes.gamma0[g, s]):
            break
        keep -= 1
    return keep


# ----------------------------------------------------------------------------- pair motion

@njit(cache=True, inline="always")
def _height_m(frame, dn, de, dd):
    """Height above the ground of a point (dn, de, dd) of the frame's local NED, m."""
    h = frame.height_m - dd
    if frame.earth_radius_m < np.inf:
        h -= (dn * dn + de * de) / (2.0 * frame.earth_radius_m)
    return h


@njit(cache=True, inline="always")
def _pair_velocities(frame, d, gamma_m2_s, core_radius_m, transport, profile, state, lateral, out):
    """NED velocities out (2, 3) of the vortices at d (2, 3) (local NED, m) with circulation Gamma."""
    # the cross plane of this node: its lateral axis is the pair's own horizontal separation
    sn = d[0, 0] - d[1, 0]
    se = d[0, 1] - d[1, 1]
    half = 0.5 * math.sqrt(sn * sn + se * se)
    if half > 0.0:
        lateral[0] = sn / (2.0 * half)
        lateral[1] = se / (2.0 * half)
    else:
        lateral[0] = 0.0
        lateral[1] = 0.0
    lateral[2] = 0.0
    state[PairColumn.Y_RIGHT] = half
    state[PairColumn.Y_LEFT] = -half
    state[PairColumn.Z_RIGHT] = _height_m(frame, d[0, 0], d[0, 1], d[0, 2])
    state[PairColumn.Z_LEFT] = _height_m(frame, d[1, 0], d[1, 1], d[1, 2])
    g = gamma_m2_s if (transport.descent and half > 0.0) else 0.0
    node_velocities_ned(state, g, -g, GroundEffect(transport.ground, core_radius_m), profile, lateral, out)


@njit(cache=True)
def _move_pair_node(nodes, g, s, frame, dt_s, gamma_m2_s, core_radius_m, transport, profile, work, state,
                    lateral):
    """Advance node s of generator g by dt_s (midpoint rule) in the frame's local NED; scratch:
    work (6, 3), state (4,), lateral (3,)."""
    d = work[0:2]
    mid = work[2:4]
    v = work[4:6]
    R = frame.R_ned_from_world
    o = frame.origin_w
    pos = nodes.pos_w[g, s]
    vel = nodes.vel_w[g, s]
    for f in range(2):
        for j in range(3):
            d[f, j] = (R[j, 0] * (pos[f, 0] - o[0]) + R[j, 1] * (pos[f, 1] - o[1])
                       + R[j, 2] * (pos[f, 2] - o[2]))
    _pair_velocities(frame, d, gamma_m2_s, core_radius_m, transport, profile, state, lateral, v)
    for f in range(2):
        for j in range(3):
            mid[f, j] = d[f, j] + 0.5 * dt_s * v[f, j]
    _pair_velocities(frame, mid, gamma_m2_s, core_radius_m, transport, profile, state, lateral, v)
    for f in range(2):
        # world displacement R^T (dt v_mid); v_mid carries the node on until its next move
        for i in range(3):
            vel[f, i] = R[0, i] * v[f, 0] + R[1, i] * v[f, 1] + R[2, i] * v[f, 2]
            pos[f, i] += dt_s * vel[f, i]


@njit(cache=True)
def history_advance_pair(nodes, span_eff_m, g, t_s, frame, transport, ambient):
    """Pair motion: move and decay generator g's nodes that are due at t_s; drop and thin.

    A node is due a sample interval after its emission, then every coarse interval (between
    moves it carries on at the velocity of its last move); each due node moves over the
    time since then (midpoint rule) with the circulation at the middle of that time and
    the core of the two-phase law (:func:`~.decay.core_radius_m` from 0; none with ``decay = "none"``).  Then the oldest
    nodes go once older than ``history_s`` or negligible, and nodes older than
    ``fine_age_s`` are thinned to the newest of each coarse interval of emission times.
    nodes: :class:`Nodes`; frame: :class:`NodeFrame` (generator g's); transport:
    :class:`~jsbsim_wake.physics.path_wake.config.Transport`; ambient: :class:`Ambient`.
    """
    cap = nodes.pos_w.shape[1]
    if t_s < nodes.next_due[g]:
        # no node is due (most steps): only the oldest may have aged out
        n = nodes.count[g]
        while n > 0 and t_s - nodes.t_emit[g, (nodes.head[g] - (n - 1)) % cap] > transport.history_s:
            n -= 1
        nodes.count[g] = n
        return
    decay_code, decay_params = transport.decay_code, transport.decay_params
    scratch = decay_params.copy()
    fine_due = transport.sample_interval_s - 1e-9
    coarse_due = transport.coarse_interval_s - 1e-9
    cap = nodes.pos_w.shape[1]
    b = span_eff_m[g]
    n = nodes.count[g]
    work = np.empty((6, 3))
    state = np.empty(4)
    lateral = np.empty(3)
    params = scratch.copy()
    keep = n
    old = False
    moved = False
    next_due = np.inf
    for k in range(n):
        s = (nodes.head[g] - k) % cap
        age = t_s - nodes.t_emit[g, s]
        if age > transport.history_s:
            keep = k
            break
        if age >= transport.fine_age_s:
            old = True
        # a new node moves one sample interval after its emission, then every coarse interval (it
        # carries on at its last velocity in between: the motion changes on the scale of t0)
        first = nodes.t_moved[g, s] == nodes.t_emit[g, s]
        due = fine_due if first else coarse_due
        dt = t_s - nodes.t_moved[g, s]
        if dt < due:
            next_due = min(next_due, nodes.t_moved[g, s] + due)
            continue
        moved = True
        next_due = min(next_due, t_s + coarse_due)
        g0 = nodes.gamma0[g, s]
        t0 = reference_time_s(g0, b)
        t2 = nodes.t2_star[g, s]
        # circulation and core at the middle of the move, then the circulation at its end
        t_mid = (age - 0.5 * dt) / t0
        gamma_mid = g0 * _node_decay(decay_code, decay_params, scratch, t2, t_mid)
        params[DecayColumn.T2_STAR] = t2
        rc = _core_radius(b, params, t_mid) if decay_code != 0 else 0.0
        _move_pair_node(nodes, g, s, frame, dt, gamma_mid, rc, transport, ambient.profile, work, state, lateral)
        nodes.gamma[g, s] = g0 * _node_decay(decay_code, decay_params, scratch, t2, age / t0)
        nodes.t_moved[g, s] = t_s
    keep = _drop_negligible(nodes, g, keep)
    nodes.count[g] = keep
    nodes.next_due[g] = next_due
    if old and moved:
        _thin(nodes, g, t_s, transport.fine_age_s, transport.coarse_interval_s)


@njit(cache=True, inline="always")
def _core_radius(b_m, params, t_star):
    # r_c^2 = 4 alpha b0^2 (nu1* t* + nu2* max(t* - T2*, 0)) (decay.core_radius_m with r_c0 = 0)
    if t_star <= 0.0:
        return 0.0
    acc = params[DecayColumn.NU1_STAR] * t_star
    if t_star > params[DecayColumn.T2_STAR]:
        acc += params[DecayColumn.NU2_STAR] * (t_star - params[DecayColumn.T2_STAR])
    return math.sqrt(4.0 * 1.25643 * b_m * b_m * acc)


@njit(cache=True)
def _thin(nodes, g, t_s, fine_age_s, coarse_interval_s):
    """Keep every node younger than fine_age_s and, older, the newest of each coarse interval of
    emission times; the kept nodes stay contiguous behind the head."""
    cap = nodes.pos_w.shape[1]
    head = nodes.head[g]
    n = nodes.count[g]
    w = 0
    last_bin = np.inf
    for k in range(n):
        s = (head - k) % cap
        te = nodes.t_emit[g, s]
        # bins of emission time, with a margin against the rounding of t = k dt (a node laid at
        # -11.000000000000002 s belongs with -11 s, not with -12 s)
        if t_s - te >= fine_age_s:
            b = math.floor(te / coarse_interval_s + 1e-6)
            if b == last_bin:
                continue
            last_bin = b
        else:
            last_bin = math.floor(te / coarse_interval_s + 1e-6)
        if w != k:
            d = (head - w) % cap
            for f in range(2):
                for j in range(3):
                    nodes.pos_w[g, d, f, j] = nodes.pos_w[g, s, f, j]
            for j in range(3):
                nodes.down_w[g, d, j] = nodes.down_w[g, s, j]
            nodes.t_emit[g, d] = te
            nodes.gamma0[g, d] = nodes.gamma0[g, s]
            nodes.gamma[g, d] = nodes.gamma[g, s]
            nodes.t2_star[g, d] = nodes.t2_star[g, s]
            nodes.t_moved[g, d] = nodes.t_moved[g, s]
            for f in range(2):
                for j in range(3):
                    nodes.vel_w[g, d, f, j] = nodes.vel_w[g, s, f, j]
        w += 1
    nodes.count[g] = w


# ----------------------------------------------------------------------------- seeding

@njit(cache=True)
def descent_distance_m(gamma0_m2_s, effective_span_m, age_s, descent, decay_code, decay_params):
    """int_0^age Gamma(a)/(2 pi b') da, m (64-panel Simpson; exact with no decay)."""
    if not descent or age_s <= 0.0:
        return 0.0
    t0 = reference_time_s(gamma0_m2_s, effective_span_m)
    n = 64
    h = age_s / n
    acc = 0.0
    for i in range(n + 1):
        wgt = 1.0 if (i == 0 or i == n) else (4.0 if i % 2 == 1 else 2.0)
        acc += wgt * decay_factor(decay_code, decay_params, (i * h) / t0)
    return gamma0_m2_s / (2.0 * math.pi * effective_span_m) * acc * h / 3.0


@njit(cache=True)
def history_seed_straight(nodes, span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps, gamma_m2_s, transport,
                          ambient):
    """Fill a straight, steady past, rigid motion (see :meth:`WakeHistory.seed_straight`)."""
    pos_w, down_w, gamma = nodes.pos_w, nodes.down_w, nodes.gamma
    head, count = nodes.head, nodes.count
    descent, decay_code, history_s, sample_interval_s = (transport.descent, transport.decay_code,
                                                         transport.history_s, transport.sample_interval_s)
    t2 = node_onset_star(transport, ambient, gamma_m2_s, span_eff_m[g])
    decay_params = transport.decay_params.copy()
    decay_params[DecayColumn.T2_STAR] = t2
    law = _P2P if decay_code == _WEATHER else decay_code
    cap = pos_w.shape[1]
    n = int(math.floor(history_s / sample_interval_s))
    if n > cap - 1:
        n = cap - 1
    count[g] = 0
    head[g] = 0
    down = np.empty(3)
    _descent_direction(tips_w, x_air_w, down)
    t0 = reference_time_s(gamma_m2_s, span_eff_m[g])
    node = np.empty((2, 3))
    for k in range(n, -1, -1):
        age = k * sample_interval_s
        z = descent_distance_m(gamma_m2_s, span_eff_m[g], age, descent, law, decay_params)
        for f in range(2):
            for j in range(3):
                node[f, j] = tips_w[f, j] - airspeed_mps * age * x_air_w[j] + z * down[j]
        history_emit(nodes, g, t_s - age, node, x_air_w, gamma_m2_s, t2)
        s = head[g]
        for j in range(3):
            down_w[g, s, j] = down[j]
        gamma[g, s] = gamma_m2_s * decay_factor(law, decay_params, age / t0)
    nodes.last_t[g] = t_s
    count[g] = _drop_negligible(nodes, g, count[g])


@njit(cache=True)
def history_seed_pair(nodes, span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps, gamma_m2_s, frame, transport,
                      ambient):
    """Fill a straight, steady past for pair motion.

    The generator flew level and steady at ``airspeed_mps`` along ``x_air_w`` (world,
    unit) in the mean wind at its own height (the frame's origin): the node of age a was
    laid at tips - (V x_air + W_ac) a and has since moved as one pair emitted then, whose
    path one integration gives for every age (the midpoint rule at the sample interval).
    Ages: every sample interval up to ``fine_age_s``, every coarse interval beyond, to
    ``history_s``; the pair motion's own thinning keeps that pattern.
    """
    b = span_eff_m[g]
    t2 = node_onset_star(transport, ambient, gamma_m2_s, b)
    decay_code = transport.decay_code
    scratch = transport.decay_params.copy()
    params = scratch.copy()
    params[DecayColumn.T2_STAR] = t2
    cap = nodes.pos_w.shape[1]
    R = frame.R_ned_from_world
    o = frame.origin_w
    interval = transport.sample_interval_s
    # the pair's path from its emission: local NED offsets from the tips of the step it was laid
    n_steps = int(math.ceil(transport.history_s / interval))
    path = np.zeros((n_steps + 1, 2, 3))
    d = np.empty((2, 3))
    mid = np.empty((2, 3))
    v = np.empty((2, 3))
    state = np.empty(4)
    lateral = np.empty(3)
    tips_ned = np.empty((2, 3))
    for f in range(2):
        for j in range(3):
            tips_ned[f, j] = (R[j, 0] * (tips_w[f, 0] - o[0]) + R[j, 1] * (tips_w[f, 1] - o[1])
                              + R[j, 2] * (tips_w[f, 2] - o[2]))
    for f in range(2):
        for j in range(3):
            d[f, j] = tips_ned[f, j]
    t0 = reference_time_s(gamma_m2_s, b)
    for k in range(n_steps):
        t_mid = (k + 0.5) * interval / t0
        gm = gamma_m2_s * _node_decay(decay_code, transport.decay_params, scratch, t2, t_mid)
        rc = _core_radius(b, params, t_mid) if decay_code != 0 else 0.0
        _pair_velocities(frame, d, gm, rc, transport, ambient.profile, state, lateral, v)
        for f in range(2):
            for j in range(3):
                mid[f, j] = d[f, j] + 0.5 * interval * v[f, j]
        _pair_velocities(frame, mid, gm, rc, transport, ambient.profile, state, lateral, v)
        for f in range(2):
            for j in range(3):
                d[f, j] += interval * v[f, j]
                path[k + 1, f, j] = d[f, j] - tips_ned[f, j]
    # the ground velocity of the generator, local NED: V x_air + W(its height)
    w_ac_n, w_ac_e, w_ac_d = wind_ned_at_height(ambient.profile, frame.height_m)
    vg = np.empty(3)
    for j in range(3):
        vg[j] = airspeed_mps * (R[j, 0] * x_air_w[0] + R[j, 1] * x_air_w[1] + R[j, 2] * x_air_w[2])
    vg[0] += w_ac_n
    vg[1] += w_ac_e
    vg[2] += w_ac_d
    nodes.count[g] = 0
    nodes.head[g] = 0
    down = np.empty(3)
    _descent_direction(tips_w, x_air_w, down)
    node = np.empty((2, 3))
    ratio = max(1, int(round(transport.coarse_interval_s / interval)))
    fine_steps = int(math.floor(transport.fine_age_s / interval))
    # the ages laid (oldest first), at most cap - 1 of them (the newest ones kept)
    n_laid = 0
    for k in range(n_steps + 1):
        if k <= fine_steps or k % ratio == 0:
            n_laid += 1
    skip = max(0, n_laid - (cap - 1))
    for k in range(n_steps, -1, -1):
        if k > fine_steps and k % ratio != 0:
            continue
        if skip > 0:
            skip -= 1
            continue
        age = k * interval
        for f in range(2):
            for j in range(3):
                dn = tips_ned[f, j] - vg[j] * age + path[k, f, j]
                d[f, j] = dn
        for f in range(2):
            for i in range(3):
                node[f, i] = o[i] + R[0, i] * d[f, 0] + R[1, i] * d[f, 1] + R[2, i] * d[f, 2]
        history_emit(nodes, g, t_s - age, node, x_air_w, gamma_m2_s, t2)
        s = nodes.head[g]
        for j in range(3):
            nodes.down_w[g, s, j] = down[j]
        nodes.gamma[g, s] = gamma_m2_s * _node_decay(decay_code, transport.decay_params, scratch, t2, age / t0)
        nodes.t_moved[g, s] = t_s
        # its velocity now: the slope of the pair's path at this age (local NED -> world)
        ka = k if k > 0 else 1
        for f in range(2):
            for i in range(3):
                nodes.vel_w[g, s, f, i] = (R[0, i] * (path[ka, f, 0] - path[ka - 1, f, 0])
                                           + R[1, i] * (path[ka, f, 1] - path[ka - 1, f, 1])
                                           + R[2, i] * (path[ka, f, 2] - path[ka - 1, f, 2])) / interval
    nodes.last_t[g] = t_s
    nodes.count[g] = _drop_negligible(nodes, g, nodes.count[g])


