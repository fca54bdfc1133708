"""Compiled formatting of a whole block of messages (numba), straight into MCAP Message records.

A message is described by a small *program*: rows of :data:`OPS_COLUMNS`
int64 ops that copy literal bytes from a pool, print values taken from one
row of a float64 value matrix (one matrix row per recorded step) as JSON
text, or copy ready-made binary bytes from one row of a uint8 matrix (the CDR
data messages, :mod:`~jsbsim_wake.record.encode_cdr`).  The kernel
:func:`format_block` runs every message program for every row and writes
each result as a complete MCAP Message record (opcode, length, channel,
sequence 0, log time, publish time = log time, body), and notes the channel,
log time and record offset of each message for the MessageIndex.

Numbers
-------
:data:`Op.FIXED` prints a fixed number of decimals (rounded as a float64
product; the scene, transform and fix topics, whose values a viewer needs to
0.1 mm or 1e-10 deg).  It prints exactly the values of which
:func:`printable` approves; both encoders leave out a message with any other
value (a diverged state: beyond 4.5e11 m at 4 decimals), like one with a
non-finite value, since the data topics keep every value exactly anyway.  If
the kernel still meets one it gives up on the block (returns -1), which the
caller reports as a bug.  :data:`Op.INT` prints an integer.
"""

from __future__ import annotations

from enum import IntEnum

import numba
import numpy as np

#: Columns of an op row: opcode, value column, pool start, pool end, extra.
OPS_COLUMNS = 5
#: Bytes of an MCAP Message record before its body: opcode, length, channel, sequence, log, publish time.
MESSAGE_HEADER_BYTES = 1 + 8 + 2 + 4 + 8 + 8
#: Largest number of bytes one printed value takes.
MAX_VALUE_BYTES = 26
_FIXED_LIMIT = 2.0 ** 52


def printable(values: np.ndarray, decimals: int) -> np.ndarray:
    """Elementwise: finite and printable by :data:`Op.FIXED` with ``decimals`` decimals."""
    with np.errstate(invalid="ignore", over="ignore"):
        return np.isfinite(values) & (np.abs(values) * 10.0 ** decimals < _FIXED_LIMIT)


class Op(IntEnum):
    """Opcodes of a message program (``extra`` is the last column)."""

    LIT = 0      #: copy pool[start:end]
    FIXED = 1    #: prefix pool[start:end] + float with ``extra`` decimals (value must be finite)
    INT = 2      #: prefix + integer
    CHOICE = 3   #: prefix + one of a table of literals (table at ``extra`` in the choice array)
    IF = 4       #: if value == 0 jump to op ``extra`` (absolute index)
    JUMP = 5     #: jump to op ``extra``
    BYTES = 6    #: copy raw[row, start:end] (binary bytes of this row)


@numba.njit(cache=True)
def _write_int(out: np.ndarray, pos: int, value: int) -> int:
    if value < 0:
        out[pos] = 45  # '-'
        pos += 1
        value = -value
    if value == 0:
        out[pos] = 48
        return pos + 1
    n = 0
    v = value
    while v:
        n += 1
        v //= 10
    end = pos + n
    while value:
        end -= 1
        out[end] = 48 + value % 10
        value //= 10
    return pos + n


