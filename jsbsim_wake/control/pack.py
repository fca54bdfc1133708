"""Set-up of the compiled autopilot's arrays (Python, once per run).

:func:`pack_gains` and :func:`pack_trim` turn the frozen gain and trim values
into the rows the kernel (:mod:`~.kernel`) reads; :func:`new_state` makes the
state it keeps.  Layouts: :mod:`~.layout`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from jsbsim_wake.control.gains import LeaderGains, PidGains, TrailerGains
from jsbsim_wake.control.kernel import reset_state
from jsbsim_wake.control.layout import (CMD, CTL, G, PID_LOOPS, REF, S, TR, LateralMode, PidTerm,
                                        ReferenceMode, RoleCode)
from jsbsim_wake.control.signals import LeaderCommand, TrimPoint
from jsbsim_wake.errors import InputError


def narrowed(g: PidGains, lo: float, hi: float) -> PidGains:
    """The same gains with the output range narrowed to ``[lo, hi]``.

    The loops add their output to a trim value: narrowing to what is left of
    the surface's or throttle's range lets the anti-windup see the true
    saturation.
    """
    return PidGains(kp=g.kp, ki=g.ki, kd=g.kd, i_limit=g.i_limit,
                    out_min=max(g.out_min, lo), out_max=min(g.out_max, hi))


def _loops(gains: LeaderGains | TrailerGains, trim: TrimPoint) -> dict[str, PidGains]:
    """Every PID loop of one aircraft as its kernel sees it, by ``PID_LOOPS`` name."""
    att, thr = gains.attitude, gains.throttle
    loops = {
        "roll": narrowed(att.roll, -1.0 - trim.aileron, 1.0 - trim.aileron),
        # the pitch PID's output is nose-up, i.e. minus the elevator delta
        "pitch": narrowed(att.pitch, trim.elevator - 1.0, trim.elevator + 1.0),
        # sideslip hold: the output is minus the rudder delta (nose right for
        # beta > 0); the integral trims out steady yawing moments
        "sideslip": PidGains(kp=att.sideslip_k, ki=att.sideslip_ki, i_limit=att.sideslip_i_limit,
                             out_min=trim.rudder - 1.0, out_max=trim.rudder + 1.0),
    }
    if isinstance(gains, LeaderGains):
        loops["speed"] = narrowed(gains.speed, thr.min - trim.throttle, thr.max - trim.throttle)
        loops["altitude"] = gains.altitude
        loops["heading"] = gains.heading
    else:
        loops["vertical"] = gains.vertical
        loops["lateral"] = gains.lateral
        loops["longitudinal"] = narrowed(gains.longitudinal, thr.min - trim.throttle,
                                         thr.max - trim.throttle)
    return loops


def role_of(gains: LeaderGains | TrailerGains) -> RoleCode:
    """The role whose control laws use these gains."""
    if isinstance(gains, LeaderGains):
        return RoleCode.LEADER
    if isinstance(gains, TrailerGains):
        return RoleCode.TRAILER
    raise TypeError(f"gains: expected LeaderGains or TrailerGains, got {type(gains).__name__}")


def pack_gains(gains: Sequence[LeaderGains | TrailerGains],
               trims: Sequence[TrimPoint]) -> np.ndarray:
    """Gains of every aircraft, shape (n, len(G)), in the telemetry's order.

    ``gains[i]`` is the role's section of the aircraft's file
    (``AircraftGains.leader`` or ``.trailer``); the role comes from its type
    (:func:`role_of`).  PID output limits are stored narrowed to the range
    left around ``trims[i]``, exactly as the loops see them.  The columns of
    the other role's loops are NaN.
    """
    if len(gains) != len(trims):
        raise InputError(f"pack_gains: {len(gains)} gain sets for {len(trims)} trim points")
    out = np.full((len(gains), len(G)), np.nan)
    for i, (g, trim) in enumerate(zip(gains, trims)):
        role_of(g)
        for loop, pid in _loops(g, trim).items():
            kp = PID_LOOPS[loop]
            for term, value in ((PidTerm.KP, pid.kp), (PidTerm.KI, pid.ki), (PidTerm.KD, pid.kd),
                                (PidTerm.I_LIMIT, pid.i_limit), (PidTerm.OUT_MIN, pid.out_min),
                                (PidTerm.OUT_MAX, pid.out_max)):
                out[i, kp + term] = value
        att, thr = g.attitude, g.throttle
        row = out[i]
        row[G.BANK_LIMIT_RAD] = att.bank_limit_rad
        row[G.PITCH_LIMIT_RAD] = att.pitch_limit_rad
        row[G.YAW_RATE_K] = att.yaw_rate_k
        row[G.ROLL_RATE_FF] = att.roll_rate_ff
        row[G.LOAD_FACTOR_ELEVATOR] = att.load_factor_elevator
        row[G.TURN_RUDDER] = att.turn_rudder
        row[G.THROTTLE_MIN] = thr.min
        row[G.THROTTLE_MAX] = thr.max
        row[G.THROTTLE_LOAD_FACTOR] = thr.load_factor
    return out


def pack_roles(gains: Sequence[LeaderGains | TrailerGains]) -> np.ndarray:
    """``Pilot.role_code``, shape (n,), int64."""
    return np.array([role_of(g) for g in gains], dtype=np.int64)


def pack_trim(trims: Sequence[TrimPoint]) -> np.ndarray:
    """Trim points of every aircraft, shape (n, len(TR))."""
    out = np.empty((len(trims), len(TR)))
    for i, t in enumerate(trims):
        for col in TR:
            out[i, col] = getattr(t, col.name.lower())
    return out


def root_of(i: int, leader_index: Sequence[int]) -> int:
    """The formation leader at the root of aircraft ``i``'s chain of leaders (``i`` for a leader)."""
    seen = {i}
    while leader_index[i] >= 0:
        i = int(leader_index[i])
        if i in seen:
            raise InputError(f"leader_index: the chain of leaders of aircraft {min(seen)} is a loop")
        seen.add(i)
    return i


