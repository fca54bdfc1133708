"""The built-in autopilots of every aircraft, one compiled call per step.

:func:`autopilot_step` flies all aircraft at once from their telemetry rows
(:class:`~jsbsim_wake.telemetry.AC`), SI throughout (rad, m, s).  Array
layouts: :mod:`~.layout`; set-up: :mod:`~.pack`.  Callable from Python and
from other ``@njit`` functions.

Control laws
------------
**PID** (:func:`pid_update`): ``u = kp e + kd e' + I``, clipped to the loop's
limits.  The derivative is the caller's (a measured rate), never a finite
difference.  ``I`` (= ki * integral(e), output units) is bounded by
``i_limit`` and does not grow while the output is saturated in the direction
of the error (anti-windup).

**Inner loops** (:func:`attitude_loops`, both roles): bank and pitch hold,
rudder as yaw damper and sideslip hold.  Rate damping acts on the body rates
beyond those of a steady coordinated turn at the present bank, so the
dampers do not fight a commanded turn: with psi' = g tan(phi) / V,

    p_turn = -psi' sin(theta),  q_turn = psi' sin(phi) cos(theta),
    r_turn = psi' cos(phi) cos(theta).

Turn feed-forwards (default zero gain): the commanded bank rate to the
aileron, the level-turn load factor n = 1/cos(phi) to the elevator, and
r_turn to the rudder.  Yaw damping uses the stability-axis rate
``(r - r_turn) - tan(alpha) (p - p_turn)``.

**Leader** (:func:`leader_step`): airspeed (throttle), altitude (pitch) and a
lateral mode: heading hold, bank hold, or turn rate, where a heading
reference is integrated at the commanded rate from the heading at entry to
the mode and the bank is atan(V psi'/g) plus a correction on the reference.
A change of mode resets the heading loop and the reference.

**Trailer** (:func:`trailer_step`): holds a station relative to its leader in
the leader's heading frame (x behind, y right, z down).  Its rate, including
the frame's rotation at the leader's heading rate:

    x' = -(dvN c + dvE s) - psi_L' y,   y' = -dvN s + dvE c + psi_L' x,   z' = dvD

Vertical: pitch = trim + flight-path feed-forward + PID(e_z, e_z');
lateral: bank = rotating-frame feed-forward - PID(e_y, e_y');
longitudinal: throttle = trim + load-factor feed-forward + PID(e_x, e_x').

**String-stable references** (:func:`autopilot_step`,
:func:`formation_trailer_step`): per trailer (``reference``, columns
:class:`~.layout.REF`) the station is measured from its leader only
(PREDECESSOR, the law above, bit for bit), from the formation leader at the
root of its chain at the chain's summed commanded offsets (LEADER), or from a
weighted sum of both errors (BLEND, weight w < 1 on the predecessor): errors
then shrink down the string by ||w T||_inf <= 1 (Swaroop & Hedrick 1996).

**Rotating-frame feed-forward** (:func:`turn_feedforward`): with e_f the
leader's heading and e_r 90 deg right of it, the station's acceleration is

    a_station = a_L + [-x'' - psi'' y - 2 psi' y' + psi'^2 x] e_f
                    + [ y'' - psi'' x - 2 psi' x' - psi'^2 y] e_r

(x'' and y'' taken as zero: the script's moves are smooth steps).  The bank
feed-forward is the level coordinated-turn bank for the component normal to
the trailer's ground track, tan(phi) = a_n / g.  a_L: normal to the
leader's track g tan(phi_L) (the lift tilts at once), along it a filtered
difference of its NED velocity; psi'' a filtered difference of psi'.  The
filters (:func:`_lag_update`) are first order with :data:`FILTER_TAU_S`.

Every expression keeps the operand order of the Python autopilots this
replaced, so that replaying their recorded inputs gives the same controls
(tests/test_control_kernel.py, to 1e-12).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.control.layout import (CMD, CTL, G, REF, S, TR, LateralMode, PidTerm, ReferenceMode,
                                        RoleCode)
from jsbsim_wake.telemetry import AC

if TYPE_CHECKING:
    from jsbsim_wake.control.pack import Pilot

#: Standard gravity, m/s^2 (the turn kinematics only need it to a few digits).
G_MPS2 = 9.80665

#: Time constant of the filters on the differenced leader acceleration,
#: heading acceleration and bank feed-forward, s: long against the 1/120 s
#: step, short against the ~2 s roll-in of a transport.
FILTER_TAU_S = 0.1

#: Largest bank of the load-factor feed-forwards, rad: a wild attitude cannot
#: ask for more than 1 g above level flight.
LOAD_FACTOR_BANK_LIMIT_RAD = math.pi / 3

#: ``state[:, S.MODE]`` is float64; numba stores no IntEnum member into it.
_MODE_NONE = float(LateralMode.NONE)
_NO_MODE = int(LateralMode.NONE)


# ------------------------------------------------------------------ helpers
# min/max/clip with Python's semantics (min keeps the first of equal values),
# so that the results are bit-identical to the builtins'.

@njit(cache=True)
def _min(a: float, b: float) -> float:
    return b if b < a else a


@njit(cache=True)
def _max(a: float, b: float) -> float:
    return b if b > a else a


@njit(cache=True)
def clip(x: float, lo: float, hi: float) -> float:
    """``x`` limited to ``[lo, hi]``."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@njit(cache=True)
