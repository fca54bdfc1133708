"""Identify a trimmed JSBSim model's responses from its own flight: roll, pitch, yaw, thrust, flight path.

Each experiment starts from a fresh trim (:class:`~.solo.SoloAircraft`), holds
every other control at its trimmed value, moves one control and fits a
linear model to the recorded response by least squares (the derivatives are
central differences of the recorded rates at 120 Hz):

* roll: aileron pulse +``ROLL_PULSE`` for 1 s; fit
  ``p' = L_p p + L_beta beta + L_r r + L_da da + c`` over 3 s;
* pitch: elevator doublet +-``PITCH_PULSE``, 1 s each; fit
  ``q' = M_q q + M_alpha da + M_de de + c`` and
  ``alpha' = Z_alpha da + Z_q q + Z_de de + c`` over 4 s (da: alpha - alpha_trim);
* yaw: rudder doublet +-``YAW_PULSE``; fit ``r' = N_r r + N_beta beta + N_p p + N_dr dr + c``;
* thrust: throttle step +``THROTTLE_STEP``; the total thrust's first-order
  response gives the spool time constant and the thrust per unit throttle
  (``K_T``: acceleration per unit throttle);
* flight path: trims at the flight-path angle +-1 deg give the throttle per
  radian of flight path (the feed-forward of a glide-slope capture).

Units: SI, per unit of normalised control (aileron, elevator, rudder -1..1,
throttle 0..1), JSBSim's signs (elevator > 0 nose down, rudder > 0 nose left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.telemetry import AC
from jsbsim_wake.tuning.solo import FlightCondition, SoloAircraft

G_MPS2 = 9.80665
ROLL_PULSE = 0.1
PITCH_PULSE = 0.05
YAW_PULSE = 0.05
THROTTLE_STEP = 0.1


@dataclass(frozen=True)
class RollModel:
    L_p_per_s: float          #: roll damping, 1/s (< 0)
    L_beta_per_s2: float      #: dihedral effect, rad/s^2 per rad
    L_da_rad_s2: float        #: roll acceleration per unit aileron, rad/s^2 (> 0 rolls right)


@dataclass(frozen=True)
class PitchModel:
    M_q_per_s: float          #: pitch damping, 1/s (< 0)
    M_alpha_per_s2: float     #: static stability, 1/s^2 (< 0 stable)
    M_de_rad_s2: float        #: pitch acceleration per unit elevator, rad/s^2 (< 0: elevator > 0 is nose down)
    Z_alpha_per_s: float      #: alpha' per alpha, 1/s (< 0); 1/|Z_alpha| is the flight-path lag T_theta2

    @property
    def flight_path_lag_s(self) -> float:
        return 1.0 / max(-self.Z_alpha_per_s, 1e-3)


@dataclass(frozen=True)
class YawModel:
    N_r_per_s: float
    N_beta_per_s2: float      #: weathercock stability, 1/s^2 (> 0 stable)
    N_dr_rad_s2: float        #: yaw acceleration per unit rudder, rad/s^2 (< 0: rudder > 0 yaws nose left)


@dataclass(frozen=True)
class ThrustModel:
    accel_per_throttle_mps2: float   #: K_T: steady dV/dt per unit throttle (thrust / mass), m/s^2
    spool_s: float                   #: first-order time constant of the thrust, s
    speed_damping_per_s: float       #: X_u = -2 D / (m V), 1/s (drag's growth with speed, level trim)
    throttle_per_flight_path: float  #: throttle per rad of flight path at constant airspeed


@dataclass(frozen=True)
class Identification:
    """Everything :mod:`.design` needs about one model in one flight condition."""

    condition: FlightCondition
    roll: RollModel
    pitch: PitchModel
    yaw: YawModel
    thrust: ThrustModel
    mass_kg: float
    trim_theta_rad: float
    trim_alpha_rad: float
    trim_throttle: float
    pitch_trim: float        #: JSBSim's pitch trim after the trim (-1..1; near +-1: little authority left)


def _fly(condition: FlightCondition, duration_s: float, controls) -> tuple[np.ndarray, np.ndarray, SoloAircraft]:
    """Fly ``controls(t, trim) -> (ail, ele, rud, thr)``; rows (n+1, len(AC)) and commands (n+1, 4)."""
    a = SoloAircraft(condition)
    n = int(round(duration_s / a.dt_s))
    rows = np.empty((n + 1, len(AC)))
    cmds = np.empty((n + 1, 4))
    rows[0] = a.row
    for k in range(n + 1):
        c = controls(k * a.dt_s, a.trim)
        cmds[k] = c
        if k == n:
            break
        a.apply(*c)
        rows[k + 1] = a.step()
    return rows, cmds, a


def _derivative(x: np.ndarray, dt_s: float) -> np.ndarray:
    return np.gradient(x, dt_s)


def _fit(y: np.ndarray, *columns: np.ndarray) -> np.ndarray:
    A = np.column_stack([*columns, np.ones_like(y)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return coef


def identify_roll(condition: FlightCondition) -> RollModel:
    def ctl(t, trim):
        da = ROLL_PULSE if t < 1.0 else 0.0
        return trim.aileron + da, trim.elevator, trim.rudder, trim.throttle
    rows, cmds, a = _fly(condition, 3.0, ctl)
    # the command at step k acts over the step from k to k+1
    p, beta, r = rows[:, AC.P_RAD_S], rows[:, AC.BETA_RAD], rows[:, AC.R_RAD_S]
    pdot = _derivative(p, a.dt_s)
    da = cmds[:, 0] - a.trim.aileron
    c = _fit(pdot[1:-1], p[1:-1], beta[1:-1], r[1:-1], da[:-2] * 0.5 + da[1:-1] * 0.5)
    return RollModel(L_p_per_s=float(c[0]), L_beta_per_s2=float(c[1]), L_da_rad_s2=float(c[3]))


def identify_pitch(condition: FlightCondition) -> PitchModel:
    def ctl(t, trim):
        de = PITCH_PULSE if t < 1.0 else (-PITCH_PULSE if t < 2.0 else 0.0)
        return trim.aileron, trim.elevator + de, trim.rudder, trim.throttle
    rows, cmds, a = _fly(condition, 4.0, ctl)
    q, alpha = rows[:, AC.Q_RAD_S], rows[:, AC.ALPHA_RAD] - a.trim.alpha_rad
    de = cmds[:, 1] - a.trim.elevator
    de_mid = de[:-2] * 0.5 + de[1:-1] * 0.5
    qdot = _derivative(q, a.dt_s)
    adot = _derivative(alpha, a.dt_s)
    cq = _fit(qdot[1:-1], q[1:-1], alpha[1:-1], de_mid)
    ca = _fit(adot[1:-1], alpha[1:-1], q[1:-1], de_mid)
    return PitchModel(M_q_per_s=float(cq[0]), M_alpha_per_s2=float(cq[1]), M_de_rad_s2=float(cq[2]),
                      Z_alpha_per_s=float(ca[0]))


def identify_yaw(condition: FlightCondition) -> YawModel:
    def ctl(t, trim):
        dr = YAW_PULSE if t < 1.0 else (-YAW_PULSE if t < 2.0 else 0.0)
        return trim.aileron, trim.elevator, trim.rudder + dr, trim.throttle
    rows, cmds, a = _fly(condition, 4.0, ctl)
    r, beta, p = rows[:, AC.R_RAD_S], rows[:, AC.BETA_RAD], rows[:, AC.P_RAD_S]
    dr = cmds[:, 2] - a.trim.rudder
    rdot = _derivative(r, a.dt_s)
    c = _fit(rdot[1:-1], r[1:-1], beta[1:-1], p[1:-1], dr[:-2] * 0.5 + dr[1:-1] * 0.5)
    return YawModel(N_r_per_s=float(c[0]), N_beta_per_s2=float(c[1]), N_dr_rad_s2=float(c[3]))


def _total_thrust_n(a: SoloAircraft) -> float:
    return sum(a.value(P.THRUST_LBF.at(i)) for i in range(a.n_engines))


def identify_thrust(condition: FlightCondition) -> ThrustModel:
    a = SoloAircraft(condition)
    mass = a.value(P.WEIGHT_LBF)
    trim = a.trim
    t0 = _total_thrust_n(a)
    step = min(THROTTLE_STEP, 1.0 - trim.throttle - 0.02) if trim.throttle < 0.9 else -THROTTLE_STEP
    n = int(round(20.0 / a.dt_s))
    thrust = np.empty(n)
    for k in range(n):
        a.apply(trim.aileron, trim.elevator, trim.rudder, trim.throttle + step)
        a.step()
        thrust[k] = _total_thrust_n(a)
    final = thrust[-1]
    dT = final - t0
    # time constant: when the thrust has made 63 % of its change
    reached = np.nonzero(np.abs(thrust - t0) >= 0.632 * abs(dT))[0]
    spool = float((reached[0] + 1) * a.dt_s) if reached.size else 20.0
    accel = dT / step / mass
    drag = t0   # level or steady flight: thrust balances drag plus weight's share along the path
    x_u = -2.0 * (drag - mass * G_MPS2 * math.sin(condition.flight_path_rad)) / (mass * condition.airspeed_mps)
    gamma = condition.flight_path_rad
    d = math.radians(1.0)
    up = SoloAircraft(replace(condition, flight_path_rad=gamma + d)).trim.throttle
    down = SoloAircraft(replace(condition, flight_path_rad=gamma - d)).trim.throttle
    return ThrustModel(accel_per_throttle_mps2=float(accel), spool_s=spool, speed_damping_per_s=float(x_u),
                       throttle_per_flight_path=float((up - down) / (2.0 * d)))


def identify(condition: FlightCondition) -> Identification:
    """Every experiment of the module docstring in ``condition``."""
    a = SoloAircraft(condition)
    pitch_trim = a.fdm[P.PITCH_TRIM_CMD.name] if a.fdm.get_property_manager().hasNode(P.PITCH_TRIM_CMD.name) else 0.0
    return Identification(
        condition=condition, roll=identify_roll(condition), pitch=identify_pitch(condition),
        yaw=identify_yaw(condition), thrust=identify_thrust(condition), mass_kg=a.value(P.WEIGHT_LBF),
        trim_theta_rad=a.trim.theta_rad, trim_alpha_rad=a.trim.alpha_rad, trim_throttle=a.trim.throttle,
        pitch_trim=float(pitch_trim))


__all__ = ["G_MPS2", "Identification", "PitchModel", "RollModel", "ThrustModel", "YawModel", "identify",
           "identify_pitch", "identify_roll", "identify_thrust", "identify_yaw"]
