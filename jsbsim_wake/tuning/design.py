"""PID gains from an identified model (:mod:`.identify`): loop shaping with time-scale separation.

Every loop is placed as a second-order system of chosen natural frequency
omega and damping zeta on the identified plant, inner loops first, each
outer loop several times slower than the one inside it (so the inner loop is
taken as its closed-loop lag):

roll (bank hold, aileron ``da = kp e + kd (p_cmd - p) + ki int e``), on
``p' = L_p p + L_da da``:  ``kp = omega_phi^2 / L_da``,
``kd = (2 zeta omega_phi + L_p) / L_da``; omega_phi is the target
:data:`ROLL_OMEGA` but no more than the aileron authority allows
(``kp * bank_limit <= ROLL_AUTHORITY``).

pitch (attitude hold, nose-up elevator u, on ``q' = M_q q + M_alpha alpha - M_de u``
with alpha ~ theta over the short period): ``omega^2 = kp M_u - M_alpha``,
``2 zeta omega = kd M_u - M_q`` (M_u = -M_de); omega_theta is :data:`PITCH_OMEGA`,
at least 1.2 times the short period's own.

heading (bank = kp e_psi - kd psi'), roll loop as a lag tau_phi = 2 zeta / omega_phi,
``psi' = (g/V) phi``: ``kp = 1 / (4 zeta_psi^2 tau_phi g/V)`` (zeta_psi = 0.9, kd = 0).

altitude and station height (pitch = trim + kp e_h - kd h' + ki int e_h), the
flight path lagging the pitch by T = 1/|Z_alpha|, ``h' = V gamma``:
``kp = omega_h^2 T / V``, ``kd = max(0, (2 zeta omega_h T - 1) / V)``.

speed (throttle = trim + kp e_V - kd V' + ki int e_V), ``V' = X_u dV + K_T dthrottle``
with the spool lag tau_T: omega_V = min(:data:`SPEED_OMEGA`, 0.4 / tau_T),
``kp = (2 zeta omega_V + X_u) / K_T``, ``ki = omega_V^2 / K_T``.

station keeping, lateral (bank = -(kp e_y + kd e_y')), ``y'' = g phi``:
``kp = omega_y^2 / g``, ``kd = 2 zeta omega_y / g``; longitudinal
(throttle, ``x'' = -K_T dthrottle``): ``kp = omega_x^2 / K_T``,
``kd = 2 zeta omega_x / K_T``.

path guidance (:mod:`jsbsim_wake.control.guidance`): cross track
``kp_y = omega_loc / (2 zeta)``, cross rate ``kp_v = 2 zeta omega_loc / g``;
height ``kp_h = omega_gs``, the climb-rate loop ``kp = 1 / V`` (halves the
flight-path lag); departure speed on pitch ``kp = omega_V' / g``.

The yaw damper and sideslip hold add damping and stiffness to the Dutch roll
identified from a rudder doublet (``zeta_dr`` = :data:`DUTCH_ROLL_ZETA`).

Integral terms are a fifth of the loop's frequency (``ki = kp omega / 5``)
with a bound on their share.  :func:`design` returns the whole gain file as
a :class:`~jsbsim_wake.control.gains.GainFile`; :mod:`.check` flies it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jsbsim_wake.control.gains import (AttitudeGains, GainFile, GuidanceGains, LeaderSection, PidGains,
                                       ThrottleLimits, TrailerSection)
from jsbsim_wake.tuning.identify import G_MPS2, Identification

ZETA = 0.8
ROLL_OMEGA = 1.2            #: rad/s, target of the bank loop
ROLL_AUTHORITY = 1.2        #: largest aileron the bank loop asks for a bank error as large as the bank limit
PITCH_OMEGA = 2.0           #: rad/s, target of the pitch-attitude loop
PITCH_AUTHORITY = 1.0       #: largest elevator the pitch loop asks for a pitch error as large as the pitch limit
YAW_GAIN_MAX = 3.0          #: largest yaw-damper and sideslip gains, rudder per rad/s and per rad
ALTITUDE_OMEGA = 0.3        #: rad/s
HEIGHT_ZETA = 1.2           #: damping of the height loops (the flight path's lag alone under-predicts the
                            #: phugoid's coupling: 0.8 overshoots 17-35 %, 1.2 5 % on the B747, measured)
SPEED_ZETA = 1.0
HEIGHT_OMEGA_MAX = 0.6      #: rad/s
SPEED_OMEGA = 0.25          #: rad/s
STATION_LATERAL_OMEGA = 0.3
STATION_LONGITUDINAL_OMEGA = 0.25
STATION_VERTICAL_OMEGA = 0.45
LOCALIZER_OMEGA = 0.15      #: rad/s, cross-track loop of the path guidance
GLIDE_SLOPE_OMEGA = 0.25    #: 1/s, height loop of the path guidance
CLIMB_SPEED_OMEGA = 0.15    #: rad/s, departure speed-on-pitch loop
DUTCH_ROLL_ZETA = 0.4
LATERAL_LAG_MIN_S = 1.0     #: s, least lag of the turn behind a bank command taken by the outer loops
HEADING_KP_MAX = 2.5        #: bank per heading error, rad/rad (the c172p at 111 kt asks 4.4 and limit-cycles)
INTEGRAL_FRACTION = 0.2     #: ki = kp omega * this


@dataclass(frozen=True)
class Limits:
    """The autopilots' authority in this configuration (written to the gain file)."""

    bank_limit_rad: float = math.radians(25.0)
    pitch_limit_rad: float = math.radians(8.0)
    throttle_min: float = 0.0
    throttle_max: float = 1.0


