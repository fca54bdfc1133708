"""The engine's side of the live Foxglove view: a per-step sink that never makes the lockstep wait.

:meth:`LiveSink.update` copies the three telemetry arrays into row buffers
(three small memcpys, no allocation); every ``1 / rate_hz`` of simulated
time the block of rows goes to the server process
(:mod:`jsbsim_wake.live.server`) in one non-blocking pipe write.  If the pipe
cannot take it (the server is behind: a busy machine, a run far faster than
real time) the block is dropped and counted, never waited for; a block
written in part is completed at the next hand-off, and the blocks in between
are dropped.  All encoding happens in the server process.

Events (:meth:`LiveSink.event`: phase changes, why the run stopped) are not
dropped with the blocks; they wait for room.  At the end the last rows,
events and FINISH are written within a bounded time.  A server that dies
during the run ends the live view, not the run: the loss is counted, stated
in :meth:`LiveSink.close`'s stats, and the run goes on.
"""

from __future__ import annotations

import importlib.util
import json
import os
import select
import subprocess
import threading
import time
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.live.config import LiveConfig
from jsbsim_wake.record.metadata import LogLevel, RunMetadata
from jsbsim_wake.record.block_pipe import check_topic_names, enlarge_pipe, hello_fields
from jsbsim_wake.record.protocol import Frame, Reply, frame_bytes, rows_header, send_frame
from jsbsim_wake.record.process import start_child
from jsbsim_wake.telemetry import Telemetry

#: How long the server process may take to listen and declare its channels, s (it imports the SDK and numpy).
START_TIMEOUT_S = 60.0
#: How long :meth:`LiveSink.close` waits for the server process to exit before it is killed, s.
STOP_TIMEOUT_S = 10.0
#: Blocks handed over per second of WALL time at most: 4x real time at the default 30 Hz.  A run that goes
#: faster skips blocks (their rows are not even copied): no viewer follows that, and the server's encoding
#: would take a core from the engine.
MAX_BLOCKS_PER_WALL_S = 120.0
#: Blocks that may go in a burst after a slower stretch (jitter of a paced loop never skips one).
BURST_BLOCKS = 8.0
#: Events kept while the pipe is busy (the oldest are dropped beyond this).
MAX_PENDING_EVENTS = 1000
#: The pipe holds at least this many blocks (the server may lag that much before blocks are dropped).
PIPE_BLOCKS = 8
_HEADER_BYTES = 5 + 4  # frame kind + length, then the row count


@dataclass(frozen=True)
class LiveStats:
    """What the sink handed to the server during a run."""

    url: str
    blocks_sent: int
    blocks_dropped: int         #: the server was behind (pipe full), or gone
    server_lost: str | None     #: why the server stopped during the run, if it did
    blocks_skipped: int = 0     #: the run went faster than :data:`MAX_BLOCKS_PER_WALL_S`

    def text(self) -> str:
        skipped = (f", {self.blocks_skipped} skipped (faster than {MAX_BLOCKS_PER_WALL_S:g} blocks "
                   f"per second of wall time)" if self.blocks_skipped else "")
        lost = f"; the server stopped during the run: {self.server_lost}" if self.server_lost else ""
        return (f"served {self.url}: {self.blocks_sent} blocks handed over, "
                f"{self.blocks_dropped} dropped{skipped}{lost}")


def block_rows(dt_s: float, rate_hz: float) -> int:
    """Rows per block: steps of ``dt_s`` (s) per ``1 / rate_hz`` (Hz), at least 1."""
    return max(1, round(1.0 / (dt_s * rate_hz)))


