"""The built-in autopilots of every aircraft, as the step loop flies them.

One :class:`~jsbsim_wake.control.pack.Pilot` (the compiled kernel's gains,
trim, state, commands and controls, one row per aircraft) and the run's
:class:`~jsbsim_wake.sim.script.ScriptTables`.  The guided aircraft (approach, departure,
crossing track: :mod:`jsbsim_wake.sim.procedures`) fly the path guidance,
``Pilot.guidance``; their rows of the Pilot are packed from their leader
gains, whose inner loops and speed loop the guidance flies.  The per-step work is the
control stage of :func:`~jsbsim_wake.sim.step_kernel.sense`; this class only
packs its structures.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from jsbsim_wake.control.guidance_layout import GuidanceMode
from jsbsim_wake.control.guidance_pack import build_guidance
from jsbsim_wake.control.layout import ReferenceMode, RoleCode
from jsbsim_wake.control.pack import Pilot, build_pilot
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.procedures import Procedures
from jsbsim_wake.sim.script import ScriptArrays, ScriptTables
from jsbsim_wake.telemetry import Telemetry


class BuiltinAutopilots:
    """Leader autopilot and station keepers of one episode (compiled)."""

    def __init__(self, scenario: Scenario, gains: dict, trims: dict, tables: ScriptTables,
                 telemetry: Telemetry, R_ned_from_ecef_all: np.ndarray,
                 procedures: Procedures | None = None) -> None:
        self.tables = tables
        self._tel = telemetry
        starts = procedures.starts if procedures is not None else {}
        role_gains = [gains[a.name].leader if a.role is Role.LEADER or a.name in starts else gains[a.name].trailer
                      for a in scenario.aircraft]
        paths = []
        for a in scenario.aircraft:
            path = starts[a.name].path if a.name in starts else None
            if path is not None and path.mode is GuidanceMode.CLIMB:
                path = replace(path, throttle=trims[a.name].throttle)     # climb at the trim's thrust
            paths.append(path)
        guidance = build_guidance(paths, [gains[a.name].guidance if a.name in starts else None
                                          for a in scenario.aircraft])
        references = [ReferenceMode[a.reference.name] for a in scenario.aircraft]
        # the telemetry's N, E, D are in the run's VL frame: NED at the origin
        R_vl = R_ned_from_ecef(telemetry.origin_lat_rad, telemetry.origin_lon_rad)
        #: the compiled kernel's arrays; its R_ned_from_ecef is ``R_ned_from_ecef_all`` (n, 3, 3), the step's frames'
        self.pilot: Pilot = build_pilot(role_gains, [trims[a.name] for a in scenario.aircraft],
                                        telemetry.leader_index, references, R_vl, R_ned_from_ecef_all,
                                        guidance)

    def deviation(self, i: int) -> dict[str, float] | None:
        """Guided aircraft ``i``'s deviations from its path at the sensed step (SI, by
        :class:`~jsbsim_wake.control.guidance_layout.DEV` name); None if it is not guided."""
        if self.pilot.role_code[i] != RoleCode.GUIDED:
            return None
        return self.pilot.guidance.deviation(self._tel.aircraft, i)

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
