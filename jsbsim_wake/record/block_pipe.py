"""What the two child-process outputs share: the recorder's writer and the live server.

Both take the run's telemetry in blocks of rows over a pipe (the frames of
:mod:`jsbsim_wake.record.protocol`), both name topics after the aircraft,
and both start with a HELLO frame that describes the run.  This module is
the one place for those: the topic-name rule, the pipe's size, and the HELLO
fields they have in common.
"""

from __future__ import annotations

import fcntl
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from jsbsim_wake.errors import InputError
from jsbsim_wake.record.metadata import RunMetadata
from jsbsim_wake.telemetry import Telemetry

#: an aircraft name that can be part of a topic name (``/aircraft/<name>/state``)
TOPIC_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
_F_SETPIPE_SZ = 1031   # Linux fcntl; absent elsewhere, then the default pipe size is used


def check_topic_names(names: Iterable[str]) -> None:
    """Raise :class:`InputError` for the first aircraft name that cannot be part of a topic name."""
    for name in names:
        if not TOPIC_NAME.match(name):
            raise InputError(f"aircraft name {name!r}: use letters, digits, '_', '.', '-' only")


def enlarge_pipe(fd: int, size_bytes: int) -> None:
    """Ask for a pipe of ``size_bytes`` (at most the system's ``pipe-max-size``); silently keep the
    default where the system does not allow it."""
    try:
        max_size = int(Path("/proc/sys/fs/pipe-max-size").read_text())
        fcntl.fcntl(fd, _F_SETPIPE_SZ, min(max_size, size_bytes))
    except (OSError, ValueError):
        pass


def hello_fields(telemetry: Telemetry, metadata: RunMetadata, visual_every: int) -> dict[str, Any]:
    """The HELLO fields both children read: the aircraft, the start time (log times are
    ``start_time_ns + t_s``), spans, phase names and the visual topics' decimation (rows)."""
    return {
        "names": list(telemetry.names),
        "leader_index": [int(i) for i in telemetry.leader_index],
        "start_time_ns": metadata.start_time_ns,
        "spans_m": {k: float(v) for k, v in metadata.spans_m.items()},
        "phase_names": {k: list(v) for k, v in metadata.phase_names.items()},
        "visual_every": int(visual_every),
    }


__all__ = ["TOPIC_NAME", "check_topic_names", "enlarge_pipe", "hello_fields"]
