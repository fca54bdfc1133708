"""Where the guided aircraft of a scenario start, what they trim for and the paths they fly (set-up, Python).

From the scenario's ``[runway]`` and each guided aircraft's procedure keys
(:mod:`jsbsim_wake.procedure`), :meth:`Procedures.build` gives every guided
aircraft its start (:class:`GuidedStart`): the position, the trim target (a
ground track and flight-path angle at its airspeed, crabbed into the wind)
and the path the guidance flies (:class:`~jsbsim_wake.control.guidance_pack.GuidedPath`).

Frames: horizontal positions and courses are taken in the run's VL frame
(NED at the origin), as the telemetry's ``N_M``, ``E_M`` that the guidance
reads; heights are WGS-84 geodetic heights (``AC.ALT_M``).  A position is
solved so that both hold exactly (:meth:`_Frame.ned_at`), and the runway's
true heading is carried into the VL frame (and an aircraft's trim track into
its own local north) through ECEF, so that meridian convergence (0.07 deg
over 11 km east-west at 36 deg N, 14 m of cross-track at 11 km) does not
turn into a localizer offset.

Placement:

* approach: ``distance_m`` before the threshold on the glide path through
  the aiming point; a trailer's ``separation_m`` (or ``separation_s`` times
  its ground speed along the path) further out than its leader;
* departure: ``distance_m`` past the threshold on the climb path from the
  lift-off point (35 ft up, ``liftoff_m`` past the threshold) at the
  aircraft's ``climb_rad``; a trailer's separation nearer the runway;
* track: on a level line crossing the leader's initial ground track at the
  angle asked, ``below_m`` under it, reached ``time_to_cross_s`` after the
  start, ``wake_age_s`` after the leader passed there.

``path_offset_m`` moves the start off the path (right, up) with the same
velocity: the guidance has to capture the path.  ``path_shift_m`` moves the
path itself (right, up): a parallel path, which the aircraft starts on.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from jsbsim_wake.control.gains import AircraftGains, available, load_gains
from jsbsim_wake.control.guidance_layout import GuidanceMode
from jsbsim_wake.control.guidance_pack import GuidedPath
from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.trim import TrimTarget
from jsbsim_wake.jsbsim_io.wind import level_velocities_ned, path_velocities_ned
from jsbsim_wake.physics.geodesy import R_ned_from_ecef, ecef_from_geodetic, geodetic_from_ecef
from jsbsim_wake.procedure import SCREEN_HEIGHT_M, Autopilot, Runway
from jsbsim_wake.scenario import AircraftConfig, OffsetUnit, Role, Scenario

#: Lowest start of a departure above the runway, m.
MIN_DEPARTURE_HEIGHT_M = 30.0
#: Lowest start of an approach above its decision height, m.
MIN_APPROACH_MARGIN_M = 30.0


@dataclass(frozen=True)
class GuidedStart:
    """One guided aircraft's start."""

    position_ned_m: tuple[float, float, float]   #: VL frame, m
    height_m: float                              #: geodetic, m
    target: TrimTarget                           #: what it is trimmed for
    path: GuidedPath                             #: what the guidance flies
    ground_speed_mps: float                      #: along its path, horizontal, m/s


