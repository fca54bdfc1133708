"""Scenario keys of the terminal-area and crossing procedures: the runway, and what each aircraft flies.

An aircraft flies either the formation autopilots (``autopilot`` left out: a
leader holds speed, altitude and heading, a trailer holds a station) or a
procedure along a straight path (:class:`Autopilot`), flown by the built-in
guidance (:mod:`jsbsim_wake.control.guidance`):

``approach``
    the runway's localizer and glide slope (:class:`Runway`), speed on the
    throttle; it levels off at the decision height (no flare, no landing).
``departure``
    the runway's extended centreline, climbing at a fixed throttle (the trim's,
    for ``climb_deg``) with the speed held on the pitch.
``track``
    a straight level line that crosses the track of the aircraft's ``leader``
    at an angle (:class:`Crossing`): the en-route wake crossing.

Keys (TOML, every unit in the name)::

    [runway]
    threshold_lat_deg = 36.0      # default: the origin's
    threshold_lon_deg = -115.0
    elevation_m = 0.0             # threshold height (WGS-84); JSBSim's terrain is put there
    heading_deg = 270.0           # true course of the landing and the take-off
    glide_slope_deg = 3.0
    aiming_point_m = 300.0        # the glide path meets the runway this far past the threshold
    decision_height_m = 60.0      # approach: level off this high above the threshold
    liftoff_m = 1500.0            # departure: the climb path starts here, 10.7 m (35 ft) up

    [[aircraft]]                  # the generator, ahead on the glide path
    name = "heavy"
    role = "leader"
    autopilot = "approach"
    distance_nm = 6.0             # before the threshold (departure: past it)
    airspeed_mps = 82.3
    flaps = 0.5                   # configuration keys: jsbsim_io.configuration
    gear = "down"
    mass_kg = 250000.0

    [[aircraft]]                  # the follower, on the same path
    name = "follower"
    role = "trailer"
    leader = "heavy"
    autopilot = "approach"
    separation_nm = 3.0           # or separation_s (time at the follower's ground speed), or distance_nm
    path_offset_m = [0.0, 0.0]    # start this far right of and above the path (a capture)
    path_shift_m = [0.0, 0.0]     # fly a parallel path, this far right of and above the procedure's
    airspeed_mps = 72.0           # default: the leader's

    [[aircraft]]                  # an en-route crossing under the leader's track
    role = "trailer"
    leader = "heavy"
    autopilot = "track"
      [aircraft.crossing]
      angle_deg = 90.0            # its track minus the leader's (> 0: crossing from left to right)
      below_m = 304.8             # 1000 ft under the leader
      wake_age_s = 60.0           # the leader passed the crossing point this long before it
      time_to_cross_s = 20.0      # it reaches the leader's track this long after the start

Errors name the key (:class:`~jsbsim_wake.errors.InputError`), as the rest of
the scenario's.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from jsbsim_wake import validation as v
from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, Gear

M_PER_NM = 1852.0
#: Screen height at the start of the climb path (FAR 25.111: 35 ft), m.
SCREEN_HEIGHT_M = 10.668
#: Default climb-out angle of a departure, rad (a twin at V2 + 10 kt climbs 6-8 deg).
DEFAULT_CLIMB_RAD = math.radians(6.0)


class Autopilot(str, enum.Enum):
    """What flies an aircraft (``autopilot``)."""

    FORMATION = "formation"     #: the leader or station-keeping autopilot of its role (the default)
    APPROACH = "approach"       #: localizer, glide slope and speed
    DEPARTURE = "departure"     #: centreline, climb at a fixed throttle, speed on the pitch
    TRACK = "track"             #: a straight level line crossing the leader's track

    @property
    def guided(self) -> bool:
        """Flown by the path guidance (not the formation autopilots)."""
        return self is not Autopilot.FORMATION

    @property
    def uses_runway(self) -> bool:
        return self in (Autopilot.APPROACH, Autopilot.DEPARTURE)


@dataclass(frozen=True)
class Runway:
    """A runway and its approach (``[runway]``), SI, angles in radians."""

    threshold_lat_rad: float
    threshold_lon_rad: float
    elevation_m: float = 0.0          #: WGS-84 height of the threshold
    heading_rad: float = 0.0          #: true course of landings and take-offs
    glide_slope_rad: float = math.radians(3.0)
    aiming_point_m: float = 300.0     #: glide-path intercept point past the threshold
    decision_height_m: float = 60.0   #: approach levels off this high above the threshold
    liftoff_m: float = 1500.0         #: departure climb path starts here past the threshold


@dataclass(frozen=True)
class Crossing:
    """Where a ``track`` aircraft crosses its leader's track (``[aircraft.crossing]``)."""

    angle_rad: float          #: its track minus the leader's, in (-pi, pi), not 0
    below_m: float            #: height under the leader's
    wake_age_s: float         #: the leader passed the crossing point this long before
    time_to_cross_s: float    #: from the start to the crossing