def pack_reference(modes: Sequence[ReferenceMode], leader_index: Sequence[int],
                   gains: Sequence[LeaderGains | TrailerGains]) -> np.ndarray:
    """Each trailer's station reference, shape (n, len(REF)).

    ``modes[i]`` is the scenario's choice (leaders: ignored); the root is found
    from ``leader_index``; the predecessor weight is the trailer gains'
    ``predecessor_weight``.  Leaders' rows are PREDECESSOR, root itself, weight NaN.
    """
    n = len(modes)
    out = np.empty((n, len(REF)))
    for i, (mode, g) in enumerate(zip(modes, gains)):
        trailer = isinstance(g, TrailerGains)
        out[i, REF.MODE] = ReferenceMode(mode) if trailer else ReferenceMode.PREDECESSOR
        out[i, REF.ROOT] = root_of(i, leader_index)
        out[i, REF.PREDECESSOR_WEIGHT] = g.predecessor_weight if trailer else math.nan
    return out


def new_state(n_aircraft: int) -> np.ndarray:
    """Controller state of ``n_aircraft`` autopilots, as after a reset, (n, len(S))."""
    state = np.empty((n_aircraft, len(S)))
    reset_state(state)
    return state


def pack_leader_command(cmd: LeaderCommand, out: np.ndarray) -> None:
    """Write a :class:`LeaderCommand` into one ``commands`` row (shape (len(CMD),)).

    The columns of the lateral modes not in force are NaN.
    """
    out[CMD.AIRSPEED_MPS] = cmd.airspeed_mps
    out[CMD.ALTITUDE_M] = cmd.altitude_m
    out[CMD.HEADING_RAD] = out[CMD.TURN_RATE_RAD_S] = out[CMD.BANK_RAD] = math.nan
    if cmd.heading_rad is not None:
        out[CMD.LATERAL_MODE] = LateralMode.HEADING
        out[CMD.HEADING_RAD] = cmd.heading_rad
    elif cmd.turn_rate_rad_s is not None:
        out[CMD.LATERAL_MODE] = LateralMode.TURN_RATE
        out[CMD.TURN_RATE_RAD_S] = cmd.turn_rate_rad_s
    else:
        out[CMD.LATERAL_MODE] = LateralMode.BANK
        out[CMD.BANK_RAD] = cmd.bank_rad


def new_commands(n_aircraft: int) -> np.ndarray:
    """A ``commands`` array, (n, len(CMD)), all NaN until a script fills it."""
    return np.full((n_aircraft, len(CMD)), np.nan)


