"""The sensed half of a step, compiled: the one function between the FDMs' reads and their writes.

:func:`sense` runs, in this order, on one :class:`~jsbsim_wake.sim.structures.Step`::

    1 read        flat reads -> SI telemetry and frames        (sim.read)
    2 couple      the wake on every receiver: straight or path  (sim.couple)
    3 turbulence  the shared field added, where it is on         (sim.turbulence_stage)
    4 control     script commands, then every built-in autopilot (sim.script, control.kernel)
    5 write       controls and wake into the flat writes         (sim.io_layout)

``stages`` (:class:`STAGE`) switches 2-4 (the solo probe couples only); 1 and 5
always run.  Returns :class:`SENSE` flags: a script phase changed at this step
(the loop logs the event), a state is not a number (the loop stops the run
after recording the step).  No Python runs per aircraft or per pair.
"""

from __future__ import annotations

from enum import IntEnum

from numba import njit

from jsbsim_wake.control.kernel import autopilot_step
from jsbsim_wake.control.layout import CMD, RoleCode
from jsbsim_wake.control.pack import Pilot
from jsbsim_wake.sim.couple import couple_path, couple_straight
from jsbsim_wake.sim.io_layout import pack_controls, pack_wake
from jsbsim_wake.sim.read import NOT_FINITE, read_states
from jsbsim_wake.sim.script import ScriptArrays, script_commands
from jsbsim_wake.sim.structures import SWITCH
from jsbsim_wake.sim.turbulence_stage import add_turbulence
from jsbsim_wake.telemetry import AC


class SENSE(IntEnum):
    """Bits of what :func:`sense` returns."""

    PHASE_CHANGED = 1
    NOT_FINITE = NOT_FINITE


class STAGE(IntEnum):
    """Bits of :func:`sense`'s ``stages``: the stages that may be off."""

    COUPLE = 1
    TURBULENCE = 2
    CONTROL = 4
    ALL = 7


@njit(cache=True)
def control_stage(t_s: float, dt_s: float, rows, script: ScriptArrays, pilot: Pilot) -> int:
    """Script commands at ``t_s`` (s), then every built-in autopilot's controls (into ``pilot.controls``).

    ``rows``: telemetry (n, len(AC)); the commanded station (``AC.CMD_*``) and the phase
    (``AC.PHASE``, -1 for leaders) are written into it.  Returns SENSE.PHASE_CHANGED if a
    phase changed.
    """
    commands, phases = pilot.commands, script.phases
    script_commands(t_s, script, commands, phases)
    flags = 0
    for i in range(rows.shape[0]):
        if script.role_code[i] == RoleCode.TRAILER:
            rows[i, AC.CMD_X_M] = commands[i, CMD.X_M]
            rows[i, AC.CMD_Y_M] = commands[i, CMD.Y_M]
            rows[i, AC.CMD_Z_M] = commands[i, CMD.Z_M]
            rows[i, AC.PHASE] = phases[i]
        else:
            rows[i, AC.PHASE] = -1.0
        if phases[i] != script.prev_phases[i]:
            flags |= SENSE.PHASE_CHANGED
    autopilot_step(rows, pilot, dt_s)
    return flags


@njit(cache=True)
def sense(step, t_s: float, dt_s: float, stages: int) -> int:
    """The sensed half of a step (see the module docstring) at run time ``t_s`` (s), step ``dt_s`` (s)."""
    flags = read_states(step.io, step.run, step.tel, step.frames)
    switches = step.run.switches
    if stages & STAGE.COUPLE:
        if switches[SWITCH.PATH] != 0:
            couple_path(step.run, step.frames, step.tel, step.receivers, step.wake, step.path)
        else:
            couple_straight(step.run, step.frames, step.tel, step.receivers, step.wake)
    if stages & STAGE.TURBULENCE and switches[SWITCH.TURBULENCE] != 0:
        add_turbulence(t_s, step.run, step.frames, step.tel.aircraft, step.turbulence, step.wake)
    if stages & STAGE.CONTROL:
        flags |= control_stage(t_s, dt_s, step.tel.aircraft, step.script, step.pilot)
        pack_controls(step.pilot.controls, step.io)
    pack_wake(step.wake, step.io)
    return flags
