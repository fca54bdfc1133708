"""The built-in autopilots of every aircraft, as the step loop flies them.

One :class:`~jsbsim_wake.control.pack.Pilot` (the compiled kernel's gains,
trim, state, commands and controls, one row per aircraft) and the run's
:class:`~jsbsim_wake.sim.script.ScriptTables`.  The per-step work is the
control stage of :func:`~jsbsim_wake.sim.step_kernel.sense`; this class only
packs its structures.
"""

from __future__ import annotations

import numpy as np

from jsbsim_wake.control.layout import ReferenceMode
from jsbsim_wake.control.pack import Pilot, build_pilot
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.script import ScriptArrays, ScriptTables
from jsbsim_wake.telemetry import Telemetry


class BuiltinAutopilots:
    """Leader autopilot and station keepers of one episode (compiled)."""

    def __init__(self, scenario: Scenario, gains: dict, trims: dict, tables: ScriptTables,
                 telemetry: Telemetry, R_ned_from_ecef_all: np.ndarray) -> None:
        self.tables = tables
        role_gains = [gains[a.name].leader if a.role is Role.LEADER else gains[a.name].trailer
                      for a in scenario.aircraft]
        references = [ReferenceMode[a.reference.name] for a in scenario.aircraft]
        # the telemetry's N, E, D are in the run's VL frame: NED at the origin
        R_vl = R_ned_from_ecef(telemetry.origin_lat_rad, telemetry.origin_lon_rad)
        #: the compiled kernel's arrays; its R_ned_from_ecef is ``R_ned_from_ecef_all`` (n, 3, 3), the step's frames'
        self.pilot: Pilot = build_pilot(role_gains, [trims[a.name] for a in scenario.aircraft],
                                        telemetry.leader_index, references, R_vl, R_ned_from_ecef_all)

    @property
    def script(self) -> ScriptArrays:
        """The script tables as the step takes them, with the phases."""
        return self.tables.arrays

    @property
    def phases(self) -> np.ndarray:
        """Each aircraft's script phase at the sensed step, (n,) int64."""
        return self.tables.arrays.phases

    @property
    def prev_phases(self) -> np.ndarray:
        """Each aircraft's script phase at the step before (-1 at the start), (n,) int64."""
        return self.tables.arrays.prev_phases

    @property
    def controls(self) -> np.ndarray:
        """The built-in controls of the sensed step, (n, 4), columns CTL (the kernel writes them)."""
        return self.pilot.controls