class LiveProcess:
    """A server process started ahead of :meth:`LiveSink.open`, so that its start-up overlaps the engine's.

    It loads the SDK, numpy and the compiled kernel (about a second) and
    then waits for its run.  Hand it to :meth:`LiveSink.open` once;
    :meth:`close` stops it unused (idempotent).
    """

    def __init__(self) -> None:
        _require_sdk()
        self._process: subprocess.Popen | None = start_child("jsbsim_wake.live.server")

    def _take(self) -> subprocess.Popen:
        process, self._process = self._process, None
        if process is None:
            raise ValueError("live server process already used or closed")
        return process

    def close(self) -> None:
        if self._process is not None:
            _stop(self._take(), kill=True)

    def __enter__(self) -> "LiveProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LiveSink:
    """Serves one run live in Foxglove; open with :meth:`open`, then :meth:`update` once per step."""

    def __init__(self, config: LiveConfig, process: subprocess.Popen, port: int, telemetry: Telemetry,
                 rows_per_block: int) -> None:
        self.config = config
        self.port = port
        self._process = process
        self._fd = process.stdin.fileno()  # type: ignore[union-attr]
        self._rows_per_block = rows_per_block
        self._ac_buf = np.empty((rows_per_block, *telemetry.aircraft.shape))
        self._pair_buf = np.empty((rows_per_block, *telemetry.pairs.shape))
        self._fil_buf = np.empty((rows_per_block, *telemetry.filaments_ned_m.shape))
        self._row = 0
        self._pending: memoryview | None = None   # the unwritten tail of a frame
        self._sent = 0
        self._dropped = 0
        self._lost: str | None = None
        self._events: list[tuple[float, int, str]] = []   # waiting for room in the pipe
        self._closed = False
        self._skipped = 0
        self._take_block = True               # whether the block being filled will be handed over
        self._tokens = BURST_BLOCKS           # token bucket of MAX_BLOCKS_PER_WALL_S
        self._tokens_s = time.monotonic()

    @classmethod
    def open(cls, config: LiveConfig, *, telemetry: Telemetry, metadata: RunMetadata, dt_s: float,
             process: LiveProcess | None = None, vortices: bool = False) -> "LiveSink":
        """Start the server process and wait until it listens with every channel declared.

        ``metadata`` gives the start time (message log times are
        ``start_time_ns + t_s``, as in the recording), the spans and the phase
        names; ``dt_s`` is the step, s.  Raises :class:`InputError` naming the
        address when the server cannot listen there (the port is in use, the
        host is not this machine's) or an aircraft name cannot be a topic, and
        :class:`RunFault` when the server process does not start.  ``process``,
        started earlier with :class:`LiveProcess`, is used (or stopped, on
        error) instead of starting one now.  ``vortices``: declare the path wake's
        ``/aircraft/<name>/vortices`` and ``/scene/vortices`` (path mode), as the recording has them.
        """
        try:
            return cls._open(config, telemetry, metadata, dt_s, process, vortices)
        finally:
            if process is not None:
                process.close()      # a no-op once _open has taken it

    @classmethod
    def _open(cls, config: LiveConfig, telemetry: Telemetry, metadata: RunMetadata, dt_s: float,
              process: LiveProcess | None, vortices: bool = False) -> "LiveSink":
        _require_sdk()
        check_topic_names(telemetry.names)
        hello = {
            "host": config.host,
            "port": config.port,
            "server_name": f"jsbsim-wake {metadata.scenario_name}",
            # a block's first row is a visual row, as the recorder's (every k-th step from the first)
            **hello_fields(telemetry, metadata, block_rows(dt_s, config.rate_hz)),
            "vortices": bool(vortices),
        }
        child = start_child("jsbsim_wake.live.server") if process is None else process._take()
        try:
            send_frame(child.stdin.fileno(), Frame.HELLO, json.dumps(hello).encode())  # type: ignore[union-attr]
            answer = _read_line(child, START_TIMEOUT_S)
        except OSError:
            answer = b""
        except BaseException:     # Ctrl-C while waiting: leave no server behind
            _stop(child, kill=True)
            raise
        if not answer.startswith(Reply.READY):
            _stop(child, kill=True)
            if answer.startswith(Reply.ERROR):
                detail = answer.removeprefix(Reply.ERROR).strip().decode(errors="replace")
                raise InputError(f"foxglove server on {config.address}: {detail}")
            raise RunFault(f"foxglove server on {config.address}: the server process did not start")
        port = int(answer.split()[1])
        sink = cls(config, child, port, telemetry, block_rows(dt_s, config.rate_hz))
        sink._prepare_pipe()
        return sink

    def _prepare_pipe(self) -> None:
        block_bytes = 8 * (self._ac_buf.size + self._pair_buf.size + self._fil_buf.size) + _HEADER_BYTES
        enlarge_pipe(self._fd, max(1 << 16, PIPE_BLOCKS * block_bytes))
        os.set_blocking(self._fd, False)

    @property
    def url(self) -> str:
        """The address a Foxglove client opens (``ws://host:port``)."""
        host = f"[{self.config.host}]" if ":" in self.config.host else self.config.host
        return f"ws://{host}:{self.port}"

    @property
    def rows_per_block(self) -> int:
        return self._rows_per_block

    def update(self, telemetry: Telemetry) -> None:
        """Buffer the current step (hot path: three array copies; a non-blocking hand-off once per block)."""
        row = self._row
        if row == 0:
            self._take_block = self._admit()
        if self._take_block:
            self._ac_buf[row] = telemetry.aircraft
            self._pair_buf[row] = telemetry.pairs
            self._fil_buf[row] = telemetry.filaments_ned_m
        row += 1
        if row == self._rows_per_block:
            self._row = 0
            if self._take_block:
                self._hand_off(row)
            else:
                self._skipped += 1
        else:
            self._row = row

    def _admit(self) -> bool:
        """Whether the next block fits :data:`MAX_BLOCKS_PER_WALL_S` (a token bucket of :data:`BURST_BLOCKS`)."""
        now = time.monotonic()
        tokens = min(BURST_BLOCKS, self._tokens + (now - self._tokens_s) * MAX_BLOCKS_PER_WALL_S)
        self._tokens_s = now
        if tokens >= 1.0:
            self._tokens = tokens - 1.0
            return True
        self._tokens = tokens
        return False

    def event(self, t_s: float, level: LogLevel, message: str, aircraft: int | None = None) -> None:
        """Log an event at simulated time ``t_s`` (s) on ``/events``.

        Events are rare and tell what happened, so they are not dropped with
        the blocks: one the pipe cannot take now waits for the next hand-off
        (at most :data:`MAX_PENDING_EVENTS`, the oldest go first).
        """
        self._events.append((float(t_s), int(level), str(message)))
        if len(self._events) > MAX_PENDING_EVENTS:
            del self._events[0]
        self._send_events()

    def vortices(self, payload: bytes) -> None:
        """Offer one sampling of the generators' centrelines (dropped, like a block, when the pipe is busy)."""
        self._offer(frame_bytes(Frame.VORTICES, payload))

    #: Foxglove clients see the run end when it stops (jsbsim_wake.run_outputs)
    serves_clients = True

    def close(self, end: object = None) -> LiveStats:
        """Hand over the last rows and events, stop the server (its clients see the connection close); idempotent.

        Waits at most :data:`STOP_TIMEOUT_S` for the server to take them and
        as long again for it to exit.
        """
        if not self._closed:
            self._closed = True
            self._finish()
        return LiveStats(self.url, self._sent, self._dropped, self._lost, self._skipped)

    def __enter__(self) -> "LiveSink":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ pipe
    def _send_events(self) -> None:
        if self._events and self._offer(frame_bytes(Frame.EVENTS, json.dumps(self._events).encode())):
            self._events = []

    def _hand_off(self, rows: int) -> None:
        if self._events:
            self._send_events()
        frame = frame_bytes(Frame.BLOCK, rows_header(rows), self._ac_buf[:rows].tobytes(),
                       self._pair_buf[:rows].tobytes(), self._fil_buf[:rows].tobytes())
        if self._offer(frame):
            self._sent += 1
        else:
            self._dropped += 1

    def _offer(self, frame: bytes) -> bool:
        """Write ``frame`` now, or what the pipe takes of it; False (nothing written) if it is busy or gone."""
        if self._lost is not None:
            return False
        try:
            if self._pending is not None:
                written = os.write(self._fd, self._pending)
                self._pending = self._pending[written:] if written < len(self._pending) else None
                if self._pending is not None:
                    return False
            written = os.write(self._fd, frame)
        except BlockingIOError:
            return False
        except OSError as exc:       # the server process has gone
            self._lost = self._why_lost(exc)
            return False
        if written < len(frame):
            self._pending = memoryview(frame)[written:]
        return True

    def _why_lost(self, exc: OSError) -> str:
        code = self._process.poll()
        return f"exit status {code}" if code is not None else type(exc).__name__

    def _finish(self) -> None:
        """The frame in flight, the pending events, the last rows and FINISH, written within the stop timeout."""
        frames = [bytes(self._pending)] if self._pending is not None else []
        self._pending = None
        if self._events:
            frames.append(frame_bytes(Frame.EVENTS, json.dumps(self._events).encode()))
            self._events = []
        rows, self._row = (self._row if self._take_block else 0), 0
        if rows:
            frames.append(frame_bytes(Frame.BLOCK, rows_header(rows), self._ac_buf[:rows].tobytes(),
                                      self._pair_buf[:rows].tobytes(), self._fil_buf[:rows].tobytes()))
        frames.append(frame_bytes(Frame.FINISH))
        if self._lost is None:
            try:
                _write_within(self._fd, b"".join(frames), time.monotonic() + STOP_TIMEOUT_S)
                self._sent += bool(rows)
            except TimeoutError:
                self._lost = f"it did not read its last frames within {STOP_TIMEOUT_S:g} s"
            except OSError as exc:
                self._lost = self._why_lost(exc)
        if self._lost is not None:
            self._dropped += bool(rows)
            _stop(self._process, kill=True)
            return
        # The server lingers a moment for its clients and then exits by itself: do not make the run wait for that.
        threading.Thread(target=_stop, args=(self._process, False), name="live-server-reaper", daemon=True).start()