@dataclass(frozen=True)
class ProcedureConfig:
    """One aircraft's procedure keys (``autopilot`` and its placement)."""

    autopilot: Autopilot = Autopilot.FORMATION
    distance_m: float | None = None        #: along the runway course from the threshold (before it: approach)
    separation_m: float | None = None      #: behind the leader along the path, horizontal
    separation_s: float | None = None      #: behind the leader, at this aircraft's ground speed
    path_offset_m: tuple[float, float] = (0.0, 0.0)   #: start right of, above the path
    #: the path itself moved right, up (a parallel path: a follower off its generator's path, as the
    #: Monte Carlo studies sample it); the decision height moves with it
    path_shift_m: tuple[float, float] = (0.0, 0.0)
    climb_rad: float = DEFAULT_CLIMB_RAD   #: departure: flight-path angle of the climb-out
    crossing: Crossing | None = None       #: track: the crossing geometry


#: Aircraft keys read here (scenario.py adds them to its own).
CONFIGURATION_KEYS = ("flaps", "gear", "mass_kg")
PROCEDURE_KEYS = ("autopilot", "distance_nm", "separation_nm", "separation_s", "path_offset_m", "path_shift_m",
                  "climb_deg",
                  "crossing")
_RUNWAY = ("threshold_lat_deg", "threshold_lon_deg", "elevation_m", "heading_deg", "glide_slope_deg",
           "aiming_point_m", "decision_height_m", "liftoff_m")
_CROSSING = ("angle_deg", "below_m", "wake_age_s", "time_to_cross_s")


def parse_configuration(a: Mapping[str, Any], path: str) -> AircraftConfiguration:
    """``flaps``, ``gear``, ``mass_kg`` of one ``[[aircraft]]`` table."""
    return AircraftConfiguration(
        flaps=v.number(a.get("flaps", 0.0), v.join(path, "flaps"), minimum=0.0, maximum=1.0),
        gear=v.enum(a.get("gear", "up"), v.join(path, "gear"), Gear),
        mass_kg=None if "mass_kg" not in a else v.number(a["mass_kg"], v.join(path, "mass_kg"),
                                                          exclusive_minimum=0.0, maximum=1.0e6))


def parse_runway(obj: Any, origin_lat_rad: float, origin_lon_rad: float) -> Runway:
    """The ``[runway]`` table; the threshold defaults to the origin."""
    r = v.mapping(obj, "runway")
    v.check_keys(r, "runway", _RUNWAY)

    def num(key: str, default: float | None = None, **lim: float) -> float:
        return v.number(v.get(r, key, "runway", default) if default is not None else v.get(r, key, "runway"),
                        f"runway.{key}", **lim)

    lat = (math.radians(num("threshold_lat_deg", minimum=-89.0, maximum=89.0)) if "threshold_lat_deg" in r
           else origin_lat_rad)
    lon = (math.radians(num("threshold_lon_deg", minimum=-180.0, maximum=180.0)) if "threshold_lon_deg" in r
           else origin_lon_rad)
    return Runway(
        threshold_lat_rad=lat, threshold_lon_rad=lon,
        elevation_m=num("elevation_m", 0.0, minimum=-400.0, maximum=5000.0),
        heading_rad=math.radians(num("heading_deg", minimum=-360.0, maximum=360.0)) % (2.0 * math.pi),
        glide_slope_rad=math.radians(num("glide_slope_deg", 3.0, minimum=1.0, maximum=8.0)),
        aiming_point_m=num("aiming_point_m", 300.0, minimum=0.0, maximum=2000.0),
        decision_height_m=num("decision_height_m", 60.0, minimum=15.0, maximum=1000.0),
        liftoff_m=num("liftoff_m", 1500.0, minimum=0.0, maximum=6000.0))