class _Frame:
    """The run's VL frame: NED axes at the origin."""

    def __init__(self, lat_rad: float, lon_rad: float, alt_m: float) -> None:
        self.ecef0 = ecef_from_geodetic(lat_rad, lon_rad, alt_m)
        self.R0 = R_ned_from_ecef(lat_rad, lon_rad)

    def ned_of_geodetic(self, lat_rad: float, lon_rad: float, h_m: float) -> np.ndarray:
        return self.R0 @ (ecef_from_geodetic(lat_rad, lon_rad, h_m) - self.ecef0)

    def geodetic_of_ned(self, ned: np.ndarray) -> tuple[float, float, float]:
        return geodetic_from_ecef(self.ecef0 + self.R0.T @ np.asarray(ned, float))

    def ned_at(self, north_m: float, east_m: float, height_m: float) -> np.ndarray:
        """The VL point with these north and east whose geodetic height is ``height_m``."""
        ned = np.array([north_m, east_m, -height_m])
        for _ in range(8):
            error = self.geodetic_of_ned(ned)[2] - height_m
            if abs(error) < 1e-6:
                break
            ned[2] += error            # dh/dD = -1 to parts in 1e4 within 100 km
        return ned

    def course_in_vl(self, lat_rad: float, lon_rad: float, heading_rad: float) -> float:
        """A true heading at (lat, lon) as a direction in the VL frame, rad."""
        u_local = np.array([math.cos(heading_rad), math.sin(heading_rad), 0.0])
        u_vl = self.R0 @ (R_ned_from_ecef(lat_rad, lon_rad).T @ u_local)
        return math.atan2(u_vl[1], u_vl[0])

    def course_at(self, ned: np.ndarray, course_vl_rad: float) -> float:
        """A VL-frame direction as a true heading at the VL point ``ned``, rad in [0, 2 pi)."""
        lat, lon, _ = self.geodetic_of_ned(ned)
        u_vl = np.array([math.cos(course_vl_rad), math.sin(course_vl_rad), 0.0])
        u_local = R_ned_from_ecef(lat, lon) @ (self.R0.T @ u_vl)
        return math.atan2(u_local[1], u_local[0]) % (2.0 * math.pi)


class Procedures:
    """The starts of every guided aircraft of a scenario, by name (empty when none is guided)."""

    def __init__(self, starts: Mapping[str, GuidedStart]) -> None:
        self.starts = dict(starts)

    def __contains__(self, name: str) -> bool:
        return name in self.starts

    @classmethod
    def build(cls, scenario: Scenario, leader_altitude_m: float,
              wind_ned_mps: Sequence[float] = (0.0, 0.0, 0.0)) -> Procedures:
        """Starts of the guided aircraft; ``leader_altitude_m``: a formation leader's start altitude.

        InputError naming the aircraft for a start below the decision height or on the runway,
        or a wind that cannot be flown along the path.
        """
        guided = [a for a in scenario.aircraft if a.guided]
        if not guided:
            return cls({})
        frame = _Frame(scenario.origin_lat_rad, scenario.origin_lon_rad, scenario.origin_alt_m)
        by_name = {a.name: a for a in scenario.aircraft}
        index = {a.name: i for i, a in enumerate(scenario.aircraft)}
        wind = [float(w) for w in wind_ned_mps]
        starts: dict[str, GuidedStart] = {}

        def start_of(a: AircraftConfig) -> GuidedStart:
            if a.name not in starts:
                where = f"aircraft[{index[a.name]}]"
                if a.procedure.autopilot is Autopilot.TRACK:
                    starts[a.name] = _crossing_start(frame, a, by_name[a.leader], start_of, leader_altitude_m,
                                                     wind, by_name, where)
                else:
                    starts[a.name] = _runway_start(frame, scenario.runway, a, by_name, start_of, wind, where)
            return starts[a.name]

        for a in guided:
            start_of(a)
        return cls(starts)

    def with_stations(self, aircraft: Sequence[AircraftConfig], positions: Mapping[str, np.ndarray],
                      heading_rad: float) -> tuple[AircraftConfig, ...]:
        """``aircraft`` with every guided trailer's ``start`` set to its offset from its leader at the
        start (leader heading frame at ``heading_rad``: x behind, y right, z down, m), as the script
        tables and the telemetry's commanded station expect of a trailer; the guidance ignores it."""
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        out = []
        for a in aircraft:
            if a.guided and a.role is Role.TRAILER:
                d = np.asarray(positions[a.name], float) - np.asarray(positions[a.leader], float)
                a = replace(a, start=(-(c * d[0] + s * d[1]), -s * d[0] + c * d[1], float(d[2])),
                            unit=OffsetUnit.METRE)
            out.append(a)
        return tuple(out)


