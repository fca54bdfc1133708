"""Stage 2 of a step: the wake on every receiver from every generator ahead of it (compiled).

Two strategies, chosen by ``Run.switches[SWITCH.PATH]``:

* **straight** (:func:`couple_straight`, the paper's): each generator's two
  filaments are straight and semi-infinite along its current velocity.
  Relative geometry is exact on the WGS-84 ellipsoid: positions are ECEF
  differences rotated into the receiver's local NED frame, which is the VL
  frame of that receiver's evaluation (origin at its c.m.); each generator's
  attitude is re-expressed in that frame through ECEF, so runs many
  kilometres long lose nothing to flat-earth arithmetic.  Every generator
  ahead of a receiver goes into one
  :func:`~jsbsim_wake.physics.coupling.evaluate_frames` call, so the
  receiver's sample lines and the averaging are computed once per receiver.
* **path** (:func:`couple_path`): every generator's wake history (ECEF:
  exact however long the run) is advanced to the step's time - wind drift,
  descent, decay - and, every ``sample_interval_s``, a node is laid at its
  effective tips; for every receiver behind a generator (the straight mode's
  rule: the vortex age along the generator's velocity is > 0) the history is
  expressed in the receiver's local NED frame and
  :func:`~jsbsim_wake.physics.path_wake.path_evaluate` gives the effective
  wind, gradients and rates.  The history starts as a straight, steady past
  (the trimmed state the run starts from).

Both superpose the generators, write the effective wind (local NED, ft/s for
the gust channel) and rates into :class:`~jsbsim_wake.sim.structures.WakeOut`
and the wake's telemetry columns, the pair diagnostics into ``Tel.pairs``
(NaN where a pair is not coupled) and each generator's filaments into
``Tel.filaments_ned_m`` (run's NED frame; path mode: along the flown path).
With the wake off both write zeros and no pairs.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from numba import njit

from jsbsim_wake.physics.coupling import DIAG_SIZE, OUT, OUT_SIZE, Generators, Lines, evaluate_frames
from jsbsim_wake.physics.frames import matmul3_into, matmul3_T, matmul3_T_into, matTvec3, matvec3, matvec3_into
from jsbsim_wake.physics.path_wake import (Nodes, PathWakeConfig, Transport, Vertices, WakeHistory, WakeOptions,
                                           gather_vertices, history_advance, history_emit, history_seed_straight,
                                           path_evaluate)
from jsbsim_wake.sim.structures import SWITCH, Frames, Receivers, Run, Tel, WakeOut
from jsbsim_wake.telemetry import AC, N_PAIR
from jsbsim_wake.units import FT_PER_M


class PathWake(NamedTuple):
    """The path wake's state in the step (n generators).

    nodes: every generator's history (:class:`~jsbsim_wake.physics.path_wake.Nodes`, ECEF, m);
    advanced_t (n,): the time each history was last advanced to, s (NaN: not yet seeded);
    wind_ned_mps (3,): the ambient wind that carries it (air velocity, NED, m/s);
    transport, options: :class:`~jsbsim_wake.physics.path_wake.Transport` and
    :class:`~jsbsim_wake.physics.path_wake.WakeOptions`; vertices: scratch of capacity + 1
    vertices; evaluations (1,) int64: the field evaluations of the last step.
    """

    nodes: Nodes
    advanced_t: npt.NDArray[np.float64]
    wind_ned_mps: npt.NDArray[np.float64]
    transport: Transport
    options: WakeOptions
    vertices: Vertices
    evaluations: npt.NDArray[np.int64]


def new_path_wake(config: PathWakeConfig | None, n: int, dt_s: float, span_eff_m: np.ndarray,
                  wind_ned_mps: np.ndarray) -> tuple[PathWake, WakeHistory | None]:
    """The path wake of ``n`` generators for a step of ``dt_s`` (``config`` None: empty, straight mode).

    Emission every ``max(sample_interval_s, 0.999 dt_s)``: at most one node per step.
    ``wind_ned_mps`` is held, not copied (the co-simulation sets it in place).
    """
    if config is None:
        config = PathWakeConfig()
        history = WakeHistory(n, 2, span_eff_m, config)     # the smallest; never used
    else:
        history = WakeHistory(n, config.capacity(dt_s), span_eff_m, config)
    interval = max(config.sample_interval_s, 0.999 * dt_s)
    path = PathWake(history.nodes_arrays, np.full(n, np.nan), wind_ned_mps, config.transport(interval),
                    config.options(), Vertices.empty(history.capacity + 1), np.zeros(1, dtype=np.int64))
    return path, history


@njit(cache=True)
def lines_of(receivers: Receivers, i: int) -> Lines:
    """Receiver ``i``'s :class:`~jsbsim_wake.physics.coupling.Lines`."""
    return Lines(receivers.segments_b[i], receivers.w_alpha[i], receivers.w_beta[i], receivers.lengths_m[i])