def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped into [-pi, pi), rad."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def heading_rate(rows: np.ndarray, i: int) -> float:
    """Euler heading rate psi' of aircraft ``i``, rad/s, from its body rates and attitude."""
    phi = rows[i, AC.PHI_RAD]
    return ((rows[i, AC.Q_RAD_S] * math.sin(phi) + rows[i, AC.R_RAD_S] * math.cos(phi))
            / math.cos(rows[i, AC.THETA_RAD]))


@njit(cache=True)
def load_factor_excess(phi_rad: float) -> float:
    """Load factor above 1 of a level turn at bank ``phi_rad``: 1/cos(phi) - 1."""
    return 1.0 / math.cos(clip(phi_rad, -LOAD_FACTOR_BANK_LIMIT_RAD,
                               LOAD_FACTOR_BANK_LIMIT_RAD)) - 1.0


@njit(cache=True)
def pid_update(gains: np.ndarray, state: np.ndarray, i: int, kp_col: int, i_col: int,
               error: float, error_rate: float, dt_s: float) -> float:
    """One step of the PID loop whose terms start at ``gains[i, kp_col]``.

    ``i_col``: the loop's integral in ``state``.  ``error`` in the loop's input
    unit, ``error_rate`` per s, ``dt_s`` s; returns the clipped output.
    """
    kp = gains[i, kp_col + PidTerm.KP]
    ki = gains[i, kp_col + PidTerm.KI]
    kd = gains[i, kp_col + PidTerm.KD]
    i_limit = gains[i, kp_col + PidTerm.I_LIMIT]
    out_min = gains[i, kp_col + PidTerm.OUT_MIN]
    out_max = gains[i, kp_col + PidTerm.OUT_MAX]
    unclipped = kp * error + kd * error_rate + state[i, i_col]
    saturated_high = unclipped >= out_max and error > 0.0
    saturated_low = unclipped <= out_min and error < 0.0
    if ki != 0.0 and not (saturated_high or saturated_low):
        integral = state[i, i_col] + ki * error * dt_s
        state[i, i_col] = _min(_max(integral, -i_limit), i_limit)
    u = kp * error + kd * error_rate + state[i, i_col]
    return _min(_max(u, out_min), out_max)


@njit(cache=True)
def _lag_update(state: np.ndarray, i: int, first: bool, prev_col: int, value_col: int,
                x: float, dt_s: float) -> float:
    """Filtered finite difference d/dt of ``x`` (first order, FILTER_TAU_S); 0 at the ``first`` sample."""
    if first:
        state[i, prev_col] = x
        state[i, value_col] = 0.0
        return 0.0
    raw = (x - state[i, prev_col]) / dt_s
    state[i, prev_col] = x
    value = state[i, value_col]
    state[i, value_col] = value + (dt_s / (FILTER_TAU_S + dt_s)) * (raw - value)
    return state[i, value_col]


@njit(cache=True)
def _first_sample(state: np.ndarray, i: int, init_col: int) -> bool:
    """Whether a filter has no sample yet; marks it as having one."""
    first = state[i, init_col] == 0.0
    state[i, init_col] = 1.0
    return first


# -------------------------------------------------------------- inner loops

