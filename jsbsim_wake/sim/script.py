"""The scripted commands of a run: trailer offsets with ramps, leader manoeuvres.

Built once from the scenario as compiled tables, one row per aircraft
(:meth:`ScriptTables.build`); at each step :func:`script_commands` fills the
autopilots' ``commands`` array (:class:`~jsbsim_wake.control.layout.CMD`)
and each aircraft's phase index for a time ``t_s``, from Python or from
another ``@njit`` function.

Trailers: a table of moves per aircraft (:class:`MOVE`).  At each phase's
``at_s`` the command starts from where it is (``P0``) and moves to ``to``
(``P1``) over ``ramp_s``, then holds.  The move follows a smooth step,
``p = p0 + (p1 - p0) (3 u^2 - 2 u^3)`` with ``u = (t - t0) / ramp_s``, so the
commanded velocity ``(p1 - p0) 6 u (1 - u) / ramp_s`` (the station keeper's
feed-forward) starts and ends at zero instead of jumping; its peak is 1.5
times the mean speed of the move.  A phase with ``ramp_s = 0`` steps.  The
table has spare rows: :meth:`ScriptTables.append_move` adds a move at run
time (a ground station moving a trailer live), starting from the command at
that moment, exactly as the scenario's own phases are added (they go through
the same method).

Leaders: a table of commands (``CMD``'s leader columns, from
:class:`LeaderScript`) and their start times; the one in force is the last
that has started.

Phase index: the number of phases started by ``t_s`` minus one, where the
phase list is ``start`` (at 0 s) followed by the scripted phases (leaders:
their script's; trailers: one per move).  The names are in
``trailer_phase_names`` / ``leader_phase_names``.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import IntEnum
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from numba import njit

from jsbsim_wake.control.layout import CMD, RoleCode
from jsbsim_wake.control.pack import new_commands, pack_leader_command
from jsbsim_wake.control.signals import LeaderCommand
from jsbsim_wake.errors import InputError
from jsbsim_wake.scenario import AircraftConfig, LeaderPhase, OffsetUnit, Role


@dataclass
class LeaderScript:
    """The leader's targets against time: the scenario's phases and any live changes.

    The Python list is the source of truth; :class:`ScriptTables` packs it
    into the compiled table (again after every live change).
    """

    phases: tuple[LeaderPhase, ...]
    commands: list[LeaderCommand]
    starts_s: list[float]
    phase_of: list[int]                 #: script phase index of each command (0 = start)
    explicit: list[frozenset[str]]      #: command fields each entry set itself (the rest are inherited)

    @classmethod
    def build(cls, cfg: AircraftConfig, airspeed_mps: float, altitude_m: float) -> LeaderScript:
        speed, alt, heading, turn = airspeed_mps, altitude_m, cfg.heading_rad, None
        commands = [LeaderCommand(airspeed_mps=speed, altitude_m=alt, heading_rad=heading)]
        starts = [0.0]
        explicit = [frozenset(("airspeed_mps", "altitude_m", "lateral"))]
        for ph in cfg.leader_script:
            explicit.append(frozenset(
                name for name, value in (("airspeed_mps", ph.airspeed_mps), ("altitude_m", ph.altitude_m),
                                         ("lateral", ph.heading_rad if ph.heading_rad is not None
                                          else ph.turn_rate_rad_s))
                if value is not None))
            speed = ph.airspeed_mps if ph.airspeed_mps is not None else speed
            alt = ph.altitude_m if ph.altitude_m is not None else alt
            if ph.heading_rad is not None:
                heading, turn = ph.heading_rad, None
            elif ph.turn_rate_rad_s is not None:
                turn = ph.turn_rate_rad_s
            commands.append(LeaderCommand(airspeed_mps=speed, altitude_m=alt,
                                          heading_rad=None if turn is not None else heading,
                                          turn_rate_rad_s=turn))
            starts.append(ph.at_s)
        return cls(cfg.leader_script, commands, starts, list(range(len(commands))), explicit)

    @property
    def phase_names(self) -> list[str]:
        return ["start"] + [p.name for p in self.phases]

    def command(self, t_s: float) -> tuple[LeaderCommand, int]:
        """(the command in force at t, its script phase index)."""
        k = bisect.bisect_right(self.starts_s, t_s) - 1
        return self.commands[k], self.phase_of[k]

    def append_change(self, t_s: float, *, airspeed_mps: float | None = None,
                      altitude_m: float | None = None, heading_rad: float | None = None) -> None:
        """From ``t_s`` on, fly the given target(s) (a heading ends a turn-rate mode).

        Later scripted phases keep what they set themselves and inherit the
        new value for the rest, as if the change had been scripted.
        """
        changes: dict[str, float | None] = {}
        if airspeed_mps is not None:
            changes["airspeed_mps"] = airspeed_mps
        if altitude_m is not None:
            changes["altitude_m"] = altitude_m
        if heading_rad is not None:
            changes.update(heading_rad=heading_rad, turn_rate_rad_s=None, bank_rad=None)
        if not changes:
            return
        fields = frozenset(_group(name) for name in changes)
        k = bisect.bisect_right(self.starts_s, t_s)
        self.commands.insert(k, replace(self.commands[k - 1], **changes))
        self.starts_s.insert(k, t_s)
        self.phase_of.insert(k, self.phase_of[k - 1])
        self.explicit.insert(k, fields)
        for j in range(k + 1, len(self.commands)):
            # a later entry that sets a field itself ends the inheritance of that field
            changes = {name: value for name, value in changes.items() if _group(name) not in self.explicit[j]}
            if not changes:
                break
            self.commands[j] = replace(self.commands[j], **changes)


def _group(field_name: str) -> str:
    """The LeaderCommand fields a phase sets together: the lateral mode is one."""
    return "lateral" if field_name in ("heading_rad", "turn_rate_rad_s", "bank_rad") else field_name


#: Rows of each trailer's move table left free for moves added at run time.
SPARE_MOVES = 256
#: Rows of each leader's command table left free for live changes.
SPARE_LEADER_CHANGES = 64


class MOVE(IntEnum):
    """Columns of one trailer move (leader heading frame: x behind, y right, z down)."""

    T0_S = 0            #: start, s
    DURATION_S = 1      #: ramp time, s (0: a step)
    P0_X_M = 2          #: where the command was at T0_S, m
    P0_Y_M = 3
    P0_Z_M = 4
    P1_X_M = 5          #: where it goes, m
    P1_Y_M = 6
    P1_Z_M = 7


@njit(cache=True)
def _bisect_right(a: np.ndarray, n: int, x: float) -> int:
    """Python's ``bisect.bisect_right(a[:n], x)``."""
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if x < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


