"""Stage 1 of a step: the flat reads into the SI telemetry and every aircraft's frames (compiled).

The state is read once: feet, knots and slugs end here (:mod:`jsbsim_wake.units`), and every
later stage (coupling, turbulence, control) reads the telemetry rows
(:class:`~jsbsim_wake.telemetry.AC`) and the :class:`~jsbsim_wake.sim.structures.Frames`
computed here, each rotation once per aircraft per step:

* position: ECEF (``AC.ECEF_*``, m) and in the run's VL frame (``AC.N_M .. D_M``:
  ``R_ned0_from_ecef (r_ecef - r_origin)``, exact on the WGS-84 ellipsoid);
* rotations: local NED from ECEF at the geodetic latitude and longitude, body from
  local NED (3-2-1 Euler), body from ECEF, wind from body (alpha, beta);
* the circulation of each aircraft's own wake, Gamma = L / (rho V b'), from its
  actual lift (:func:`~jsbsim_wake.physics.coupling.circulation_from_lift`);
* each trailer's position relative to its leader in the leader's heading frame
  (x behind, y right, z down: ``AC.REL_*``) and that position's rate in the turning
  frame (``AC.REL_*_RATE_MPS``, :func:`~jsbsim_wake.control.kernel.relative_rate_mps`).

Returns :class:`~jsbsim_wake.sim.step_kernel.SENSE` ``NOT_FINITE`` when a state is not a number.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jsbsim_wake.control.kernel import relative_rate_mps
from jsbsim_wake.physics.coupling import circulation_from_lift
from jsbsim_wake.physics.frames import R_b_from_ned_into, R_w_from_b_into, matmul3_into, matvec3
from jsbsim_wake.physics.geodesy import R_ned_from_ecef_into
from jsbsim_wake.sim.io_layout import READ, READ_MAP
from jsbsim_wake.sim.structures import Frames, Io, Run, Tel
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import KG_M3_PER_SLUG_FT3, KG_PER_LB, M_PER_FT, N_PER_LBF

#: ``read_states``'s flag for a state that is not a number (SENSE.NOT_FINITE).
NOT_FINITE = 2


@njit(cache=True)
def _engines(reads: np.ndarray, s: int, n_engines: int, has_fuel: int, t: np.ndarray) -> None:
    """Throttle (engine 0's), total thrust (N) and total fuel flow (kg/s; NaN without one)."""
    if n_engines == 0:
        t[AC.THROTTLE_CMD] = np.nan
        t[AC.THRUST_N] = np.nan
        t[AC.FUEL_FLOW_KG_S] = np.nan
        return
    t[AC.THROTTLE_CMD] = reads[s + READ.THROTTLE]
    thrust = 0.0
    for e in range(n_engines):
        thrust += reads[s + READ.THROTTLE + 1 + e]
    t[AC.THRUST_N] = thrust * N_PER_LBF
    if has_fuel:
        fuel = 0.0
        for e in range(n_engines):
            fuel += reads[s + READ.THROTTLE + 1 + n_engines + e]
        t[AC.FUEL_FLOW_KG_S] = fuel * KG_PER_LB
    else:
        t[AC.FUEL_FLOW_KG_S] = np.nan


@njit(cache=True)
def read_states(io: Io, run: Run, tel: Tel, frames: Frames) -> int:
    """Fill the telemetry rows and the frames from the flat reads (see the module docstring)."""
    reads, read_map = io.reads, io.read_map
    rows = tel.aircraft
    n = rows.shape[0]
    flags = 0
    for i in range(n):
        s = read_map[i, READ_MAP.START]
        t = rows[i]
        ecef = frames.ecef_m[i]
        for j in range(3):
            ecef[j] = reads[s + READ.ECEF_X_FT + j] * M_PER_FT
        R_ned_from_ecef_into(reads[s + READ.LAT_RAD], reads[s + READ.LON_RAD], frames.R_ned_from_ecef[i])
        R_b_from_ned_into(reads[s + READ.PHI_RAD], reads[s + READ.THETA_RAD], reads[s + READ.PSI_RAD],
                          frames.R_b_from_ned[i])
        matmul3_into(frames.R_b_from_ned[i], frames.R_ned_from_ecef[i], frames.R_b_from_ecef[i])
        R_w_from_b_into(reads[s + READ.ALPHA_RAD], reads[s + READ.BETA_RAD], frames.R_w_from_b[i])
        pos = matvec3(run.R_ned0_from_ecef, ecef - run.origin_ecef_m)
        t[AC.T_S] = reads[s + READ.T_S]
        t[AC.LAT_RAD] = reads[s + READ.LAT_RAD]
        t[AC.LON_RAD] = reads[s + READ.LON_RAD]
        t[AC.ALT_M] = reads[s + READ.GEOD_ALT_FT] * M_PER_FT
        for j in range(3):
            t[AC.N_M + j] = pos[j]
            t[AC.VN_MPS + j] = reads[s + READ.VN_FPS + j] * M_PER_FT
            t[AC.PHI_RAD + j] = reads[s + READ.PHI_RAD + j]
            t[AC.P_RAD_S + j] = reads[s + READ.P_RAD_S + j]
            t[AC.ECEF_X_M + j] = ecef[j]
        t[AC.ALPHA_RAD] = reads[s + READ.ALPHA_RAD]
        t[AC.BETA_RAD] = reads[s + READ.BETA_RAD]
        t[AC.VTAS_MPS] = reads[s + READ.VT_FPS] * M_PER_FT
        t[AC.VCAS_MPS] = reads[s + READ.VC_FPS] * M_PER_FT
        t[AC.AILERON_CMD] = reads[s + READ.AILERON]
        t[AC.ELEVATOR_CMD] = reads[s + READ.ELEVATOR]
        t[AC.RUDDER_CMD] = reads[s + READ.RUDDER]
        _engines(reads, s, read_map[i, READ_MAP.N_ENGINES], read_map[i, READ_MAP.HAS_FUEL], t)
        t[AC.RHO_KG_M3] = reads[s + READ.RHO_SLUG_FT3] * KG_M3_PER_SLUG_FT3
        t[AC.LIFT_N] = reads[s + READ.LIFT_LBF] * N_PER_LBF
        t[AC.GAMMA_M2_S] = circulation_from_lift(t[AC.LIFT_N], t[AC.RHO_KG_M3], t[AC.VTAS_MPS],
                                                 run.span_eff_m[i])
        for c in range(AC.N_M, AC.R_RAD_S + 1):
            if not math.isfinite(t[c]):
                flags |= NOT_FINITE
    # relative to the leader: needs every aircraft's frames
    for i in range(n):
        L = run.leader_index[i]
        if L < 0:
            continue
        t = rows[i]
        d = matvec3(frames.R_ned_from_ecef[L], frames.ecef_m[i] - frames.ecef_m[L])
        cps, sps = math.cos(rows[L, AC.PSI_RAD]), math.sin(rows[L, AC.PSI_RAD])
        t[AC.REL_X_M] = -(cps * d[0] + sps * d[1])
        t[AC.REL_Y_M] = -sps * d[0] + cps * d[1]
        t[AC.REL_Z_M] = d[2]
    for i in range(n):
        L = run.leader_index[i]
        if L >= 0:
            x_dot, y_dot, z_dot = relative_rate_mps(rows, i, L)
            rows[i, AC.REL_X_RATE_MPS] = x_dot
            rows[i, AC.REL_Y_RATE_MPS] = y_dot
            rows[i, AC.REL_Z_RATE_MPS] = z_dot
    return flags
