"""The scripted commands of a run: trailer offsets with ramps, leader manoeuvres.

Trailer offsets: at each phase's ``at_s`` the command starts from where it is
and moves to ``to`` over ``ramp_s``, then holds.  The move follows a smooth
step, ``p = p0 + (p1 - p0) (3 u^2 - 2 u^3)`` with ``u = (t - t0)/ramp_s``, so
the commanded velocity (the station keeper's feed-forward) starts and ends at
zero instead of jumping; its peak is 1.5 times the mean speed of the move.
A phase with ``ramp_s = 0`` steps.

Live changes (a ground station's PARAM_SET, applied by the step loop between
two steps) enter through :meth:`TrailerScript.append_move` and
:meth:`LeaderScript.append_change`: they start at the given time from the
command in force, and a scripted phase that starts later still takes over at
its own time (from wherever the command then is).  They add no script phase.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, replace

import numpy as np

from jsbsim_wake.control.signals import LeaderCommand
from jsbsim_wake.scenario import AircraftConfig, LeaderPhase, OffsetUnit


@dataclass(frozen=True)
class _Move:
    t0_s: float
    duration_s: float
    p0_m: np.ndarray
    p1_m: np.ndarray


@dataclass
class TrailerScript:
    """Commanded offset (x behind, y right, z down; m) of one trailer against time."""

    start_m: np.ndarray
    moves: list[_Move]
    move_starts_s: list[float]
    phase_starts_s: list[float]
    phase_names: list[str]

    @classmethod
    def build(cls, cfg: AircraftConfig, leader_span_m: float) -> TrailerScript:
        scale = leader_span_m if cfg.unit is OffsetUnit.SPAN else 1.0
        start = np.asarray(cfg.start, float) * scale
        script = cls(start, [], [], [0.0], ["start"])
        for ph in cfg.trailer_script:
            # a phase that starts during a move takes over from where the command is
            here, _, _ = script.command(ph.at_s)
            script.moves.append(_Move(ph.at_s, ph.ramp_s, here.copy(), np.asarray(ph.to, float) * scale))
            script.move_starts_s.append(ph.at_s)
            script.phase_starts_s.append(ph.at_s)
            script.phase_names.append(ph.name)
        return script

    def append_move(self, t_s: float, to_m: np.ndarray, ramp_s: float) -> None:
        """From ``t_s`` on, move the command from where it is to ``to_m`` (m) over ``ramp_s`` (s)."""
        here, _, _ = self.command(t_s)
        k = bisect.bisect_right(self.move_starts_s, t_s)
        self.moves.insert(k, _Move(t_s, max(0.0, ramp_s), here.copy(), np.array(to_m, float)))
        self.move_starts_s.insert(k, t_s)
        # later moves start from wherever the command now is at their start
        for j in range(k + 1, len(self.moves)):
            later = self.moves[j]
            self.moves[j] = _Move(later.t0_s, later.duration_s, self._command_before(j, later.t0_s),
                                  later.p1_m)

    def _command_before(self, j: int, t_s: float) -> np.ndarray:
        """The offset at ``t_s`` from the moves before move ``j`` only, m."""
        if j == 0:
            return self.start_m.copy()
        m = self.moves[j - 1]
        if m.duration_s <= 0.0 or t_s >= m.t0_s + m.duration_s:
            return m.p1_m.copy()
        u = (t_s - m.t0_s) / m.duration_s
        return m.p0_m + (m.p1_m - m.p0_m) * (u * u * (3.0 - 2.0 * u))

    def target_m(self, t_s: float) -> np.ndarray:
        """Where the command in force at ``t_s`` is heading (the end of its move), m."""
        k = bisect.bisect_right(self.move_starts_s, t_s) - 1
        return self.start_m if k < 0 else self.moves[k].p1_m

    @property
    def offsets_m(self) -> np.ndarray:
        """The start and the end point of every move, (n + 1, 3)."""
        return np.array([self.start_m] + [m.p1_m for m in self.moves])

    def command(self, t_s: float) -> tuple[np.ndarray, np.ndarray, int]:
        """(offset m, rate m/s, phase index) at time t."""
        phase = bisect.bisect_right(self.phase_starts_s, t_s) - 1
        k = bisect.bisect_right(self.move_starts_s, t_s) - 1
        if k < 0:
            return self.start_m, np.zeros(3), phase
        m = self.moves[k]
        if m.duration_s <= 0.0 or t_s >= m.t0_s + m.duration_s:
            return m.p1_m, np.zeros(3), phase
        u = (t_s - m.t0_s) / m.duration_s
        d = m.p1_m - m.p0_m
        return (m.p0_m + d * (u * u * (3.0 - 2.0 * u)),
                d * (6.0 * u * (1.0 - u) / m.duration_s), phase)


@dataclass
class LeaderScript:
    """The leader's targets against time."""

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
