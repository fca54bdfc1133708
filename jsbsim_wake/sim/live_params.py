"""The parameters a live run exposes to ground stations, and how a change is flown.

Per vehicle (all values REAL32 on the wire):

=============  ========  =========================================================
name           unit      meaning, range
=============  ========  =========================================================
``SK_X_M``     m         trailer: commanded offset behind its leader (leader's
``SK_Y_M``     m         heading frame: x behind, y right, z down); each in
``SK_Z_M``     m         [-R, R] with R = 0.5 * ``limits.max_separation_m``
``AP_TAS_MPS`` m/s       leader: commanded true airspeed, in
                         [(1 + min_airspeed_fraction) / 2, (1 + max_airspeed_fraction) / 2]
                         times its initial airspeed (halfway to each divergence limit)
``AP_ALT_M``   m MSL     leader: commanded altitude, in
                         [min(alt0, min_agl_m + R), alt0 + 1000] (terrain at sea level,
                         JSBSim's default; trailers may sit up to R below their leader)
``AP_HDG_DEG`` deg       leader: commanded true heading, in [0, 360] (360 is north);
                         in a turn-rate phase it reads the current heading
=============  ========  =========================================================

A trailer's value is where its command is heading (the end of the move in
force).  A change moves the command from where it is to the new point along
the script's smooth step, over ``distance / limits.live_ramp_mps`` seconds
(the mean speed of the move; its peak is 1.5 times that).  A leader's change
is a step of its target, like a scripted phase: its autopilot's own gains and
limits shape the response.  Nothing here touches the FDMs: :meth:`apply` only
edits the scripts, between two steps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from jsbsim_wake.mavlink.params import ParamChange, ParamSpec
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.script import ScriptTables, TrailerScript
from jsbsim_wake.telemetry import AC, Telemetry

TRAILER_AXES = ("SK_X_M", "SK_Y_M", "SK_Z_M")
LEADER_TAS, LEADER_ALT, LEADER_HDG = "AP_TAS_MPS", "AP_ALT_M", "AP_HDG_DEG"
#: Highest commandable leader altitude above its initial one, m.
MAX_CLIMB_M = 1000.0


def offset_bound_m(scenario: Scenario) -> float:
    """R: the largest |component| of a commanded trailer offset, m."""
    return 0.5 * scenario.limits.max_separation_m


class LiveParameters:
    """:class:`~jsbsim_wake.mavlink.params.ParameterSource` of a scripted run (writable)."""

    writable = True

    def __init__(self, scenario: Scenario, telemetry: Telemetry, tables: ScriptTables,
                 trailer_scripts: Mapping[str, TrailerScript], leader_altitude_m: float) -> None:
        self._telemetry = telemetry
        self._tables = tables
        self._lead_index = next(i for i, a in enumerate(scenario.aircraft) if a.role is Role.LEADER)
        self._leader = tables.leader_scripts[self._lead_index]
        self._trailers = dict(trailer_scripts)
        self._names = tuple(a.name for a in scenario.aircraft)
        self._ramp_mps = scenario.limits.live_ramp_mps
        lim = scenario.limits
        r_m = offset_bound_m(scenario)
        lead = next(a for a in scenario.aircraft if a.role is Role.LEADER)
        v0 = float(lead.airspeed_mps or 0.0)
        alt0 = float(leader_altitude_m)
        trailer_specs = tuple(
            ParamSpec(name, -r_m, r_m, "m", f"commanded offset from the leader, {axis} (leader heading frame)")
            for name, axis in zip(TRAILER_AXES, ("x behind", "y right", "z down")))
        leader_specs = (
            ParamSpec(LEADER_TAS, 0.5 * (1.0 + lim.min_airspeed_fraction) * v0,
                      0.5 * (1.0 + lim.max_airspeed_fraction) * v0, "m/s", "commanded true airspeed"),
            ParamSpec(LEADER_ALT, min(alt0, lim.min_agl_m + r_m), alt0 + MAX_CLIMB_M, "m",
                      "commanded altitude MSL"),
            ParamSpec(LEADER_HDG, 0.0, 360.0, "deg", "commanded true heading"),
        )
        self._specs = [leader_specs if a.role is Role.LEADER else trailer_specs for a in scenario.aircraft]

    def specs(self, aircraft: int) -> Sequence[ParamSpec]:
        return self._specs[aircraft]

    def values(self, aircraft: int, t_s: float) -> Sequence[float]:
        name = self._names[aircraft]
        script = self._trailers.get(name)
        if script is not None:
            return [float(v) for v in script.target_m(t_s)]
        cmd, _ = self._leader.command(t_s)
        if cmd.heading_rad is not None:
            heading_rad = cmd.heading_rad
        else:
            heading_rad = float(self._telemetry.aircraft[aircraft, AC.PSI_RAD])
        return [cmd.airspeed_mps, cmd.altitude_m, math.degrees(heading_rad) % 360.0]

    def apply(self, change: ParamChange, t_s: float) -> str:
        """Fly ``change`` from ``t_s`` on (s); return the event text that records it."""
        script = self._trailers.get(change.aircraft)
        if script is not None:
            axis = TRAILER_AXES.index(change.name)
            here, _, _ = script.command(t_s)
            to_m = np.array(script.target_m(t_s), float)
            to_m[axis] = change.value
            ramp_s = float(np.linalg.norm(to_m - here)) / self._ramp_mps
            script.insert_move(t_s, to_m, ramp_s)
            return (f"{change.aircraft}: ground station set {change.name} {change.previous:.3f} -> "
                    f"{change.value:.3f} m; offset to [{to_m[0]:.3f}, {to_m[1]:.3f}, {to_m[2]:.3f}] m "
                    f"over {ramp_s:.2f} s")
        change_leader, lead = self._tables.change_leader, self._lead_index
        if change.name == LEADER_TAS:
            change_leader(lead, t_s, airspeed_mps=change.value)
            unit = "m/s"
        elif change.name == LEADER_ALT:
            change_leader(lead, t_s, altitude_m=change.value)
            unit = "m"
        else:
            change_leader(lead, t_s, heading_rad=math.radians(change.value % 360.0))
            unit = "deg"
        return (f"{change.aircraft}: ground station set {change.name} {change.previous:.3f} -> "
                f"{change.value:.3f} {unit}")