def _airspeed(a: AircraftConfig, by_name: Mapping[str, AircraftConfig]) -> float:
    cur = a
    while cur.airspeed_mps is None:          # a trailer's default: its leader's
        cur = by_name[cur.leader]            # type: ignore[index]
    return float(cur.airspeed_mps)


def _ground_speed(airspeed_mps: float, course_rad: float, flight_path_rad: float, wind: Sequence[float],
                  where: str) -> float:
    try:
        _, v_ground, _ = path_velocities_ned(airspeed_mps, course_rad, flight_path_rad, wind)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    return math.hypot(v_ground[0], v_ground[1])


def _runway_start(frame: _Frame, runway: Runway | None, a: AircraftConfig, by_name, start_of, wind,
                  where: str) -> GuidedStart:
    assert runway is not None                # scenario parsing requires it
    p = a.procedure
    thr = frame.ned_of_geodetic(runway.threshold_lat_rad, runway.threshold_lon_rad, runway.elevation_m)
    course = frame.course_in_vl(runway.threshold_lat_rad, runway.threshold_lon_rad, runway.heading_rad)
    u = np.array([math.cos(course), math.sin(course)])
    right = np.array([-u[1], u[0]])
    v = _airspeed(a, by_name)
    approach = p.autopilot is Autopilot.APPROACH
    if approach:
        gamma = -runway.glide_slope_rad
        ref_x, ref_h, floor = runway.aiming_point_m, runway.elevation_m, runway.elevation_m + runway.decision_height_m
    else:
        gamma = p.climb_rad
        ref_x, ref_h, floor = runway.liftoff_m, runway.elevation_m + SCREEN_HEIGHT_M, -math.inf
    # along-course position of the aircraft from the threshold (> 0 past it)
    track_true = runway.heading_rad
    ground_speed = _ground_speed(v, track_true, gamma, wind, where)
    if p.distance_m is not None:
        x = -p.distance_m if approach else p.distance_m
        what = "distance_nm"
    else:
        lead = start_of(by_name[a.leader])
        lead_x = float((np.asarray(lead.position_ned_m[:2]) - thr[:2]) @ u)
        sep = p.separation_m if p.separation_m is not None else p.separation_s * ground_speed
        x = lead_x - sep                     # behind it: further out on an approach, nearer the runway on a departure
        what = "separation_nm" if p.separation_m is not None else "separation_s"
    shift_right, shift_up = p.path_shift_m
    height = ref_h + (x - ref_x) * math.tan(gamma) + shift_up
    ref_h += shift_up                        # a parallel path: its reference point and floor move with it
    floor += shift_up
    if approach and height < floor + MIN_APPROACH_MARGIN_M:
        raise InputError(f"{where}.{what}: the approach would start {height - runway.elevation_m:.0f} m above "
                         f"the threshold, below the decision height ({runway.decision_height_m:g} m) + "
                         f"{MIN_APPROACH_MARGIN_M:g} m")
    if not approach and (x <= ref_x or height - runway.elevation_m < MIN_DEPARTURE_HEIGHT_M):
        raise InputError(f"{where}.{what}: the departure would start {x:.0f} m past the threshold, "
                         f"{max(height - runway.elevation_m, 0.0):.0f} m up: still on the runway or below "
                         f"{MIN_DEPARTURE_HEIGHT_M:g} m (its climb path starts {runway.liftoff_m:g} m past it)")
    ref = thr[:2] + ref_x * u + shift_right * right
    horizontal = thr[:2] + x * u + (shift_right + p.path_offset_m[0]) * right
    ned = frame.ned_at(horizontal[0], horizontal[1], height + p.path_offset_m[1])
    target = TrimTarget(v, track_rad=frame.course_at(ned, course), flight_path_rad=gamma)
    mode = GuidanceMode.LINE if approach else GuidanceMode.CLIMB
    path = GuidedPath(mode=mode, ref_n_m=float(ref[0]), ref_e_m=float(ref[1]), ref_h_m=ref_h,
                      course_rad=course, flight_path_rad=gamma, airspeed_mps=v, floor_h_m=floor)
    return GuidedStart(tuple(ned.tolist()), height + p.path_offset_m[1], target, path, ground_speed)


