"""The recorder the engine calls at every step.

Design: :meth:`Recorder.record` only copies the three telemetry arrays into
the current block buffer (three small memcpys, no allocation).  When a
simulated second's worth of rows is buffered, the block goes to a writer
process (:mod:`jsbsim_wake.record.writer`) through a non-blocking pipe
(:mod:`jsbsim_wake.record.handoff`): written at once when the pipe has room,
else queued and written a piece at a time by later :meth:`Recorder.record`
calls, from a pool of block buffers so that nothing queued is overwritten.
Only when :attr:`Recorder.max_queued_blocks` blocks are queued does the
engine wait (back-pressure, reported by :attr:`Recorder.backpressure`).
That process builds the messages, compresses and flushes one MCAP chunk per
block.  JSON encoding of ~10 messages per step costs far more than a
co-simulation step, so it must not run in the engine's process; on a second
core it runs alongside the engine.

The writer takes a few tenths of a second to start (numpy, numba, its
compiled kernel); a command that records starts it first thing
(:class:`~jsbsim_wake.record.process.EarlyWriter`) and hands it to
:meth:`Recorder.open`, which does not wait for it either.  Everything bad
input can break is checked before the writer is told anything
(:class:`InputError`); a writer that fails later anyway (the directory
vanished, the disk is full, it crashed or was killed) is reported as
:class:`RunFault`, with the writer's own message, at the first hand-off,
:meth:`Recorder.sync` or :meth:`Recorder.finish` after the failure.
:meth:`Recorder.finish` returns as soon as the writer confirms that the file
is complete and closed; the writer then exits on its own.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import re
import subprocess
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from types import TracebackType

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.record.handoff import BackPressure, PipeQueue, Slot, small_frame
from jsbsim_wake.record.metadata import LogLevel, RunMetadata
from jsbsim_wake.record.process import WriterProcess, close_pipes, start_writer
from jsbsim_wake.record.protocol import Frame, Reply
from jsbsim_wake.record.topics import VISUAL_TOPICS_TEXT
from jsbsim_wake.telemetry import Telemetry

__all__ = ["BackPressure", "FLUSH_INTERVAL_S", "DEFAULT_VISUAL_RATE_HZ", "QUEUE_BYTES", "Recorder", "WriterProcess"]

#: Rows are handed to the writer (and a chunk is flushed) once per this much simulated time, s.
FLUSH_INTERVAL_S = 1.0
#: Rate of the Foxglove visual topics (/tf, /scene, /aircraft/<name>/fix) unless chosen, Hz.
DEFAULT_VISUAL_RATE_HZ = 30.0
#: Telemetry the recorder may queue for a writer that is behind before the engine waits, bytes.
QUEUE_BYTES = 64 << 20
#: Fewest blocks that may be queued, whatever their size.
MIN_QUEUED_BLOCKS = 4
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
_F_SETPIPE_SZ = 1031  # Linux fcntl; absent elsewhere, then the default pipe size is used


def _check_path(path: Path) -> None:
    """Raise InputError unless ``path`` can be created or overwritten as a file."""
    if path.is_dir():
        raise InputError(f"{path}: is a directory")
    parent = path.parent
    if not parent.is_dir():
        raise InputError(f"{path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise InputError(f"{path}: not writable")


def _decimation(dt_s: float, record_rate_hz: float | None) -> int:
    """Record every n-th step; ``record_rate_hz`` must divide the step rate."""
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise InputError(f"dt_s: must be a finite number > 0, got {dt_s}")
    if record_rate_hz is None:
        return 1
    return _divisor("record_rate_hz", 1.0 / dt_s, "the step rate", record_rate_hz)


def _divisor(name: str, of_hz: float, what: str, rate_hz: float) -> int:
    """``of_hz / rate_hz`` when that is a whole number >= 1, else InputError naming ``name``."""
    if not (math.isfinite(rate_hz) and 0.0 < rate_hz <= of_hz * (1 + 1e-9)):
        raise InputError(f"{name}: must be > 0 and <= {what} {of_hz:g} Hz, got {rate_hz:g}")
    every = round(of_hz / rate_hz)
    if abs(every * rate_hz - of_hz) > 1e-6 * of_hz:
        raise InputError(f"{name}: must divide {what} {of_hz:g} Hz evenly, got {rate_hz:g}")
    return every


def visual_decimation(dt_s: float, every: int, visual_rate_hz: float | None) -> int:
    """Every how many recorded rows the visual topics are written.

    ``every``: the recording's step decimation (:func:`_decimation`).  A chosen
    ``visual_rate_hz`` must divide the step rate; at or above the recording
    rate the visual topics follow the recording, below it it must divide the
    recording rate too.  None: :data:`DEFAULT_VISUAL_RATE_HZ`, or the highest
    rate below it that divides the recording rate.
    """
    step_rate_hz = 1.0 / dt_s
    record_rate_hz = step_rate_hz / every
    if visual_rate_hz is None:
        k = max(1, math.ceil(record_rate_hz / DEFAULT_VISUAL_RATE_HZ - 1e-9))
        rows = round(record_rate_hz * FLUSH_INTERVAL_S)
        while rows % k and k < rows:  # a whole number of visual rows per block (and per second)
            k += 1
        return k
    _divisor("visual_rate_hz", step_rate_hz, "the step rate", visual_rate_hz)
    if visual_rate_hz >= record_rate_hz * (1 - 1e-9):
        return 1
    return _divisor("visual_rate_hz", record_rate_hz, "the recording rate", visual_rate_hz)


class Recorder:
    """Records one run to one MCAP file; open with :meth:`open`."""

    def __init__(self, path: Path, process: subprocess.Popen, telemetry: Telemetry,
                 every: int, rows_per_block: int, max_queued_blocks: int | None = None,
                 give_back: Callable[[subprocess.Popen], None] | None = None) -> None:
        self._path = path
        self._process = process
        self._fd = process.stdin.fileno()  # type: ignore[union-attr]
        self._every = every
        self._countdown = 0
        self._shapes = (telemetry.aircraft.shape, telemetry.pairs.shape, telemetry.filaments_ned_m.shape)
        self._rows_per_block = rows_per_block
        self._slots: list[Slot] = []
        self._use(self._new_slot())
        block_bytes = self._slot.buffer.nbytes
        self._max_queued = (max(MIN_QUEUED_BLOCKS, QUEUE_BYTES // block_bytes)
                            if max_queued_blocks is None else max(1, int(max_queued_blocks)))
        self._queue = PipeQueue(self._fd)
        self._pending = self._queue.pending  # tested on every recorded step: no call while empty
        self._waits = 0
        self._wait_s = 0.0
        self._row = 0
        self._events: list[tuple[float, int, str]] = []
        self._finished = False
        self._give_back = give_back   # see WriterProcess.give_back
        self._ready_pending = True  # the writer's READY (or ERROR) line has not been read yet
        self._fault: str | None = None  # set once the writer has said it cannot write the file

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, telemetry: Telemetry, metadata: RunMetadata,
             dt_s: float, record_rate_hz: float | None = None, visual_rate_hz: float | None = None,
             writer: WriterProcess | None = None, max_queued_blocks: int | None = None) -> "Recorder":
        """Start (or take) the writer process and send it the file header and run metadata.

        Raises :class:`InputError` (before anything is written) when ``path``
        cannot be written, an aircraft name cannot serve as a topic name, or
        ``record_rate_hz`` does not divide ``1/dt_s`` or ``visual_rate_hz``
        is not a valid rate (:func:`visual_decimation`).  ``dt_s`` is the
        step, s; ``record_rate_hz`` None records every step;
        ``visual_rate_hz`` None writes the Foxglove visual topics at
        :data:`DEFAULT_VISUAL_RATE_HZ`.  Returns without waiting for the
        writer; if it cannot write the file after all, the first hand-off,
        :meth:`sync` or :meth:`finish` raises :class:`RunFault` naming the
        path and the writer's reason.  ``writer``, a process started earlier
        (:class:`~jsbsim_wake.record.process.WriterProcess`), is used (or,
        when InputError is raised, stopped) instead of starting one now.
        ``max_queued_blocks`` bounds the blocks queued for a writer that is
        behind (default: :data:`QUEUE_BYTES` worth, at least
        :data:`MIN_QUEUED_BLOCKS`).
        """
        try:
            return cls._open(Path(path), telemetry, metadata, dt_s, record_rate_hz, visual_rate_hz, writer,
                             max_queued_blocks)
        except InputError:
            if writer is not None:
                writer.close()
            raise

    @classmethod
    def _open(cls, path: Path, telemetry: Telemetry, metadata: RunMetadata, dt_s: float,
              record_rate_hz: float | None, visual_rate_hz: float | None, writer: WriterProcess | None,
              max_queued_blocks: int | None) -> "Recorder":
        every = _decimation(dt_s, record_rate_hz)
        visual_every = visual_decimation(dt_s, every, visual_rate_hz)
        for name in telemetry.names:
            if not _NAME.match(name):
                raise InputError(f"aircraft name {name!r}: use letters, digits, '_', '.', '-' only")
        _check_path(path)
        rate_hz = 1.0 / (dt_s * every)
        rows_per_block = max(1, round(rate_hz * FLUSH_INTERVAL_S))
        hello = {
            "path": str(path.resolve()),
            "names": list(telemetry.names),
            "leader_index": [int(i) for i in telemetry.leader_index],
            "start_time_ns": metadata.start_time_ns,
            "spans_m": {k: float(v) for k, v in metadata.spans_m.items()},
            "phase_names": {k: list(v) for k, v in metadata.phase_names.items()},
            "visual_every": visual_every,
            "metadata": {
                **metadata.to_record(),
                "dt_s": repr(float(dt_s)),
                "record_rate_hz": repr(rate_hz),
                "visual_rate_hz": repr(rate_hz / visual_every),
                "visual_topics": VISUAL_TOPICS_TEXT,
                "aircraft": json.dumps([
                    {"name": n, "role": r, "leader_index": int(k)}
                    for n, r, k in zip(telemetry.names, telemetry.roles, telemetry.leader_index)
                ]),
                "origin_lat_rad": repr(float(telemetry.origin_lat_rad)),
                "origin_lon_rad": repr(float(telemetry.origin_lon_rad)),
                "origin_alt_m": repr(float(telemetry.origin_alt_m)),
                "filament_length_m": repr(float(telemetry.filament_length_m)),
                "world_frame": "world = ENU at the VL origin (x east, y north, z up); <name> = body FRD",
            },
        }
        give_back = None if writer is None else writer.give_back
        if give_back is not None:
            hello["serve_more"] = True      # after this file the writer waits for the next one
        process = start_writer() if writer is None else writer.take()
        recorder = cls(path, process, telemetry, every, rows_per_block, max_queued_blocks, give_back)
        recorder._enlarge_pipe()
        # The pipe holds the HELLO frame until the writer reads it; its READY is read at the first reply.
        try:
            recorder._write(small_frame(Frame.HELLO, json.dumps(hello).encode()))
        except RunFault:
            recorder._finished = True
            recorder._release(confirmed=False)
            raise
        return recorder

    def _enlarge_pipe(self) -> None:
        # Whole blocks in the pipe: the writer reads them as it gets to them, the engine rarely queues.
        block_bytes = self._slot.buffer.nbytes
        try:
            max_size = int(Path("/proc/sys/fs/pipe-max-size").read_text())
            fcntl.fcntl(self._fd, _F_SETPIPE_SZ, min(max_size, max(1 << 20, 2 * block_bytes)))
        except (OSError, ValueError):
            pass

    @property
    def path(self) -> Path:
        return self._path

    @property
    def writer_pid(self) -> int:
        """Process id of the writer process."""
        return self._process.pid

    @property
    def finished(self) -> bool:
        return self._finished

    @property
    def backpressure(self) -> BackPressure:
        """Hand-offs so far that waited for the writer, and the total wait, s."""
        return BackPressure(self._waits, self._wait_s)

    @property
    def max_queued_blocks(self) -> int:
        """Blocks that may wait for the pipe before a hand-off waits for the writer."""
        return self._max_queued

    @property
    def queued_blocks(self) -> int:
        """Blocks handed off that the pipe has not taken in full yet."""
        return sum(1 for _, slot in self._pending if slot >= 0)

    def record(self, telemetry: Telemetry) -> None:
        """Buffer the current step (hot path: three array copies; a hand-off once per simulated second).

        Never waits for the writer unless :attr:`max_queued_blocks` blocks are
        already queued (then :attr:`backpressure` counts the wait).
        """
        if self._countdown:
            self._countdown -= 1
            return
        self._countdown = self._every - 1
        row = self._row
        self._ac_buf[row] = telemetry.aircraft
        self._pair_buf[row] = telemetry.pairs
        self._fil_buf[row] = telemetry.filaments_ned_m
        row += 1
        if row == self._rows_per_block:
            self._row = 0
            self._hand_off(row)
        else:
            self._row = row
            if self._pending:
                self._pump()

    def event(self, t_s: float, level: LogLevel, message: str) -> None:
        """Log an event at simulated time ``t_s`` (s) on ``/events``; written with the next block."""
        self._events.append((float(t_s), int(level), str(message)))

    def sync(self) -> None:
        """Hand off what is buffered and wait until the writer has put it all in the file."""
        self._hand_off(self._row)
        self._row = 0
        self._write(small_frame(Frame.SYNC), drain=True)
        if self._read_reply() != Reply.SYNCED:
            raise RunFault(f"recorder: the writer process for {self._path} stopped")

    def finish(self, reason: str = "completed", status: Mapping[str, str] | None = None) -> None:
        """Write the remaining rows and the final status, and return once the writer says the file is closed.

        Idempotent.  ``reason`` is free text ("completed", "interrupted",
        "diverged: ...").  ``status``: more fields of the status metadata
        record (strings; the writer's own ``reason``, ``complete``, ``rows``
        ... take precedence).  Raises :class:`RunFault` if the writer did not
        confirm (it failed, died or was killed); what it wrote before stays
        readable.  The writer exits on its own after confirming.
        """
        if self._finished:
            return
        self._finished = True
        confirmed = False
        try:
            self._hand_off(self._row, check=False)
            self._row = 0
            finish = {"reason": reason, "status": {str(k): str(v) for k, v in (status or {}).items()}}
            self._write(small_frame(Frame.FINISH, json.dumps(finish).encode()), drain=True)
            confirmed = self._read_reply() == Reply.DONE
        finally:
            self._release(confirmed)
        if not confirmed:
            raise RunFault(f"recorder: the writer process exited before finishing {self._path}")

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc is None:
            self.finish("completed")
            return
        if isinstance(exc, KeyboardInterrupt):
            reason = "interrupted"
        elif isinstance(exc, RunFault):
            reason = exc.reason
        else:
            reason = f"error: {type(exc).__name__}: {exc}"
        try:
            self.finish(reason)
        except RunFault:
            pass  # the exception in flight is the one to report

    # ------------------------------------------------------------ hand-off
    def _new_slot(self) -> Slot:
        slot = Slot(len(self._slots), self._rows_per_block, self._shapes)
        self._slots.append(slot)
        return slot

    def _use(self, slot: Slot) -> None:
        self._slot = slot
        self._ac_buf, self._pair_buf, self._fil_buf = slot.views

    def _next_slot(self) -> Slot:
        """A block buffer not queued: a free one, a new one within the bound, or, waiting, the next one written."""
        free = self._queue.free
        if free:
            return self._slots[free.pop()]
        if len(self._slots) <= self._max_queued:
            return self._new_slot()
        start = time.perf_counter()
        self._waits += 1
        try:
            while not self._queue.pump():
                if free:
                    break
                self._queue.wait()
        finally:
            self._wait_s += time.perf_counter() - start
        return self._slots[free.pop()]

    def _hand_off(self, rows: int, check: bool = True) -> None:
        if check and self._finished:
            raise RunFault(f"recorder: {self._path} is already finished")
        if self._events:
            self._write(small_frame(Frame.EVENTS, json.dumps(self._events).encode()))
            self._events = []
        if rows:
            if self._fault is not None:
                raise RunFault(self._fault)
            slot = self._slot
            try:
                self._queue.put(slot.frame(rows), slot.index)
                self._use(self._next_slot())
            except OSError:
                self._writer_gone()

    def _write(self, frame: memoryview, drain: bool = False) -> None:
        """Queue a small frame (and with ``drain``, wait until the pipe has taken everything)."""
        if self._fault is not None:
            raise RunFault(self._fault)
        try:
            self._queue.put(frame)
            if drain:
                self._queue.drain()
        except OSError:
            self._writer_gone()

    def _pump(self) -> None:
        try:
            self._queue.pump()
        except OSError:
            self._writer_gone()

    def _writer_gone(self) -> None:
        """The pipe broke: the writer has gone; if it said why (it could not open the file), that is the news."""
        self._check_started()
        self._fault = f"recorder: the writer process for {self._path} died"
        raise RunFault(self._fault) from None

    def _check_started(self) -> None:
        """Consume the writer's start-up answer (once); RunFault with its message unless it is READY."""
        if not self._ready_pending:
            return
        self._ready_pending = False
        answer = self._readline()
        if answer != Reply.READY:
            detail = answer.removeprefix(Reply.ERROR).strip().decode(errors="replace")
            self._fault = f"recorder: cannot write {self._path}: {detail or 'the writer process failed to start'}"
            raise RunFault(self._fault)

    def _read_reply(self) -> bytes:
        """The next reply line, after the start-up answer."""
        self._check_started()
        return self._readline()

    def _readline(self) -> bytes:
        try:
            return self._process.stdout.readline().strip()  # type: ignore[union-attr]
        except (OSError, ValueError):  # ValueError: the stream is closed already
            return b""

    def _release(self, confirmed: bool) -> None:
        """Let the writer go: after its DONE it exits by itself (not waited for), else it is reaped now.

        A confirmed writer that serves more recordings goes back to its pool instead.
        """
        if confirmed and self._give_back is not None and self._process.poll() is None:
            os.set_blocking(self._fd, True)
            process, self._process = self._process, None
            self._give_back(process)
            return
        close_pipes(self._process)
        if confirmed:
            self._process.poll()
        else:
            self._process.wait()

    def __del__(self) -> None:
        # After its DONE the writer only has to exit (milliseconds), which finish() did not wait for:
        # reap it here so that it leaves no zombie and subprocess has nothing to warn about.
        process = getattr(self, "_process", None)
        if process is not None and self._finished and process.returncode is None:
            try:
                process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