def _pid(kp: float, ki: float = 0.0, kd: float = 0.0, i_limit: float = math.inf,
         out_min: float = -math.inf, out_max: float = math.inf) -> PidGains:
    r = lambda x: float(f"{x:.4g}") if math.isfinite(x) else x        # noqa: E731  (4 digits in the file)
    return PidGains(kp=r(kp), ki=r(ki), kd=r(kd), i_limit=r(i_limit), out_min=r(out_min), out_max=r(out_max))


def roll_gains(ident: Identification, limits: Limits) -> tuple[PidGains, float]:
    """(bank loop, its closed-loop lag tau_phi in s)."""
    L_da = max(ident.roll.L_da_rad_s2, 1e-3)
    L_p = ident.roll.L_p_per_s
    # a roll damping beyond 2 zeta omega would leave kd < 0: place the poles faster instead (else the
    # slow pole of the over-damped loop lags the heading loop: 36 % overshoot on the c172p, measured)
    omega = max(ROLL_OMEGA, -L_p / (2.0 * ZETA))
    omega = min(omega, math.sqrt(ROLL_AUTHORITY * L_da / limits.bank_limit_rad))
    kp = omega * omega / L_da
    kd = max(0.0, (2.0 * ZETA * omega + L_p) / L_da)
    ki = INTEGRAL_FRACTION * kp * omega
    return _pid(kp, ki, kd, i_limit=0.1), 2.0 * ZETA / omega


def pitch_gains(ident: Identification, limits: Limits) -> tuple[PidGains, float]:
    """(pitch-attitude loop, its closed-loop lag 2 zeta / omega_theta in s)."""
    M_u = max(-ident.pitch.M_de_rad_s2, 1e-3)
    M_a = ident.pitch.M_alpha_per_s2
    M_q = ident.pitch.M_q_per_s
    omega = max(PITCH_OMEGA, 1.2 * math.sqrt(max(-M_a, 0.0)), -M_q / (2.0 * ZETA))
    # no more than the elevator's authority: kp * pitch_limit <= PITCH_AUTHORITY
    omega = min(omega, math.sqrt(max(PITCH_AUTHORITY * M_u / limits.pitch_limit_rad - M_a, 1e-6)))
    kp = max(0.0, (omega * omega + M_a) / M_u)
    kd = max(0.0, (2.0 * ZETA * omega + M_q) / M_u)
    return _pid(kp, INTEGRAL_FRACTION * kp * omega * 0.5, kd, i_limit=0.3), 2.0 * ZETA / omega


