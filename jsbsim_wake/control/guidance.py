"""Path guidance: localizer, glide slope, climb-out and crossing tracks into the inner loops (compiled).

Every guided aircraft (``role == RoleCode.GUIDED``) flies a straight path
(:class:`~.guidance_layout.PATH`): a reference point, a course and a
flight-path angle.  The approach's path is the runway's localizer and glide
path (reference point: where the glide path meets the runway), the
departure's the extended centreline climbing from the lift-off point, a
crossing's a level line across another aircraft's track.  The guidance turns
the deviations from the path (:func:`path_deviation`, columns
:class:`~.guidance_layout.DEV`) into bank and pitch references for the
formation autopilots' inner loops (:func:`~.kernel.attitude_loops`: the
same bank and pitch holds, dampers and limits) and a throttle; SI
throughout.  Deviations are linear (metres from the path), as a GBAS/LPV
approach flies them, not the angular ones of an ILS receiver.

Lateral (both modes), two cascaded loops: the cross-track error y (m, right
of the line) commands a cross-track rate, limited to the intercept angle
chi_i, and the rate error commands the bank::

    y'_cmd = clip(-(kp_y y + ki_y int y), +-V_g sin chi_i)
    phi_cmd = clip(kp_v (y'_cmd - y') + ki_v int(...), +-bank limit)

Near the line this is y'' = g phi, a second-order loop with
omega^2 = g kp_v kp_y and 2 zeta omega = g kp_v; a steady crosswind needs
no integral (y' is measured over the ground, so the aircraft crabs).

Vertical, ``LINE``: the height error h - h_ref (m, above the path) commands a
climb-rate correction on top of the path's own climb rate along the
aircraft's motion, and the climb-rate error trims the pitch beyond the
flight-path feed-forward::

    h'_cmd = h'_ref + clip(-(kp_h dh + ki_h int dh) - kd_h dh', limits)
    gamma_cmd = asin(h'_cmd / V),   gamma_trim = theta_trim - alpha_trim
    theta_cmd = theta_trim + (gamma_cmd - gamma_trim) + PID(h'_cmd - h')
    throttle = throttle_trim + k_gamma (gamma_cmd - gamma_trim) + speed PID(V_cmd - V)

The reference height is floored at ``PATH.FLOOR_H_M`` (the approach levels
off at the decision height: there is no flare and no landing).  Vertical,
``CLIMB`` (departure): the throttle stays at the trim's (climb thrust), and
the pitch holds the airspeed, theta_cmd = theta_trim + PID(V - V_cmd).

Limits: the bank and pitch limits of the aircraft's gains (the pitch within
``pitch_limit_rad`` of the trim's), the throttle range, the surfaces -1..1.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from typing import TYPE_CHECKING

from jsbsim_wake.control.guidance_layout import DEV, GG, GS, PATH, GuidanceMode
from jsbsim_wake.control.kernel import G_MPS2, attitude_loops, clip, load_factor_excess, pid_update
from jsbsim_wake.control.layout import CTL, G, S, TR, PidTerm, RoleCode

if TYPE_CHECKING:
    from jsbsim_wake.control.pack import Pilot
from jsbsim_wake.telemetry import AC

_LINE = int(GuidanceMode.LINE)
_CLIMB = int(GuidanceMode.CLIMB)


@njit(cache=True)
def deviations(rows: np.ndarray, i: int, path: np.ndarray
               ) -> tuple[float, float, float, float, float, float, float]:
    """Aircraft ``i``'s deviations from its path, SI, in :class:`DEV` order (a tuple: no allocation).

    ``rows``: telemetry (n, len(AC)); ``path``: (n, len(PATH)).  Along and
    cross from the VL-frame north and east, the height from the geodetic
    height; rates from the ground velocity.
    """
    dn = rows[i, AC.N_M] - path[i, PATH.REF_N_M]
    de = rows[i, AC.E_M] - path[i, PATH.REF_E_M]
    c = math.cos(path[i, PATH.COURSE_RAD])
    s = math.sin(path[i, PATH.COURSE_RAD])
    vn = rows[i, AC.VN_MPS]
    ve = rows[i, AC.VE_MPS]
    along = dn * c + de * s
    along_rate = vn * c + ve * s
    slope = math.tan(path[i, PATH.FLIGHT_PATH_RAD])
    h_ref = path[i, PATH.REF_H_M] + along * slope
    ref_climb = along_rate * slope
    if h_ref < path[i, PATH.FLOOR_H_M]:
        h_ref = path[i, PATH.FLOOR_H_M]
        ref_climb = 0.0
    return (along, -dn * s + de * c, rows[i, AC.ALT_M] - h_ref, along_rate, -vn * s + ve * c,
            -rows[i, AC.VD_MPS] - ref_climb, ref_climb)


@njit(cache=True)
def path_deviation(rows: np.ndarray, i: int, path: np.ndarray, out: np.ndarray) -> None:
    """:func:`deviations` written into ``out`` (len(DEV),), columns :class:`DEV`."""
    along, cross, height, along_rate, cross_rate, height_rate, ref_climb = deviations(rows, i, path)
    out[DEV.ALONG_M] = along
    out[DEV.CROSS_M] = cross
    out[DEV.HEIGHT_M] = height
    out[DEV.ALONG_RATE_MPS] = along_rate
    out[DEV.CROSS_RATE_MPS] = cross_rate
    out[DEV.HEIGHT_RATE_MPS] = height_rate
    out[DEV.REF_CLIMB_MPS] = ref_climb


@njit(cache=True)
def limited_pid(gains: np.ndarray, state: np.ndarray, i: int, kp_col: int, i_col: int, error: float,
                error_rate: float, dt_s: float, lo: float, hi: float, integrate: bool) -> float:
    """:func:`~.kernel.pid_update` with its output range further narrowed to ``[lo, hi]`` this step,
    and its integral frozen unless ``integrate``.

    The anti-windup sees the narrowed range (the intercept angle's cross-track
    rate, which scales with the ground speed, is known only at run time); the
    integrals run only once the path is captured (``integrate``), so that a
    capture's large errors do not wind them up.
    """
    lo = max(lo, gains[i, kp_col + PidTerm.OUT_MIN])
    hi = min(hi, gains[i, kp_col + PidTerm.OUT_MAX])
    kp = gains[i, kp_col + PidTerm.KP]
    ki = gains[i, kp_col + PidTerm.KI]
    kd = gains[i, kp_col + PidTerm.KD]
    i_limit = gains[i, kp_col + PidTerm.I_LIMIT]
    unclipped = kp * error + kd * error_rate + state[i, i_col]
    saturated = (unclipped >= hi and error > 0.0) or (unclipped <= lo and error < 0.0)
    if ki != 0.0 and integrate and not saturated:
        state[i, i_col] = clip(state[i, i_col] + ki * error * dt_s, -i_limit, i_limit)
    return clip(kp * error + kd * error_rate + state[i, i_col], lo, hi)


@njit(cache=True)
def lateral_bank(rows: np.ndarray, i: int, ggains: np.ndarray, gstate: np.ndarray, gains: np.ndarray,
                 cross_m: float, cross_rate_mps: float, dt_s: float) -> float:
    """Bank command, rad, that captures and holds the line (module docstring, lateral).

    ``cross_m``, ``cross_rate_mps``: the cross-track deviation (right of the line) and its rate.
    """
    vg = max(math.hypot(rows[i, AC.VN_MPS], rows[i, AC.VE_MPS]), 1.0)
    rate_limit = vg * math.sin(ggains[i, GG.INTERCEPT_RAD])
    captured = abs(cross_m) <= ggains[i, GG.CAPTURE_CROSS_M]
    y_dot_cmd = limited_pid(ggains, gstate, i, GG.CROSS_TRACK_KP, GS.CROSS_TRACK_I, -cross_m,
                            -cross_rate_mps, dt_s, -rate_limit, rate_limit, captured)
    bank_limit = gains[i, G.BANK_LIMIT_RAD]
    # d/dt (y'_cmd - y') ~ -y'' = -g tan(phi) (the command's own rate neglected)
    return limited_pid(ggains, gstate, i, GG.CROSS_RATE_KP, GS.CROSS_RATE_I, y_dot_cmd - cross_rate_mps,
                       -G_MPS2 * math.tan(rows[i, AC.PHI_RAD]), dt_s, -bank_limit, bank_limit, captured)


@njit(cache=True)
def speed_rate(rows: np.ndarray, i: int, gstate: np.ndarray, dt_s: float) -> float:
    """dV/dt of aircraft ``i`` by difference with the last step, m/s^2 (0 at the first)."""
    v = rows[i, AC.VTAS_MPS]
    v_prev = gstate[i, GS.V_PREV_MPS]
    gstate[i, GS.V_PREV_MPS] = v
    return 0.0 if math.isnan(v_prev) else (v - v_prev) / dt_s


@njit(cache=True)
def guided_step(rows: np.ndarray, i: int, pilot: Pilot, dt_s: float) -> None:
    """Controls of guided aircraft ``i`` (module docstring) into ``pilot.controls[i]`` (columns CTL).

    ``pilot.guidance`` holds the path, the guidance gains and state; the inner loops and
    the speed loop are the autopilots' (``pilot.gains``, ``trim``, ``state``: the aircraft's
    row is packed from its leader gains).
    """
    guidance = pilot.guidance
    path, ggains, gstate = guidance.path, guidance.gains, guidance.state
    gains, trim, state, controls_out = pilot.gains, pilot.trim, pilot.state, pilot.controls
    _, cross, height, _, cross_rate, height_rate, ref_climb = deviations(rows, i, path)
    v = max(rows[i, AC.VTAS_MPS], 1.0)
    v_dot = speed_rate(rows, i, gstate, dt_s)
    phi_cmd = lateral_bank(rows, i, ggains, gstate, gains, cross, cross_rate, dt_s)
    theta_trim = trim[i, TR.THETA_RAD]
    mode = int(path[i, PATH.MODE])
    if mode == _CLIMB:
        theta_cmd = theta_trim + limited_pid(ggains, gstate, i, GG.CLIMB_SPEED_KP, GS.CLIMB_SPEED_I,
                                             v - path[i, PATH.AIRSPEED_MPS], v_dot, dt_s, -math.inf, math.inf,
                                             True)
        throttle = path[i, PATH.THROTTLE]
    else:
        captured = abs(height) <= ggains[i, GG.CAPTURE_HEIGHT_M]
        climb_cmd = ref_climb + limited_pid(
            ggains, gstate, i, GG.HEIGHT_KP, GS.HEIGHT_I, -height, -height_rate, dt_s,
            -math.inf, math.inf, captured)
        gamma_delta = (math.asin(clip(climb_cmd / v, -0.5, 0.5))
                       - (theta_trim - trim[i, TR.ALPHA_RAD]))
        theta_cmd = theta_trim + gamma_delta + limited_pid(
            ggains, gstate, i, GG.CLIMB_RATE_KP, GS.CLIMB_RATE_I, climb_cmd + rows[i, AC.VD_MPS], 0.0, dt_s,
            -math.inf, math.inf, captured)
        throttle = (trim[i, TR.THROTTLE] + ggains[i, GG.THROTTLE_PER_FLIGHT_PATH] * gamma_delta
                    + pid_update(gains, state, i, G.SPEED_KP, S.SPEED_I, path[i, PATH.AIRSPEED_MPS] - v,
                                 -v_dot, dt_s))
    throttle += gains[i, G.THROTTLE_LOAD_FACTOR] * load_factor_excess(rows[i, AC.PHI_RAD])
    aileron, elevator, rudder = attitude_loops(rows, i, gains, trim, state, phi_cmd, theta_cmd, dt_s, 0.0)
    controls_out[i, CTL.AILERON] = aileron
    controls_out[i, CTL.ELEVATOR] = elevator
    controls_out[i, CTL.RUDDER] = rudder
    controls_out[i, CTL.THROTTLE] = clip(throttle, gains[i, G.THROTTLE_MIN], gains[i, G.THROTTLE_MAX])


@njit(cache=True)
def guidance_step(rows: np.ndarray, pilot: Pilot, dt_s: float) -> None:
    """One step of every guided aircraft (``pilot.role_code[i] == RoleCode.GUIDED``); the others are
    left alone (:func:`~.kernel.autopilot_step` flies them)."""
    role_code = pilot.role_code
    for i in range(rows.shape[0]):
        if role_code[i] == RoleCode.GUIDED:
            guided_step(rows, i, pilot, dt_s)


@njit(cache=True)
def path_stations(rows: np.ndarray, pilot: Pilot) -> None:
    """Write each guided trailer's path as its commanded station (``AC.CMD_X_M .. CMD_Z_M``).

    The station is the point of the path abreast of the aircraft, in its leader's heading
    frame (x behind, y right, z down, m): the telemetry's station error ``REL - CMD`` is then
    the deviation from the path (cross track and height, the along-track part zero), and
    ``h + (REL_Z - CMD_Z)`` the path's height, the undisturbed reference of the severity
    figures.  The path's cross-track axis is taken as the leader frame's y (the courses are
    the same on an approach and a departure); across the leader's track (a crossing) the
    station is the height alone (x, y the aircraft's own).
    """
    path = pilot.guidance.path
    for i in range(rows.shape[0]):
        if pilot.role_code[i] != RoleCode.GUIDED or pilot.leader_index[i] < 0:
            continue
        _, cross, height, _, _, _, _ = deviations(rows, i, path)
        rows[i, AC.CMD_Z_M] = rows[i, AC.REL_Z_M] + height
        # the cross track along the leader frame's y where the path runs along the leader's heading
        # (to its crab angle in a crosswind, a few degrees)
        rows[i, AC.CMD_X_M] = rows[i, AC.REL_X_M]
        along = math.cos(path[i, PATH.COURSE_RAD] - rows[pilot.leader_index[i], AC.PSI_RAD]) > 0.9
        rows[i, AC.CMD_Y_M] = rows[i, AC.REL_Y_M] - cross if along else rows[i, AC.REL_Y_M]


@njit(cache=True)
def reset_guidance(gstate: np.ndarray) -> None:
    """Clear every guidance integral and memory (a new run)."""
    for i in range(gstate.shape[0]):
        for col in range(gstate.shape[1]):
            gstate[i, col] = 0.0
        gstate[i, GS.V_PREV_MPS] = math.nan


__all__ = ["deviations", "guidance_step", "guided_step", "path_stations", "lateral_bank", "limited_pid", "path_deviation", "reset_guidance",
           "speed_rate"]
