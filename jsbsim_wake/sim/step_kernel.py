"""The compiled half of a step: everything between reading the states and writing the controls.

One call per step (:func:`sense_straight`) does, in this order::

    flat reads -> raw rows (io_layout) -> wake bridge (effective wind and
    rates, telemetry) -> script commands -> built-in autopilots -> flat writes

so that no Python runs per aircraft or per pair.  With the shared turbulence
field on, :func:`sense_straight_turbulent` (chosen when the run starts) adds
the field's wind and rates after the wake bridge
(:mod:`~jsbsim_wake.sim.turbulence_bridge`).  In path mode the bridge is
Python-driven (:class:`~jsbsim_wake.sim.path_bridge.PathBridge`), and the
loop calls :func:`control_step` after it instead.

Both return :class:`SENSE` flags: a script phase changed at this step (the
loop logs the event), a state is not a number (the loop stops the run after
recording the step).
"""

from __future__ import annotations

import math
from enum import IntEnum

from numba import njit

from jsbsim_wake.control.guidance import guidance_step
from jsbsim_wake.control.kernel import formation_autopilot_step
from jsbsim_wake.control.layout import CMD, RoleCode
from jsbsim_wake.sim.bridge import bridge_step
from jsbsim_wake.sim.io_layout import pack_controls, pack_wake, raw_from_reads
from jsbsim_wake.sim.script import script_commands
from jsbsim_wake.sim.telemetry import AC
from jsbsim_wake.sim.turbulence_bridge import turbulence_bridge


class SENSE(IntEnum):
    """Bits of what :func:`control_step` and :func:`sense_straight` return."""

    PHASE_CHANGED = 1
    NOT_FINITE = 2


@njit(cache=True)
def control_step(t_s, dt_s, rows, role_code, start_m, moves, n_moves, phase_starts_s, n_phases,
                 leader_starts_s, leader_commands, leader_phase_of, n_leader, leader_index,
                 reference, R_vl_from_ecef, gains, trim,
                 ap_state, commands, phases, prev_phases, controls, guidance, write_map, writes, gust_ned_fps,
                 rates_eff):
    """Script commands at ``t_s`` (s), every built-in autopilot, and the flat writes.

    ``rows``: telemetry (n, len(AC)); the commanded station (``AC.CMD_*``)
    and the phase (``AC.PHASE``, -1 for leaders) are written into it.  The
    script tables are :meth:`ScriptTables.kernel_args
    <jsbsim_wake.sim.script.ScriptTables.kernel_args>`; ``leader_index`` ..
    ``controls`` the :class:`~jsbsim_wake.control.pack.Autopilots` arrays
    (``reference``, ``R_vl_from_ecef``: the trailers' station references, see
    :func:`~jsbsim_wake.control.kernel.formation_autopilot_step`);
    ``phases``/``prev_phases`` (n,) int64.  ``guidance``: the path guidance's
    (role, path, gains, state) (:attr:`~jsbsim_wake.control.guidance_pack.Guidance.args`): its role
    array is the one the autopilots see (GUIDED aircraft are skipped by the
    formation kernel and flown by :func:`~jsbsim_wake.control.guidance.guidance_step`).
    ``writes`` receives the controls and the wake (``gust_ned_fps``,
    ``rates_eff``).  Returns :class:`SENSE` flags.
    """
    script_commands(t_s, role_code, start_m, moves, n_moves, phase_starts_s, n_phases,
                    leader_starts_s, leader_commands, leader_phase_of, n_leader, commands, phases)
    flags = 0
    for i in range(rows.shape[0]):
        if role_code[i] == RoleCode.TRAILER:
            rows[i, AC.CMD_X_M] = commands[i, CMD.X_M]
            rows[i, AC.CMD_Y_M] = commands[i, CMD.Y_M]
            rows[i, AC.CMD_Z_M] = commands[i, CMD.Z_M]
            rows[i, AC.PHASE] = phases[i]
        else:
            rows[i, AC.PHASE] = -1.0
        if phases[i] != prev_phases[i]:
            flags |= SENSE.PHASE_CHANGED
        for c in range(AC.N_M, AC.R_RAD_S + 1):
            if not math.isfinite(rows[i, c]):
                flags |= SENSE.NOT_FINITE
    role, path, guidance_gains, guidance_state = guidance
    formation_autopilot_step(rows, leader_index, role, reference, R_vl_from_ecef, gains, trim, ap_state,
                             commands, dt_s, controls)
    guidance_step(rows, role, path, guidance_gains, guidance_state, gains, trim, ap_state, dt_s, controls)
    pack_controls(controls, write_map, writes)
    pack_wake(gust_ned_fps, rates_eff, write_map, writes)
    return flags


