"""The CDR bodies of every data message of a block, built with numpy (no value is printed).

:class:`DataEncoder` lays the data messages of one step (per aircraft: state,
wake, and autopilot for a trailer; :mod:`~jsbsim_wake.record.cdr` layouts)
side by side in one packed row record, fills a whole block of rows with a few
array assignments, and hands the block back as a (rows, row bytes) uint8
matrix; :meth:`DataEncoder.span` says where each message lies in a row.  The
autopilot's ``phase_name`` string, the only variable part, is not in the row:
:meth:`DataEncoder.phase_tails` gives its bytes per phase, for the caller to
append.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jsbsim_wake.record import cdr
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.telemetry import AC

_DATA_TOPICS = (AircraftTopic.STATE, AircraftTopic.WAKE, AircraftTopic.AUTOPILOT)


def _field(kind: AircraftTopic, i: int) -> str:
    return f"{kind.value}{i}"


def _columns(values: Sequence[AC]) -> slice | list[int]:
    """``values`` as a slice of the AC axis when contiguous (a view, no gather), else a list."""
    index = [int(c) for c in values]
    if index == list(range(index[0], index[-1] + 1)):
        return slice(index[0], index[-1] + 1)
    return index


class DataEncoder:
    """Data messages of one run: ``names`` in telemetry order, ``leader_index`` -1 for a leader."""

    def __init__(self, names: Sequence[str], leader_index: Sequence[int],
                 phase_names: Mapping[str, Sequence[str]]) -> None:
        n = len(names)
        self._names = tuple(names)
        self._trailers = tuple(i for i in range(n) if leader_index[i] >= 0)
        self._generators = [[k for k in range(n) if k != i] for i in range(n)]
        parts: list[tuple[str, np.ndarray]] = []
        for i in range(n):
            parts.append((_field(AircraftTopic.STATE, i), cdr.filled(cdr.state_dtype(), 1)))
            generators = [names[k] for k in self._generators[i]]
            parts.append((_field(AircraftTopic.WAKE, i), cdr.filled(cdr.wake_dtype(generators), 1, generators)))
            if i in self._trailers:
                parts.append((_field(AircraftTopic.AUTOPILOT, i), cdr.filled(cdr.autopilot_dtype(), 1)))
        offsets = np.cumsum([0] + [p.dtype.itemsize for _, p in parts]).tolist()
        self._spans = {name: (offsets[j], offsets[j + 1]) for j, (name, _) in enumerate(parts)}
        self._row = np.dtype({"names": [name for name, _ in parts], "formats": [p.dtype for _, p in parts],
                              "offsets": offsets[:-1], "itemsize": offsets[-1]})
        self._template = np.zeros(1, dtype=self._row)
        for name, part in parts:
            self._template[name] = part
        self._phase_tails = {
            i: [cdr.string_bytes(p) for p in phase_names.get(names[i], ())] for i in self._trailers
        }
        self._state = _columns(cdr.STATE_VALUES)
        self._wake = _columns(cdr.WAKE_VALUES)
        self._autopilot = _columns(cdr.AUTOPILOT_VALUES)

    @property
    def row_bytes(self) -> int:
        return self._row.itemsize

    def has(self, kind: AircraftTopic, i: int) -> bool:
        return _field(kind, i) in self._spans

    def span(self, kind: AircraftTopic, i: int) -> tuple[int, int]:
        """Byte range [start, end) of aircraft ``i``'s ``kind`` message in a row."""
        return self._spans[_field(kind, i)]

    def phase_tails(self, i: int) -> tuple[list[bytes], bytes]:
        """``phase_name`` bytes of trailer ``i`` per phase index, and for an unknown phase (empty name)."""
        return self._phase_tails[i], cdr.string_bytes("")

    def encode(self, aircraft: np.ndarray, pairs: np.ndarray, log_ns: np.ndarray) -> np.ndarray:
        """(rows, row_bytes) uint8: the data messages of each row, phase names left out.

        ``aircraft`` (rows, n, len(AC)), ``pairs`` (rows, n, n, len(PAIR)),
        ``log_ns`` (rows,) int64 absolute log times, ns (the messages' timestamp).
        """
        rows = aircraft.shape[0]
        block = np.repeat(self._template, rows)
        sec, nanosec = np.divmod(log_ns, 1_000_000_000)
        phase = np.nan_to_num(aircraft[:, :, AC.PHASE], nan=-1.0).astype(np.int32)
        for i in range(len(self._names)):
            ac = aircraft[:, i]
            for kind in _DATA_TOPICS:
                if self.has(kind, i):
                    message = block[_field(kind, i)]
                    message["sec"] = sec
                    message["nanosec"] = nanosec
            block[_field(AircraftTopic.STATE, i)]["values"] = ac[:, self._state]
            wake = block[_field(AircraftTopic.WAKE, i)]
            wake["values"] = ac[:, self._wake]
            for j, k in enumerate(self._generators[i]):
                wake[cdr.generator_field(j)] = pairs[:, i, k]
            if i in self._trailers:
                autopilot = block[_field(AircraftTopic.AUTOPILOT, i)]
                autopilot["values"] = ac[:, self._autopilot]
                autopilot["phase"] = phase[:, i]
        return block.view(np.uint8).reshape(rows, self._row.itemsize)
