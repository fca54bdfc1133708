"""Fly a model's gains in closed loop and measure how its loops hold (compiled autopilots, real JSBSim).

Leader loops (:func:`leader_response`): from the trim, a step in one of the
commanded heading, altitude or airspeed; the response's peak deviation,
overshoot, time to settle in a band, and the largest bank, pitch change and
throttle flown.  Path guidance (:func:`path_response`): the aircraft
starts off its path (right of and above it) and captures it; the tracking
errors after the capture, the airspeed error and the limits flown.  The
load-factor feed-forwards (:func:`measure_turn_feedforwards`) come from a
steady banked turn flown with the loops: the elevator and throttle the
integrators settle at, per unit of load factor above one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.control.gains import AircraftGains
from jsbsim_wake.control.guidance_layout import DEV, GuidanceMode
from jsbsim_wake.control.guidance import guidance_step
from jsbsim_wake.control.guidance_pack import GuidedPath, build_guidance
from jsbsim_wake.control.kernel import autopilot_step, wrap_pi
from jsbsim_wake.control.layout import CTL
from jsbsim_wake.control.pack import build_pilot, pack_leader_command
from jsbsim_wake.control.signals import LeaderCommand
from jsbsim_wake.telemetry import AC
from jsbsim_wake.tuning.solo import FlightCondition, SoloAircraft


class LeaderFlight:
    """A solo aircraft flown by the leader autopilot (its gains' leader section)."""

    def __init__(self, condition: FlightCondition, gains: AircraftGains) -> None:
        self.aircraft = SoloAircraft(condition)
        self.pilot = build_pilot([gains.leader], [self.aircraft.trim], [-1])
        self.rows = self.aircraft.row[None, :]
        self.t_s = 0.0

    def fly(self, command: LeaderCommand, duration_s: float) -> np.ndarray:
        """Fly ``command`` for ``duration_s``; the rows, (n, len(AC)), and the controls, (n, len(CTL))."""
        a, pilot = self.aircraft, self.pilot
        pack_leader_command(command, pilot.commands[0])
        n = int(round(duration_s / a.dt_s))
        out = np.empty((n, len(AC)))
        c = pilot.controls
        for k in range(n):
            self.rows[0] = a.row
            autopilot_step(self.rows, pilot, a.dt_s)
            a.apply(c[0, CTL.AILERON], c[0, CTL.ELEVATOR], c[0, CTL.RUDDER], c[0, CTL.THROTTLE])
            out[k] = a.step()
        self.t_s += duration_s
        return out


@dataclass(frozen=True)
class StepResponse:
    """One commanded step: the response of the loop's variable (SI) and what was flown."""

    loop: str
    step: float                 #: commanded change (rad, m or m/s)
    overshoot: float            #: beyond the command, fraction of the step
    settle_s: float             #: time until it stays within ``band`` of the command (inf: never)
    band: float
    final_error: float          #: mean error over the last 10 s
    max_bank_rad: float
    max_pitch_change_rad: float  #: largest |theta - theta_trim|
    throttle_range: tuple[float, float]
    diverged: bool

    def line(self) -> str:
        return (f"{self.loop:8s} step {self.step:+8.3f}: overshoot {100 * self.overshoot:5.1f} %, settles "
                f"within {self.band:g} in {self.settle_s:5.1f} s, final error {self.final_error:+.3f}, "
                f"bank <= {math.degrees(self.max_bank_rad):4.1f} deg, pitch change <= "
                f"{math.degrees(self.max_pitch_change_rad):4.1f} deg, throttle {self.throttle_range[0]:.2f}"
                f"..{self.throttle_range[1]:.2f}{', DIVERGED' if self.diverged else ''}")


_BANDS = {"heading": math.radians(2.0), "altitude": 5.0, "speed": 1.0}


def leader_response(condition: FlightCondition, gains: AircraftGains, loop: str, step: float,
                    duration_s: float = 90.0) -> StepResponse:
    """Step ``loop`` (heading rad, altitude m, speed m/s) by ``step`` from the trim and measure it."""
    f = LeaderFlight(condition, gains)
    trim = f.aircraft.trim
    psi0 = f.aircraft.row[AC.PSI_RAD]
    h0 = f.aircraft.row[AC.ALT_M]
    cmd = LeaderCommand(airspeed_mps=trim.airspeed_mps + (step if loop == "speed" else 0.0),
                        altitude_m=h0 + (step if loop == "altitude" else 0.0),
                        heading_rad=psi0 + (step if loop == "heading" else 0.0))
    rows = f.fly(cmd, duration_s)
    t = np.arange(1, len(rows) + 1) * f.aircraft.dt_s
    if loop == "heading":
        y = np.array([wrap_pi(x - psi0) for x in rows[:, AC.PSI_RAD]])
    elif loop == "altitude":
        y = rows[:, AC.ALT_M] - h0
    else:
        y = rows[:, AC.VTAS_MPS] - trim.airspeed_mps
    return _response(loop, step, t, y, rows, trim)


def _response(loop: str, step: float, t: np.ndarray, y: np.ndarray, rows: np.ndarray, trim,
              band: float | None = None) -> StepResponse:
    band = _BANDS[loop] if band is None else band
    err = y - step
    outside = np.nonzero(np.abs(err) > band)[0]
    settle = 0.0 if outside.size == 0 else (math.inf if outside[-1] == len(t) - 1 else float(t[outside[-1]]))
    overshoot = max(0.0, float(np.max(np.sign(step) * err)) / abs(step)) if step else 0.0
    last = t >= t[-1] - 10.0
    finite = np.all(np.isfinite(rows[:, AC.N_M:AC.R_RAD_S + 1]))
    return StepResponse(
        loop=loop, step=step, overshoot=overshoot, settle_s=settle, band=band,
        final_error=float(np.mean(err[last])), max_bank_rad=float(np.max(np.abs(rows[:, AC.PHI_RAD]))),
        max_pitch_change_rad=float(np.max(np.abs(rows[:, AC.THETA_RAD] - trim.theta_rad))),
        throttle_range=(float(np.min(rows[:, AC.THROTTLE_CMD])), float(np.max(rows[:, AC.THROTTLE_CMD]))),
        diverged=not finite or settle == math.inf)


def measure_turn_feedforwards(condition: FlightCondition, gains: AircraftGains,
                              bank_rad: float = math.radians(25.0), duration_s: float = 60.0) -> tuple[float, float]:
    """(elevator nose-up per unit load factor above 1, throttle per unit load factor above 1) in a steady
    level turn at ``bank_rad``, flown with the loops (heading replaced by a bank hold)."""
    f = LeaderFlight(condition, gains)
    trim = f.aircraft.trim
    cmd = LeaderCommand(airspeed_mps=trim.airspeed_mps, altitude_m=f.aircraft.row[AC.ALT_M], bank_rad=bank_rad)
    rows = f.fly(cmd, duration_s)
    last = slice(-int(20.0 / f.aircraft.dt_s), None)
    n_excess = 1.0 / math.cos(np.mean(rows[last, AC.PHI_RAD])) - 1.0
    elevator = float(np.mean(rows[last, AC.ELEVATOR_CMD]) - trim.elevator)
    throttle = float(np.mean(rows[last, AC.THROTTLE_CMD]) - trim.throttle)
    return -elevator / n_excess, throttle / n_excess


class GuidedFlight:
    """A solo aircraft on a straight path flown by the path guidance.

    The path is the one the aircraft was trimmed on (through its start, along
    its heading at the trim's flight-path angle), moved ``offset_m`` = (left,
    down) of the aircraft: the aircraft starts that far right of and above it.
    """

    def __init__(self, condition: FlightCondition, gains: AircraftGains, mode: GuidanceMode,
                 offset_m: tuple[float, float] = (0.0, 0.0), ahead_m: float = 20000.0) -> None:
        if gains.guidance is None:
            raise ValueError(f"gains {gains.name!r}: no [guidance] section")
        a = self.aircraft = SoloAircraft(condition)
        course = condition.heading_rad
        c, s = math.cos(course), math.sin(course)
        gamma = condition.flight_path_rad
        right, down = offset_m
        # reference point ahead on the path: the aircraft is at along = -ahead, cross = +right, above by down
        ref_n = ahead_m * c + right * s
        ref_e = ahead_m * s - right * c
        ref_h = a.row[AC.ALT_M] + ahead_m * math.tan(gamma) - down
        path = GuidedPath(mode=mode, ref_n_m=ref_n, ref_e_m=ref_e, ref_h_m=ref_h, course_rad=course,
                          flight_path_rad=gamma, airspeed_mps=a.trim.airspeed_mps,
                          throttle=a.trim.throttle if mode == GuidanceMode.CLIMB else math.nan)
        self.pilot = build_pilot([gains.leader], [a.trim], [-1],
                                 guidance=build_guidance([path], [gains.guidance]))
        self.rows = a.row[None, :]

    def fly(self, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(rows (n, len(AC)), deviations (n, len(DEV))) over ``duration_s``."""
        a, pilot = self.aircraft, self.pilot
        g = pilot.guidance
        n = int(round(duration_s / a.dt_s))
        rows = np.empty((n, len(AC)))
        dev = np.empty((n, len(DEV)))
        c = pilot.controls
        for k in range(n):
            self.rows[0] = a.row
            guidance_step(self.rows, pilot, a.dt_s)
            a.apply(c[0, CTL.AILERON], c[0, CTL.ELEVATOR], c[0, CTL.RUDDER], c[0, CTL.THROTTLE])
            rows[k] = a.step()
            d = g.deviation(rows[k:k + 1], 0)
            dev[k] = [d[m.name.lower()] for m in DEV]
        return rows, dev


@dataclass(frozen=True)
class PathResponse:
    """A capture and track of a path."""

    mode: str
    offset_m: tuple[float, float]
    capture_s: float               #: when both deviations first came within the tolerances (inf: never)
    max_cross_after_m: float       #: largest |cross-track| after the capture
    max_height_after_m: float      #: largest |height error| after the capture (CLIMB: not held, for the record)
    rms_cross_after_m: float
    rms_height_after_m: float
    max_speed_error_after_mps: float
    max_bank_rad: float
    max_pitch_change_rad: float
    throttle_range: tuple[float, float]
    flight_path_after_rad: float   #: mean flight-path angle after the capture (departure: the climb)

    def line(self) -> str:
        return (f"{self.mode:6s} from {self.offset_m[0]:+.0f} m right, {self.offset_m[1]:+.0f} m up: captured "
                f"in {self.capture_s:5.1f} s; then |cross| <= {self.max_cross_after_m:.2f} m (rms "
                f"{self.rms_cross_after_m:.2f}), |height| <= {self.max_height_after_m:.2f} m (rms "
                f"{self.rms_height_after_m:.2f}), |dV| <= {self.max_speed_error_after_mps:.2f} m/s; bank <= "
                f"{math.degrees(self.max_bank_rad):.1f} deg, pitch change <= "
                f"{math.degrees(self.max_pitch_change_rad):.1f} deg, throttle {self.throttle_range[0]:.2f}.."
                f"{self.throttle_range[1]:.2f}, flight path {math.degrees(self.flight_path_after_rad):+.2f} deg")


def path_response(condition: FlightCondition, gains: AircraftGains, mode: GuidanceMode,
                  offset_m: tuple[float, float] = (150.0, 30.0), duration_s: float = 100.0,
                  cross_tol_m: float = 5.0, height_tol_m: float = 3.0) -> PathResponse:
    """Capture from ``offset_m`` (right, up) and track for ``duration_s``."""
    f = GuidedFlight(condition, gains, mode, offset_m)
    rows, dev = f.fly(duration_s)
    t = np.arange(1, len(rows) + 1) * f.aircraft.dt_s
    # captured: the first time both deviations are within the tolerances (the height not tracked in CLIMB)
    height_ok = (np.ones(len(t), bool) if mode == GuidanceMode.CLIMB
                 else np.abs(dev[:, DEV.HEIGHT_M]) <= height_tol_m)
    ok = np.nonzero((np.abs(dev[:, DEV.CROSS_M]) <= cross_tol_m) & height_ok)[0]
    k0 = int(ok[0]) if ok.size else len(t) - 1
    after = slice(k0, None)
    vg = np.hypot(rows[:, AC.VN_MPS], rows[:, AC.VE_MPS])
    gamma = np.arctan2(-rows[:, AC.VD_MPS], vg)
    trim = f.aircraft.trim
    return PathResponse(
        mode=mode.name.lower(), offset_m=offset_m, capture_s=float(t[k0]) if ok.size else math.inf,
        max_cross_after_m=float(np.max(np.abs(dev[after, DEV.CROSS_M]))),
        max_height_after_m=float(np.max(np.abs(dev[after, DEV.HEIGHT_M]))),
        rms_cross_after_m=float(np.sqrt(np.mean(dev[after, DEV.CROSS_M] ** 2))),
        rms_height_after_m=float(np.sqrt(np.mean(dev[after, DEV.HEIGHT_M] ** 2))),
        max_speed_error_after_mps=float(np.max(np.abs(rows[after, AC.VTAS_MPS] - trim.airspeed_mps))),
        max_bank_rad=float(np.max(np.abs(rows[:, AC.PHI_RAD]))),
        max_pitch_change_rad=float(np.max(np.abs(rows[:, AC.THETA_RAD] - trim.theta_rad))),
        throttle_range=(float(np.min(rows[:, AC.THROTTLE_CMD])), float(np.max(rows[:, AC.THROTTLE_CMD]))),
        flight_path_after_rad=float(np.mean(gamma[after])))


__all__ = ["GuidedFlight", "LeaderFlight", "PathResponse", "StepResponse", "leader_response",
           "measure_turn_feedforwards", "path_response"]