def _crossing_start(frame: _Frame, a: AircraftConfig, lead: AircraftConfig, start_of, leader_altitude_m: float,
                    wind, by_name, where: str) -> GuidedStart:
    c = a.procedure.crossing
    assert c is not None
    if lead.guided:
        ls = start_of(lead)
        p0 = np.asarray(ls.position_ned_m[:2])
        h_lead = ls.height_m
        course_l = ls.path.course_rad
        speed_l = ls.ground_speed_mps
    elif lead.role is Role.LEADER:
        p0 = np.zeros(2)
        h_lead = leader_altitude_m
        vg = level_velocities_ned(float(lead.airspeed_mps), lead.heading_rad, wind)[1]
        course_l = math.atan2(vg[1], vg[0])      # the origin's local frame is the VL frame
        speed_l = math.hypot(vg[0], vg[1])
    else:
        raise InputError(f"{where}.leader: a crossing is flown against a leader or a guided aircraft, "
                         f"{lead.name!r} keeps a station")
    u_l = np.array([math.cos(course_l), math.sin(course_l)])
    crossing_point = p0 + speed_l * (c.time_to_cross_s - c.wake_age_s) * u_l
    course = course_l + c.angle_rad
    u = np.array([math.cos(course), math.sin(course)])
    right = np.array([-u[1], u[0]])
    v = _airspeed(a, by_name)
    shift_right, shift_up = a.procedure.path_shift_m
    crossing_point = crossing_point + shift_right * right
    height = h_lead - c.below_m + shift_up
    ned0 = frame.ned_at(crossing_point[0], crossing_point[1], height)
    speed = _ground_speed(v, frame.course_at(ned0, course), 0.0, wind, where)
    horizontal = crossing_point - speed * c.time_to_cross_s * u + a.procedure.path_offset_m[0] * right
    ned = frame.ned_at(horizontal[0], horizontal[1], height + a.procedure.path_offset_m[1])
    target = TrimTarget(v, track_rad=frame.course_at(ned, course), flight_path_rad=0.0)
    path = GuidedPath(mode=GuidanceMode.LINE, ref_n_m=float(crossing_point[0]), ref_e_m=float(crossing_point[1]),
                      ref_h_m=height, course_rad=course, flight_path_rad=0.0, airspeed_mps=v)
    return GuidedStart(tuple(ned.tolist()), height + a.procedure.path_offset_m[1], target, path, speed)


def gains_name(a: AircraftConfig) -> str:
    """The gains an aircraft flies with: its ``gains``, else for the runway procedures
    ``<model>_approach`` where that file ships (tuned with flaps and gear out), else ``<model>``."""
    if a.gains is not None:
        return a.gains
    if a.procedure.autopilot.uses_runway and f"{a.model}_approach" in available():
        return f"{a.model}_approach"
    return a.model


def load_aircraft_gains(a: AircraftConfig, where: str) -> AircraftGains:
    """:func:`~jsbsim_wake.control.gains.load_gains` of :func:`gains_name`; a guided aircraft's file must
    have a ``[guidance]`` section.  InputError naming ``where`` (``aircraft[i].gains``)."""
    try:
        gains = load_gains(gains_name(a))
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    if a.guided and gains.guidance is None:
        raise InputError(f"{where}: gains {gains.name!r} ({gains.source}) have no [guidance] section, which "
                         f"autopilot = {a.procedure.autopilot.value!r} needs")
    return gains


__all__ = ["GuidedStart", "gains_name", "load_aircraft_gains", "MIN_APPROACH_MARGIN_M", "MIN_DEPARTURE_HEIGHT_M", "Procedures"]