class ScriptArrays(NamedTuple):
    """The compiled view of :class:`ScriptTables` (same arrays, same meaning), and the phases.

    phases, prev_phases (n,) int64: each aircraft's script phase at the sensed step and at
    the one before (-1 at the start; the step loop logs the changes and catches up).
    """

    role_code: npt.NDArray[np.int64]
    start_m: npt.NDArray[np.float64]
    moves: npt.NDArray[np.float64]
    n_moves: npt.NDArray[np.int64]
    phase_starts_s: npt.NDArray[np.float64]
    n_phases: npt.NDArray[np.int64]
    leader_starts_s: npt.NDArray[np.float64]
    leader_commands: npt.NDArray[np.float64]
    leader_phase_of: npt.NDArray[np.int64]
    n_leader: npt.NDArray[np.int64]
    phases: npt.NDArray[np.int64]
    prev_phases: npt.NDArray[np.int64]


@njit(cache=True)
def trailer_command(t_s: float, i: int, script: ScriptArrays, commands_out: np.ndarray) -> int:
    """Write trailer ``i``'s commanded offset and rate at ``t_s`` into ``commands_out[i]``; its phase."""
    start_m, moves, n_moves = script.start_m, script.moves, script.n_moves
    phase_starts_s, n_phases = script.phase_starts_s, script.n_phases
    phase = _bisect_right(phase_starts_s[i], n_phases[i], t_s) - 1
    k = _bisect_right(moves[i, :, MOVE.T0_S], n_moves[i], t_s) - 1
    out = commands_out[i]
    if k < 0:
        out[CMD.X_M], out[CMD.Y_M], out[CMD.Z_M] = start_m[i, 0], start_m[i, 1], start_m[i, 2]
        out[CMD.X_RATE_MPS] = out[CMD.Y_RATE_MPS] = out[CMD.Z_RATE_MPS] = 0.0
        return phase
    m = moves[i, k]
    duration = m[MOVE.DURATION_S]
    if duration <= 0.0 or t_s >= m[MOVE.T0_S] + duration:
        out[CMD.X_M], out[CMD.Y_M], out[CMD.Z_M] = m[MOVE.P1_X_M], m[MOVE.P1_Y_M], m[MOVE.P1_Z_M]
        out[CMD.X_RATE_MPS] = out[CMD.Y_RATE_MPS] = out[CMD.Z_RATE_MPS] = 0.0
        return phase
    u = (t_s - m[MOVE.T0_S]) / duration
    shape = u * u * (3.0 - 2.0 * u)
    slope = 6.0 * u * (1.0 - u) / duration
    dx = m[MOVE.P1_X_M] - m[MOVE.P0_X_M]
    dy = m[MOVE.P1_Y_M] - m[MOVE.P0_Y_M]
    dz = m[MOVE.P1_Z_M] - m[MOVE.P0_Z_M]
    out[CMD.X_M] = m[MOVE.P0_X_M] + dx * shape
    out[CMD.Y_M] = m[MOVE.P0_Y_M] + dy * shape
    out[CMD.Z_M] = m[MOVE.P0_Z_M] + dz * shape
    out[CMD.X_RATE_MPS] = dx * slope
    out[CMD.Y_RATE_MPS] = dy * slope
    out[CMD.Z_RATE_MPS] = dz * slope
    return phase


