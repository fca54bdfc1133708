"""The writer process: turns blocks of telemetry into an MCAP file.

Started by :func:`~jsbsim_wake.record.process.start_writer` (entry point
:func:`jsbsim_wake.record.process.writer_main`, which calls :func:`main`); the
:class:`~jsbsim_wake.record.recorder.Recorder` talks to it over stdin/stdout
(:mod:`jsbsim_wake.record.protocol`).  A BLOCK payload is its row count, then
the rows, each the aircraft, pair and filament arrays of one step back to
back (:mod:`jsbsim_wake.record.handoff`).
It ignores SIGINT (the parent decides how a run ends and says so in FINISH);
if its stdin reaches EOF without FINISH the parent is gone, and the file is
finished with the status :data:`~jsbsim_wake.record.topics.LOST_PARENT_REASON`.
On FINISH it closes the file and only then answers DONE, so the parent may
use the file at once; the process then ends without interpreter teardown.

A thread drains stdin into a bounded queue so that the parent's block
hand-off is never held up by encoding; the bound applies back-pressure only
when the writer is more than :data:`QUEUE_BLOCKS` blocks behind.
"""

from __future__ import annotations

import json
import os
import queue
import signal
import sys
import threading
from datetime import datetime, timezone
from typing import Any, BinaryIO

import numpy as np

from jsbsim_wake import __version__
from jsbsim_wake.record import blockfmt
from jsbsim_wake.record.channels import log_message, message_encoding, schema_record
from jsbsim_wake.record.encode import RunLayout
from jsbsim_wake.record.encode_fast import EncodedBlock, FastBlockEncoder
from jsbsim_wake.record.mcap_file import McapFile, message_record
from jsbsim_wake.record.protocol import Frame, Reply, read_frame, split_rows
from jsbsim_wake.record.topics import (
    EVENTS_TOPIC,
    LOST_PARENT_REASON,
    RUN_METADATA_NAME,
    STATUS_METADATA_NAME,
    SchemaName,
)
from jsbsim_wake.telemetry import AC, PAIR

#: Frames the writer may hold in memory before the parent has to wait.
QUEUE_BLOCKS = 128


class McapRun:
    """One open run file in the writer process.

    The data topics are CDR under ros2msg schemas (:mod:`~jsbsim_wake.record.cdr`),
    the Foxglove topics JSON under their JSON Schemas.
    Blocks go through the compiled encoder (:mod:`~jsbsim_wake.record.encode_fast`)
    into :class:`~jsbsim_wake.record.mcap_file.McapFile` chunks.
    Events wait for the next chunk.
    """

    def __init__(self, stream: BinaryIO, hello: dict[str, Any]) -> None:
        self._stream = stream
        self._layout = RunLayout(
            names=tuple(hello["names"]),
            leader_index=tuple(int(i) for i in hello["leader_index"]),
            start_time_ns=int(hello["start_time_ns"]),
            spans_m={k: float(v) for k, v in hello["spans_m"].items()},
            phase_names={k: tuple(v) for k, v in hello["phase_names"].items()},
            visual_every=int(hello["visual_every"]),
        )
        n = self._layout.n_aircraft
        self._shapes = ((n, len(AC)), (n, n, len(PAIR)), (n, 2, 2, 3))
        self._row_floats = sum(int(np.prod(shape)) for shape in self._shapes)
        self._file = McapFile(stream, library=f"jsbsim-wake {__version__}")
        schema_ids = {s.value: self._file.add_schema(*schema_record(s)) for s in SchemaName}
        self._channels = {
            topic: self._file.add_channel(topic, message_encoding(SchemaName(schema)), schema_ids[schema])
            for topic, schema in self._layout.topics()
        }
        self._file.add_metadata(RUN_METADATA_NAME, hello["metadata"])
        self._encoder = FastBlockEncoder(self._layout, self._channels)
        self._encoder.warm_up()
        self._events: list[tuple[int, int, bytes]] = []  # (channel id, log ns, Message record)
        self._rows = 0
        self._last_t_s = float("nan")

    def write_block(self, payload: bytes) -> None:
        rows, data = split_rows(payload)
        table = np.frombuffer(data, dtype=np.float64, count=rows * self._row_floats).reshape(rows, self._row_floats)
        arrays = []
        column = 0
        for shape in self._shapes:
            width = int(np.prod(shape))
            arrays.append(np.ascontiguousarray(table[:, column:column + width]).reshape((rows, *shape)))
            column += width
        self._write_chunk(self._encoder.encode(*arrays, row0=self._rows))
        self._rows += rows
        self._last_t_s = float(arrays[0][-1, 0, AC.T_S])

    def _write_chunk(self, block: EncodedBlock | None) -> None:
        if self._events:
            events = _as_block(self._events)
            self._events = []
            if block is not None:
                shift = len(events.records)
                events = EncodedBlock(
                    memoryview(bytes(events.records) + bytes(block.records)),
                    np.concatenate((events.channel_ids, block.channel_ids)),
                    np.concatenate((events.log_ns, block.log_ns)),
                    np.concatenate((events.offsets, block.offsets + shift)))
            block = events
        if block is not None:
            self._file.write_chunk(block.records, block.channel_ids, block.log_ns, block.offsets)

    def write_events(self, payload: bytes) -> None:
        channel = self._channels[EVENTS_TOPIC]
        for t_s, level, message in json.loads(payload):
            t_ns = int(round(float(t_s) * 1e9)) + self._layout.start_time_ns
            self._events.append((channel, t_ns, message_record(channel, t_ns, log_message(t_ns, level, message))))

    def flush(self) -> None:
        self._write_chunk(None)
        self._stream.flush()

    def finish(self, reason: str, complete: bool, status: dict[str, str] | None = None) -> None:
        self._write_chunk(None)
        self._file.add_metadata(STATUS_METADATA_NAME, {
            **(status or {}),
            "reason": reason,
            "complete": "true" if complete else "false",
            "rows": str(self._rows),
            "end_t_s": repr(self._last_t_s),
            "finished_utc": datetime.now(timezone.utc).isoformat(),
        })
        self._file.finish()
        self._stream.flush()
        self._stream.close()