def vertical_lag_s(ident: Identification, tau_theta_s: float) -> float:
    """The lag of the climb rate behind a pitch command, s: the pitch loop's plus the flight path's."""
    return ident.pitch.flight_path_lag_s + tau_theta_s


def height_gains(ident: Identification, omega: float, out_rad: float, tau_theta_s: float) -> PidGains:
    T = ident.pitch.flight_path_lag_s
    V = ident.condition.airspeed_mps
    # a quick flight path (small T, a light aircraft) allows a quicker height loop, a slow pitch loop
    # (the MD11's weak elevator: omega_theta 0.8 rad/s) needs a slower one
    omega = min(HEIGHT_OMEGA_MAX, max(omega, 0.5 / T), 0.8 / vertical_lag_s(ident, tau_theta_s))
    kp = omega * omega * T / V
    kd = max(0.0, (2.0 * HEIGHT_ZETA * omega * T - 1.0) / V)
    # a small integral (it trims a slow pitch bias, the fuel burn's): a larger one winds up over a climb
    # and overshoots (ki = 0.1 kp omega, bound 0.05 rad: 33 % on a 60 m step of the B747)
    return _pid(kp, 0.05 * kp * omega, kd, i_limit=0.02, out_min=-out_rad, out_max=out_rad)


def speed_gains(ident: Identification, limits: Limits) -> tuple[PidGains, float]:
    K = max(ident.thrust.accel_per_throttle_mps2, 1e-3)
    omega = min(SPEED_OMEGA, 0.4 / max(ident.thrust.spool_s, 1e-3))
    kp = max(0.0, (2.0 * SPEED_ZETA * omega + ident.thrust.speed_damping_per_s) / K)
    ki = omega * omega / K
    return _pid(kp, ki, 0.0, i_limit=0.5 * (limits.throttle_max - limits.throttle_min)), omega


def lateral_lag_s(ident: Identification, tau_phi_s: float) -> float:
    """The lag of the turn behind a bank command, s: the bank loop's, the Dutch roll's (the turn is
    coordinated only once the sideslip has settled), at least :data:`LATERAL_LAG_MIN_S`."""
    omega_dr = math.sqrt(max(ident.yaw.N_beta_per_s2, 1e-3))
    return max(tau_phi_s, 2.0 / omega_dr, LATERAL_LAG_MIN_S)


def heading_gains(ident: Identification, tau_lat_s: float, limits: Limits) -> PidGains:
    a = G_MPS2 / ident.condition.airspeed_mps
    kp = min(HEADING_KP_MAX, 1.0 / (4.0 * 0.9 * 0.9 * tau_lat_s * a))
    return _pid(kp, 0.0, 0.0, out_min=-limits.bank_limit_rad, out_max=limits.bank_limit_rad)


def yaw_gains(ident: Identification) -> tuple[float, float, float]:
    """(yaw_rate_k, sideslip_k, sideslip_ki)."""
    N_dr = ident.yaw.N_dr_rad_s2
    if not N_dr < -1e-4:                     # no usable rudder power measured
        return 0.0, 0.0, 0.0
    omega_dr = math.sqrt(max(ident.yaw.N_beta_per_s2, 1e-3))
    damping_needed = 2.0 * DUTCH_ROLL_ZETA * omega_dr + ident.yaw.N_r_per_s   # N_r < 0 helps
    yaw_rate_k = min(YAW_GAIN_MAX, max(0.0, damping_needed / -N_dr))
    sideslip_k = min(YAW_GAIN_MAX, 0.5 * ident.yaw.N_beta_per_s2 / -N_dr)
    return yaw_rate_k, sideslip_k, 0.5 * sideslip_k


