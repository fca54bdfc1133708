"""Replay a recorded run through the MAVLink streamer.

:class:`RunReplay` rebuilds the :class:`~jsbsim_wake.telemetry.Telemetry`
of a loaded :class:`~jsbsim_wake.record.reader.Run` (names, roles, origin from
the run metadata) and refills its ``aircraft`` rows, step by recorded step,
from the per-topic columns (state, wake, autopilot), so the live
:class:`~jsbsim_wake.mavlink.streamer.MavlinkStreamer` can send them exactly
as it would during the run.  ``pairs`` and ``filaments_ned_m`` stay NaN: the
stream does not carry them.

The time base is the recorded state times of the first aircraft, cut to the
times every aircraft's state topic reaches (a killed recording may end a
little earlier for one aircraft than for another).  Rows of other topics are
matched to it by exact time; a time a topic lacks leaves that topic's
columns NaN.  Rows are materialised in blocks, so memory stays bounded for a
long run.

The run file may name each aircraft's system id in its metadata,
:data:`SYSIDS_METADATA_KEY` (JSON object name -> id); :func:`sysids_metadata`
makes that entry for ``RunMetadata.extra``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.pacer import Pacer
from jsbsim_wake.mavlink.streamer import MavlinkStreamer
from jsbsim_wake.record.reader import Run
from jsbsim_wake.record.topics import (
    AUTOPILOT_COLUMNS,
    STATE_COLUMNS,
    WAKE_COLUMNS,
    AircraftTopic,
    field_name,
)
from jsbsim_wake.telemetry import AC, Telemetry

#: Run-metadata key of the recorded MAVLink system ids: JSON object, aircraft name -> id.
SYSIDS_METADATA_KEY = "mavlink_sysids"
#: Steps materialised at a time: (block, n_aircraft, len(AC)) float64.
BLOCK_STEPS = 2048

#: Telemetry columns each topic fills (``t_s`` of the wake/autopilot topics is only used to match rows).
_TOPIC_COLUMNS: tuple[tuple[AircraftTopic, tuple[AC, ...]], ...] = (
    (AircraftTopic.STATE, STATE_COLUMNS),
    (AircraftTopic.WAKE, WAKE_COLUMNS),
    (AircraftTopic.AUTOPILOT, AUTOPILOT_COLUMNS + (AC.PHASE,)),
)


def sysids_metadata(names: Sequence[str], sysids: Sequence[int]) -> dict[str, str]:
    """The run-metadata entry that records the system id of each aircraft."""
    return {SYSIDS_METADATA_KEY: json.dumps({n: int(s) for n, s in zip(names, sysids, strict=True)})}


def recorded_sysids(run: Run) -> dict[str, int] | None:
    """System ids recorded in the run metadata (name -> id), or None when there are none."""
    text = run.metadata.get(SYSIDS_METADATA_KEY)
    if text is None:
        return None
    item = f"{run.path}: run metadata {SYSIDS_METADATA_KEY}"
    try:
        table = json.loads(text)
    except json.JSONDecodeError:
        raise InputError(f"{item}: not JSON") from None
    if not isinstance(table, dict) or not all(
            isinstance(v, int) and not isinstance(v, bool) for v in table.values()):
        raise InputError(f"{item}: expected an object of integer ids")
    return {str(k): int(v) for k, v in table.items()}


def _metadata_float(run: Run, key: str, default: float | None = None) -> float:
    text = run.metadata.get(key)
    if text is None:
        if default is not None:
            return default
        raise InputError(f"{run.path}: run metadata has no {key}")
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{run.path}: run metadata {key} {text!r} is not a number") from None
    if not math.isfinite(value) and default is None:
        raise InputError(f"{run.path}: run metadata {key} is not finite")
    return value


def telemetry_for(run: Run) -> Telemetry:
    """An empty (all-NaN) Telemetry with the run's aircraft and origin."""
    if not run.names:
        raise InputError(f"{run.path}: the run metadata lists no aircraft")
    return Telemetry(
        names=run.names, roles=run.roles, leader_index=run.leader_index,
        origin_lat_rad=_metadata_float(run, "origin_lat_rad"),
        origin_lon_rad=_metadata_float(run, "origin_lon_rad"),
        origin_alt_m=_metadata_float(run, "origin_alt_m"),
        filament_length_m=_metadata_float(run, "filament_length_m", default=math.nan),
    )


def _match_rows(times_s: np.ndarray, topic_t_s: np.ndarray) -> np.ndarray:
    """For each time of ``times_s`` (sorted), the row of ``topic_t_s`` at exactly that time, or -1."""
    rows = np.full(times_s.size, -1, dtype=np.int64)
    if topic_t_s.size == 0:
        return rows
    order = np.argsort(topic_t_s, kind="stable")
    sorted_t = topic_t_s[order]
    at = np.minimum(np.searchsorted(sorted_t, times_s), sorted_t.size - 1)
    hit = sorted_t[at] == times_s
    rows[hit] = order[at[hit]]
    return rows


