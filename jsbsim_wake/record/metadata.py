"""What the engine tells the recorder about a run, and the event levels."""

from __future__ import annotations

import json
import platform
from dataclasses import dataclass, field
from datetime import datetime, timezone
from enum import IntEnum
from importlib import metadata as importlib_metadata
from typing import Mapping

from jsbsim_wake import __version__


class LogLevel(IntEnum):
    """Event severity; the values are those of ``foxglove.Log``."""

    UNKNOWN = 0
    DEBUG = 1
    INFO = 2
    WARNING = 3
    ERROR = 4
    FATAL = 5


def _jsbsim_version() -> str:
    # Read from the installed distribution so that recording never imports jsbsim.
    try:
        return importlib_metadata.version("jsbsim")
    except importlib_metadata.PackageNotFoundError:
        return "unknown"


def _now_utc() -> datetime:
    return datetime.now(timezone.utc)


@dataclass(frozen=True)
class RunMetadata:
    """Facts about a run written once at its start (MCAP metadata ``jsbsim_wake.run``).

    ``spans_m`` maps aircraft name to wing span (m), used to draw the aircraft.
    ``phase_names`` maps aircraft name to the names of its script phases, in
    the order of :attr:`~jsbsim_wake.telemetry.AC.PHASE` indices.
    ``solo_reference`` maps aircraft name to values of the same aircraft flying
    alone at the same condition, keys ``"thrust_n"`` and/or ``"fuel_flow_kg_s"``;
    ``inspect`` reports the change against them.
    """

    scenario_name: str
    scenario_text: str
    coupling_model: str
    start_time_utc: datetime = field(default_factory=_now_utc)
    package_version: str = __version__
    jsbsim_version: str = field(default_factory=_jsbsim_version)
    python_version: str = field(default_factory=platform.python_version)
    spans_m: Mapping[str, float] = field(default_factory=dict)
    phase_names: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    solo_reference: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    extra: Mapping[str, str] = field(default_factory=dict)

    @property
    def start_time_ns(self) -> int:
        """Start time as nanoseconds since the Unix epoch (naive times are taken as UTC)."""
        start = self.start_time_utc
        if start.tzinfo is None:
            start = start.replace(tzinfo=timezone.utc)
        return int(round(start.timestamp() * 1e6)) * 1000

    def to_record(self) -> dict[str, str]:
        """The string map stored in the MCAP metadata record."""
        record = {
            "scenario_name": self.scenario_name,
            "scenario_text": self.scenario_text,
            "coupling_model": self.coupling_model,
            "start_time_utc": self.start_time_utc.isoformat(),
            "start_time_ns": str(self.start_time_ns),
            "package_version": self.package_version,
            "jsbsim_version": self.jsbsim_version,
            "python_version": self.python_version,
            "spans_m": json.dumps({k: float(v) for k, v in self.spans_m.items()}),
            "phase_names": json.dumps({k: list(v) for k, v in self.phase_names.items()}),
            "solo_reference": json.dumps(
                {k: {q: float(x) for q, x in v.items()} for k, v in self.solo_reference.items()}
            ),
        }
        for key, value in self.extra.items():
            record.setdefault(key, str(value))
        return record
