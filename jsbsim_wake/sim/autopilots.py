"""The built-in autopilots of every aircraft, as the step loop flies them.

One :class:`~jsbsim_wake.control.pack.Autopilots` bundle (the compiled
kernel's gains, trim, state, commands and controls, one row per aircraft)
and the run's :class:`~jsbsim_wake.sim.script.ScriptTables`.  The per-step
work is :func:`~jsbsim_wake.sim.step_kernel.control_step`, inside the fused
step kernel; this class only packs its arguments.
"""

from __future__ import annotations

import numpy as np

from jsbsim_wake.control.kernel import relative_rate_mps
from jsbsim_wake.control.layout import ReferenceMode
from jsbsim_wake.control.pack import Autopilots
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.script import ScriptTables
from jsbsim_wake.sim.telemetry import Telemetry


class BuiltinAutopilots:
    """Leader autopilot and station keepers of one episode (compiled)."""

    def __init__(self, scenario: Scenario, gains: dict, trims: dict, tables: ScriptTables,
                 telemetry: Telemetry, leader_index: np.ndarray) -> None:
        self._tel = telemetry
        self.tables = tables
        role_gains = [gains[a.name].leader if a.role is Role.LEADER else gains[a.name].trailer
                      for a in scenario.aircraft]
        references = [ReferenceMode[a.reference.name] for a in scenario.aircraft]
        # the telemetry's N, E, D are in the run's VL frame: NED at the origin
        R_vl = R_ned_from_ecef(telemetry.origin_lat_rad, telemetry.origin_lon_rad)
        self.bundle = Autopilots.build(role_gains, [trims[a.name] for a in scenario.aircraft],
                                       [int(k) for k in leader_index], references, R_vl)
        n = len(scenario.aircraft)
        #: each aircraft's script phase at the sensed step, and at the one before (-1 at the start)
        self.phases = np.full(n, -1, dtype=np.int64)
        self.prev_phases = np.full(n, -1, dtype=np.int64)

    @property
    def controls(self) -> np.ndarray:
        """The built-in controls of the sensed step, (n, 4), columns CTL (the kernel writes them)."""
        return self.bundle.controls

    def control_args(self) -> tuple:
        """:func:`~jsbsim_wake.sim.step_kernel.control_step`'s arguments from ``role_code`` to ``controls``."""
        b = self.bundle
        return (*self.tables.kernel_args(), b.leader_index, b.reference, b.R_vl_from_ecef, b.gains, b.trim,
                b.state, b.commands, self.phases, self.prev_phases, b.controls)

    def relative_rate_mps(self, i: int, leader: int) -> np.ndarray:
        """Rate of aircraft i's position relative to its leader, leader heading frame, m/s."""
        return np.array(relative_rate_mps(self._tel.aircraft, i, leader))