class Pilot(NamedTuple):
    """Every array :func:`~.kernel.autopilot_step` takes, for one run (one row per aircraft).

    role_code (n,) int64 (RoleCode); leader_index (n,) int64, -1 for a leader;
    reference (n, len(REF)): each trailer's station reference; R_vl_from_ecef (3, 3): the
    run's VL frame (positions relative to a chain's root); R_ned_from_ecef (n, 3, 3): each
    aircraft's local NED at the step (the step points it at its frames; a caller that fills
    rows by other means fills it, see :func:`~jsbsim_wake.physics.geodesy.R_ned_from_ecef`);
    gains (n, len(G)); trim (n, len(TR)); state (n, len(S)), updated by each step;
    commands (n, len(CMD)), filled by the script; controls (n, len(CTL)), written by each step.
    """

    role_code: npt.NDArray[np.int64]
    leader_index: npt.NDArray[np.int64]
    reference: npt.NDArray[np.float64]
    R_vl_from_ecef: npt.NDArray[np.float64]
    R_ned_from_ecef: npt.NDArray[np.float64]
    gains: npt.NDArray[np.float64]
    trim: npt.NDArray[np.float64]
    state: npt.NDArray[np.float64]
    commands: npt.NDArray[np.float64]
    controls: npt.NDArray[np.float64]


def build_pilot(gains: Sequence[LeaderGains | TrailerGains], trims: Sequence[TrimPoint],
                leader_index: Sequence[int] | np.ndarray, references: Sequence[ReferenceMode] | None = None,
                R_vl_from_ecef: np.ndarray | None = None, R_ned_from_ecef: np.ndarray | None = None) -> Pilot:
    """A :class:`Pilot` packed from each aircraft's role gains, trim point and leader (-1: none).

    ``references``: each trailer's :class:`ReferenceMode` (default all
    PREDECESSOR); any other needs ``R_vl_from_ecef``, the rotation of the
    frame the telemetry's ``N_M .. D_M`` are in.  ``leader_index``, when an int64
    array, is held (not copied); ``R_ned_from_ecef`` (n, 3, 3) likewise (default: zeros).
    """
    n = len(gains)
    if len(leader_index) != n:
        raise InputError(f"Pilot: {len(leader_index)} leader indices for {n} aircraft")
    roles = pack_roles(gains)
    for i, (role, k) in enumerate(zip(roles, leader_index)):
        if role == RoleCode.TRAILER and not (0 <= k < n and k != i):
            raise InputError(f"Pilot: trailer {i} has no valid leader (index {k})")
    if references is None:
        references = [ReferenceMode.PREDECESSOR] * n
    if len(references) != n:
        raise InputError(f"Pilot: {len(references)} references for {n} aircraft")
    leaders = [int(k) for k in leader_index]
    reference = pack_reference(references, leaders, gains)
    needs_frame = any(r != ReferenceMode.PREDECESSOR for r, role in zip(reference[:, REF.MODE], roles)
                      if role == RoleCode.TRAILER)
    if R_vl_from_ecef is None:
        if needs_frame:
            raise InputError("Pilot: a leader or blend reference needs R_vl_from_ecef")
        R_vl_from_ecef = np.full((3, 3), np.nan)
    if R_ned_from_ecef is None:
        R_ned_from_ecef = np.zeros((n, 3, 3))
    index = (leader_index if isinstance(leader_index, np.ndarray) and leader_index.dtype == np.int64
             else np.asarray(leaders, dtype=np.int64))
    return Pilot(role_code=roles, leader_index=index, reference=reference,
                 R_vl_from_ecef=np.ascontiguousarray(R_vl_from_ecef, dtype=np.float64),
                 R_ned_from_ecef=R_ned_from_ecef, gains=pack_gains(gains, trims), trim=pack_trim(trims),
                 state=new_state(n), commands=new_commands(n), controls=np.zeros((n, len(CTL))))


def empty_pilot(n: int) -> Pilot:
    """A :class:`Pilot` of ``n`` aircraft that flies nothing (the step before the autopilots exist)."""
    return Pilot(role_code=np.full(n, -1, dtype=np.int64), leader_index=np.full(n, -1, dtype=np.int64),
                 reference=np.zeros((n, len(REF))), R_vl_from_ecef=np.full((3, 3), np.nan),
                 R_ned_from_ecef=np.zeros((n, 3, 3)), gains=np.full((n, len(G)), np.nan),
                 trim=np.full((n, len(TR)), np.nan), state=new_state(n), commands=new_commands(n),
                 controls=np.zeros((n, len(CTL))))


__all__ = ["Pilot", "build_pilot", "empty_pilot", "narrowed", "new_commands", "new_state", "pack_gains", "pack_leader_command",
           "pack_reference", "pack_roles", "pack_trim", "role_of", "root_of"]