@njit(cache=True)
def store_wake(i: int, acc: np.ndarray, R_b_from_ned: np.ndarray, wake: WakeOut, rows: np.ndarray) -> None:
    """Receiver ``i``'s summed outputs ``acc`` (OUT_SIZE,) into its wake inputs and telemetry row."""
    wind_ned = matTvec3(R_b_from_ned, acc[OUT.WIND_BX_MPS:OUT.WIND_BZ_MPS + 1])
    t = rows[i]
    for j in range(3):
        wake.gust_ned_fps[i, j] = wind_ned[j] * FT_PER_M
        wake.rates_eff[i, j] = acc[OUT.P_RAD_S + j]
    for j in range(3):
        t[AC.WIND_BX_MPS + j] = acc[OUT.WIND_BX_MPS + j]
        t[AC.WIND_N_MPS + j] = wind_ned[j]
        t[AC.P_EFF_RAD_S + j] = acc[OUT.P_RAD_S + j]
    for j in range(6):
        t[AC.DWX_DY_PER_S + j] = acc[OUT.DWX_DY_PER_S + j]


@njit(cache=True)
def couple_straight(run: Run, frames: Frames, tel: Tel, receivers: Receivers, wake: WakeOut) -> None:
    """The straight strategy (module docstring)."""
    rows, tel_pairs, tel_fil = tel
    n = rows.shape[0]
    wake_on = run.switches[SWITCH.WAKE] != 0
    ecef = frames.ecef_m
    acc = np.empty(OUT_SIZE)
    diag = np.empty((n, DIAG_SIZE))
    rx_position = np.zeros(3)
    gen_position = np.empty((n, 3))
    gen_R_b = np.empty((n, 3, 3))
    gen_R_w = np.empty((n, 3, 3))
    gen_V = np.empty(n)
    gen_gamma = np.empty(n)
    gen_tips = np.empty((n, 2, 3))
    gen_of = np.empty(n, dtype=np.int64)
    d_ecef = np.empty(3)
    filament_length_m = run.filament_length_m[0]
    for i in range(n):
        R_bi = frames.R_b_from_ned[i]
        R_ned_i = frames.R_ned_from_ecef[i]
        n_gen = 0
        for k in range(n):
            for c in range(N_PAIR):
                tel_pairs[i, k, c] = np.nan
            if k == i or not wake_on:
                continue
            V_k = rows[k, AC.VTAS_MPS]
            if V_k <= 0.0:
                continue
            Rb = gen_R_b[n_gen]
            Rw = gen_R_w[n_gen]
            pos = gen_position[n_gen]
            for j in range(3):
                d_ecef[j] = ecef[k, j] - ecef[i, j]
            matvec3_into(R_ned_i, d_ecef, pos)
            # body k from NED i = (body k from ECEF) (NED i from ECEF)^T; wind k = (wind from body) body k
            matmul3_T_into(frames.R_b_from_ecef[k], R_ned_i, Rb)
            matmul3_into(frames.R_w_from_b[k], Rb, Rw)
            # vortex age first: a generator that is not ahead induces nothing (pairs stay NaN)
            if pos[0] * Rw[0, 0] + pos[1] * Rw[0, 1] + pos[2] * Rw[0, 2] <= 0.0:
                continue
            gen_V[n_gen] = V_k
            gen_gamma[n_gen] = rows[k, AC.GAMMA_M2_S]
            gen_tips[n_gen] = run.tips_b[k]
            gen_of[n_gen] = k
            n_gen += 1
        if n_gen == 0:
            acc[:] = 0.0
        else:
            # contributions superpose (a generator with tau <= 0 adds nothing inside evaluate_frames)
            gens = Generators(gen_position[:n_gen], gen_R_b[:n_gen], gen_R_w[:n_gen], gen_V[:n_gen],
                              gen_gamma[:n_gen], gen_tips[:n_gen])
            evaluate_frames(rx_position, R_bi, lines_of(receivers, i), receivers.model, gens, acc,
                            diag[:n_gen])
            for g_row in range(n_gen):
                for c in range(N_PAIR):
                    tel_pairs[i, gen_of[g_row], c] = diag[g_row, c]
        store_wake(i, acc, R_bi, wake, rows)
        # filaments of aircraft i as a generator, in the run's NED frame
        R_ned0_from_bi = matmul3_T(run.R_ned0_from_ecef, frames.R_b_from_ecef[i])
        x_w_ned0 = matvec3(R_ned0_from_bi, frames.R_w_from_b[i][0])
        pos = rows[i, AC.N_M:AC.D_M + 1]
        for f in range(2):
            tip = pos + matvec3(R_ned0_from_bi, run.tips_b[i, f])
            for j in range(3):
                tel_fil[i, f, 0, j] = tip[j]
                tel_fil[i, f, 1, j] = tip[j] - filament_length_m * x_w_ned0[j]