@njit(cache=True)
def attitude_loops(rows: np.ndarray, i: int, gains: np.ndarray, trim: np.ndarray,
                   state: np.ndarray, phi_cmd_rad: float, theta_cmd_rad: float,
                   dt_s: float, phi_cmd_rate_rad_s: float) -> tuple[float, float, float]:
    """(aileron, elevator, rudder), each limited to -1..1, that fly the bank and pitch commands.

    ``phi_cmd_rate_rad_s`` (the bank command's rate) is fed forward to the
    aileron and into the roll loop's derivative while the command is inside
    the bank limit.
    """
    phi = rows[i, AC.PHI_RAD]
    theta = rows[i, AC.THETA_RAD]
    p = rows[i, AC.P_RAD_S]
    v = _max(rows[i, AC.VTAS_MPS], 1.0)
    bank_limit = gains[i, G.BANK_LIMIT_RAD]
    phi_cmd = clip(phi_cmd_rad, -bank_limit, bank_limit)
    phi_cmd_rate = phi_cmd_rate_rad_s if phi_cmd == phi_cmd_rad else 0.0
    # no load-factor feed-forward on pitch: in a level banked turn
    # theta ~ alpha cos(phi), so the same theta already gives alpha / cos(phi)
    theta_trim = trim[i, TR.THETA_RAD]
    pitch_limit = gains[i, G.PITCH_LIMIT_RAD]
    theta_cmd = clip(theta_cmd_rad, theta_trim - pitch_limit, theta_trim + pitch_limit)

    psi_dot = G_MPS2 * math.tan(phi) / v
    p_turn = -psi_dot * math.sin(theta)
    q_turn = psi_dot * math.sin(phi) * math.cos(theta)
    r_turn = psi_dot * math.cos(phi) * math.cos(theta)

    aileron = (trim[i, TR.AILERON] + gains[i, G.ROLL_RATE_FF] * phi_cmd_rate
               + pid_update(gains, state, i, G.ROLL_KP, S.ROLL_I, phi_cmd - phi,
                            phi_cmd_rate - (p - p_turn), dt_s))
    # on the commanded bank: it leads the actual one, and feeding the actual
    # bank back into pitch couples the two axes into an oscillation (f16)
    elevator = (trim[i, TR.ELEVATOR] - gains[i, G.LOAD_FACTOR_ELEVATOR] * load_factor_excess(phi_cmd)
                - pid_update(gains, state, i, G.PITCH_KP, S.PITCH_I, theta_cmd - theta,
                             -(rows[i, AC.Q_RAD_S] - q_turn), dt_s))
    # damp the yaw rate about the velocity vector (stability axes): a roll
    # about the body x axis at incidence alpha needs r = p tan(alpha) to
    # stay coordinated, and damping body r alone would fight it
    r_stab = ((rows[i, AC.R_RAD_S] - r_turn)
              - math.tan(rows[i, AC.ALPHA_RAD]) * (p - p_turn))
    rudder = (trim[i, TR.RUDDER] + gains[i, G.YAW_RATE_K] * r_stab + gains[i, G.TURN_RUDDER] * r_turn
              - pid_update(gains, state, i, G.SIDESLIP_KP, S.SIDESLIP_I,
                           rows[i, AC.BETA_RAD], 0.0, dt_s))
    return clip(aileron, -1.0, 1.0), clip(elevator, -1.0, 1.0), clip(rudder, -1.0, 1.0)


# ------------------------------------------------------------------- leader

