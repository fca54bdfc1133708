"""Framing between the recorder (parent) and its writer process (child).

Parent -> child, on the child's stdin: frames of ``kind`` (1 byte) +
``length`` (uint32, little endian) + payload (the parent builds them in
:mod:`jsbsim_wake.record.handoff`).  Child -> parent, on the child's
stdout: one ASCII line per reply.  Reading stdin to EOF without a FINISH frame
means the parent died.
"""

from __future__ import annotations

import os
import struct
from enum import IntEnum
from typing import BinaryIO

_HEADER = struct.Struct("<BI")
_ROWS = struct.Struct("<I")
#: The head of a BLOCK frame: frame head, then the row count that starts its payload.
BLOCK_HEAD = struct.Struct("<BII")


class Frame(IntEnum):
    """Kinds of parent -> child frames."""

    HELLO = 1    #: JSON: run layout, metadata record, path
    BLOCK = 2    #: uint32 rows, then the rows: each the float64 aircraft, pair and filament arrays of one step
    EVENTS = 3   #: JSON list of [t_s, level, message]
    SYNC = 4     #: empty; the child answers ``synced`` once everything before it is on disk
    FINISH = 5   #: JSON: {"reason": finish reason, "status": more string fields of the status record}
    SOLO = 6     #: uint32 rows, uint32 aircraft, then float64 (rows, aircraft, 3): the solo run's t_s, thrust, fuel flow


class Reply:
    """Child -> parent reply lines."""

    READY = b"ready"
    ERROR = b"error"
    SYNCED = b"synced"
    DONE = b"done"


def frame(kind: Frame, payload: bytes = b"") -> bytes:
    """One whole frame."""
    return _HEADER.pack(int(kind), len(payload)) + payload


def pack_block_head(buffer: bytearray | memoryview, offset: int, rows: int, rows_bytes: int) -> None:
    """Write the head of a BLOCK frame of ``rows`` rows (``rows_bytes`` bytes of them) at ``offset``."""
    BLOCK_HEAD.pack_into(buffer, offset, int(Frame.BLOCK), _ROWS.size + rows_bytes, rows)


def write_all(fd: int, data: bytes | memoryview) -> None:
    """Write all of ``data`` to the blocking descriptor ``fd``."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def send_frame(fd: int, kind: Frame, *payload: bytes | memoryview) -> None:
    """Send one frame whose payload is the concatenation of ``payload`` (blocking; the live view's control frames)."""
    length = sum(memoryview(p).nbytes for p in payload)
    write_all(fd, _HEADER.pack(int(kind), length))
    for part in payload:
        write_all(fd, part)


def frame_bytes(kind: Frame, *payload: bytes) -> bytes:
    """One whole frame as bytes (for a writer that must hand it over in one non-blocking write)."""
    return _HEADER.pack(int(kind), sum(len(p) for p in payload)) + b"".join(payload)


def rows_header(rows: int) -> bytes:
    return _ROWS.pack(rows)


def split_rows(payload: bytes) -> tuple[int, memoryview]:
    """(rows, remaining bytes) of a BLOCK payload."""
    (rows,) = _ROWS.unpack_from(payload)
    return rows, memoryview(payload)[_ROWS.size:]


def read_exact(stream: BinaryIO, size: int) -> bytes | None:
    """``size`` bytes from ``stream``, or None at end of stream (also for a partial frame)."""
    chunks = []
    remaining = size
    while remaining:
        chunk = stream.read(remaining)
        if not chunk:
            return None
        chunks.append(chunk)
        remaining -= len(chunk)
    return b"".join(chunks)


def read_frame(stream: BinaryIO) -> tuple[Frame, bytes] | None:
    """The next frame, or None when the parent has gone (end of stream)."""
    header = read_exact(stream, _HEADER.size)
    if header is None:
        return None
    kind, length = _HEADER.unpack(header)
    payload = read_exact(stream, length) if length else b""
    if payload is None:
        return None
    return Frame(kind), payload
