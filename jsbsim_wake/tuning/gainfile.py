"""Write a :class:`~jsbsim_wake.control.gains.GainFile` as TOML that :func:`~jsbsim_wake.control.gains.load_gains` reads back.

Every table of the file layout (:mod:`jsbsim_wake.control.gains`), each PID
with its non-default terms only, a header of comments (how the gains were
found and what they were checked against).
"""

from __future__ import annotations

import math
from dataclasses import fields, is_dataclass
from pathlib import Path

from jsbsim_wake.control.gains import GainFile, PidGains

_PID_DEFAULTS = PidGains(kp=0.0)


def _value(x) -> str:
    if isinstance(x, str):
        return '"' + x.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def _table(name: str, obj, lines: list[str]) -> None:
    scalars, tables = [], []
    for f in fields(obj):
        value = getattr(obj, f.name)
        if value is None:
            continue
        if is_dataclass(value):
            tables.append((f"{name}.{f.name}" if name else f.name, value))
        elif isinstance(obj, PidGains) and f.name != "kp" and value == getattr(_PID_DEFAULTS, f.name):
            continue
        else:
            scalars.append(f"{f.name} = {_value(value)}")
    if name and (scalars or not tables):
        lines.append("")
        lines.append(f"[{name}]")
    lines.extend(scalars)
    for sub, value in tables:
        _table(sub, value, lines)


def gain_file_text(gains: GainFile, header: str = "") -> str:
    """The TOML text; ``header`` lines become comments at the top."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines.append(f"description = {_value(gains.description)}")
    for f in fields(gains):
        value = getattr(gains, f.name)
        if is_dataclass(value):
            _table(f.name, value, lines)
    return "\n".join(lines) + "\n"


def write_gain_file(path: Path, gains: GainFile, header: str = "") -> None:
    Path(path).write_text(gain_file_text(gains, header))


__all__ = ["gain_file_text", "write_gain_file"]