@njit(cache=True)
def leader_step(rows: np.ndarray, i: int, pilot: Pilot, dt_s: float) -> None:
    """Controls of leader ``i`` (into ``pilot.controls``) from its row and ``pilot.commands[i]``
    (CMD's leader columns)."""
    gains, trim, state, commands, controls_out = pilot.gains, pilot.trim, pilot.state, pilot.commands, pilot.controls
    v = rows[i, AC.VTAS_MPS]
    psi = rows[i, AC.PSI_RAD]
    psi_dot = heading_rate(rows, i)
    mode = commands[i, CMD.LATERAL_MODE]
    if mode != state[i, S.MODE]:
        state[i, S.HEADING_I] = 0.0
        state[i, S.PSI_REF_RAD] = psi
        state[i, S.MODE] = mode

    lateral = int(mode) if mode == mode else _NO_MODE   # NaN: no lateral command
    if lateral == LateralMode.HEADING:
        phi_cmd = pid_update(gains, state, i, G.HEADING_KP, S.HEADING_I,
                             wrap_pi(commands[i, CMD.HEADING_RAD] - psi), -psi_dot, dt_s)
    elif lateral == LateralMode.TURN_RATE:
        rate = commands[i, CMD.TURN_RATE_RAD_S]
        state[i, S.PSI_REF_RAD] = wrap_pi(state[i, S.PSI_REF_RAD] + rate * dt_s)
        phi_cmd = (math.atan(v * rate / G_MPS2)
                   + pid_update(gains, state, i, G.HEADING_KP, S.HEADING_I,
                                wrap_pi(state[i, S.PSI_REF_RAD] - psi), rate - psi_dot, dt_s))
    else:
        phi_cmd = commands[i, CMD.BANK_RAD]

    # d/dt (h_cmd - h) = v_down
    theta_cmd = trim[i, TR.THETA_RAD] + pid_update(
        gains, state, i, G.ALTITUDE_KP, S.ALTITUDE_I,
        commands[i, CMD.ALTITUDE_M] - rows[i, AC.ALT_M], rows[i, AC.VD_MPS], dt_s)
    aileron, elevator, rudder = attitude_loops(rows, i, gains, trim, state, phi_cmd,
                                               theta_cmd, dt_s, 0.0)

    v_prev = state[i, S.V_PREV_MPS]
    v_dot = 0.0 if math.isnan(v_prev) else (v - v_prev) / dt_s
    state[i, S.V_PREV_MPS] = v
    throttle = (trim[i, TR.THROTTLE]
                + gains[i, G.THROTTLE_LOAD_FACTOR] * load_factor_excess(rows[i, AC.PHI_RAD])
                + pid_update(gains, state, i, G.SPEED_KP, S.SPEED_I,
                             commands[i, CMD.AIRSPEED_MPS] - v, -v_dot, dt_s))
    controls_out[i, CTL.AILERON] = aileron
    controls_out[i, CTL.ELEVATOR] = elevator
    controls_out[i, CTL.RUDDER] = rudder
    controls_out[i, CTL.THROTTLE] = clip(throttle, gains[i, G.THROTTLE_MIN], gains[i, G.THROTTLE_MAX])


# ------------------------------------------------------------------ trailer

@njit(cache=True)
def relative_rate_mps(rows: np.ndarray, i: int, leader: int) -> tuple[float, float, float]:
    """Rate of trailer ``i``'s position relative to ``leader``, leader heading frame, m/s.

    The frame-rotation terms use the trailer's ``REL_X_M``/``REL_Y_M``.
    """
    return relative_rate_about(rows, i, leader, rows[i, AC.REL_X_M], rows[i, AC.REL_Y_M])


@njit(cache=True)
def relative_rate_about(rows: np.ndarray, i: int, ref: int, x_m: float, y_m: float
                        ) -> tuple[float, float, float]:
    """Rate of aircraft ``i``'s position relative to aircraft ``ref``, ``ref``'s heading frame, m/s.

    ``x_m``, ``y_m``: that position (behind, right), m, for the frame-rotation terms.
    """
    leader = ref
    psi = rows[leader, AC.PSI_RAD]
    c, s = math.cos(psi), math.sin(psi)
    dvn = rows[i, AC.VN_MPS] - rows[leader, AC.VN_MPS]
    dve = rows[i, AC.VE_MPS] - rows[leader, AC.VE_MPS]
    dvd = rows[i, AC.VD_MPS] - rows[leader, AC.VD_MPS]
    psi_dot = heading_rate(rows, leader)
    x_dot = -(dvn * c + dve * s) - psi_dot * y_m
    y_dot = -dvn * s + dve * c + psi_dot * x_m
    return x_dot, y_dot, dvd


@njit(cache=True)
def turn_feedforward(rows: np.ndarray, i: int, leader: int, state: np.ndarray,
                     commands: np.ndarray, dt_s: float) -> tuple[float, float]:
    """(bank rad, its filtered rate rad/s) the rotating frame asks of trailer ``i``."""
    return turn_feedforward_about(rows, i, leader, state, commands[i, CMD.X_M], commands[i, CMD.Y_M],
                                  commands[i, CMD.X_RATE_MPS], commands[i, CMD.Y_RATE_MPS], dt_s)