@njit(cache=True)
def _advance_history(path: PathWake, run: Run, frames: Frames, k: int, t: float, tips_w: np.ndarray,
                     x_w: np.ndarray, V: float, gamma: float) -> None:
    """Generator ``k``'s history: seeded at the first step, then advanced to ``t`` and a node laid when due."""
    advanced_t = path.advanced_t
    if math.isnan(advanced_t[k]):
        history_seed_straight(path.nodes, run.span_eff_m, k, t, tips_w, x_w, V, gamma, path.transport)
        advanced_t[k] = t
    elif t > advanced_t[k]:
        wind_w = matTvec3(frames.R_ned_from_ecef[k], path.wind_ned_mps)
        history_advance(path.nodes, run.span_eff_m, k, t, t - advanced_t[k], wind_w, path.transport)
        advanced_t[k] = t
        if t - path.nodes.last_t[k] >= path.transport.sample_interval_s - 1e-9:
            history_emit(path.nodes, k, t, tips_w, x_w, gamma)


@njit(cache=True)
def _path_filaments(path: PathWake, run: Run, k: int, tips_w: np.ndarray, tel_fil: np.ndarray) -> None:
    """Generator ``k``'s filament telemetry: from each tip along the flown path, ``filament_length_m`` long."""
    pos_w, head, count = path.nodes.pos_w, path.nodes.head, path.nodes.count
    origin_ecef_m, R_ned0_from_ecef = run.origin_ecef_m, run.R_ned0_from_ecef
    filament_length_m = run.filament_length_m[0]
    cap = pos_w.shape[1]
    for f in range(2):
        px, py, pz = tips_w[k, f, 0], tips_w[k, f, 1], tips_w[k, f, 2]
        arc = 0.0
        for q in range(count[k]):
            s = (head[k] - q) % cap
            nx, ny, nz = pos_w[k, s, f, 0], pos_w[k, s, f, 1], pos_w[k, s, f, 2]
            arc += math.sqrt((nx - px) ** 2 + (ny - py) ** 2 + (nz - pz) ** 2)
            px, py, pz = nx, ny, nz
            if arc >= filament_length_m:
                break
        for j in range(3):
            tel_fil[k, f, 0, j] = 0.0
            tel_fil[k, f, 1, j] = 0.0
            for m in range(3):
                tel_fil[k, f, 0, j] += R_ned0_from_ecef[j, m] * (tips_w[k, f, m] - origin_ecef_m[m])
            tel_fil[k, f, 1, j] += (R_ned0_from_ecef[j, 0] * (px - origin_ecef_m[0])
                                    + R_ned0_from_ecef[j, 1] * (py - origin_ecef_m[1])
                                    + R_ned0_from_ecef[j, 2] * (pz - origin_ecef_m[2]))


@njit(cache=True)
def couple_path(run: Run, frames: Frames, tel: Tel, receivers: Receivers, wake: WakeOut, path: PathWake) -> None:
    """The path strategy (module docstring); the field evaluations go into ``path.evaluations[0]``."""
    rows, tel_pairs, tel_fil = tel
    n = rows.shape[0]
    ecef = frames.ecef_m
    for i in range(n):
        for k in range(n):
            for c in range(N_PAIR):
                tel_pairs[i, k, c] = np.nan
    tips_w = np.empty((n, 2, 3))
    x_w = np.empty((n, 3))
    for k in range(n):
        R_b_from_ecef = frames.R_b_from_ecef[k]
        for f in range(2):
            tip = matTvec3(R_b_from_ecef, run.tips_b[k, f])
            for j in range(3):
                tips_w[k, f, j] = ecef[k, j] + tip[j]
        x_w[k] = matTvec3(R_b_from_ecef, frames.R_w_from_b[k][0])
        _advance_history(path, run, frames, k, rows[k, AC.T_S], tips_w[k], x_w[k], rows[k, AC.VTAS_MPS],
                         rows[k, AC.GAMMA_M2_S])
        _path_filaments(path, run, k, tips_w, tel_fil)
    evals = 0
    acc = np.zeros(OUT_SIZE)
    if run.switches[SWITCH.WAKE] == 0:
        for i in range(n):
            store_wake(i, acc, frames.R_b_from_ned[i], wake, rows)
        path.evaluations[0] = evals
        return
    out = np.empty(OUT_SIZE)
    diag = np.empty(4)
    origin = np.zeros(3)
    for i in range(n):
        R_bi = frames.R_b_from_ned[i]
        acc[:] = 0.0
        for k in range(n):
            if k == i or rows[k, AC.GAMMA_M2_S] == 0.0:
                continue
            sep = ecef[k] - ecef[i]
            if sep[0] * x_w[k, 0] + sep[1] * x_w[k, 1] + sep[2] * x_w[k, 2] <= 0.0:
                continue   # not behind the generator: its trailing wake induces nothing (as straight mode)
            nv = gather_vertices(path.nodes, k, rows[k, AC.T_S], tips_w[k], rows[k, AC.GAMMA_M2_S],
                                 frames.R_ned_from_ecef[i], ecef[i], path.vertices)
            x_fwd = matvec3(frames.R_ned_from_ecef[i], x_w[k])
            evals += path_evaluate(origin, R_bi, lines_of(receivers, i), receivers.model, path.vertices, nv,
                                   path.options, x_fwd, out, diag)
            acc += out
            for c in range(N_PAIR):
                tel_pairs[i, k, c] = diag[c]
        store_wake(i, acc, R_bi, wake, rows)
    path.evaluations[0] = evals