def _crossing(obj: Any, path: str) -> Crossing:
    c = v.mapping(obj, path)
    v.check_keys(c, path, _CROSSING)
    angle = v.number(v.get(c, "angle_deg", path), v.join(path, "angle_deg"), minimum=-170.0, maximum=170.0)
    if abs(angle) < 10.0:
        raise InputError(f"{v.join(path, 'angle_deg')}: a crossing needs at least 10 deg between the tracks, "
                         f"got {angle:g}")
    return Crossing(
        angle_rad=math.radians(angle),
        below_m=v.number(v.get(c, "below_m", path), v.join(path, "below_m"), minimum=-3000.0, maximum=3000.0),
        wake_age_s=v.number(v.get(c, "wake_age_s", path), v.join(path, "wake_age_s"), exclusive_minimum=0.0,
                            maximum=600.0),
        time_to_cross_s=v.number(v.get(c, "time_to_cross_s", path), v.join(path, "time_to_cross_s"),
                                 exclusive_minimum=0.0, maximum=3600.0))


def parse_procedure(a: Mapping[str, Any], path: str, *, leader: bool, has_runway: bool) -> ProcedureConfig:
    """``autopilot`` and the placement keys of one ``[[aircraft]]`` table (``leader``: its role)."""
    autopilot = v.enum(a.get("autopilot", "formation"), v.join(path, "autopilot"), Autopilot)
    given = [k for k in PROCEDURE_KEYS if k in a and k != "autopilot"]
    if not autopilot.guided:
        if given:
            raise InputError(f"{v.join(path, given[0])}: only an aircraft with autopilot = \"approach\", "
                             "\"departure\" or \"track\" takes it")
        return ProcedureConfig()
    if autopilot.uses_runway and not has_runway:
        raise InputError(f"{v.join(path, 'autopilot')}: {autopilot.value!r} needs the scenario's [runway] table")
    if autopilot is Autopilot.TRACK:
        if leader:
            raise InputError(f"{v.join(path, 'autopilot')}: \"track\" crosses a leader's track: give it "
                             "role = \"trailer\" and the leader it crosses")
        for key in ("distance_nm", "separation_nm", "separation_s", "climb_deg"):
            if key in a:
                raise InputError(f"{v.join(path, key)}: not a key of autopilot = \"track\" (see crossing)")
        return ProcedureConfig(autopilot=autopilot, path_offset_m=_offset(a, path),
                               path_shift_m=_offset(a, path, "path_shift_m"),
                               crossing=_crossing(v.get(a, "crossing", path), v.join(path, "crossing")))
    if "crossing" in a:
        raise InputError(f"{v.join(path, 'crossing')}: only autopilot = \"track\" takes it")
    places = [k for k in ("distance_nm", "separation_nm", "separation_s") if k in a]
    if leader:
        bad = [k for k in places if k != "distance_nm"]
        if bad:
            raise InputError(f"{v.join(path, bad[0])}: the leader of a procedure is placed by distance_nm "
                             "(a separation is a trailer's, from its leader)")
        if not places:
            raise InputError(f"{v.join(path, 'distance_nm')}: missing required field")
    if not leader and len(places) != 1:
        raise InputError(f"{path}: give exactly one of distance_nm, separation_nm, separation_s "
                         f"(got {', '.join(places) or 'none'})")
    if "climb_deg" in a and autopilot is not Autopilot.DEPARTURE:
        raise InputError(f"{v.join(path, 'climb_deg')}: only autopilot = \"departure\" takes it")

    def opt(key: str, scale: float, **lim: float) -> float | None:
        return None if key not in a else v.number(a[key], v.join(path, key), **lim) * scale

    return ProcedureConfig(
        autopilot=autopilot,
        distance_m=opt("distance_nm", M_PER_NM, minimum=0.0, maximum=60.0),
        separation_m=opt("separation_nm", M_PER_NM, exclusive_minimum=0.0, maximum=30.0),
        separation_s=opt("separation_s", 1.0, exclusive_minimum=0.0, maximum=900.0),
        path_offset_m=_offset(a, path),
        path_shift_m=_offset(a, path, "path_shift_m"),
        climb_rad=math.radians(v.number(a.get("climb_deg", math.degrees(DEFAULT_CLIMB_RAD)),
                                        v.join(path, "climb_deg"), minimum=1.0, maximum=15.0)))


def _offset(a: Mapping[str, Any], path: str, key: str = "path_offset_m") -> tuple[float, float]:
    off = v.vector(a.get(key, [0.0, 0.0]), v.join(path, key), 2)
    for i, x in enumerate(off):
        if abs(x) > 5000.0:
            raise InputError(f"{v.join(v.join(path, key), i)}: must be within 5000 m, got {x:g}")
    return off[0], off[1]


__all__ = ["Autopilot", "CONFIGURATION_KEYS", "Crossing", "DEFAULT_CLIMB_RAD", "M_PER_NM", "PROCEDURE_KEYS",
           "ProcedureConfig", "Runway", "SCREEN_HEIGHT_M", "parse_configuration", "parse_procedure",
           "parse_runway"]