@njit(cache=True)
def turn_feedforward_about(rows: np.ndarray, i: int, leader: int, state: np.ndarray, x: float, y: float,
                           x_dot: float, y_dot: float, dt_s: float) -> tuple[float, float]:
    """:func:`turn_feedforward` for a station (x, y) m behind/right of aircraft ``leader``
    in its heading frame, moving at (x_dot, y_dot) m/s."""
    lvn = rows[leader, AC.VN_MPS]
    lve = rows[leader, AC.VE_MPS]
    first = _first_sample(state, i, S.ACCEL_INIT)   # one filter of (vN, vE)
    a_diff_n = _lag_update(state, i, first, S.ACCEL_PREV_N_MPS, S.ACCEL_N_MPS2, lvn, dt_s)
    a_diff_e = _lag_update(state, i, first, S.ACCEL_PREV_E_MPS, S.ACCEL_E_MPS2, lve, dt_s)
    # the leader's normal acceleration from its bank (the lift tilts at once;
    # the differenced one lags by the filter), the along-track one from the
    # differenced velocity
    lspeed = _max(math.hypot(lvn, lve), 1.0)
    ln, le = lvn / lspeed, lve / lspeed
    a_along_l = a_diff_n * ln + a_diff_e * le
    a_norm_l = G_MPS2 * math.tan(rows[leader, AC.PHI_RAD])
    a_leader_n = a_along_l * ln - a_norm_l * le
    a_leader_e = a_along_l * le + a_norm_l * ln
    psi_dot = heading_rate(rows, leader)
    psi_ddot = _lag_update(state, i, _first_sample(state, i, S.HEADING_ACCEL_INIT),
                           S.HEADING_ACCEL_PREV_RAD_S, S.HEADING_ACCEL_RAD_S2, psi_dot, dt_s)

    a_fwd = -psi_ddot * y - 2.0 * psi_dot * y_dot + psi_dot**2 * x
    a_right = -psi_ddot * x - 2.0 * psi_dot * x_dot - psi_dot**2 * y
    psi = rows[leader, AC.PSI_RAD]
    c, s = math.cos(psi), math.sin(psi)
    a_n = a_leader_n + a_fwd * c - a_right * s
    a_e = a_leader_e + a_fwd * s + a_right * c

    vn, ve = rows[i, AC.VN_MPS], rows[i, AC.VE_MPS]
    speed = math.hypot(vn, ve)
    if speed < 1.0:   # no ground track to be normal to
        return 0.0, 0.0
    cn, ce = vn / speed, ve / speed
    normal = -a_n * ce + a_e * cn
    bank = math.atan(normal / G_MPS2)
    bank_rate = _lag_update(state, i, _first_sample(state, i, S.BANK_RATE_INIT),
                            S.BANK_RATE_PREV_RAD, S.BANK_RATE_RAD_S, bank, dt_s)
    return bank, bank_rate


class StationError(NamedTuple):
    """What a station keeper flies on (:func:`station_controls`).

    ex, ey, ez: position minus station (behind, right, down), m, and ex_dot, ey_dot,
    ez_dot their rates, m/s; sink_mps: the station's descent rate (flight-path
    feed-forward), m/s; bank_ff, bank_ff_rate: :func:`turn_feedforward_about`, rad, rad/s.
    """

    ex: float
    ey: float
    ez: float
    ex_dot: float
    ey_dot: float
    ez_dot: float
    sink_mps: float
    bank_ff: float
    bank_ff_rate: float


@njit(cache=True)
def station_controls(rows: np.ndarray, i: int, pilot: Pilot, error: StationError, dt_s: float) -> None:
    """Controls of trailer ``i`` (into ``pilot.controls``) from its station error and the feed-forwards."""
    gains, trim, state, controls_out = pilot.gains, pilot.trim, pilot.state, pilot.controls
    ex, ey, ez, ex_dot, ey_dot, ez_dot, sink_mps, bank_ff, bank_ff_rate = error
    v = _max(rows[i, AC.VTAS_MPS], 1.0)
    gamma_ff = -math.asin(clip(sink_mps / v, -0.5, 0.5))
    theta_cmd = (trim[i, TR.THETA_RAD] + gamma_ff
                 + pid_update(gains, state, i, G.VERTICAL_KP, S.VERTICAL_I, ez, ez_dot, dt_s))
    phi_cmd = bank_ff - pid_update(gains, state, i, G.LATERAL_KP, S.LATERAL_I, ey, ey_dot, dt_s)
    aileron, elevator, rudder = attitude_loops(rows, i, gains, trim, state, phi_cmd,
                                               theta_cmd, dt_s, bank_ff_rate)

    throttle = (trim[i, TR.THROTTLE]
                + gains[i, G.THROTTLE_LOAD_FACTOR] * load_factor_excess(rows[i, AC.PHI_RAD])
                + pid_update(gains, state, i, G.LONGITUDINAL_KP, S.LONGITUDINAL_I,
                             ex, ex_dot, dt_s))
    controls_out[i, CTL.AILERON] = aileron
    controls_out[i, CTL.ELEVATOR] = elevator
    controls_out[i, CTL.RUDDER] = rudder
    controls_out[i, CTL.THROTTLE] = clip(throttle, gains[i, G.THROTTLE_MIN], gains[i, G.THROTTLE_MAX])