@njit(cache=True)
def leader_command(t_s: float, i: int, script: ScriptArrays, commands_out: np.ndarray) -> int:
    """Write leader ``i``'s command in force at ``t_s`` into ``commands_out[i]``; its phase."""
    leader_starts_s, leader_commands = script.leader_starts_s, script.leader_commands
    leader_phase_of, n_leader = script.leader_phase_of, script.n_leader
    k = _bisect_right(leader_starts_s[i], n_leader[i], t_s) - 1
    # before the first start (t < 0) the Python list index -1 took the last command
    row = k if k >= 0 else n_leader[i] - 1
    src = leader_commands[i, row]
    out = commands_out[i]
    out[CMD.AIRSPEED_MPS] = src[CMD.AIRSPEED_MPS]
    out[CMD.ALTITUDE_M] = src[CMD.ALTITUDE_M]
    out[CMD.LATERAL_MODE] = src[CMD.LATERAL_MODE]
    out[CMD.HEADING_RAD] = src[CMD.HEADING_RAD]
    out[CMD.TURN_RATE_RAD_S] = src[CMD.TURN_RATE_RAD_S]
    out[CMD.BANK_RAD] = src[CMD.BANK_RAD]
    return leader_phase_of[i, k] if k >= 0 else k


@njit(cache=True)
def script_commands(t_s: float, script: ScriptArrays, commands_out: np.ndarray, phases_out: np.ndarray) -> None:
    """Every aircraft's command (``commands_out`` (n, len(CMD))) and phase (``phases_out`` (n,) int64) at ``t_s``."""
    for i in range(script.role_code.shape[0]):
        if script.role_code[i] == RoleCode.TRAILER:
            phases_out[i] = trailer_command(t_s, i, script, commands_out)
        else:
            phases_out[i] = leader_command(t_s, i, script, commands_out)


def empty_script_arrays(n: int) -> ScriptArrays:
    """The script of ``n`` aircraft with no commands (the step before the scripts exist)."""
    return ScriptArrays(np.full(n, -1, dtype=np.int64), np.zeros((n, 3)), np.zeros((n, 0, len(MOVE))),
                        np.zeros(n, np.int64), np.zeros((n, 1)), np.zeros(n, np.int64), np.zeros((n, 1)),
                        np.zeros((n, 1, len(CMD))), np.zeros((n, 1), np.int64), np.zeros(n, np.int64),
                        np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64))


