"""The run's outputs behind one protocol: the recorder, the MAVLink stream and the live view.

The step loop keeps its open outputs in one list and treats them alike:

* :meth:`Output.update` once per step with the telemetry of the sensed step
  (the hot path: each output copies what it needs and returns);
* :meth:`Output.event` for what happened (a script phase, a parameter change,
  the run's stop), at simulated time ``t_s``;
* :meth:`Output.close` once, with the :class:`OutputEnd`.

Outputs that serve clients (``serves_clients``: ground stations, Foxglove)
are closed when the run stops, so that their clients see it end at once; the
recording is closed after the run's solo run (:mod:`jsbsim_wake.sim.solo`),
whose thrust and fuel flow it carries.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from jsbsim_wake.metrics.history import History
from jsbsim_wake.record.metadata import LogLevel
from jsbsim_wake.telemetry import Telemetry


@dataclass(frozen=True)
class OutputEnd:
    """How the run ended, for its outputs.

    t_s: the last step's simulated time, s; status: extra text fields of the
    recording's final status; solo: the solo run's full-rate history (None: not
    flown), for the recording's solo topic; closing_messages: messages written once at the end on
    their own topics (the encounters' severity, :meth:`~jsbsim_wake.record.recorder.Recorder.finish`).
    """

    reason: str
    ok: bool
    t_s: float
    status: Mapping[str, str] = field(default_factory=dict)
    solo: History | None = None
    closing_messages: list[dict] | None = None

    @property
    def level(self) -> LogLevel:
        return LogLevel.INFO if self.ok else LogLevel.ERROR


@runtime_checkable
class Output(Protocol):
    """What the step loop asks of an output (see the module docstring)."""

    #: closed when the run stops (clients are waiting), rather than after its solo run
    serves_clients: bool

    def update(self, telemetry: Telemetry) -> None: ...

    def event(self, t_s: float, level: LogLevel, message: str, aircraft: int | None = None) -> None:
        """``message`` at simulated time ``t_s``; ``aircraft``: the index of the aircraft it is about
        (its name leads the message), None: the run."""

    def close(self, end: OutputEnd | None = None) -> object: ...


def close_outputs(outputs: list[Output], end: OutputEnd, *, serving_clients: bool) -> list[object]:
    """Tell ``outputs`` the run stopped and close those whose ``serves_clients`` is ``serving_clients``;
    returns what each closed output returned, in order (its statistics, or None)."""
    closed = []
    for out in outputs:
        if out.serves_clients is serving_clients:
            out.event(end.t_s, end.level, f"run stopped: {end.reason}")
            closed.append(out.close(end))
    return closed


__all__ = ["Output", "OutputEnd", "close_outputs"]
