"""Capture a :class:`~.signals.TrimPoint` from a trimmed JSBSim model."""

from __future__ import annotations

from typing import TYPE_CHECKING

from jsbsim_wake.control.signals import TrimPoint
from jsbsim_wake.jsbsim_io.properties import P, bind, read_si

if TYPE_CHECKING:
    import jsbsim

_TRIM_READ = (P.AILERON_CMD, P.ELEVATOR_CMD, P.RUDDER_CMD, P.THROTTLE_CMD.at(0),
              P.VTAS_FPS, P.ALT_SL_FT, P.THETA_RAD, P.ALPHA_RAD)


def capture_trim(fdm: jsbsim.FGFDMExec) -> TrimPoint:
    """The trim point of ``fdm`` right after ``simulation/do_simple_trim``.

    Throttle is engine 0's (the trim sets every engine alike).
    """
    nodes = bind(fdm, _TRIM_READ)
    r = [read_si(nodes, p) for p in _TRIM_READ]
    return TrimPoint(aileron=r[0], elevator=r[1], rudder=r[2], throttle=r[3],
                     airspeed_mps=r[4], alt_m=r[5], theta_rad=r[6], alpha_rad=r[7])
