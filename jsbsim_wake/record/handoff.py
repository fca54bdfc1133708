"""The recorder's side of the pipe: whole blocks handed off without blocking the engine.

Layout
------
A block is ``rows_per_block`` telemetry rows, each row the aircraft, pair and
filament arrays of one recorded step back to back (float64, C order).  It
lives in a *slot*, one preallocated buffer that also has room for the frame
header in front (:data:`HEAD_BYTES`, laid out so that the rows start 8-byte
aligned), so a full block goes to the pipe as one contiguous write with no
copy.  The recorder fills the slot through three strided views
(:class:`Slot`).

Hand-off
--------
The pipe's write end is non-blocking.  A finished block is queued
(:class:`PipeQueue`) and written as far as the pipe takes it; what is left
(the pipe is full while the writer starts or falls behind) is written by
later calls of :meth:`PipeQueue.pump`, which the recorder makes on each
recorded step while anything is queued.  A queued slot is not written to
again until the pipe has taken all of it.  The slots form a pool of at most
``max_queued + 1`` buffers (allocated as needed): when all are queued, the
recorder has to wait for the writer (back-pressure, counted and timed in
:class:`BackPressure`).  No thread is involved.
"""

from __future__ import annotations

import os
import select
import signal
from collections import deque
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.record.protocol import BLOCK_HEAD, Frame, frame, pack_block_head

#: Bytes in front of a slot's rows; the BLOCK frame's head ends exactly there.
HEAD_BYTES = 16
_HEAD_AT = HEAD_BYTES - BLOCK_HEAD.size
#: Longest single wait for the pipe to take more, s (then the writer is checked again).
_POLL_S = 0.25
_SIGINT = {signal.SIGINT}


@dataclass(frozen=True)
class BackPressure:
    """How often, and how long in total, the engine waited because the writer fell behind."""

    waits: int = 0          #: hand-offs that had to wait for a free block buffer
    seconds: float = 0.0    #: wall time spent waiting, s


class Slot:
    """One block buffer: frame head, then ``rows`` rows of (aircraft, pairs, filaments)."""

    def __init__(self, index: int, rows: int, shapes: tuple[tuple[int, ...], ...]) -> None:
        self.index = index
        sizes = [int(np.prod(s)) * 8 for s in shapes]
        self.row_bytes = sum(sizes)
        self.buffer = np.zeros(HEAD_BYTES + rows * self.row_bytes, dtype=np.uint8)
        self.views: list[np.ndarray] = []
        offset = HEAD_BYTES
        for shape, size in zip(shapes, sizes):
            inner = tuple(int(np.prod(shape[k + 1:])) * 8 for k in range(len(shape)))
            self.views.append(np.ndarray((rows, *shape), dtype=np.float64, buffer=self.buffer.data,
                                         offset=offset, strides=(self.row_bytes, *inner)))
            offset += size

    def frame(self, rows: int) -> memoryview:
        """The BLOCK frame of the first ``rows`` rows (head written now), ready for the pipe."""
        pack_block_head(self.buffer.data, _HEAD_AT, rows, rows * self.row_bytes)
        return memoryview(self.buffer)[_HEAD_AT:HEAD_BYTES + rows * self.row_bytes]


def small_frame(kind: Frame, payload: bytes = b"") -> memoryview:
    """A frame other than BLOCK, as one buffer."""
    return memoryview(frame(kind, payload))


class PipeQueue:
    """Frames waiting for the non-blocking pipe ``fd``, oldest first.

    ``pending`` (a deque of ``[remaining bytes, slot index or -1]``) is
    public so that the hot path can test it without a call; a slot index
    comes back through ``free`` once its frame is written in full.
    Errors of the pipe (the writer has gone: ``BrokenPipeError``) propagate
    as ``OSError``.
    """

    def __init__(self, fd: int) -> None:
        os.set_blocking(fd, False)
        self._fd = fd
        self.pending: deque[list] = deque()
        self.free: list[int] = []
        self._poll = select.poll()
        self._poll.register(fd, select.POLLOUT)

    def put(self, frame: memoryview, slot: int = -1) -> None:
        self.pending.append([frame, slot])
        self.pump()

    def pump(self) -> bool:
        """Write as much as the pipe takes now; True when nothing is left.

        SIGINT is held back meanwhile: a KeyboardInterrupt raised between a
        write and the bookkeeping of how much it wrote would make the next
        write repeat or skip bytes, and the writer would read garbage.
        """
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGINT)
        try:
            return self._write_pending()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)

    def _write_pending(self) -> bool:
        pending = self.pending
        while pending:
            head = pending[0]
            try:
                written = os.write(self._fd, head[0])
            except BlockingIOError:
                return False
            except InterruptedError:
                continue
            if written < len(head[0]):
                head[0] = head[0][written:]
                return False
            pending.popleft()
            if head[1] >= 0:
                self.free.append(head[1])
        return True

    def wait(self) -> None:
        """Block until the pipe takes more (or reports an error, which the next write raises)."""
        self._poll.poll(_POLL_S * 1000)

    def drain(self) -> None:
        """Write everything queued, waiting as needed."""
        while not self.pump():
            self.wait()