@njit(cache=True)
def trailer_step(rows: np.ndarray, i: int, leader: int, pilot: Pilot, dt_s: float) -> None:
    """Controls of trailer ``i`` holding ``pilot.commands[i]`` (CMD's trailer columns) behind ``leader``.

    Its position relative to ``leader`` and that position's rate are the rows' ``REL_*``
    and ``REL_*_RATE_MPS`` (:func:`fill_relative_rates`).
    """
    state, commands = pilot.state, pilot.commands
    x_dot, y_dot, z_dot = rows[i, AC.REL_X_RATE_MPS], rows[i, AC.REL_Y_RATE_MPS], rows[i, AC.REL_Z_RATE_MPS]
    ex = rows[i, AC.REL_X_M] - commands[i, CMD.X_M]
    ey = rows[i, AC.REL_Y_M] - commands[i, CMD.Y_M]
    ez = rows[i, AC.REL_Z_M] - commands[i, CMD.Z_M]
    ex_dot = x_dot - commands[i, CMD.X_RATE_MPS]
    ey_dot = y_dot - commands[i, CMD.Y_RATE_MPS]
    ez_dot = z_dot - commands[i, CMD.Z_RATE_MPS]
    # the feed-forward's filters and the PIDs keep separate state: the order is free
    sink_mps = rows[leader, AC.VD_MPS] + commands[i, CMD.Z_RATE_MPS]
    bank_ff, bank_ff_rate = turn_feedforward(rows, i, leader, state, commands, dt_s)
    station_controls(rows, i, pilot, StationError(ex, ey, ez, ex_dot, ey_dot, ez_dot, sink_mps, bank_ff,
                                                  bank_ff_rate), dt_s)


# ------------------------------------------------- string-stable references

@njit(cache=True)
def chain_station(i: int, leader_index: np.ndarray, role_code: np.ndarray, commands: np.ndarray
                  ) -> tuple[float, float, float, float, float, float]:
    """Station of trailer ``i`` relative to the root of its chain of leaders, and its rate.

    The sum of the commanded offsets (CMD.X_M .. Z_RATE_MPS) of ``i``, its
    leader, its leader's leader ... up to the formation leader: the rigid
    formation the script describes, taken in the root's heading frame (x
    behind, y right, z down), m and m/s.
    """
    x = y = z = x_dot = y_dot = z_dot = 0.0
    j = i
    for _ in range(role_code.shape[0]):     # chains are checked acyclic; bounded anyway
        if role_code[j] != RoleCode.TRAILER:
            break
        x += commands[j, CMD.X_M]
        y += commands[j, CMD.Y_M]
        z += commands[j, CMD.Z_M]
        x_dot += commands[j, CMD.X_RATE_MPS]
        y_dot += commands[j, CMD.Y_RATE_MPS]
        z_dot += commands[j, CMD.Z_RATE_MPS]
        j = leader_index[j]
    return x, y, z, x_dot, y_dot, z_dot


