"""The wake bridge: aircraft states in, effective wind and rates out (compiled).

One call per step computes, for every receiver i and every other aircraft k,
the coupling core's effective wind and rates (superposed over all k; a k that
is not ahead induces nothing), and fills the telemetry arrays.

Relative geometry is exact on the WGS-84 ellipsoid: positions are ECEF
differences rotated into the receiver's local NED frame, which is the VL
frame of that receiver's evaluation (origin at its c.m.); each generator's
attitude is re-expressed in that frame through ECEF, so runs many kilometres
long lose nothing to flat-earth arithmetic.

Circulation from the generator's actual lift: Gamma = L / (rho V b').
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from jsbsim_wake.physics.coupling import DIAG_SIZE, OUT, OUT_SIZE, evaluate_frames
from jsbsim_wake.physics.frames import (R_b_from_ned, R_w_from_b, matmul3, matmul3_into, matmul3_T,
                                        matmul3_T_into, matTvec3, matvec3, matvec3_into)
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.sim.telemetry import AC, N_PAIR
from jsbsim_wake.units import FT_PER_M, KG_M3_PER_SLUG_FT3, KG_PER_LB, M_PER_FT, N_PER_LBF


class RAW(IntEnum):
    """Columns of the raw per-aircraft state row, in JSBSim units, as read."""

    T_S = 0
    LAT_RAD = 1
    LON_RAD = 2
    GEOD_ALT_FT = 3      #: WGS-84 geodetic height
    ECEF_X_FT = 4
    ECEF_Y_FT = 5
    ECEF_Z_FT = 6
    VN_FPS = 7
    VE_FPS = 8
    VD_FPS = 9
    PHI_RAD = 10
    THETA_RAD = 11
    PSI_RAD = 12
    P_RAD_S = 13
    Q_RAD_S = 14
    R_RAD_S = 15
    ALPHA_RAD = 16
    BETA_RAD = 17
    VT_FPS = 18
    VC_FPS = 19
    RHO_SLUG_FT3 = 20
    LIFT_LBF = 21
    AILERON = 22
    ELEVATOR = 23
    RUDDER = 24
    THROTTLE = 25
    THRUST_LBF = 26
    FUEL_FLOW_LB_S = 27


N_RAW = len(RAW)


@njit(cache=True)
def bridge_step(raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m, segments_b,
                w_alpha, w_beta, lengths_m, rate_terms, model_code, core_coefficient,
                viscosity_m2_s, wake_on, filament_length_m, leader_index,
                gust_ned_fps, rates_eff, tel, tel_pairs, tel_fil):
    """Wake on every aircraft from every other; fill the telemetry.

    raw:            (n, N_RAW) raw states (columns :class:`RAW`, JSBSim units).
    origin_ecef_m:  (3,) ECEF of the run's VL origin; R_ned0_from_ecef (3, 3) its NED.
    tips_b:         (n, 2, 3) effective tips (m); effective_span_m (n,).
    segments_b, w_alpha, w_beta, lengths_m: per-receiver tables, stacked on axis 0.
    rate_terms, model_code, core_coefficient, viscosity_m2_s: the coupling model.
    wake_on:        False writes zeros (a solo-equivalent run).
    filament_length_m: drawn length of each filament in ``tel_fil``.
    leader_index:   (n,) int, each aircraft's leader (-1: none), for the relative
                    position in the leader's heading frame (x behind, y right, z down).
    gust_ned_fps:   (n, 3) out: effective wind in NED, ft/s, for atmosphere/gust-*.
    rates_eff:      (n, 3) out: p, q, r_eff in rad/s, for wake/*-eff-rad_sec.
    tel, tel_pairs, tel_fil: the telemetry arrays (see sim.telemetry).
    """
    n = raw.shape[0]
    ecef = raw[:, RAW.ECEF_X_FT:RAW.ECEF_Z_FT + 1] * M_PER_FT
    R_ned_from_ecef_all = np.empty((n, 3, 3))
    R_b_from_ecef = np.empty((n, 3, 3))
    for i in range(n):
        R_ned_from_ecef_all[i] = R_ned_from_ecef(raw[i, RAW.LAT_RAD], raw[i, RAW.LON_RAD])
        R_b_from_ecef[i] = matmul3(R_b_from_ned(raw[i, RAW.PHI_RAD], raw[i, RAW.THETA_RAD], raw[i, RAW.PSI_RAD]),
                                   R_ned_from_ecef_all[i])
    gamma = np.empty(n)
    for k in range(n):
        V = raw[k, RAW.VT_FPS] * M_PER_FT
        rho = raw[k, RAW.RHO_SLUG_FT3] * KG_M3_PER_SLUG_FT3
        lift = raw[k, RAW.LIFT_LBF] * N_PER_LBF
        gamma[k] = lift / (rho * V * effective_span_m[k]) if V > 0.0 and rho > 0.0 else 0.0
    # body -> wind of every aircraft, once: a generator's wind frame in a receiver's NED is this
    # times its body frame there
    R_w_from_b_all = np.empty((n, 3, 3))
    for k in range(n):
        R_w_from_b_all[k] = R_w_from_b(raw[k, RAW.ALPHA_RAD], raw[k, RAW.BETA_RAD])
    # every generator ahead of a receiver in one evaluate_frames() call: its sample lines, and the
    # averaging of the integrals over them, are computed once per receiver, not once per pair; poses
    # go in as rotation matrices (no Euler round trip per pair)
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
    for i in range(n):
        R_bi = R_b_from_ned(raw[i, RAW.PHI_RAD], raw[i, RAW.THETA_RAD], raw[i, RAW.PSI_RAD])
        R_ned_i = R_ned_from_ecef_all[i]
        n_gen = 0
        for k in range(n):
            for c in range(N_PAIR):
                tel_pairs[i, k, c] = np.nan
            if k == i or not wake_on:
                continue
            V_k = raw[k, RAW.VT_FPS] * M_PER_FT
            if V_k <= 0.0:
                continue
            Rb = gen_R_b[n_gen]
            Rw = gen_R_w[n_gen]
            pos = gen_position[n_gen]
            for j in range(3):
                d_ecef[j] = ecef[k, j] - ecef[i, j]
            matvec3_into(R_ned_i, d_ecef, pos)
            # body k from NED i = (body k from ECEF) (NED i from ECEF)^T; wind k = (wind from body) body k
            matmul3_T_into(R_b_from_ecef[k], R_ned_i, Rb)
            matmul3_into(R_w_from_b_all[k], Rb, Rw)
            # vortex age first: a generator that is not ahead induces nothing (pairs stay NaN)
            if pos[0] * Rw[0, 0] + pos[1] * Rw[0, 1] + pos[2] * Rw[0, 2] <= 0.0:
                continue
            gen_V[n_gen] = V_k
            gen_gamma[n_gen] = gamma[k]
            gen_tips[n_gen] = tips_b[k]
            gen_of[n_gen] = k
            n_gen += 1
        if n_gen == 0:
            acc[:] = 0.0
        else:
            # contributions superpose (a generator with tau <= 0 adds nothing inside evaluate_frames)
            evaluate_frames(rx_position, R_bi, segments_b[i], w_alpha[i], w_beta[i], lengths_m[i], rate_terms,
                            model_code, core_coefficient, viscosity_m2_s, gen_position[:n_gen], gen_R_b[:n_gen],
                            gen_R_w[:n_gen], gen_V[:n_gen], gen_gamma[:n_gen], gen_tips[:n_gen], acc,
                            diag[:n_gen])
            for g_row in range(n_gen):
                for c in range(N_PAIR):
                    tel_pairs[i, gen_of[g_row], c] = diag[g_row, c]
        wind_ned = matTvec3(R_bi, acc[OUT.WIND_BX_MPS:OUT.WIND_BZ_MPS + 1])
        for j in range(3):
            gust_ned_fps[i, j] = wind_ned[j] * FT_PER_M
            rates_eff[i, j] = acc[OUT.P_RAD_S + j]
        # telemetry
        pos = matvec3(R_ned0_from_ecef, ecef[i] - origin_ecef_m)
        t = tel[i]
        t[AC.T_S] = raw[i, RAW.T_S]
        t[AC.LAT_RAD] = raw[i, RAW.LAT_RAD]
        t[AC.LON_RAD] = raw[i, RAW.LON_RAD]
        t[AC.ALT_M] = raw[i, RAW.GEOD_ALT_FT] * M_PER_FT
        for j in range(3):
            t[AC.N_M + j] = pos[j]
            t[AC.VN_MPS + j] = raw[i, RAW.VN_FPS + j] * M_PER_FT
            t[AC.PHI_RAD + j] = raw[i, RAW.PHI_RAD + j]
            t[AC.P_RAD_S + j] = raw[i, RAW.P_RAD_S + j]
        t[AC.ALPHA_RAD] = raw[i, RAW.ALPHA_RAD]
        t[AC.BETA_RAD] = raw[i, RAW.BETA_RAD]
        t[AC.VTAS_MPS] = raw[i, RAW.VT_FPS] * M_PER_FT
        t[AC.VCAS_MPS] = raw[i, RAW.VC_FPS] * M_PER_FT
        t[AC.AILERON_CMD] = raw[i, RAW.AILERON]
        t[AC.ELEVATOR_CMD] = raw[i, RAW.ELEVATOR]
        t[AC.RUDDER_CMD] = raw[i, RAW.RUDDER]
        t[AC.THROTTLE_CMD] = raw[i, RAW.THROTTLE]
        t[AC.THRUST_N] = raw[i, RAW.THRUST_LBF] * N_PER_LBF
        t[AC.FUEL_FLOW_KG_S] = raw[i, RAW.FUEL_FLOW_LB_S] * KG_PER_LB
        for j in range(3):
            t[AC.WIND_BX_MPS + j] = acc[OUT.WIND_BX_MPS + j]
            t[AC.WIND_N_MPS + j] = wind_ned[j]
            t[AC.P_EFF_RAD_S + j] = acc[OUT.P_RAD_S + j]
        for j in range(6):
            t[AC.DWX_DY_PER_S + j] = acc[OUT.DWX_DY_PER_S + j]
        L = leader_index[i]
        if L >= 0:
            d = matvec3(R_ned_from_ecef_all[L], ecef[i] - ecef[L])
            cps, sps = math.cos(raw[L, RAW.PSI_RAD]), math.sin(raw[L, RAW.PSI_RAD])
            t[AC.REL_X_M] = -(cps * d[0] + sps * d[1])
            t[AC.REL_Y_M] = -sps * d[0] + cps * d[1]
            t[AC.REL_Z_M] = d[2]
        # filaments of aircraft i as a generator, in the run's NED frame
        R_ned0_from_bi = matmul3_T(R_ned0_from_ecef, R_b_from_ecef[i])
        ca, sa = math.cos(raw[i, RAW.ALPHA_RAD]), math.sin(raw[i, RAW.ALPHA_RAD])
        cb, sb = math.cos(raw[i, RAW.BETA_RAD]), math.sin(raw[i, RAW.BETA_RAD])
        x_w_b = np.array([ca * cb, sb, sa * cb])
        x_w_ned0 = matvec3(R_ned0_from_bi, x_w_b)
        for f in range(2):
            tip = pos + matvec3(R_ned0_from_bi, tips_b[i, f])
            for j in range(3):
                tel_fil[i, f, 0, j] = tip[j]
                tel_fil[i, f, 1, j] = tip[j] - filament_length_m * x_w_ned0[j]