@dataclass(frozen=True)
class _Source:
    """Where one aircraft's columns of one topic come from: source row per step (-1: none)."""

    aircraft: int
    rows: np.ndarray                                   #: shape (n_steps,), int64
    columns: tuple[tuple[int, np.ndarray], ...]        #: (AC column, 1-D source array)


class RunReplay:
    """The recorded steps of a run as successive states of one Telemetry."""

    def __init__(self, run: Run) -> None:
        """Raise InputError when the run has no aircraft, no origin or no state rows."""
        self.run = run
        self.telemetry = telemetry_for(run)
        self.times_s = self._time_base(run)
        self._sources = self._plan(run, self.times_s)
        # an aircraft without an autopilot topic flies no script (a leader): phase -1, as live
        self._no_script = [i for i, name in enumerate(run.names)
                           if "t_s" not in run.topic(name, AircraftTopic.AUTOPILOT)]

    @staticmethod
    def _time_base(run: Run) -> np.ndarray:
        ends = []
        for name in run.names:
            t_s = run.topic(name, AircraftTopic.STATE).get("t_s", np.empty(0))
            t_s = t_s[np.isfinite(t_s)]
            if t_s.size == 0:
                raise InputError(f"{run.path}: no recorded state of aircraft {name!r}")
            ends.append(float(t_s.max()))
        base = np.unique(run.topic(run.names[0], AircraftTopic.STATE)["t_s"])   # sorted, finite first
        return base[np.isfinite(base) & (base <= min(ends))]

    @staticmethod
    def _plan(run: Run, times_s: np.ndarray) -> tuple[_Source, ...]:
        sources = []
        for index, name in enumerate(run.names):
            for kind, columns in _TOPIC_COLUMNS:
                table = run.topic(name, kind)
                if "t_s" not in table:
                    continue
                present = tuple((int(c), np.asarray(table[field_name(c)], dtype=float))
                                for c in columns if field_name(c) in table)
                sources.append(_Source(index, _match_rows(times_s, table["t_s"]), present))
        return tuple(sources)

    @property
    def n_steps(self) -> int:
        return int(self.times_s.size)

    @property
    def duration_s(self) -> float:
        """Simulated time spanned by the replayed steps, s."""
        return float(self.times_s[-1] - self.times_s[0]) if self.n_steps else 0.0

    def _block(self, start: int, stop: int) -> np.ndarray:
        block = np.full((stop - start, self.telemetry.n_aircraft, len(AC)), np.nan)
        for source in self._sources:
            rows = source.rows[start:stop]
            have = rows >= 0
            picked = rows[have]
            for column, values in source.columns:
                block[have, source.aircraft, column] = values[picked]
        block[:, self._no_script, int(AC.PHASE)] = -1.0
        return block

    def frames(self, block_steps: int = BLOCK_STEPS) -> Iterator[Telemetry]:
        """Yield :attr:`telemetry` filled with each recorded step in turn (the same object).

        ``block_steps`` steps are materialised at a time (memory vs. per-block overhead).
        """
        if block_steps < 1:
            raise InputError(f"block_steps: must be >= 1, got {block_steps}")
        rows = self.telemetry.aircraft
        for start in range(0, self.n_steps, block_steps):
            block = self._block(start, min(start + block_steps, self.n_steps))
            for step in block:
                rows[:] = step
                yield self.telemetry


@dataclass(frozen=True)
class ReplayResult:
    """What a replay did."""

    steps: int          #: recorded steps handed to the streamer
    last_t_s: float     #: simulation time of the last of them, s (NaN if none)


def stream_replay(replay: RunReplay, streamer: MavlinkStreamer, speed: float = 1.0,
                  on_step: Callable[[int, float], None] | None = None) -> ReplayResult:
    """Hand every recorded step to ``streamer``, paced at ``speed`` (0: no pacing).

    ``on_step(step, t_s)`` is called after each step (progress, tests).
    A KeyboardInterrupt propagates; the caller closes the streamer.
    """
    if not (math.isfinite(speed) and speed >= 0.0):
        raise InputError(f"speed: must be a finite number >= 0, got {speed}")
    pacer = Pacer(speed) if speed > 0.0 else None
    steps, t_s = 0, math.nan
    t_column = int(AC.T_S)
    for telemetry in replay.frames():
        t_s = telemetry.aircraft.item(0, t_column)
        if pacer is not None:
            pacer.pace(t_s)
        streamer.update(telemetry)
        steps += 1
        if on_step is not None:
            on_step(steps - 1, t_s)
    return ReplayResult(steps=steps, last_t_s=t_s)

