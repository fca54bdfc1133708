"""Path wake: the history of wake nodes (ring buffers) and their transport.

Every ``sample_interval_s`` a node (right and left tip) is stored; nodes drift with the
ambient wind, descend under the pair's mutual induction and lose circulation by the
decay law (:mod:`.config`).  World frame: Cartesian and fixed (ECEF in the
co-simulation, a flat NED frame in tests).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.path_wake.config import PathWakeConfig, Transport, decay_factor, reference_time_s


class Nodes(NamedTuple):
    """The ring buffers of :class:`WakeHistory` as the kernels take them (world frame, m; s)."""

    pos_w: np.ndarray
    down_w: np.ndarray
    t_emit: np.ndarray
    gamma0: np.ndarray
    gamma: np.ndarray
    head: np.ndarray
    count: np.ndarray
    last_t: np.ndarray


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
    last_t   (n,)           time of the newest node; span_eff_m (n,) b'.

    The kernels of this module and :mod:`jsbsim_wake.sim.couple` work on
    the arrays directly; the methods are the Python entry points.
    """

    def __init__(self, n_generators: int, capacity: int, span_eff_m: np.ndarray,
                 config: PathWakeConfig) -> None:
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
        self.span_eff_m = np.asarray(span_eff_m, dtype=float).copy()
        self.transport = config.transport()

    @property
    def nodes_arrays(self) -> Nodes:
        """The arrays as the kernels take them."""
        return Nodes(self.pos_w, self.down_w, self.t_emit, self.gamma0, self.gamma, self.head, self.count,
                     self.last_t)

    def emit(self, g: int, t_s: float, tips_w: np.ndarray, x_w: np.ndarray, gamma_m2_s: float) -> None:
        """Store a node for generator g: tips_w (2, 3) right/left tips, x_w its flight direction."""
        history_emit(self.nodes_arrays, g, t_s, tips_w, x_w, gamma_m2_s)

    def advance(self, g: int, t_s: float, dt_s: float, wind_w: np.ndarray) -> None:
        """Move generator g's nodes over dt_s to time t_s (wind drift, descent, decay)."""
        history_advance(self.nodes_arrays, self.span_eff_m, g, t_s, dt_s, wind_w, self.transport)

    def seed_straight(self, g: int, t_s: float, tips_w: np.ndarray, x_air_w: np.ndarray,
                      airspeed_mps: float, gamma_m2_s: float) -> None:
        """Fill generator g's history as if it had flown straight and steady until t_s.

        Node of age a: emitted at tips - V a x_air (the air-relative path; the
        wind drift of the node cancels the wind part of the ground track),
        then descended and decayed for a.
        """
        history_seed_straight(self.nodes_arrays, self.span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps,
                              gamma_m2_s, self.transport)

    def nodes(self, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Newest first: positions (m, 2, 3), ages at ``last`` time (s), Gamma0, Gamma."""
        n = int(self.count[g])
        idx = [(int(self.head[g]) - k) % self.capacity for k in range(n)]
        return (self.pos_w[g, idx].copy(), self.t_emit[g, idx].copy(), self.gamma0[g, idx].copy(),
                self.gamma[g, idx].copy())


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
def history_emit(nodes, g, t_s, tips_w, x_w, gamma_m2_s):
    """Push a node (see :meth:`WakeHistory.emit`); ``nodes``: :class:`Nodes`."""
    pos_w, down_w, t_emit, gamma0, gamma, head, count, last_t = nodes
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
    last_t[g] = t_s


@njit(cache=True)
def history_advance(nodes, span_eff_m, g, t_s, dt_s, wind_w, transport):
    """Transport and decay generator g's nodes over dt_s, ending at t_s; drop old ones.

    nodes: :class:`Nodes`; span_eff_m (n,) b', m; wind_w (3,) the ambient wind in the
    world frame, m/s; transport: :class:`~jsbsim_wake.physics.path_wake.config.Transport`.
    Descent over the step uses the circulation at its end (first order in dt;
    the circulation changes on the scale of t0, seconds, against dt ~ 0.01 s).
    """
    pos_w, down_w, t_emit, gamma0, gamma, head, count, _ = nodes
    descent, decay_code, decay_params, history_s, _interval = transport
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
        gamma[g, s] = gamma0[g, s] * decay_factor(decay_code, decay_params, age / t0)
        w = gamma[g, s] / (2.0 * math.pi * b) if descent else 0.0
        for j in range(3):
            dj = (wind_w[j] + w * down_w[g, s, j]) * dt_s
            pos_w[g, s, 0, j] += dj
            pos_w[g, s, 1, j] += dj
    count[g] = keep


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
def history_seed_straight(nodes, span_eff_m, g, t_s, tips_w, x_air_w, airspeed_mps, gamma_m2_s, transport):
    """Fill a straight, steady past (see :meth:`WakeHistory.seed_straight`)."""
    pos_w, down_w, t_emit, gamma0, gamma, head, count, last_t = nodes
    descent, decay_code, decay_params, history_s, sample_interval_s = transport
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
        z = descent_distance_m(gamma_m2_s, span_eff_m[g], age, descent, decay_code, decay_params)
        for f in range(2):
            for j in range(3):
                node[f, j] = tips_w[f, j] - airspeed_mps * age * x_air_w[j] + z * down[j]
        history_emit(nodes, g, t_s - age, node, x_air_w, gamma_m2_s)
        s = head[g]
        for j in range(3):
            down_w[g, s, j] = down[j]
        gamma[g, s] = gamma_m2_s * decay_factor(decay_code, decay_params, age / t0)
    last_t[g] = t_s