@dataclass
class ScriptTables:
    """The scripts of every aircraft of a run; arrays are (n_aircraft, ...) in the telemetry's order.

    Trailer rows of the leader tables and leader rows of the trailer tables
    are unused (counts 0).
    """

    role_code: np.ndarray            #: (n,) int64, RoleCode
    start_m: np.ndarray              #: (n, 3) trailer offset before any move, m
    moves: np.ndarray                #: (n, capacity, len(MOVE)); rows past n_moves unused
    n_moves: np.ndarray              #: (n,) int64
    phase_starts_s: np.ndarray       #: (n, capacity + 1) trailer phase starts, s (0 first)
    n_phases: np.ndarray             #: (n,) int64
    leader_starts_s: np.ndarray      #: (n, n_leader_max) leader phase starts, s (0 first)
    leader_commands: np.ndarray      #: (n, n_leader_max, len(CMD)) leader columns filled
    leader_phase_of: np.ndarray      #: (n, n_leader_max) int64 script phase of each leader command
    n_leader: np.ndarray             #: (n,) int64
    trailer_phase_names: list[list[str]]   #: per aircraft (empty for leaders)
    leader_phase_names: list[list[str]]    #: per aircraft (empty for trailers)
    leader_scripts: dict[int, LeaderScript] = field(default_factory=dict)   #: the leaders' sources

    @classmethod
    def build(cls, aircraft: Sequence[AircraftConfig], leader_span_m: Mapping[str, float],
              leader_airspeed_mps: float, leader_altitude_m: float,
              spare_moves: int = SPARE_MOVES) -> ScriptTables:
        """Tables of the scenario's ``aircraft``.

        ``leader_span_m``: span of each trailer's leader by trailer name, m
        (offsets in ``unit = "span"`` scale by it).  The leaders start at
        ``leader_airspeed_mps`` and ``leader_altitude_m`` on their heading.
        """
        n = len(aircraft)
        roles = np.array([RoleCode.LEADER if a.role is Role.LEADER else RoleCode.TRAILER
                          for a in aircraft], dtype=np.int64)
        capacity = max([len(a.trailer_script) for a in aircraft] + [0]) + int(spare_moves)
        leader_scripts = {i: LeaderScript.build(a, leader_airspeed_mps, leader_altitude_m)
                          for i, a in enumerate(aircraft) if a.role is Role.LEADER}
        n_leader_max = max([len(s.commands) for s in leader_scripts.values()] + [1]) + SPARE_LEADER_CHANGES
        tables = cls(
            role_code=roles, start_m=np.full((n, 3), np.nan),
            moves=np.full((n, capacity, len(MOVE)), np.nan), n_moves=np.zeros(n, np.int64),
            phase_starts_s=np.full((n, capacity + 1), np.nan), n_phases=np.zeros(n, np.int64),
            leader_starts_s=np.full((n, n_leader_max), np.nan),
            leader_commands=np.full((n, n_leader_max, len(CMD)), np.nan),
            leader_phase_of=np.full((n, n_leader_max), -1, np.int64),
            n_leader=np.zeros(n, np.int64),
            trailer_phase_names=[[] for _ in range(n)], leader_phase_names=[[] for _ in range(n)])
        for i, a in enumerate(aircraft):
            if a.role is Role.LEADER:
                tables.leader_scripts[i] = leader_scripts[i]
                tables.leader_phase_names[i] = list(leader_scripts[i].phase_names)
                tables.pack_leader(i)
                continue
            scale = leader_span_m[a.name] if a.unit is OffsetUnit.SPAN else 1.0
            tables.start_m[i] = np.asarray(a.start, float) * scale
            tables.phase_starts_s[i, 0] = 0.0
            tables.n_phases[i] = 1
            tables.trailer_phase_names[i] = ["start"]
            for ph in a.trailer_script:
                tables.append_move(i, ph.at_s, np.asarray(ph.to, float) * scale, ph.ramp_s, ph.name)
        return tables

    @property
    def n_aircraft(self) -> int:
        return int(self.role_code.shape[0])

    @property
    def capacity(self) -> int:
        """Rows of each trailer's move table."""
        return int(self.moves.shape[1])

    def evaluate(self, t_s: float, commands_out: np.ndarray, phases_out: np.ndarray) -> None:
        """:func:`script_commands` on these tables."""
        script_commands(t_s, self.arrays, commands_out, phases_out)

    @functools.cached_property
    def arrays(self) -> ScriptArrays:
        """The tables as the step takes them (the same arrays: edits show at the next step)."""
        n = self.n_aircraft
        return ScriptArrays(self.role_code, self.start_m, self.moves, self.n_moves, self.phase_starts_s,
                            self.n_phases, self.leader_starts_s, self.leader_commands, self.leader_phase_of,
                            self.n_leader, np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64))

    def pack_leader(self, i: int) -> None:
        """Leader ``i``'s compiled rows from its :class:`LeaderScript` (after a live change too)."""
        script = self.leader_scripts[i]
        if len(script.commands) > self.leader_starts_s.shape[1]:
            raise InputError(f"leader change of aircraft {i}: the command table is full "
                             f"({self.leader_starts_s.shape[1]} entries)")
        n = len(script.commands)
        for k, (t0, cmd, ph) in enumerate(zip(script.starts_s, script.commands, script.phase_of)):
            self.leader_starts_s[i, k] = t0
            pack_leader_command(cmd, self.leader_commands[i, k])
            self.leader_phase_of[i, k] = ph
        self.n_leader[i] = n

    def change_leader(self, i: int, t_s: float, **targets: float | None) -> None:
        """A live change of leader ``i``'s targets from ``t_s`` on (:meth:`LeaderScript.append_change`)."""
        self.leader_scripts[i].append_change(t_s, **targets)
        self.pack_leader(i)

    def target_m(self, i: int, t_s: float) -> np.ndarray:
        """Where trailer ``i``'s command in force at ``t_s`` is heading (the end of its move), m."""
        self._check_trailer(i)
        n = int(self.n_moves[i])
        k = bisect.bisect_right(list(self.moves[i, :n, MOVE.T0_S]), t_s) - 1
        if k < 0:
            return self.start_m[i].copy()
        return self.moves[i, k, MOVE.P1_X_M:MOVE.P1_Z_M + 1].copy()

    def insert_move(self, i: int, t_s: float, to_m: Sequence[float] | np.ndarray, ramp_s: float) -> None:
        """A live move of trailer ``i``: from ``t_s`` on, go from where the command is to ``to_m``.

        Unlike :meth:`append_move` it is no new phase (the recording's phase
        list stays as the scenario gives it), and it may come before scripted
        moves still to start: those then start from wherever the command is
        at their own start, as if the live move had been scripted.
        """
        self._check_trailer(i)
        to = np.asarray(to_m, dtype=float)
        if to.shape != (3,) or not np.isfinite(to).all():
            raise InputError(f"move of aircraft {i}: to_m must be 3 finite metres, got {to_m!r}")
        if not (math.isfinite(ramp_s) and ramp_s >= 0.0 and math.isfinite(t_s)):
            raise InputError(f"move of aircraft {i}: need finite t_s and ramp_s >= 0, got {t_s}, {ramp_s}")
        n = int(self.n_moves[i])
        if n >= self.capacity:
            raise InputError(f"move of aircraft {i}: the move table is full ({self.capacity} moves)")
        here, _, _ = self.trailer_offset(i, t_s)
        k = bisect.bisect_right(list(self.moves[i, :n, MOVE.T0_S]), t_s)
        rows = self.moves[i].copy()
        rows[k + 1:n + 1] = rows[k:n]
        rows[k, MOVE.T0_S] = t_s
        rows[k, MOVE.DURATION_S] = ramp_s
        rows[k, MOVE.P0_X_M:MOVE.P0_Z_M + 1] = here
        rows[k, MOVE.P1_X_M:MOVE.P1_Z_M + 1] = to
        scratch = new_commands(self.n_aircraft)
        counts = self.n_moves.copy()
        for j in range(k + 1, n + 1):
            # a later move starts from the command the moves before it give at its start
            counts[i] = j
            work = self.moves.copy()
            work[i] = rows
            trailer_command(float(rows[j, MOVE.T0_S]), i,
                            self.arrays._replace(moves=work, n_moves=counts), scratch)
            rows[j, MOVE.P0_X_M:MOVE.P0_Z_M + 1] = scratch[i, CMD.X_M:CMD.Z_M + 1]
        # between two steps: the rows, then the count
        self.moves[i] = rows
        self.n_moves[i] = n + 1

    def trailer_offset(self, i: int, t_s: float) -> tuple[np.ndarray, np.ndarray, int]:
        """(offset m, rate m/s, phase) of trailer ``i`` at ``t_s``, each offset/rate shape (3,)."""
        self._check_trailer(i)
        out = new_commands(self.n_aircraft)
        phase = trailer_command(float(t_s), i, self.arrays, out)
        return (out[i, CMD.X_M:CMD.Z_M + 1].copy(), out[i, CMD.X_RATE_MPS:CMD.Z_RATE_MPS + 1].copy(),
                phase)

    def offsets_m(self, i: int) -> np.ndarray:
        """Trailer ``i``'s start and the end point of every move, (n_moves + 1, 3), m."""
        self._check_trailer(i)
        ends = self.moves[i, :self.n_moves[i], MOVE.P1_X_M:MOVE.P1_Z_M + 1]
        return np.vstack([self.start_m[i][None], ends])

    def append_move(self, i: int, t_s: float, to_m: Sequence[float] | np.ndarray,
                    ramp_s: float, name: str = "move") -> int:
        """Add a move of trailer ``i``: from ``t_s`` on, go from where the command is to ``to_m``.

        ``to_m``: (x behind, y right, z down) in the leader's heading frame,
        m; ``ramp_s``: duration of the smooth step, s (0: a step).  The move
        is a new phase named ``name``.  ``t_s`` must not be before the last
        phase's start.  Returns the new phase index.  Raises
        :class:`InputError` for a bad value or a full table.
        """
        self._check_trailer(i)
        to = np.asarray(to_m, dtype=float)
        if to.shape != (3,) or not np.isfinite(to).all():
            raise InputError(f"move of aircraft {i}: to_m must be 3 finite metres, got {to_m!r}")
        if not (math.isfinite(ramp_s) and ramp_s >= 0.0):
            raise InputError(f"move of aircraft {i}: ramp_s must be >= 0, got {ramp_s}")
        last_start = self.phase_starts_s[i, self.n_phases[i] - 1]
        if not (math.isfinite(t_s) and t_s >= last_start):
            raise InputError(f"move of aircraft {i}: t_s must be >= {last_start} "
                             f"(the last phase's start), got {t_s}")
        k = int(self.n_moves[i])
        if k >= self.capacity:
            raise InputError(f"move of aircraft {i}: the move table is full ({self.capacity} moves)")
        here, _, _ = self.trailer_offset(i, t_s)
        row = self.moves[i, k]
        row[MOVE.T0_S] = t_s
        row[MOVE.DURATION_S] = ramp_s
        row[MOVE.P0_X_M:MOVE.P0_Z_M + 1] = here
        row[MOVE.P1_X_M:MOVE.P1_Z_M + 1] = to
        self.phase_starts_s[i, self.n_phases[i]] = t_s
        # the counts last: a compiled reader sees the move whole or not at all
        self.n_moves[i] = k + 1
        self.n_phases[i] += 1
        self.trailer_phase_names[i].append(name)
        return int(self.n_phases[i] - 1)

    def _check_trailer(self, i: int) -> None:
        if not (0 <= i < self.n_aircraft) or self.role_code[i] != RoleCode.TRAILER:
            raise InputError(f"aircraft {i}: not a trailer")


