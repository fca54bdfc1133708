"""Recording runs to MCAP, and reading them back.

The engine uses :class:`Recorder` (with :class:`RunMetadata` and
:class:`LogLevel`, and a :class:`WriterProcess` started early, for example
from an :class:`EarlyWriter` factory; :class:`BackPressure` reports how long
it waited for the writer); analysis and the CLI use :func:`load_run`.  Names are
imported on first use, so that the writer process, which imports submodules
of this package, does not pay for the reader (the mcap library) at start-up.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "LogLevel": "jsbsim_wake.record.metadata",
    "RunMetadata": "jsbsim_wake.record.metadata",
    "ReadMode": "jsbsim_wake.record.reader",
    "Run": "jsbsim_wake.record.reader",
    "load_run": "jsbsim_wake.record.reader",
    "Recorder": "jsbsim_wake.record.recorder",
    "WriterProcess": "jsbsim_wake.record.process",
    "EarlyWriter": "jsbsim_wake.record.process",
    "BackPressure": "jsbsim_wake.record.handoff",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
