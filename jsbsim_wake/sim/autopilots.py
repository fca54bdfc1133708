"""The built-in autopilots of every aircraft, as the step loop flies them.

One :class:`~jsbsim_wake.control.pack.Autopilots` bundle (the compiled
kernel's gains, trim, state, commands and controls, one row per aircraft),
the path guidance of the guided aircraft (:class:`~jsbsim_wake.control.guidance_pack.Guidance`:
approach, departure, crossing track; their rows of the bundle are packed
from their leader gains, whose inner loops and speed loop the guidance
flies) and the run's :class:`~jsbsim_wake.sim.script.ScriptTables`.  The
per-step work is :func:`~jsbsim_wake.sim.step_kernel.control_step`, inside
the fused step kernel; this class only packs its arguments.
"""

from __future__ import annotations

import numpy as np

from dataclasses import replace

from jsbsim_wake.control.guidance_layout import GuidanceMode
from jsbsim_wake.control.guidance_pack import Guidance
from jsbsim_wake.control.kernel import relative_rate_mps
from jsbsim_wake.control.layout import ReferenceMode, RoleCode
from jsbsim_wake.control.pack import Autopilots
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.procedures import Procedures
from jsbsim_wake.sim.script import ScriptTables
from jsbsim_wake.sim.telemetry import Telemetry


class BuiltinAutopilots:
    """Leader autopilot and station keepers of one episode (compiled)."""

    def __init__(self, scenario: Scenario, gains: dict, trims: dict, tables: ScriptTables,
                 telemetry: Telemetry, leader_index: np.ndarray, procedures: Procedures | None = None) -> None:
        self._tel = telemetry
        self.tables = tables
        role_gains = [gains[a.name].leader if a.role is Role.LEADER or a.guided else gains[a.name].trailer
                      for a in scenario.aircraft]
        references = [ReferenceMode[a.reference.name] for a in scenario.aircraft]
        # the telemetry's N, E, D are in the run's VL frame: NED at the origin
        R_vl = R_ned_from_ecef(telemetry.origin_lat_rad, telemetry.origin_lon_rad)
        self.bundle = Autopilots.build(role_gains, [trims[a.name] for a in scenario.aircraft],
                                       [int(k) for k in leader_index], references, R_vl)
        n = len(scenario.aircraft)
        starts = procedures.starts if procedures is not None else {}
        paths = []
        for a in scenario.aircraft:
            path = starts[a.name].path if a.name in starts else None
            if path is not None and path.mode == GuidanceMode.CLIMB:
                path = replace(path, throttle=trims[a.name].throttle)     # climb at the trim's thrust
            paths.append(path)
        role = [RoleCode.GUIDED if a.name in starts else int(tables.role_code[i])
                for i, a in enumerate(scenario.aircraft)]
        #: the path guidance of the guided aircraft (its role array replaces the script's in the autopilots)
        self.guidance = Guidance.build(role, paths, [gains[a.name].guidance if a.name in starts else None
                                                     for a in scenario.aircraft])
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
                b.state, b.commands, self.phases, self.prev_phases, b.controls, self.guidance.args)

    def deviation(self, i: int) -> dict[str, float] | None:
        """Guided aircraft ``i``'s deviations from its path at the sensed step (SI, by
        :class:`~jsbsim_wake.control.guidance_layout.DEV` name); None if it is not guided."""
        if self.guidance.role[i] != RoleCode.GUIDED:
            return None
        return self.guidance.deviation(self._tel.aircraft, i)

    def relative_rate_mps(self, i: int, leader: int) -> np.ndarray:
        """Rate of aircraft i's position relative to its leader, leader heading frame, m/s."""
        return np.array(relative_rate_mps(self._tel.aircraft, i, leader))