@njit(cache=True)
def relative_position_about(rows: np.ndarray, i: int, ref: int, R_ned_from_ecef_ref: np.ndarray,
                            R_vl_from_ecef: np.ndarray) -> tuple[float, float, float]:
    """Position of aircraft ``i`` relative to aircraft ``ref``, ``ref``'s heading frame, m.

    As the read stage's ``REL_*``: the difference is rotated into ``ref``'s local
    NED (``R_ned_from_ecef_ref`` (3, 3), at its latitude and longitude), exact on the
    ellipsoid.  The rows' ``N_M, E_M, D_M`` are in the run's VL frame,
    ``R_vl_from_ecef`` (3, 3) its rotation from ECEF; their difference is a plain ECEF
    difference rotated.
    """
    dn = rows[i, AC.N_M] - rows[ref, AC.N_M]
    de = rows[i, AC.E_M] - rows[ref, AC.E_M]
    dd = rows[i, AC.D_M] - rows[ref, AC.D_M]
    R = R_ned_from_ecef_ref
    d = np.empty(3)
    for r in range(3):
        acc = 0.0
        for c in range(3):
            # (R_ref R_vl^T) d_vl: ECEF from VL is the transpose
            m = R[r, 0] * R_vl_from_ecef[c, 0] + R[r, 1] * R_vl_from_ecef[c, 1] + R[r, 2] * R_vl_from_ecef[c, 2]
            acc += m * (dn if c == 0 else de if c == 1 else dd)
        d[r] = acc
    cps, sps = math.cos(rows[ref, AC.PSI_RAD]), math.sin(rows[ref, AC.PSI_RAD])
    return -(cps * d[0] + sps * d[1]), -sps * d[0] + cps * d[1], d[2]


@njit(cache=True)
def formation_trailer_step(rows: np.ndarray, i: int, leader: int, root: int, weight: float, pilot: Pilot,
                           dt_s: float) -> None:
    """Trailer ``i`` with leader-and-predecessor information (``REF`` modes LEADER and BLEND).

    The station error is a weighted sum of two errors::

        e = w (p_i - p_pred - d_i) + (1 - w) (p_i - p_root - D_i)

    the first in the predecessor's heading frame (``REL_*``, ``commands[i]``),
    the second in the formation leader's: ``D_i`` is the chain's summed
    commanded offset (:func:`chain_station`), ``p_i - p_root`` is
    :func:`relative_position_about`.  Rates alike.  The feed-forwards (flight
    path and rotating frame, :func:`turn_feedforward_about`) are taken about
    the root's station ``D_i``: they carry the formation leader's manoeuvre
    to every aircraft at once instead of relaying each predecessor's own
    corrections down the string.

    Why this is string stable (constant-spacing control with leader
    information: Swaroop, Hedrick, Chien & Ioannou, "A comparison of spacing
    and headway control laws for automatically controlled vehicles", Vehicle
    System Dynamics 23 (1994) 597-625; Rajamani, *Vehicle Dynamics and
    Control*, 2nd ed. 2012, Sec. 7.6): with the root unperturbed, a deviation
    delta_{k-1} of the predecessor from its formation station moves the
    follower's reference by w delta_{k-1}, so per axis

        delta_k(s) = w T(s) delta_{k-1}(s),

    T the closed station-keeping loop (reference to position).  Swaroop &
    Hedrick's condition (String stability of interconnected systems, IEEE
    TAC 41 (1996) 349-357) for errors not to grow down the string is
    ||w T||_inf <= 1.  Pure predecessor following (w = 1, feed-forward from
    the predecessor) has ||T||_inf > 1 here; w = 0 is pure virtual-leader
    following, string stable trivially, but deaf to the predecessor's actual
    position (the one that makes the wake).  The weight is a gain
    (``[trailer] predecessor_weight``); its choice is in the README.
    """
    state, commands = pilot.state, pilot.commands
    sx, sy, sz, sx_dot, sy_dot, sz_dot = chain_station(i, pilot.leader_index, pilot.role_code, commands)
    rx, ry, rz = relative_position_about(rows, i, root, pilot.R_ned_from_ecef[root], pilot.R_vl_from_ecef)
    rx_dot, ry_dot, rz_dot = relative_rate_about(rows, i, root, rx, ry)
    px_dot, py_dot, pz_dot = rows[i, AC.REL_X_RATE_MPS], rows[i, AC.REL_Y_RATE_MPS], rows[i, AC.REL_Z_RATE_MPS]
    w = weight
    u = 1.0 - weight
    ex = w * (rows[i, AC.REL_X_M] - commands[i, CMD.X_M]) + u * (rx - sx)
    ey = w * (rows[i, AC.REL_Y_M] - commands[i, CMD.Y_M]) + u * (ry - sy)
    ez = w * (rows[i, AC.REL_Z_M] - commands[i, CMD.Z_M]) + u * (rz - sz)
    ex_dot = w * (px_dot - commands[i, CMD.X_RATE_MPS]) + u * (rx_dot - sx_dot)
    ey_dot = w * (py_dot - commands[i, CMD.Y_RATE_MPS]) + u * (ry_dot - sy_dot)
    ez_dot = w * (pz_dot - commands[i, CMD.Z_RATE_MPS]) + u * (rz_dot - sz_dot)
    sink_mps = rows[root, AC.VD_MPS] + sz_dot
    bank_ff, bank_ff_rate = turn_feedforward_about(rows, i, root, state, sx, sy, sx_dot, sy_dot, dt_s)
    station_controls(rows, i, pilot, StationError(ex, ey, ez, ex_dot, ey_dot, ez_dot, sink_mps, bank_ff,
                                                  bank_ff_rate), dt_s)


