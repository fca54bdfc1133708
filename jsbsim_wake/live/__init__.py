"""Watch a run live in Foxglove (the official SDK's WebSocket server), with the recording's topics.

The engine calls :class:`LiveSink` (``open``, ``update`` once per step,
``event``, ``close``); the server process (:mod:`jsbsim_wake.live.server`)
encodes with the recorder's encoders and serves.  :func:`parse_live` turns
``--foxglove [HOST:]PORT`` into a :class:`LiveConfig` (loopback unless asked
otherwise).  Nothing here is imported unless a run is served live; the SDK
(pip ``foxglove-sdk``, extra ``live``) is imported only by the server process.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "LiveConfig": "jsbsim_wake.live.config",
    "parse_live": "jsbsim_wake.live.config",
    "LiveSink": "jsbsim_wake.live.sink",
    "LiveStats": "jsbsim_wake.live.sink",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
