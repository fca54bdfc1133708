"""Why an episode terminated, by name: :class:`Termination` (``info["termination"]``).

Two sources:

* the environment's own limits, checked after every environment step
  (:class:`EpisodeLimits`): the station lost (the error beyond
  ``max_station_error_m``) and an upset (roll beyond ``max_roll_rad`` or
  pitch off trim beyond ``max_pitch_error_rad``).  The episode's run then
  ends with that reason (recorded, if it is recorded);
* the run's own stop, a fault of the step loop (the scenario's ``[limits]``:
  stall, too slow, overspeed, the ground, the separation limit; a state that
  is not finite; an FDM that stopped or raised), named from the loop's
  stated reason by :func:`classify_fault`.

Truncation (the episode's duration reached) is not a termination:
``info["termination"]`` is None then, and while the episode runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from jsbsim_wake.errors import InputError


class Termination(str, Enum):
    """Named terminations (values are the strings in ``info["termination"]``)."""

    STATION_LOST = "station_lost"   #: station error above the episode's limit
    UPSET = "upset"                 #: roll or pitch beyond the episode's limits
    STALL = "stall"                 #: angle of attack above the scenario's limit
    TOO_SLOW = "too_slow"           #: airspeed below the scenario's fraction of the initial one
    OVERSPEED = "overspeed"         #: above it
    CRASH = "crash"                 #: hit the ground
    SEPARATION = "separation"       #: farther from the leader than the scenario's limit
    DIVERGED = "diverged"           #: a state is not finite
    FDM_FAULT = "fdm_fault"         #: JSBSim stopped an aircraft, or the step raised
    FAULT = "fault"                 #: any other stop of the run before its end


# the loop's reasons (sim/loop.py, _check_limits and the step's guards), most specific first
_PATTERNS: tuple[tuple[str, Termination], ...] = (
    (" stalled", Termination.STALL),
    (" too slow", Termination.TOO_SLOW),
    (" overspeed", Termination.OVERSPEED),
    ("hit the ground", Termination.CRASH),
    (" from its leader", Termination.SEPARATION),
    ("not a number", Termination.DIVERGED),
    ("JSBSim stopped", Termination.FDM_FAULT),
    ("error: ", Termination.FDM_FAULT),
)


def classify_fault(reason: str) -> Termination:
    """The named termination of a run that stopped with ``reason`` (the loop's stated reason)."""
    for needle, kind in _PATTERNS:
        if needle in reason:
            return kind
    return Termination.FAULT


@dataclass(frozen=True)
class EpisodeLimits:
    """The environment's own termination limits (checked after every environment step)."""

    max_station_error_m: float = 10.0              #: |e| above this: station lost
    max_roll_rad: float = math.radians(75.0)       #: |phi| above this: upset
    max_pitch_error_rad: float = math.radians(30.0)  #: |theta - theta_trim| above this: upset

    def __post_init__(self) -> None:
        for name in ("max_station_error_m", "max_roll_rad", "max_pitch_error_rad"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InputError(f"{name}: must be a finite number > 0, got {value!r}")

    def check(self, error_m: float, roll_rad: float, pitch_error_rad: float) -> Termination | None:
        """The termination these values call for, or None."""
        if not error_m <= self.max_station_error_m:       # NaN counts as lost
            return Termination.STATION_LOST
        if abs(roll_rad) > self.max_roll_rad or abs(pitch_error_rad) > self.max_pitch_error_rad:
            return Termination.UPSET
        return None

    def reason(self, kind: Termination, error_m: float, roll_rad: float, pitch_error_rad: float) -> str:
        """The stated reason of an environment termination (what the recording says)."""
        if kind is Termination.STATION_LOST:
            return (f"terminated: station lost ({error_m:.1f} m from the station, "
                    f"limit {self.max_station_error_m:g} m)")
        return (f"terminated: upset (roll {math.degrees(roll_rad):.0f} deg, pitch off trim "
                f"{math.degrees(pitch_error_rad):.0f} deg; limits {math.degrees(self.max_roll_rad):.0f}, "
                f"{math.degrees(self.max_pitch_error_rad):.0f} deg)")
