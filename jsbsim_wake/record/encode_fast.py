"""Compiled encoder: a whole block of telemetry rows -> MCAP Message records in one numba call.

It produces the same messages as :class:`~jsbsim_wake.record.encode.BlockEncoder`
(same topics, fields, order and omissions) by compiling that encoder's JSON
``%``-templates into :mod:`~jsbsim_wake.record.blockfmt` programs once per
run.  Per block, numpy fills one value matrix (one row per step: timestamp,
ENU pose, quaternion, fix, filament points, validity flags, phase) and the
CDR bodies of the data topics (:class:`~jsbsim_wake.record.encode_cdr.DataEncoder`,
one byte row per step), and a single kernel call writes every message: the
JSON topics printed with their fixed decimals, the data topics copied.

A transform, fix or filament line with a value the kernel cannot print
(not finite, or beyond the fixed-decimal range: see
:func:`~jsbsim_wake.record.blockfmt.printable`) is left out, exactly as the
template encoder does, so the compiled encoder is the only one the recorder
needs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Mapping, Union

import numpy as np

from jsbsim_wake.record import blockfmt
from jsbsim_wake.record.blockfmt import OPS_COLUMNS, Op
from jsbsim_wake.record.encode import BlockEncoder, RunLayout
from jsbsim_wake.record.encode_cdr import DataEncoder
from jsbsim_wake.record.frames import enu_from_ned, quat_enu_from_body
from jsbsim_wake.record.topics import AIRCRAFT_SCENE_TOPIC, SCENE_TOPIC, TF_TOPIC, AircraftTopic, \
    aircraft_topic
from jsbsim_wake.telemetry import AC, PAIR

_TOKEN = re.compile(r"(%s|%\.4f|%\.10f|%d|%%)")
_DECIMALS = {"%.4f": 4, "%.10f": 10}
OpRow = tuple[int, int, int, int, int]
Slot = Union[int, list["_Item"]]


@dataclass(frozen=True)
class _Item:
    """One op before the literal pool is laid out: data is the op's literal (prefix); span a BYTES range."""

    op: Op
    column: int = 0
    data: bytes = b""
    extra: int = 0
    span: tuple[int, int] = (0, 0)


def _lit(text: str) -> _Item:
    return _Item(Op.LIT, data=text.encode())


@dataclass(frozen=True)
class EncodedBlock:
    """MCAP Message records of a block and their index entries (one per message)."""

    records: memoryview          #: concatenated Message records
    channel_ids: np.ndarray      #: (messages,) int64
    log_ns: np.ndarray           #: (messages,) int64, ns
    offsets: np.ndarray          #: (messages,) int64, byte offset of each record in ``records``


def _compile(template: str, slots: list[Slot]) -> list[_Item]:
    """Ops of a ``%``-template; ``slots`` gives, in order, a value column per number and a program per ``%s``."""
    items: list[_Item] = []
    pending = ""
    queue = list(slots)
    for token in _TOKEN.split(template):
        if token == "%%":
            pending += "%"
        elif token == "%s":
            items.append(_lit(pending))
            pending = ""
            sub = queue.pop(0)
            assert isinstance(sub, list)
            items.extend(sub)
        elif token in ("%.4f", "%.10f", "%d"):
            column = queue.pop(0)
            assert isinstance(column, int)
            if token == "%d":
                items.append(_Item(Op.INT, column, pending.encode()))
            else:
                items.append(_Item(Op.FIXED, column, pending.encode(), _DECIMALS[token]))
            pending = ""
        else:
            pending += token
    assert not queue, "template and slots disagree"
    items.append(_lit(pending))
    return [item for item in items if item.op is not Op.LIT or item.data]


