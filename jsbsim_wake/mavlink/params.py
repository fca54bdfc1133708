"""The boundary between the MAVLink parameter protocol and the step loop.

The streamer answers PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET from
a :class:`ParameterSource` the loop provides (what each vehicle exposes, its
range, its current value), and never touches the simulation itself: a
PARAM_SET that passes validation becomes a :class:`ParamChange` in a queue
that the loop drains once per step (``MavlinkStreamer.take_changes()``) and
applies between two steps.  Everything here is plain data, so the same
boundary serves the scripted loop of today and any loop that replaces it.

Values are SI (metres, m/s) except headings, which are degrees as a ground
station's parameter editor shows them (the name says so: ``_DEG``).  On the
wire every parameter is a MAV_PARAM_TYPE_REAL32.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

#: PARAM_VALUE.param_id holds at most 16 characters.
MAX_NAME_CHARS = 16


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of one vehicle: name (<= 16 chars), inclusive range, unit, meaning."""

    name: str
    lo: float
    hi: float
    unit: str
    description: str

    def __post_init__(self) -> None:
        if not (0 < len(self.name) <= MAX_NAME_CHARS and self.name.isascii()):
            raise ValueError(f"parameter name {self.name!r}: 1..{MAX_NAME_CHARS} ASCII characters")
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo <= self.hi):
            raise ValueError(f"parameter {self.name}: bad range [{self.lo}, {self.hi}]")

    def accepts(self, value: float) -> bool:
        """True for a finite value inside [lo, hi]."""
        return math.isfinite(value) and self.lo <= value <= self.hi


@dataclass(frozen=True)
class ParamChange:
    """A validated PARAM_SET, for the loop to apply: aircraft (by name), parameter, new and old value."""

    aircraft: str
    name: str
    value: float
    previous: float


class ParameterSource(Protocol):
    """What the loop tells the streamer about parameters.

    ``writable`` False (a replay) makes every PARAM_SET answer the unchanged value.
    ``specs(i)`` is fixed for the run.  ``values(i, t_s)`` gives aircraft ``i``'s
    current values in ``specs(i)`` order at simulation time ``t_s``, s; it is
    called only when a ground station asks.
    """

    @property
    def writable(self) -> bool: ...

    def specs(self, aircraft: int) -> Sequence[ParamSpec]: ...

    def values(self, aircraft: int, t_s: float) -> Sequence[float]: ...


class ParamTable:
    """The streamer's view of one source: lookup by name/index, validation, pending overlay.

    A change accepted at one step is reported by later reads at once, before
    the loop has applied it (the overlay is dropped when the loop takes the
    changes, because the source then reports them itself).
    """

    def __init__(self, source: ParameterSource | None, names: Sequence[str]) -> None:
        self._source = source
        self._names = tuple(names)
        self._specs: list[tuple[ParamSpec, ...]] = [
            tuple(source.specs(i)) if source is not None else () for i in range(len(names))]
        self._index = [{s.name: k for k, s in enumerate(specs)} for specs in self._specs]
        self._pending: dict[tuple[int, str], float] = {}
        self._changes: list[ParamChange] = []

    @property
    def writable(self) -> bool:
        return self._source is not None and self._source.writable

    def count(self, aircraft: int) -> int:
        return len(self._specs[aircraft])

    def find(self, aircraft: int, name: str, index: int) -> int | None:
        """Index of a parameter by name, or by ``index`` when ``index`` >= 0; None if unknown."""
        specs = self._specs[aircraft]
        if index >= 0:
            return index if index < len(specs) else None
        return self._index[aircraft].get(name)

    def spec(self, aircraft: int, index: int) -> ParamSpec:
        return self._specs[aircraft][index]

    def value(self, aircraft: int, index: int, t_s: float) -> float:
        spec = self._specs[aircraft][index]
        pending = self._pending.get((aircraft, spec.name))
        if pending is not None:
            return pending
        assert self._source is not None
        return float(self._source.values(aircraft, t_s)[index])

    def all_values(self, aircraft: int, t_s: float) -> list[float]:
        if not self._specs[aircraft]:
            return []
        assert self._source is not None
        values = [float(v) for v in self._source.values(aircraft, t_s)]
        for k, spec in enumerate(self._specs[aircraft]):
            values[k] = self._pending.get((aircraft, spec.name), values[k])
        return values

    def set(self, aircraft: int, index: int, value: float, t_s: float) -> float:
        """Validate a PARAM_SET; queue it if good.  Return the value to answer with."""
        old = self.value(aircraft, index, t_s)
        spec = self._specs[aircraft][index]
        if not (self.writable and spec.accepts(value)):
            return old
        self._pending[(aircraft, spec.name)] = value
        self._changes.append(ParamChange(self._names[aircraft], spec.name, value, old))
        return value

    def take_changes(self) -> list[ParamChange]:
        changes, self._changes = self._changes, []
        self._pending.clear()
        return changes
