"""The values that cross the controller boundary: trim, commands, controls.

Sign conventions of the normalised controls (JSBSim's, checked on paper_uav,
c172x, f16 and 737): aileron > 0 rolls right, elevator > 0 pitches nose down,
rudder > 0 yaws nose left, throttle 0..1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jsbsim_wake.errors import InputError


@dataclass(frozen=True, slots=True)
class TrimPoint:
    """The trimmed state the controllers work around (feed-forward).

    ``aileron`` .. ``throttle`` are the normalised ``fcs/*-cmd-norm`` values
    after JSBSim's trim, in the order of :class:`Controls` (and of the
    controls' columns ``CTL``).  JSBSim's trim puts the pitch trim into
    ``fcs/pitch-trim-cmd-norm``, which stays set, so ``elevator`` is usually 0.
    """

    aileron: float
    elevator: float
    rudder: float
    throttle: float
    airspeed_mps: float     #: true airspeed at trim, m/s
    alt_m: float            #: altitude above MSL at trim, m
    theta_rad: float = 0.0  #: pitch angle at trim, rad
    alpha_rad: float = 0.0  #: angle of attack at trim, rad

    def __post_init__(self) -> None:
        for name in ("aileron", "elevator", "rudder", "throttle", "airspeed_mps",
                     "alt_m", "theta_rad", "alpha_rad"):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"trim.{name}: must be finite, got {getattr(self, name)}")
        if not self.airspeed_mps > 0.0:
            raise InputError(f"trim.airspeed_mps: must be > 0, got {self.airspeed_mps}")


@dataclass(frozen=True, slots=True)
class Controls:
    """Normalised commands for ``fcs/{aileron,elevator,rudder,throttle}-cmd-norm``.

    Surfaces in -1..1, throttle in 0..1 (the same value for every engine).
    Anything else (out of range, not finite, not a number) is an
    :class:`~jsbsim_wake.errors.InputError` naming the field.
    """

    aileron: float
    elevator: float
    rudder: float
    throttle: float

    def __post_init__(self) -> None:
        # chained comparisons are False for NaN, so this also rejects non-finite values
        try:
            ok = (-1.0 <= self.aileron <= 1.0 and -1.0 <= self.elevator <= 1.0
                  and -1.0 <= self.rudder <= 1.0 and 0.0 <= self.throttle <= 1.0)
        except TypeError:
            ok = False
        if not ok:
            for name, lo in (("aileron", -1.0), ("elevator", -1.0), ("rudder", -1.0), ("throttle", 0.0)):
                value = getattr(self, name)
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise InputError(f"controls.{name}: must be a number, got {value!r}")
                if not lo <= value <= 1.0:
                    raise InputError(f"controls.{name}: must be in [{lo:g}, 1], got {value!r}")


@dataclass(frozen=True, slots=True)
class LeaderCommand:
    """What the leader is asked to fly; exactly one lateral mode is given.

    ``heading_rad`` holds a true heading; ``turn_rate_rad_s`` flies a turn at
    that heading rate (> 0 turns right); ``bank_rad`` holds a bank angle
    (> 0 right wing down).
    """

    airspeed_mps: float
    altitude_m: float
    heading_rad: float | None = None
    turn_rate_rad_s: float | None = None
    bank_rad: float | None = None

    def __post_init__(self) -> None:
        modes = [n for n in ("heading_rad", "turn_rate_rad_s", "bank_rad")
                 if getattr(self, n) is not None]
        if len(modes) != 1:
            raise InputError("leader command: give exactly one of heading_rad, "
                             f"turn_rate_rad_s, bank_rad (got {modes or 'none'})")
        for name in ("airspeed_mps", "altitude_m", modes[0]):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"leader command.{name}: must be finite")
        if not self.airspeed_mps > 0.0:
            raise InputError(f"leader command.airspeed_mps: must be > 0, got {self.airspeed_mps}")