class _Columns:
    """Column numbers of the value matrix."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.sec, self.nsec = 0, 1
        self.tf = 2
        self.tf_ok = self.tf + 7 * n
        self.fix = self.tf_ok + n
        self.fix_ok = self.fix + 3 * n
        self.fil = self.fix_ok + n
        self.fil_ok = self.fil + 12 * n
        self.phase = self.fil_ok + n
        self.first = self.phase + n  # 1 on the first row of a block (it carries the aircraft shapes), else 0
        self.visual = self.first + 1  # 1 on the rows that carry the visual topics, else 0
        self.total = self.visual + 1


class FastBlockEncoder:
    """Compiled encoder of one run; ``channels`` maps each topic to its MCAP channel id."""

    def __init__(self, layout: RunLayout, channels: Mapping[str, int]) -> None:
        self._layout = layout
        n = layout.n_aircraft
        self._cols = cols = _Columns(n)
        ref = BlockEncoder(layout)
        self._data = data = DataEncoder(layout.names, layout.leader_index, layout.phase_names)
        stamp = _compile('{"sec":%d,"nsec":%d}', [cols.sec, cols.nsec])
        messages: list[tuple[int, list[_Item], int]] = []
        self._choice_tables: list[tuple[list[bytes], bytes]] = []
        for i, name in enumerate(layout.names):
            for kind in (AircraftTopic.STATE, AircraftTopic.WAKE):
                messages.append((channels[aircraft_topic(name, kind)], [_Item(Op.BYTES, span=data.span(kind, i))], -1))
            if data.has(AircraftTopic.AUTOPILOT, i):
                table = len(self._choice_tables)
                self._choice_tables.append(data.phase_tails(i))
                messages.append((channels[aircraft_topic(name, AircraftTopic.AUTOPILOT)], [
                    _Item(Op.BYTES, span=data.span(AircraftTopic.AUTOPILOT, i)),
                    _Item(Op.CHOICE, cols.phase + i, extra=table)], -1))
            fix = [cols.fix + 3 * i + j for j in range(3)]
            messages.append((channels[aircraft_topic(name, AircraftTopic.FIX)],
                             _compile(ref._fix_tmpl[i], [stamp, *fix]), cols.fix_ok + i))
        for i in range(n):
            tf = [cols.tf + 7 * i + j for j in range(7)]
            messages.append((channels[TF_TOPIC], _compile(ref._tf_tmpl[i], [stamp, *tf]), cols.tf_ok + i))
        shapes: list[_Item] = [_lit('{"deletions":[],"entities":[')]
        for i in range(n):
            if i:
                shapes.append(_lit(","))
            shapes.extend(_compile(ref._aircraft_entity[i], [stamp]))
        shapes.append(_lit("]}"))
        messages.append((channels[AIRCRAFT_SCENE_TOPIC], shapes, cols.first))
        scene: list[_Item] = [_lit('{"deletions":[],"entities":[')]
        point = '{"x":%.4f,"y":%.4f,"z":%.4f}'
        for i in range(n):
            if i:
                scene.append(_lit(","))
            points = _compile(",".join([point] * 4), [cols.fil + 12 * i + j for j in range(12)])
            lines = _compile(ref._wake_line[i], [points])
            # if the filaments are not finite the entity gets an empty line list
            scene.extend(_compile(ref._wake_entity[i], [stamp, [
                _Item(Op.IF, cols.fil_ok + i, extra=len(lines) + 2), *lines,
                _Item(Op.JUMP, extra=2), _lit("[]")]]))
        scene.append(_lit("]}"))
        messages.append((channels[SCENE_TOPIC], scene, cols.visual))
        self._build_tables(messages)

    def _build_tables(self, messages: list[tuple[int, list[_Item], int]]) -> None:
        pool = bytearray()

        def place(data: bytes) -> tuple[int, int]:
            start = len(pool)
            pool.extend(data)
            return start, len(pool)

        ops: list[OpRow] = []
        table_rows: list[int] = []
        choice_at: list[int] = []
        for entries, default in self._choice_tables:
            choice_at.append(len(table_rows))
            table_rows.extend((len(entries), *place(default)))
            for entry in entries:
                table_rows.extend(place(entry))
        rows: list[tuple[int, int, int, int]] = []
        self._max_bytes_per_row = 0
        for channel, items, guard in messages:
            first = len(ops)
            size = blockfmt.MESSAGE_HEADER_BYTES
            for item in items:
                start, end = item.span if item.op is Op.BYTES else place(item.data)
                size += end - start
                extra = item.extra
                if item.op in (Op.IF, Op.JUMP):
                    extra = len(ops) + item.extra  # relative in _Item, absolute in the table
                elif item.op is Op.CHOICE:
                    extra = choice_at[item.extra]
                    entries, default = self._choice_tables[item.extra]
                    size += max(len(t) for t in entries + [default])
                if item.op in (Op.FIXED, Op.INT):
                    size += blockfmt.MAX_VALUE_BYTES
                ops.append((int(item.op), item.column, start, end, extra))
            rows.append((channel, first, len(ops), guard))
            self._max_bytes_per_row += size
        self._ops = np.array(ops, dtype=np.int64).reshape(-1, OPS_COLUMNS)
        self._messages = np.array(rows, dtype=np.int64)
        self._pool = np.frombuffer(bytes(pool) or b"\0", dtype=np.uint8)
        self._choices = np.array(table_rows or [0], dtype=np.int64)
        self._out = np.empty(0, dtype=np.uint8)

    def warm_up(self) -> None:
        """Load the compiled kernel now (from numba's cache, or compile it) rather than at the first block."""
        n = self._cols.n
        self.encode(np.zeros((1, n, len(AC))), np.zeros((1, n, n, len(PAIR))), np.zeros((1, n, 2, 2, 3)))

    def _values(self, aircraft: np.ndarray, filaments_ned_m: np.ndarray, row0: int) -> tuple[np.ndarray, np.ndarray]:
        cols = self._cols
        n = cols.n
        rows = aircraft.shape[0]
        v = np.empty((rows, cols.total))
        log_ns = np.rint(aircraft[:, 0, AC.T_S] * 1e9).astype(np.int64) + self._layout.start_time_ns
        v[:, cols.sec] = log_ns // 1_000_000_000
        v[:, cols.nsec] = log_ns % 1_000_000_000
        tf = v[:, cols.tf:cols.tf_ok].reshape(rows, n, 7)
        tf[..., :3] = enu_from_ned(aircraft[:, :, AC.N_M:AC.D_M + 1])
        tf[..., 3:] = quat_enu_from_body(aircraft[:, :, AC.PHI_RAD], aircraft[:, :, AC.THETA_RAD],
                                         aircraft[:, :, AC.PSI_RAD])
        visual = self._layout.visual_rows(row0, rows)
        v[:, cols.visual] = visual
        # a transform or fix goes out on visual rows only, and only when printable (JSON has no NaN)
        v[:, cols.tf_ok:cols.fix] = (blockfmt.printable(tf[..., :3], 4).all(axis=-1)
                                     & blockfmt.printable(tf[..., 3:], 10).all(axis=-1)) & visual[:, None]
        fix = v[:, cols.fix:cols.fix_ok].reshape(rows, n, 3)
        fix[..., 0] = np.degrees(aircraft[:, :, AC.LAT_RAD])
        fix[..., 1] = np.degrees(aircraft[:, :, AC.LON_RAD])
        fix[..., 2] = aircraft[:, :, AC.ALT_M]
        v[:, cols.fix_ok:cols.fil] = (blockfmt.printable(fix[..., :2], 10).all(axis=-1)
                                      & blockfmt.printable(fix[..., 2], 4)) & visual[:, None]
        fil = enu_from_ned(filaments_ned_m.reshape(rows, n, 4, 3))
        v[:, cols.fil:cols.fil_ok] = fil.reshape(rows, -1)
        v[:, cols.fil_ok:cols.phase] = blockfmt.printable(fil, 4).all(axis=(-1, -2))
        v[:, cols.phase:cols.first] = np.nan_to_num(aircraft[:, :, AC.PHASE], nan=-1.0).astype(np.int64)
        v[:, cols.first] = 0.0
        v[0, cols.first] = 1.0
        return v, log_ns

    def encode(self, aircraft: np.ndarray, pairs: np.ndarray, filaments_ned_m: np.ndarray,
               row0: int = 0) -> EncodedBlock:
        """Message records of a block (arguments as for :meth:`BlockEncoder.encode`)."""
        values, log_ns = self._values(aircraft, filaments_ned_m, row0)
        raw = self._data.encode(aircraft, pairs, log_ns)
        rows = values.shape[0]
        need = rows * self._max_bytes_per_row
        if self._out.size < need:
            self._out = np.empty(need, dtype=np.uint8)
        most = rows * self._messages.shape[0]
        channel_ids = np.empty(most, dtype=np.int64)
        times = np.empty(most, dtype=np.int64)
        offsets = np.empty(most, dtype=np.int64)
        used, count = blockfmt.format_block(values, raw, log_ns, self._messages, self._ops, self._pool,
                                            self._choices, self._out, channel_ids, times, offsets)
        if used < 0:   # printable() approved a value the kernel refused: the two disagree
            raise RuntimeError("compiled encoder: a value passed printable() but not the kernel")
        return EncodedBlock(memoryview(self._out)[:used], channel_ids[:count], times[:count], offsets[:count])