def _as_block(records: list[tuple[int, int, bytes]]) -> EncodedBlock:
    """An :class:`EncodedBlock` of (channel id, log ns, Message record) triples."""
    sizes = np.array([len(r) for _, _, r in records], dtype=np.int64)
    return EncodedBlock(
        memoryview(b"".join(r for _, _, r in records)),
        np.array([c for c, _, _ in records], dtype=np.int64),
        np.array([t for _, t, _ in records], dtype=np.int64),
        np.concatenate(([0], np.cumsum(sizes)[:-1])).astype(np.int64) if records else sizes,
    )


def _drain(stream: BinaryIO, frames: queue.Queue, more: bool) -> None:
    """Move frames from ``stream`` to ``frames`` until EOF (or, unless ``more``, the first FINISH)."""
    while True:
        frame = read_frame(stream)
        frames.put(frame)
        if frame is None or (frame[0] is Frame.FINISH and not more):
            return


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def serve(stdin: BinaryIO, reply_fd: int) -> int:
    """Serve runs: HELLO, then BLOCK/EVENTS/SYNC frames, then FINISH or EOF.

    After FINISH of a run whose HELLO asked for ``serve_more`` the writer
    waits for the next HELLO (a :class:`~jsbsim_wake.record.process.WriterPool`);
    EOF while it waits ends it normally.
    """

    def reply(line: bytes) -> None:
        try:
            os.write(reply_fd, line + b"\n")
        except BrokenPipeError:
            # the parent is gone before it read the reply: its stdin reaches EOF next, and the run
            # is finished as LOST_PARENT_REASON like any orphaned run (no traceback on its terminal)
            pass

    # A writer may be started long before its run is known (WriterProcess): get the kernel ready meanwhile.
    blockfmt.load_kernel()
    frames: queue.Queue = queue.Queue(maxsize=QUEUE_BLOCKS)
    drain: threading.Thread | None = None
    served = 0
    while True:
        if drain is None:
            first = read_frame(stdin)
        else:
            first = frames.get()
        if first is None or first[0] is not Frame.HELLO:
            return 0 if served else 1
        hello = json.loads(first[1])
        more = bool(hello.get("serve_more", False))
        try:
            stream = open(hello["path"], "wb")
        except OSError as exc:
            reply(Reply.ERROR + b" " + _one_line(exc).encode())
            return 2          # the recorder does not give a writer that failed back to its pool
        with stream:  # closed by McapRun.finish on the way out, or here on an error
            run = McapRun(stream, hello)
            reply(Reply.READY)
            if drain is None:
                drain = threading.Thread(target=_drain, args=(stdin, frames, more), daemon=True)
                drain.start()
            while True:
                frame = frames.get()
                if frame is None:
                    run.finish(LOST_PARENT_REASON, complete=False)
                    return 0
                kind, payload = frame
                if kind is Frame.BLOCK:
                    run.write_block(payload)
                elif kind is Frame.EVENTS:
                    run.write_events(payload)
                elif kind is Frame.SYNC:
                    run.flush()
                    reply(Reply.SYNCED)
                elif kind is Frame.FINISH:
                    finish = json.loads(payload)
                    run.finish(str(finish["reason"]), complete=True,
                               status={str(k): str(v) for k, v in finish.get("status", {}).items()})
                    reply(Reply.DONE)
                    break
        served += 1
        if not more:
            return 0


def main() -> int:
    """Serve one run on stdin/stdout; the exit status (the caller ends the process with it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Replies go to the original stdout; anything printed by accident goes to stderr instead.
    reply_fd = os.dup(1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    stdin = os.fdopen(os.dup(0), "rb", buffering=1 << 20)
    return serve(stdin, reply_fd)