@njit(cache=True)
def sense_straight(reads, read_map, raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m,
                   segments_b, w_alpha, w_beta, lengths_m, rate_terms, model_code, core_coefficient,
                   viscosity_m2_s, wake_on, filament_length_m, gust_ned_fps, rates_eff, tel, tel_pairs,
                   tel_fil, t_s, dt_s, role_code, start_m, moves, n_moves, phase_starts_s, n_phases,
                   leader_starts_s, leader_commands, leader_phase_of, n_leader, leader_index,
                   reference, R_vl_from_ecef, gains,
                   trim, ap_state, commands, phases, prev_phases, controls, guidance, write_map, writes):
    """The whole sensed half of a straight-mode step (see the module docstring)."""
    raw_from_reads(reads, read_map, raw)
    bridge_step(raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m, segments_b, w_alpha,
                w_beta, lengths_m, rate_terms, model_code, core_coefficient, viscosity_m2_s, wake_on,
                filament_length_m, leader_index, gust_ned_fps, rates_eff, tel, tel_pairs, tel_fil)
    return control_step(t_s, dt_s, tel, role_code, start_m, moves, n_moves, phase_starts_s, n_phases,
                        leader_starts_s, leader_commands, leader_phase_of, n_leader, leader_index,
                        reference, R_vl_from_ecef, gains,
                        trim, ap_state, commands, phases, prev_phases, controls, guidance, write_map, writes,
                        gust_ned_fps, rates_eff)


@njit(cache=True)
def sense_straight_turbulent(reads, read_map, raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m,
                             segments_b, w_alpha, w_beta, lengths_m, rate_terms, model_code, core_coefficient,
                             viscosity_m2_s, wake_on, filament_length_m, gust_ned_fps, rates_eff, tel,
                             tel_pairs, tel_fil, t_s, dt_s, role_code, start_m, moves, n_moves, phase_starts_s,
                             n_phases, leader_starts_s, leader_commands, leader_phase_of, n_leader,
                             leader_index,
                             reference, R_vl_from_ecef, gains, trim, ap_state, commands, phases, prev_phases,
                             controls, guidance,
                             write_map, writes, *turbulence):
    """:func:`sense_straight` with the shared turbulence field added to the wake before the writes.

    ``turbulence``: :attr:`TurbulenceBridge.args <jsbsim_wake.sim.turbulence_bridge.TurbulenceBridge.args>`.
    A kernel of its own, chosen when the run starts, so that a run without the
    shared field calls :func:`sense_straight` unchanged (bit-identical, no cost).
    """
    raw_from_reads(reads, read_map, raw)
    bridge_step(raw, origin_ecef_m, R_ned0_from_ecef, tips_b, effective_span_m, segments_b, w_alpha,
                w_beta, lengths_m, rate_terms, model_code, core_coefficient, viscosity_m2_s, wake_on,
                filament_length_m, leader_index, gust_ned_fps, rates_eff, tel, tel_pairs, tel_fil)
    turbulence_bridge(t_s, tel, gust_ned_fps, rates_eff, *turbulence)
    return control_step(t_s, dt_s, tel, role_code, start_m, moves, n_moves, phase_starts_s, n_phases,
                        leader_starts_s, leader_commands, leader_phase_of, n_leader, leader_index,
                        reference, R_vl_from_ecef, gains,
                        trim, ap_state, commands, phases, prev_phases, controls, guidance, write_map, writes,
                        gust_ned_fps, rates_eff)
