"""Column sets of the path guidance's arrays (:mod:`~.guidance`), one row per aircraft.

``path``    (n, len(PATH)) float64: the straight path each guided aircraft flies (NaN rows: not guided)
``ggains``  (n, len(GG))   float64: the guidance gains (:func:`~.guidance_pack.pack_guidance_gains`)
``gstate``  (n, len(GS))   float64: the guidance's integrals and memory
``role``    (n,)           int64:   :class:`~.layout.RoleCode` per aircraft as the autopilots see it
                                    (GUIDED for these, the formation roles for the others)

PID blocks keep :class:`~.layout.PidTerm` order from their ``*_KP`` column, as
in :class:`~.layout.G`, so :func:`~.kernel.pid_update` works on them.
"""

from __future__ import annotations

from enum import IntEnum

from jsbsim_wake.control.layout import PidTerm


class GuidanceMode(IntEnum):
    """What the guidance does with the path (``PATH.MODE``)."""

    NONE = 0        #: not guided
    LINE = 1        #: approach and track: cross-track and height on the line, speed on the throttle
    CLIMB = 2       #: departure: cross-track on the line, fixed throttle, speed on the pitch


class PATH(IntEnum):
    """Columns of ``path``: a straight line through a reference point, SI.

    Horizontal coordinates are the run's VL frame (N, E of the origin); the
    height is the WGS-84 geodetic height (``AC.ALT_M``), so a path tens of
    kilometres long does not drop by the earth's curvature (31 m at 20 km).
    """

    MODE = 0                #: a GuidanceMode
    REF_N_M = 1             #: reference point (approach: where the glide path meets the runway), VL north, m
    REF_E_M = 2             #: ... VL east, m
    REF_H_M = 3             #: its geodetic height, m
    COURSE_RAD = 4          #: the line's course in the VL frame, rad
    FLIGHT_PATH_RAD = 5     #: its flight-path angle along the course, rad (> 0 climbs; approach -3 deg)
    FLOOR_H_M = 6           #: lowest height of the reference, m (approach: decision height; -inf: none)
    AIRSPEED_MPS = 7        #: commanded true airspeed, m/s
    THROTTLE = 8            #: CLIMB: the fixed throttle (the trim's); LINE: NaN


class GG(IntEnum):
    """Columns of ``ggains`` (units in :class:`~jsbsim_wake.control.gains.GuidanceGains`)."""

    INTERCEPT_RAD = 0               #: largest angle between track and line while capturing, rad
    CROSS_TRACK_KP = 1              #: cross-track error, m -> cross-track rate command, m/s
    CROSS_TRACK_KI = 2
    CROSS_TRACK_KD = 3
    CROSS_TRACK_I_LIMIT = 4
    CROSS_TRACK_OUT_MIN = 5
    CROSS_TRACK_OUT_MAX = 6
    CROSS_RATE_KP = 7               #: cross-track rate error, m/s -> bank, rad
    CROSS_RATE_KI = 8
    CROSS_RATE_KD = 9
    CROSS_RATE_I_LIMIT = 10
    CROSS_RATE_OUT_MIN = 11
    CROSS_RATE_OUT_MAX = 12
    HEIGHT_KP = 13                  #: height error below the path, m -> climb-rate correction, m/s
    HEIGHT_KI = 14
    HEIGHT_KD = 15
    HEIGHT_I_LIMIT = 16
    HEIGHT_OUT_MIN = 17
    HEIGHT_OUT_MAX = 18
    CLIMB_RATE_KP = 19              #: climb-rate error, m/s -> pitch, rad (beyond the flight-path feed-forward)
    CLIMB_RATE_KI = 20
    CLIMB_RATE_KD = 21
    CLIMB_RATE_I_LIMIT = 22
    CLIMB_RATE_OUT_MIN = 23
    CLIMB_RATE_OUT_MAX = 24
    CLIMB_SPEED_KP = 25             #: departure: airspeed excess, m/s -> pitch up, rad
    CLIMB_SPEED_KI = 26
    CLIMB_SPEED_KD = 27
    CLIMB_SPEED_I_LIMIT = 28
    CLIMB_SPEED_OUT_MIN = 29
    CLIMB_SPEED_OUT_MAX = 30
    THROTTLE_PER_FLIGHT_PATH = 31   #: throttle per rad of commanded flight path beyond the trim's
    CAPTURE_CROSS_M = 32            #: the lateral integrals run only this close to the line, m
    CAPTURE_HEIGHT_M = 33           #: the vertical integrals run only this close to the path, m


#: The ``*_KP`` column of every guidance PID loop, by loop name (lower case).
GUIDANCE_LOOPS: dict[str, GG] = {m.name[:-3].lower(): m for m in GG if m.name.endswith("_KP")}


class GS(IntEnum):
    """Columns of ``gstate``."""

    CROSS_TRACK_I = 0
    CROSS_RATE_I = 1
    HEIGHT_I = 2
    CLIMB_RATE_I = 3
    CLIMB_SPEED_I = 4
    V_PREV_MPS = 5          #: airspeed of the last step, m/s (NaN after a reset)


class DEV(IntEnum):
    """The deviations of one aircraft from its path (:func:`~.guidance.path_deviation`), SI."""

    ALONG_M = 0             #: along the course from the reference point, m (approach: < 0 before it)
    CROSS_M = 1             #: right of the line, m (the localizer deviation)
    HEIGHT_M = 2            #: above the path's reference height, m (the glide-slope deviation)
    ALONG_RATE_MPS = 3      #: ground speed along the course, m/s
    CROSS_RATE_MPS = 4      #: ground speed to the right of the line, m/s
    HEIGHT_RATE_MPS = 5     #: climb rate relative to the reference's, m/s
    REF_CLIMB_MPS = 6       #: the reference height's own rate along the aircraft's motion, m/s


def _check_layout() -> None:
    for enum in (PATH, GG, GS, DEV):
        if [int(m) for m in enum] != list(range(len(enum))):
            raise AssertionError(f"{enum.__name__}: columns must be 0..n-1 in order")
    for loop, kp in GUIDANCE_LOOPS.items():
        for term in PidTerm:
            if GG[f"{loop.upper()}_{term.name}"] != kp + term:
                raise AssertionError(f"GG.{loop.upper()}_{term.name}: not at {loop} KP + {term.name}")


_check_layout()

__all__ = ["DEV", "GG", "GS", "GUIDANCE_LOOPS", "GuidanceMode", "PATH"]