@numba.njit(cache=True)
def _write_fixed(out: np.ndarray, pos: int, x: float, decimals: int) -> int:
    """Print ``x`` with ``decimals`` decimals; -1 when x * 10**decimals is not exactly representable."""
    scale = 10.0 ** decimals
    y = x * scale
    if not (abs(y) < _FIXED_LIMIT):
        return -1
    m = np.int64(np.floor(abs(y) + 0.5))
    if x < 0.0 and m != 0:  # a value that rounds to zero is printed without its sign
        out[pos] = 45
        pos += 1
    p10 = np.int64(1)
    for _ in range(decimals):
        p10 *= 10
    pos = _write_int(out, pos, m // p10)
    if decimals:
        out[pos] = 46
        pos += 1
        frac = m % p10
        end = pos + decimals
        for j in range(end - 1, pos - 1, -1):
            out[j] = 48 + frac % 10
            frac //= 10
        pos = end
    return pos


@numba.njit(cache=True)
def _put_u64(out: np.ndarray, pos: int, value: int) -> None:
    for j in range(8):
        out[pos + j] = (value >> (8 * j)) & 0xFF


@numba.njit(cache=True)
def _copy(out: np.ndarray, pos: int, pool: np.ndarray, start: int, end: int) -> int:
    n = end - start
    out[pos:pos + n] = pool[start:end]  # a block copy: the CDR bodies are a few hundred bytes each
    return pos + n


@numba.njit(cache=True)
def format_block(values: np.ndarray, raw: np.ndarray, log_ns: np.ndarray, messages: np.ndarray, ops: np.ndarray,
                 pool: np.ndarray, choices: np.ndarray, out: np.ndarray,
                 index_channel: np.ndarray, index_time: np.ndarray, index_offset: np.ndarray) -> tuple[int, int]:
    """Format every message of every row into ``out``; returns (bytes used, messages), or (-1, 0).

    ``values`` (rows, columns) float64; ``raw`` (rows, bytes) uint8;
    ``log_ns`` (rows,) int64 log times, ns;
    ``messages`` (kinds, 4) int64: channel id, first op, end op, guard column
    (-1: always; else the message is written only when that value is not 0).
    ``out`` must hold the largest possible output; ``index_*`` one entry per
    possible message.  (-1, 0) means a value was outside the fixed-decimal range.
    """
    pos = 0
    count = 0
    for r in range(values.shape[0]):
        row = values[r]
        raw_row = raw[r]
        t = log_ns[r]
        for m in range(messages.shape[0]):
            guard = messages[m, 3]
            if guard >= 0 and row[guard] == 0.0:
                continue
            start = pos
            out[pos] = 0x05
            channel = messages[m, 0]
            out[pos + 9] = channel & 0xFF
            out[pos + 10] = (channel >> 8) & 0xFF
            for j in range(11, 15):
                out[pos + j] = 0
            _put_u64(out, pos + 15, t)
            _put_u64(out, pos + 23, t)
            pos += MESSAGE_HEADER_BYTES
            i = messages[m, 1]
            end_op = messages[m, 2]
            while i < end_op:
                code = ops[i, 0]
                if code == 0:
                    pos = _copy(out, pos, pool, ops[i, 2], ops[i, 3])
                elif code == 6:
                    pos = _copy(out, pos, raw_row, ops[i, 2], ops[i, 3])
                elif code == 1:
                    pos = _copy(out, pos, pool, ops[i, 2], ops[i, 3])
                    pos = _write_fixed(out, pos, row[ops[i, 1]], ops[i, 4])
                    if pos < 0:
                        return -1, 0
                elif code == 2:
                    pos = _copy(out, pos, pool, ops[i, 2], ops[i, 3])
                    pos = _write_int(out, pos, np.int64(row[ops[i, 1]]))
                elif code == 3:
                    pos = _copy(out, pos, pool, ops[i, 2], ops[i, 3])
                    table = ops[i, 4]
                    k = np.int64(row[ops[i, 1]])
                    if k < 0 or k >= choices[table]:
                        k = -1  # entry -1 is the default
                    pos = _copy(out, pos, pool, choices[table + 3 + 2 * k], choices[table + 4 + 2 * k])
                elif code == 4:
                    if row[ops[i, 1]] == 0.0:
                        i = ops[i, 4]
                        continue
                elif code == 5:
                    i = ops[i, 4]
                    continue
                i += 1
            _put_u64(out, start + 1, pos - start - 9)
            index_channel[count] = channel
            index_time[count] = t
            index_offset[count] = start
            count += 1
    return pos, count


def load_kernel() -> None:
    """Load (or compile) :func:`format_block` for the argument types the encoder passes, with an empty block.

    The writer calls this before it knows the run's layout, so that the
    kernel is ready when the first block arrives.  The pool is a read-only
    view in the encoder (``np.frombuffer``), and numba types it apart.
    """
    i64 = np.zeros(0, dtype=np.int64)
    format_block(np.zeros((0, 1)), np.zeros((0, 1), dtype=np.uint8), i64, np.zeros((0, 4), dtype=np.int64),
                 np.zeros((0, OPS_COLUMNS), dtype=np.int64), np.frombuffer(b"\0", dtype=np.uint8), np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.uint8),
                 i64.copy(), i64.copy(), i64.copy())