def _write_within(fd: int, data: bytes, deadline_s: float) -> None:
    """Write all of ``data`` to the non-blocking ``fd`` by ``deadline_s`` (monotonic); TimeoutError if not."""
    view = memoryview(data)
    while view:
        remaining = deadline_s - time.monotonic()
        if remaining <= 0 or not select.select([], [fd], [], remaining)[1]:
            raise TimeoutError
        try:
            view = view[os.write(fd, view):]
        except BlockingIOError:
            pass


def _require_sdk() -> None:
    if importlib.util.find_spec("foxglove") is None:
        raise InputError("foxglove live view: the Foxglove SDK is not installed "
                         "(pip install 'jsbsim-wake[live]')")


def _read_line(process: subprocess.Popen, timeout_s: float) -> bytes:
    """The child's next reply line, or b"" if it exits or says nothing within ``timeout_s``."""
    stream = process.stdout
    assert stream is not None
    deadline = time.monotonic() + timeout_s
    line = b""
    fd = stream.fileno()
    while not line.endswith(b"\n"):
        remaining = deadline - time.monotonic()
        if remaining <= 0 or not select.select([fd], [], [], remaining)[0]:
            return b""
        chunk = os.read(fd, 4096)
        if not chunk:
            return b""
        line += chunk
    return line.strip()


def _stop(process: subprocess.Popen, kill: bool) -> None:
    """Close the pipes and reap ``process`` (killed at once if ``kill``, else after :data:`STOP_TIMEOUT_S`)."""
    for stream in (process.stdin, process.stdout):
        try:
            stream.close()  # type: ignore[union-attr]
        except OSError:
            pass
    if kill:
        process.kill()
    try:
        process.wait(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
