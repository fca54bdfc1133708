"""The parameters of a replayed run: the live set, read-only.

A replay exposes the same names as the live run (:mod:`jsbsim_wake.sim.live_params`),
and every PARAM_SET is answered with the unchanged value (``writable`` False).

* Trailers (``SK_X_M``, ``SK_Y_M``, ``SK_Z_M``): the recorded commanded offset
  of the step being replayed (the autopilot topic's ``cmd_*_m``, which
  includes any live move a ground station made during the run).
* The leader (``AP_TAS_MPS``, ``AP_ALT_M``, ``AP_HDG_DEG``): its command from
  the recorded scenario's script, with the ground-station changes recorded
  on ``/events`` applied at their times.  A run file without its scenario
  text falls back to the recorded flown values.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Sequence

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.params import ParamSpec
from jsbsim_wake.record.reader import Run
from jsbsim_wake.scenario import Role, parse_scenario
from jsbsim_wake.sim.live_params import LEADER_ALT, LEADER_HDG, LEADER_TAS, TRAILER_AXES
from jsbsim_wake.sim.script import LeaderScript
from jsbsim_wake.telemetry import AC, Telemetry

#: A ground-station change as :meth:`LiveParameters.apply` words its event.
_EVENT = re.compile(r"^(?P<aircraft>\S+): ground station set (?P<name>[A-Z_]+) \S+ -> (?P<value>\S+) ")
_WIDE = 1e9     # read-only: the range only documents; nothing is validated against it


class RecordedParameters:
    """:class:`~jsbsim_wake.mavlink.params.ParameterSource` of a replay (read-only)."""

    writable = False

    def __init__(self, run: Run, telemetry: Telemetry) -> None:
        self._telemetry = telemetry
        self._roles = tuple(telemetry.roles)
        self._leader = _leader_script(run)
        trailer = tuple(ParamSpec(n, -_WIDE, _WIDE, "m", "commanded offset (recorded)") for n in TRAILER_AXES)
        leader = (ParamSpec(LEADER_TAS, 0.0, _WIDE, "m/s", "commanded true airspeed"),
                  ParamSpec(LEADER_ALT, -_WIDE, _WIDE, "m", "commanded altitude MSL"),
                  ParamSpec(LEADER_HDG, 0.0, 360.0, "deg", "commanded true heading"))
        self._specs = [leader if role == Role.LEADER.value else trailer for role in self._roles]

    def specs(self, aircraft: int) -> Sequence[ParamSpec]:
        return self._specs[aircraft]

    def values(self, aircraft: int, t_s: float) -> Sequence[float]:
        row = self._telemetry.aircraft[aircraft]
        if self._roles[aircraft] != Role.LEADER.value:
            return [_finite(row[AC.CMD_X_M]), _finite(row[AC.CMD_Y_M]), _finite(row[AC.CMD_Z_M])]
        psi_rad = float(row[AC.PSI_RAD])
        if self._leader is None:
            return [_finite(row[AC.VTAS_MPS]), _finite(row[AC.ALT_M]), _degrees(psi_rad)]
        cmd, _ = self._leader.command(t_s)
        heading_rad = cmd.heading_rad if cmd.heading_rad is not None else psi_rad
        return [cmd.airspeed_mps, cmd.altitude_m, _degrees(heading_rad)]


def _finite(value: float) -> float:
    return float(value) if math.isfinite(value) else 0.0


def _degrees(angle_rad: float) -> float:
    return math.degrees(angle_rad) % 360.0 if math.isfinite(angle_rad) else 0.0


def _leader_script(run: Run) -> LeaderScript | None:
    """The leader's script from the recorded scenario text and change events; None without the text."""
    text = run.metadata.get("scenario_text", "")
    if not text:
        return None
    try:
        scenario = parse_scenario(tomllib.loads(text), name=run.scenario_name or "recorded")
    except (InputError, tomllib.TOMLDecodeError):
        return None
    lead = next(a for a in scenario.aircraft if a.role is Role.LEADER)
    alt0 = lead.altitude_m if lead.altitude_m is not None else scenario.origin_alt_m
    script = LeaderScript.build(lead, lead.airspeed_mps, alt0)
    events = run.events
    for t_s, message in zip(events.get("t_s", ()), events.get("message", ())):
        match = _EVENT.match(str(message))
        if match is None or match["aircraft"] != lead.name:
            continue
        try:
            value = float(match["value"])
        except ValueError:
            continue
        if match["name"] == LEADER_TAS:
            script.append_change(float(t_s), airspeed_mps=value)
        elif match["name"] == LEADER_ALT:
            script.append_change(float(t_s), altitude_m=value)
        elif match["name"] == LEADER_HDG:
            script.append_change(float(t_s), heading_rad=math.radians(value % 360.0))
    return script
