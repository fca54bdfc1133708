"""The built-in autopilots of every aircraft, as the step loop senses them.

:meth:`BuiltinAutopilots.sense` evaluates the script commands at the step's
time, writes the commanded station (``AC.CMD_*``) and the phase
(``AC.PHASE``) into the telemetry, and fills every aircraft's controls
(columns :class:`~jsbsim_wake.sim.observation.CTRL`) without writing them to
JSBSim: the loop decides whose controls fly.
"""

from __future__ import annotations

import numpy as np

from jsbsim_wake.control import LeaderAutopilot, StationKeeper
from jsbsim_wake.control.station_keeping import relative_rate_mps
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.script import LeaderScript, TrailerScript
from jsbsim_wake.sim.telemetry import AC, Telemetry


class BuiltinAutopilots:
    """Leader autopilot and station keepers of one episode."""

    def __init__(self, scenario: Scenario, gains: dict, trims: dict, leader_script: LeaderScript,
                 trailer_scripts: dict[str, TrailerScript], telemetry: Telemetry) -> None:
        self._tel = telemetry
        self._leader_script = leader_script
        self._items = []
        for a in scenario.aircraft:
            g = gains[a.name]
            if a.role is Role.LEADER:
                self._items.append((True, LeaderAutopilot(g.leader, trims[a.name]), None, None))
            else:
                self._items.append((False, StationKeeper(g.trailer, trims[a.name]),
                                    scenario.index(a.leader), trailer_scripts[a.name]))
        self._dt = scenario.dt_s
        self._phases = [-1] * len(self._items)

    def sense(self, t_s: float, controls_out: np.ndarray) -> list[int]:
        """Controls of every aircraft into ``controls_out`` (n, 4); returns the phase indices."""
        rows = self._tel.aircraft
        dt = self._dt
        phases = self._phases
        for i, (is_leader, ctl, L, script) in enumerate(self._items):
            row = rows[i]
            if is_leader:
                cmd, phase = self._leader_script.command(t_s)
                c = ctl.update(row, cmd, dt)
                row[AC.PHASE] = -1
            else:
                off, rate, phase = script.command(t_s)
                row[AC.CMD_X_M] = off[0]
                row[AC.CMD_Y_M] = off[1]
                row[AC.CMD_Z_M] = off[2]
                c = ctl.update(row, rows[L], off, rate, dt)
                row[AC.PHASE] = phase
            phases[i] = phase
            out = controls_out[i]
            out[0], out[1], out[2], out[3] = c.aileron, c.elevator, c.rudder, c.throttle
        return phases

    def relative_rate_mps(self, i: int, leader: int) -> np.ndarray:
        """Rate of aircraft i's position relative to its leader, leader heading frame, m/s."""
        rows = self._tel.aircraft
        return np.array(relative_rate_mps(rows[i], rows[leader]))