# --------------------------------------------------------------- every one

@njit(cache=True)
def fill_relative_rates(rows: np.ndarray, leader_index: np.ndarray) -> None:
    """Every trailer's ``REL_*_RATE_MPS`` from its ``REL_*`` and the velocities (:func:`relative_rate_mps`).

    The step's read stage does this; call it on rows filled by other means.
    """
    for i in range(rows.shape[0]):
        L = leader_index[i]
        if L >= 0:
            x_dot, y_dot, z_dot = relative_rate_mps(rows, i, L)
            rows[i, AC.REL_X_RATE_MPS] = x_dot
            rows[i, AC.REL_Y_RATE_MPS] = y_dot
            rows[i, AC.REL_Z_RATE_MPS] = z_dot


@njit(cache=True)
def autopilot_step(rows: np.ndarray, pilot: Pilot, dt_s: float) -> None:
    """One step of every aircraft's autopilot, each trailer's station reference chosen by ``pilot.reference``.

    ``rows``: telemetry (n, len(AC)), read only, with the relative rates
    (:func:`fill_relative_rates`); ``pilot``: the :class:`~.pack.Pilot` (its state updated,
    its controls written); ``dt_s`` the step, s.  The aircraft are independent of each
    other's controls, so their order does not matter.  Per trailer ``reference`` (n,
    len(REF)) holds a :class:`ReferenceMode`, the root of its chain and the predecessor
    weight (:func:`~.pack.pack_reference`): PREDECESSOR trailers fly :func:`trailer_step`,
    LEADER and BLEND ones :func:`formation_trailer_step`.
    """
    role_code, reference, leader_index = pilot.role_code, pilot.reference, pilot.leader_index
    for i in range(rows.shape[0]):
        if role_code[i] == RoleCode.LEADER:
            leader_step(rows, i, pilot, dt_s)
        elif role_code[i] == RoleCode.TRAILER:
            mode = int(reference[i, REF.MODE])
            if mode == ReferenceMode.PREDECESSOR:
                trailer_step(rows, i, leader_index[i], pilot, dt_s)
            else:
                weight = 0.0 if mode == ReferenceMode.LEADER else reference[i, REF.PREDECESSOR_WEIGHT]
                formation_trailer_step(rows, i, leader_index[i], int(reference[i, REF.ROOT]), weight, pilot,
                                       dt_s)


@njit(cache=True)
def reset_aircraft(state: np.ndarray, i: int) -> None:
    """Clear aircraft ``i``'s integrators, filters and mode memory (a new run)."""
    for col in range(state.shape[1]):
        state[i, col] = 0.0
    state[i, S.MODE] = _MODE_NONE
    state[i, S.V_PREV_MPS] = math.nan


@njit(cache=True)
def reset_state(state: np.ndarray) -> None:
    """Clear every aircraft's controller state (see :func:`reset_aircraft`)."""
    for i in range(state.shape[0]):
        reset_aircraft(state, i)


__all__ = ["FILTER_TAU_S", "G_MPS2", "StationError", "attitude_loops", "autopilot_step", "chain_station", "clip",
           "fill_relative_rates", "formation_trailer_step", "heading_rate", "leader_step",
           "load_factor_excess", "pid_update", "relative_position_about", "relative_rate_about",
           "relative_rate_mps", "reset_aircraft", "reset_state", "station_controls", "trailer_step",
           "turn_feedforward", "turn_feedforward_about", "wrap_pi"]
