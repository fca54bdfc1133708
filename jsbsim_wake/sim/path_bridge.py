"""The wake bridge of path mode: the flown-path wake on every receiver (compiled).

One call per step, in place of :func:`~jsbsim_wake.sim.bridge.bridge_step`:

1. :func:`~jsbsim_wake.sim.bridge.bridge_step` with the wake off fills the
   telemetry exactly as in straight mode (one implementation of it);
2. every generator's wake history (ECEF: exact however long the run) is
   advanced to the step's time - wind drift, descent, decay - and, every
   ``sample_interval_s``, a node is laid at its effective tips;
3. for every receiver behind a generator (the straight mode's rule: the
   vortex age along the generator's velocity is > 0), the history is
   expressed in the receiver's local NED frame (origin at its c.m.) and
   :func:`~jsbsim_wake.physics.path_wake.path_evaluate` gives the effective
   wind, gradients and rates; generators superpose;
4. the gusts, rates, wake telemetry and pair diagnostics (vortex age and
   distance at the wake's point nearest the receiver) are overwritten, and
   each filament's telemetry ends on the flown path ``filament_length_m``
   behind its tip.

The history starts as a straight, steady past (the trimmed state the run
starts from, :meth:`~jsbsim_wake.physics.path_wake.WakeHistory.seed_straight`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jsbsim_wake.physics.coupling import OUT, OUT_SIZE
from jsbsim_wake.physics.frames import R_b_from_ned, matmul3, matTvec3, matvec3
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.physics.path_wake import (DECAY_CODE, NEAR_FIELD_CODE, PathWakeConfig,
                                           WakeHistory, gather_vertices, history_advance,
                                           history_emit, history_seed_straight, path_evaluate)
from jsbsim_wake.sim.bridge import RAW, bridge_step
from jsbsim_wake.sim.telemetry import AC, N_PAIR
from jsbsim_wake.units import FT_PER_M, KG_M3_PER_SLUG_FT3, M_PER_FT, N_PER_LBF


@njit(cache=True)
def path_bridge_step(raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m, segments_b,
                     w_alpha, w_beta, lengths_m, rate_terms, model_code, core_coefficient,
                     viscosity_m2_s, wake_on, filament_length_m, leader_index,
                     gust_ned_fps, rates_eff, tel, tel_pairs, tel_fil,
                     pos_w, down_w, t_emit, gamma0, gamma, head, count, last_t, advanced_t,
                     wind_ned_mps, sample_interval_s, history_s, descent, decay_code, decay_params,
                     near_field, merge_ratio, cull_distance_m, verts, age_buf, g0_buf, g_buf):
    """Path-mode wake on every aircraft from every other; fill the telemetry.

    The first 21 arguments are those of :func:`~jsbsim_wake.sim.bridge.bridge_step`.
    pos_w .. last_t: the :class:`~jsbsim_wake.physics.path_wake.WakeHistory`
    arrays (world frame ECEF, m); advanced_t (n,): time each history was last
    advanced to (NaN: not yet seeded).  wind_ned_mps (3,): ambient wind (air
    velocity, NED).  sample_interval_s .. cull_distance_m: the
    :class:`~jsbsim_wake.physics.path_wake.PathWakeConfig` (codes for enums).
    verts, age_buf, g0_buf, g_buf: scratch of capacity + 1 vertices.
    Returns the number of field evaluations of this step.
    """
    bridge_step(raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m, segments_b,
                w_alpha, w_beta, lengths_m, rate_terms, model_code, core_coefficient,
                viscosity_m2_s, False, filament_length_m, leader_index,
                gust_ned_fps, rates_eff, tel, tel_pairs, tel_fil)
    n = raw.shape[0]
    ecef = raw[:, RAW.ECEF_X_FT:RAW.ECEF_Z_FT + 1] * M_PER_FT
    R_ned = np.empty((n, 3, 3))
    tips_w = np.empty((n, 2, 3))
    x_w = np.empty((n, 3))
    gam = np.empty(n)
    for k in range(n):
        R_ned[k] = R_ned_from_ecef(raw[k, RAW.LAT_RAD], raw[k, RAW.LON_RAD])
        R_b_from_ecef = matmul3(R_b_from_ned(raw[k, RAW.PHI_RAD], raw[k, RAW.THETA_RAD], raw[k, RAW.PSI_RAD]), R_ned[k])
        for f in range(2):
            tip = matTvec3(R_b_from_ecef, tips_b[k, f])
            for j in range(3):
                tips_w[k, f, j] = ecef[k, j] + tip[j]
        ca, sa = math.cos(raw[k, RAW.ALPHA_RAD]), math.sin(raw[k, RAW.ALPHA_RAD])
        cb, sb = math.cos(raw[k, RAW.BETA_RAD]), math.sin(raw[k, RAW.BETA_RAD])
        x_w[k] = matTvec3(R_b_from_ecef, np.array([ca * cb, sb, sa * cb]))
        V = raw[k, RAW.VT_FPS] * M_PER_FT
        rho = raw[k, RAW.RHO_SLUG_FT3] * KG_M3_PER_SLUG_FT3
        gam[k] = (raw[k, RAW.LIFT_LBF] * N_PER_LBF / (rho * V * effective_span_m[k])
                  if V > 0.0 and rho > 0.0 else 0.0)
        # history: seed, advance to now, lay a node when due
        t = raw[k, RAW.T_S]
        if math.isnan(advanced_t[k]):
            history_seed_straight(pos_w, down_w, t_emit, gamma0, gamma, head, count, last_t,
                                  effective_span_m, k, t, tips_w[k], x_w[k], V, gam[k],
                                  sample_interval_s, history_s, descent, decay_code, decay_params)
            advanced_t[k] = t
        elif t > advanced_t[k]:
            wind_w = matTvec3(R_ned[k], wind_ned_mps)
            history_advance(pos_w, down_w, t_emit, gamma0, gamma, head, count, effective_span_m, k,
                            t, t - advanced_t[k], wind_w, descent, decay_code, decay_params, history_s)
            advanced_t[k] = t
            if t - last_t[k] >= sample_interval_s - 1e-9:
                history_emit(pos_w, down_w, t_emit, gamma0, gamma, head, count, last_t, k, t,
                             tips_w[k], x_w[k], gam[k])
        # filament telemetry: from the tip along the flown path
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
    evals = 0
    if not wake_on:
        return evals
    out = np.empty(OUT_SIZE)
    diag = np.empty(4)
    origin = np.zeros(3)
    for i in range(n):
        R_bi = R_b_from_ned(raw[i, RAW.PHI_RAD], raw[i, RAW.THETA_RAD], raw[i, RAW.PSI_RAD])
        acc = np.zeros(OUT_SIZE)
        for k in range(n):
            if k == i or gam[k] == 0.0:
                continue
            sep = ecef[k] - ecef[i]
            if sep[0] * x_w[k, 0] + sep[1] * x_w[k, 1] + sep[2] * x_w[k, 2] <= 0.0:
                continue   # not behind the generator: its trailing wake induces nothing (as straight mode)
            nv = gather_vertices(pos_w, t_emit, gamma0, gamma, head, count, k, raw[k, RAW.T_S], tips_w[k],
                                 gam[k], R_ned[i], ecef[i], verts, age_buf, g0_buf, g_buf)
            x_fwd = matvec3(R_ned[i], x_w[k])
            evals += path_evaluate(origin, R_bi, segments_b[i], w_alpha[i], w_beta[i], lengths_m[i],
                                   rate_terms, model_code, core_coefficient, viscosity_m2_s, verts,
                                   age_buf, g0_buf, g_buf, nv, near_field, x_fwd, merge_ratio,
                                   cull_distance_m, out, diag)
            acc += out
            for c in range(N_PAIR):
                tel_pairs[i, k, c] = diag[c]
        wind_ned = matTvec3(R_bi, acc[OUT.WIND_BX_MPS:OUT.WIND_BZ_MPS + 1])
        t_row = tel[i]
        for j in range(3):
            gust_ned_fps[i, j] = wind_ned[j] * FT_PER_M
            rates_eff[i, j] = acc[OUT.P_RAD_S + j]
            t_row[AC.WIND_BX_MPS + j] = acc[OUT.WIND_BX_MPS + j]
            t_row[AC.WIND_N_MPS + j] = wind_ned[j]
            t_row[AC.P_EFF_RAD_S + j] = acc[OUT.P_RAD_S + j]
        for j in range(6):
            t_row[AC.DWX_DY_PER_S + j] = acc[OUT.DWX_DY_PER_S + j]
    return evals


class PathBridge:
    """Owns the wake histories of a co-simulation in path mode and runs its step."""

    def __init__(self, config: PathWakeConfig, n_aircraft: int, dt_s: float,
                 span_eff_m: np.ndarray, wind_ned_mps: np.ndarray | None = None) -> None:
        self.config = config
        self.history = WakeHistory(n_aircraft, config.capacity(dt_s), span_eff_m, config)
        self.sample_interval_s = max(config.sample_interval_s, 0.999 * dt_s)
        self.advanced_t = np.full(n_aircraft, np.nan)
        self.wind_ned_mps = np.zeros(3) if wind_ned_mps is None else np.asarray(wind_ned_mps, float)
        cap = self.history.capacity + 1
        self._verts = np.empty((cap, 2, 3))
        self._age = np.empty(cap)
        self._g0 = np.empty(cap)
        self._g = np.empty(cap)
        self._decay_code = DECAY_CODE[config.decay]
        self._near = NEAR_FIELD_CODE[config.near_field]
        self.evaluations = 0
        self._args: tuple | None = None
        self._args_wake: bool | None = None

    def reset(self, wind_ned_mps) -> None:
        """Forget the histories (they are seeded again at the next step)."""
        self.advanced_t[:] = np.nan
        self.history.count[:] = 0
        self.wind_ned_mps[:] = wind_ned_mps      # in place: the cached call holds this array

    def couple(self, sim) -> None:
        """The step for a :class:`~jsbsim_wake.sim.engine.CoSimulation` ``sim``."""
        if self._args is None or self._args_wake is not sim.wake:
            self._args = self._arguments(sim)
            self._args_wake = sim.wake
        self.evaluations = path_bridge_step(*self._args)

    def _arguments(self, sim) -> tuple:
        # every argument is a persistent array or a constant: build the call once
        tel, h, cfg = sim.telemetry, self.history, self.config
        return (
            sim.raw, sim.origin_ecef_m, sim.R_ned0_from_ecef, sim._tips, sim._span_eff,
            sim._segments, sim._w_alpha, sim._w_beta, sim._lengths, sim.model.rate_terms,
            sim._code, sim._k, sim._nu, sim.wake, tel.filament_length_m, sim._leader_index,
            sim.gust_ned_fps, sim.rates_eff, tel.aircraft, tel.pairs, tel.filaments_ned_m,
            h.pos_w, h.down_w, h.t_emit, h.gamma0, h.gamma, h.head, h.count, h.last_t,
            self.advanced_t, self.wind_ned_mps, self.sample_interval_s, cfg.history_s,
            cfg.descent, self._decay_code, h.decay_params, self._near, cfg.merge_ratio,
            cfg.cull_distance_m, self._verts, self._age, self._g0, self._g)