class TrailerScript:
    """One trailer's rows of a :class:`ScriptTables` (a view: moves appended later show)."""

    def __init__(self, tables: ScriptTables, index: int) -> None:
        tables._check_trailer(index)
        self.tables = tables
        self.index = index

    @classmethod
    def build(cls, cfg: AircraftConfig, leader_span_m: float,
              spare_moves: int = SPARE_MOVES) -> TrailerScript:
        """The script of one trailer alone (leader span in m, for ``unit = "span"``)."""
        return cls(ScriptTables.build((cfg,), {cfg.name: leader_span_m}, math.nan, math.nan,
                                      spare_moves), 0)

    @property
    def phase_names(self) -> list[str]:
        return self.tables.trailer_phase_names[self.index]

    @property
    def offsets_m(self) -> np.ndarray:
        """The start and the end point of every move, (n + 1, 3), m."""
        return self.tables.offsets_m(self.index)

    def command(self, t_s: float) -> tuple[np.ndarray, np.ndarray, int]:
        """(offset m, rate m/s, phase index) at time t (each vector shape (3,))."""
        return self.tables.trailer_offset(self.index, t_s)

    def append_move(self, t_s: float, to_m: Sequence[float] | np.ndarray, ramp_s: float,
                    name: str = "move") -> int:
        """:meth:`ScriptTables.append_move` for this trailer (a new phase)."""
        return self.tables.append_move(self.index, t_s, to_m, ramp_s, name)

    def insert_move(self, t_s: float, to_m: Sequence[float] | np.ndarray, ramp_s: float) -> None:
        """:meth:`ScriptTables.insert_move` for this trailer (a live move, no new phase)."""
        self.tables.insert_move(self.index, t_s, to_m, ramp_s)

    def target_m(self, t_s: float) -> np.ndarray:
        """:meth:`ScriptTables.target_m` for this trailer."""
        return self.tables.target_m(self.index, t_s)


__all__ = ["MOVE", "SPARE_MOVES", "LeaderScript", "ScriptTables", "TrailerScript", "leader_command",
           "script_commands", "trailer_command"]