def design(ident: Identification, limits: Limits = Limits(), description: str = "",
           load_factor_elevator: float = 0.0, throttle_load_factor: float = 0.0) -> GainFile:
    """The gain file for the identified model (module docstring).  The load-factor feed-forwards are
    measured in flight by :func:`.check.measure_turn_feedforwards` and passed in."""
    V = ident.condition.airspeed_mps
    roll, tau_phi = roll_gains(ident, limits)
    pitch, tau_theta = pitch_gains(ident, limits)
    speed, omega_v = speed_gains(ident, limits)
    yaw_rate_k, sideslip_k, sideslip_ki = yaw_gains(ident)
    attitude = AttitudeGains(roll=roll, pitch=pitch, bank_limit_rad=limits.bank_limit_rad,
                             pitch_limit_rad=limits.pitch_limit_rad, yaw_rate_k=round(yaw_rate_k, 3),
                             sideslip_k=round(sideslip_k, 3), sideslip_ki=round(sideslip_ki, 3),
                             sideslip_i_limit=0.3, load_factor_elevator=round(load_factor_elevator, 3))
    out_rad = 0.8 * limits.pitch_limit_rad
    tau_lat = lateral_lag_s(ident, tau_phi)
    leader = LeaderSection(speed=speed, altitude=height_gains(ident, ALTITUDE_OMEGA, out_rad, tau_theta),
                           heading=heading_gains(ident, tau_lat, limits))
    K = max(ident.thrust.accel_per_throttle_mps2, 1e-3)
    w_x = min(STATION_LONGITUDINAL_OMEGA, omega_v * 1.2)
    w_y = min(STATION_LATERAL_OMEGA, 0.5 / tau_lat)
    trailer = TrailerSection(
        vertical=height_gains(ident, STATION_VERTICAL_OMEGA, out_rad, tau_theta),
        lateral=_pid(w_y * w_y / G_MPS2, 0.1 * w_y ** 3 / G_MPS2, 2.0 * ZETA * w_y / G_MPS2, i_limit=0.1,
                     out_min=-limits.bank_limit_rad, out_max=limits.bank_limit_rad),
        longitudinal=_pid(w_x * w_x / K, 0.1 * w_x ** 3 / K, 2.0 * ZETA * w_x / K, i_limit=0.3))
    w_loc = min(LOCALIZER_OMEGA, 0.25 / tau_lat)
    climb_rate_limit = 0.06 * V           # about 3.4 deg of flight path
    # the integrals sit in the inner (rate) loops: they trim out a steady bank or pitch bias without
    # winding up over a capture's large position errors
    k_v = 2.0 * ZETA * w_loc / G_MPS2
    guidance = GuidanceGains(
        cross_track=_pid(w_loc / (2.0 * ZETA)),
        cross_rate=_pid(k_v, INTEGRAL_FRACTION * k_v * w_loc, i_limit=math.radians(3.0)),
        height=_pid(min(GLIDE_SLOPE_OMEGA, 0.8 / vertical_lag_s(ident, tau_theta)),
                    out_min=-climb_rate_limit, out_max=climb_rate_limit),
        climb_rate=_pid(1.0 / V, 0.2 / V, i_limit=0.05, out_min=-out_rad, out_max=out_rad),
        climb_speed=_pid(CLIMB_SPEED_OMEGA / G_MPS2, INTEGRAL_FRACTION * CLIMB_SPEED_OMEGA ** 2 / G_MPS2,
                         i_limit=0.05, out_min=-out_rad, out_max=out_rad),
        intercept_angle_rad=round(math.radians(30.0), 4),
        throttle_per_flight_path=round(ident.thrust.throttle_per_flight_path, 3))
    return GainFile(attitude=attitude, leader=leader, trailer=trailer,
                    throttle=ThrottleLimits(limits.throttle_min, limits.throttle_max,
                                            round(throttle_load_factor, 3)),
                    description=description, guidance=guidance)


__all__ = ["Limits", "design", "heading_gains", "height_gains", "pitch_gains", "roll_gains", "speed_gains",
           "yaw_gains"]
