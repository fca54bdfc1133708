"""The recorder the engine calls at every step.

Design: :meth:`Recorder.record` only copies the three telemetry arrays into
preallocated row buffers (three small memcpys, no allocation).  When a
simulated second's worth of rows is buffered, the raw bytes are written to a
writer process (:mod:`jsbsim_wake.record.writer`) through a pipe enlarged to
hold a whole block, so the hand-off returns at once; that process builds the
JSON messages, compresses and flushes one MCAP chunk per block.  JSON encoding
of ~10 messages per step costs far more than a co-simulation step, so it must
not run in the engine's process; on a second core it runs alongside the engine.

:meth:`Recorder.open` does not wait for the writer to start (importing numpy
and numba and loading the compiled kernel takes a few tenths of a second,
which then overlaps the engine's own start-up).  Everything bad input can
break is checked before the writer starts (:class:`InputError`); a writer
that fails later anyway (the directory vanished, the disk is full, it
crashed) is reported as :class:`RunFault`, with the writer's own message, at
the first hand-off, :meth:`Recorder.sync` or :meth:`Recorder.finish` after
the failure.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path
from types import TracebackType

import numpy as np

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.record.metadata import LogLevel, RunMetadata
from jsbsim_wake.record.protocol import Frame, Reply, rows_header, send_frame
from jsbsim_wake.sim.telemetry import Telemetry

#: Rows are handed to the writer (and a chunk is flushed) once per this much simulated time, s.
FLUSH_INTERVAL_S = 1.0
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
    step_rate_hz = 1.0 / dt_s
    if not (math.isfinite(record_rate_hz) and 0.0 < record_rate_hz <= step_rate_hz * (1 + 1e-9)):
        raise InputError(f"record_rate_hz: must be > 0 and <= the step rate {step_rate_hz:g} Hz, got {record_rate_hz}")
    every = round(step_rate_hz / record_rate_hz)
    if abs(every * record_rate_hz - step_rate_hz) > 1e-6 * step_rate_hz:
        raise InputError(
            f"record_rate_hz: must divide the step rate {step_rate_hz:g} Hz evenly, got {record_rate_hz}")
    return every


def start_child(module: str = "jsbsim_wake.record.writer") -> subprocess.Popen:
    """Start the writer process (or another child ``module`` fed the same way) with SIGINT ignored from its first instruction.

    The parent decides how a run ends (a Ctrl-C becomes the finish reason
    "interrupted"), so the writer must survive the SIGINT a terminal sends to
    the whole process group, also while it is still importing.  An ignored
    disposition survives exec and Python keeps it, so it is set around the
    spawn (only the main thread may set handlers; elsewhere the writer sets it
    itself as soon as it runs).
    """
    argv = [sys.executable, "-m", module]
    if threading.current_thread() is not threading.main_thread():
        return subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0, close_fds=True)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0, close_fds=True)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


class WriterProcess:
    """A writer process started ahead of :meth:`Recorder.open`.

    Its start-up (interpreter, numpy, numba, the compiled kernel: a few
    tenths of a second) then overlaps whatever the engine does before it can
    open the recorder (loading and trimming the FDMs).  Hand it to
    :meth:`Recorder.open` once; :meth:`close` stops it unused (idempotent).
    """

    def __init__(self) -> None:
        self._process: subprocess.Popen | None = start_child()

    def _take(self) -> subprocess.Popen:
        process, self._process = self._process, None
        if process is None:
            raise ValueError("writer process already used or closed")
        return process

    def close(self) -> None:
        """Stop the process if it was not used (it exits at the end of its input)."""
        if self._process is not None:
            _stop_unused(self._take())

    def __enter__(self) -> "WriterProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _stop_unused(process: subprocess.Popen) -> None:
    for stream in (process.stdin, process.stdout):
        try:
            stream.close()  # type: ignore[union-attr]
        except OSError:
            pass
    process.wait()


class Recorder:
    """Records one run to one MCAP file; open with :meth:`open`."""

    def __init__(self, path: Path, process: subprocess.Popen, telemetry: Telemetry,
                 every: int, rows_per_block: int) -> None:
        self._path = path
        self._process = process
        self._fd = process.stdin.fileno()  # type: ignore[union-attr]
        self._every = every
        self._countdown = 0
        n = telemetry.n_aircraft
        self._ac_buf = np.empty((rows_per_block, *telemetry.aircraft.shape))
        self._pair_buf = np.empty((rows_per_block, *telemetry.pairs.shape))
        self._fil_buf = np.empty((rows_per_block, *telemetry.filaments_ned_m.shape))
        self._rows_per_block = rows_per_block
        self._row = 0
        self._events: list[tuple[float, int, str]] = []
        self._finished = False
        self._n = n
        self._ready_pending = True  # the writer's READY (or ERROR) line has not been read yet
        self._fault: str | None = None  # set once the writer has said it cannot write the file

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, telemetry: Telemetry, metadata: RunMetadata,
             dt_s: float, record_rate_hz: float | None = None,
             writer: WriterProcess | None = None) -> "Recorder":
        """Start the writer process and write the file header and run metadata.

        Raises :class:`InputError` (before anything is written) when ``path``
        cannot be written, an aircraft name cannot serve as a topic name, or
        ``record_rate_hz`` does not divide ``1/dt_s``.  ``dt_s`` is the step, s;
        ``record_rate_hz`` None records every step.  Returns without waiting
        for the writer; if it cannot write the file after all, the first
        hand-off, :meth:`sync` or :meth:`finish` raises :class:`RunFault`
        naming the path and the writer's reason.  ``writer``, a process
        started earlier with :class:`WriterProcess`, is used (or, when
        InputError is raised, stopped) instead of starting one now.
        """
        try:
            return cls._open(Path(path), telemetry, metadata, dt_s, record_rate_hz, writer)
        except InputError:
            if writer is not None:
                writer.close()
            raise

    @classmethod
    def _open(cls, path: Path, telemetry: Telemetry, metadata: RunMetadata, dt_s: float,
              record_rate_hz: float | None, writer: WriterProcess | None) -> "Recorder":
        every = _decimation(dt_s, record_rate_hz)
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
            "metadata": {
                **metadata.to_record(),
                "dt_s": repr(float(dt_s)),
                "record_rate_hz": repr(rate_hz),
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
        process = start_child() if writer is None else writer._take()
        recorder = cls(path, process, telemetry, every, rows_per_block)
        recorder._enlarge_pipe()
        # The pipe holds the HELLO frame until the writer reads it; its READY is read at the first reply.
        try:
            recorder._send(Frame.HELLO, json.dumps(hello).encode())
        except RunFault:
            recorder._finished = True
            recorder._reap()
            raise
        return recorder

    def _enlarge_pipe(self) -> None:
        # A block must fit in the pipe so that the hand-off never waits for the writer.
        block_bytes = 8 * (self._ac_buf.size + self._pair_buf.size + self._fil_buf.size) + 64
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

    def record(self, telemetry: Telemetry) -> None:
        """Buffer the current step (hot path: three array copies; a hand-off once per simulated second)."""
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

    def event(self, t_s: float, level: LogLevel, message: str) -> None:
        """Log an event at simulated time ``t_s`` (s) on ``/events``; written with the next block."""
        self._events.append((float(t_s), int(level), str(message)))

    def sync(self) -> None:
        """Hand off what is buffered and wait until the writer has put it all in the file."""
        self._hand_off(self._row)
        self._row = 0
        self._send(Frame.SYNC)
        if self._read_reply() != Reply.SYNCED:
            raise RunFault(f"recorder: the writer process for {self._path} stopped")

    def finish(self, reason: str = "completed") -> None:
        """Write the remaining rows and the final status, close the file, stop the writer.

        Idempotent.  ``reason`` is free text ("completed", "interrupted",
        "diverged: ...").  Raises :class:`RunFault` if the writer did not confirm.
        """
        if self._finished:
            return
        self._finished = True
        try:
            self._hand_off(self._row, check=False)
            self._row = 0
            self._send(Frame.FINISH, reason.encode())
            confirmed = self._read_reply() == Reply.DONE
        finally:
            self._reap()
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

    def _hand_off(self, rows: int, check: bool = True) -> None:
        if check and self._finished:
            raise RunFault(f"recorder: {self._path} is already finished")
        if self._events:
            self._send(Frame.EVENTS, json.dumps(self._events).encode())
            self._events = []
        if rows:
            self._send(Frame.BLOCK, rows_header(rows), self._ac_buf[:rows].data,
                       self._pair_buf[:rows].data, self._fil_buf[:rows].data)

    def _send(self, kind: Frame, *payload: bytes | memoryview) -> None:
        if self._fault is not None:
            raise RunFault(self._fault)
        try:
            send_frame(self._fd, kind, *payload)
        except OSError:
            # the writer has gone; if it said why (it could not open the file), that is the news
            self._check_started()
            raise RunFault(f"recorder: the writer process for {self._path} died") from None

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

    def _reap(self) -> None:
        _stop_unused(self._process)
