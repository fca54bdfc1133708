"""The data topics as ROS 2 messages in CDR: their ros2msg definitions and byte layouts (numpy dtypes).

``/aircraft/<name>/state``, ``/wake`` and ``/autopilot`` are written as ROS 2
messages (MCAP schema encoding ``ros2msg``, message encoding ``cdr``), which
Foxglove decodes without ROS: a binary float64 is exact and costs no
printing, and NaN ("not defined at this step") is simply stored.

Wire format (XCDR1, little endian, as ROS 2 writes it): a 4-byte
encapsulation header ``00 01 00 00`` (CDR_LE, no options), then the fields in
definition order, each primitive aligned to its own size counted from the
first byte *after* the header (float64 to 8); a sequence is a uint32 count
then its elements; a string a uint32 length that counts a terminating NUL,
then the UTF-8 bytes and the NUL.

Every message is a fixed layout per run (the generator names of a wake
message are known when the run starts), so a message is one record of a
packed numpy structured dtype whose field offsets follow those rules: the
writer fills a whole block of records with array assignments and
``tobytes()``, and the reader decodes with ``np.frombuffer`` and the same
dtype.  Only the autopilot's ``phase_name`` string varies; it ends the
message, so the dtype covers the message up to ``phase`` and the string is
appended (the writer) or sliced off (the reader).
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from jsbsim_wake.record.schemas import schema_dict
from jsbsim_wake.record.topics import (
    AUTOPILOT_COLUMNS,
    GENERATOR_COLUMNS,
    STATE_COLUMNS,
    WAKE_COLUMNS,
    SchemaName,
    field_name,
)
from jsbsim_wake.telemetry import AC

#: CDR_LE encapsulation header (representation identifier 0x0001, options 0).
ENCAPSULATION = b"\x00\x01\x00\x00"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"

#: ROS 2 type names, written as the MCAP schema names of the data topics.
ROS2_TYPE: dict[SchemaName, str] = {
    SchemaName.STATE: "jsbsim_wake/msg/AircraftState",
    SchemaName.WAKE: "jsbsim_wake/msg/AircraftWake",
    SchemaName.AUTOPILOT: "jsbsim_wake/msg/AircraftAutopilot",
}
GENERATOR_TYPE = "jsbsim_wake/AircraftWakeGenerator"
TIME_TYPE = "builtin_interfaces/Time"
_SEPARATOR = "=" * 80

#: float64 columns of each message after the timestamp, in order.
STATE_VALUES: tuple[AC, ...] = STATE_COLUMNS
WAKE_VALUES: tuple[AC, ...] = (AC.T_S, *WAKE_COLUMNS)
#: The wake message of files written before the shared turbulence field (issue 14): no
#: ``turbulence_*`` fields.  The reader still decodes them (those columns read NaN).
LEGACY_WAKE_VALUES: tuple[AC, ...] = tuple(c for c in WAKE_VALUES if c < AC.TURBULENCE_N_MPS)
AUTOPILOT_VALUES: tuple[AC, ...] = (AC.T_S, *AUTOPILOT_COLUMNS)

_U32 = struct.Struct("<I")


class _Cursor:
    """Lays out fields by the CDR rules; offsets are absolute (header included)."""

    def __init__(self) -> None:
        self.names: list[str] = ["encapsulation"]
        self.formats: list[object] = [("u1", (4,))]
        self.offsets: list[int] = [0]
        self.position = 0  # relative to the first byte after the header

    def add(self, name: str, base: str, count: int = 1) -> None:
        size = np.dtype(base).itemsize
        if np.dtype(base).kind in "iuf":  # primitives align to their size; string bytes do not
            self.position += -self.position % size
        self.names.append(name)
        self.formats.append(base if count == 1 else (base, (count,)))
        self.offsets.append(len(ENCAPSULATION) + self.position)
        self.position += size * count

    def add_string(self, name: str, text: str) -> None:
        self.add(f"{name}_length", "<u4")
        self.add(name, f"S{len(text.encode()) + 1}")

    def dtype(self) -> np.dtype:
        return np.dtype({"names": self.names, "formats": self.formats, "offsets": self.offsets,
                         "itemsize": len(ENCAPSULATION) + self.position})


def _stamped(values: int) -> _Cursor:
    cursor = _Cursor()
    cursor.add("sec", "<i4")
    cursor.add("nanosec", "<u4")
    cursor.add("values", "<f8", values)
    return cursor


def state_dtype() -> np.dtype:
    """One ``AircraftState`` message: timestamp, then ``values`` (len(STATE_VALUES),) float64."""
    return _stamped(len(STATE_VALUES)).dtype()


def generator_field(j: int) -> str:
    """Field of the ``j``-th generator's float64 values (GENERATOR_COLUMNS order) in a wake dtype."""
    return f"generator{j}"


def wake_dtype(generators: Sequence[str], values: Sequence[AC] = WAKE_VALUES) -> np.dtype:
    """One ``AircraftWake`` message whose ``generators`` sequence holds these names, in order.

    ``values``: the float64 fields before ``generators`` (:data:`LEGACY_WAKE_VALUES` for old files).
    """
    cursor = _stamped(len(values))
    cursor.add("generator_count", "<u4")
    for j, name in enumerate(generators):
        cursor.add_string(f"{generator_field(j)}_name", name)
        cursor.add(generator_field(j), "<f8", len(GENERATOR_COLUMNS))
    return cursor.dtype()


def autopilot_dtype() -> np.dtype:
    """An ``AircraftAutopilot`` message up to and including ``phase`` (int32); ``phase_name`` follows."""
    cursor = _stamped(len(AUTOPILOT_VALUES))
    cursor.add("phase", "<i4")
    return cursor.dtype()


def string_bytes(text: str) -> bytes:
    """A CDR string: uint32 length (NUL included), UTF-8 bytes, NUL (4-aligned where it starts here)."""
    data = text.encode() + b"\0"
    return _U32.pack(len(data)) + data


def filled(dtype: np.dtype, rows: int, generators: Sequence[str] = ()) -> np.ndarray:
    """``rows`` records of ``dtype`` with the constant parts (header, sequence count, names) set, the rest 0."""
    one = np.zeros(1, dtype=dtype)
    one["encapsulation"] = np.frombuffer(ENCAPSULATION, dtype=np.uint8)
    if "generator_count" in dtype.names:
        one["generator_count"] = len(generators)
        for j, name in enumerate(generators):
            one[f"{generator_field(j)}_name_length"] = len(name.encode()) + 1
            one[f"{generator_field(j)}_name"] = name.encode()
    return np.repeat(one, rows)


def _doc(name: SchemaName) -> tuple[str, dict[str, str]]:
    """Description and field descriptions of a data message, from its JSON Schema (one source for both)."""
    document = schema_dict(name)
    about = document["description"].split(" A field whose value is NaN")[0]
    fields = {key: value.get("description", "") for key, value in document["properties"].items()}
    return about + " NaN where a value is not defined at this step.", fields


def _line(kind: str, name: str, comment: str) -> str:
    return f"{kind} {name}  # {comment}" if comment else f"{kind} {name}"


def _definition(name: SchemaName, values: Sequence[AC], extra: Sequence[str] = ()) -> list[str]:
    about, fields = _doc(name)
    lines = [f"# {ROS2_TYPE[name]}: {about}", _line(TIME_TYPE, "timestamp", fields["timestamp"])]
    lines += [_line("float64", field_name(c), fields[field_name(c)]) for c in values]
    return lines + list(extra)


def _dependency(type_name: str, lines: Sequence[str]) -> list[str]:
    return [_SEPARATOR, f"MSG: {type_name}", *lines]


_TIME_DEFINITION = _dependency(TIME_TYPE, ["int32 sec", "uint32 nanosec"])


def schema_text(name: SchemaName) -> bytes:
    """The ros2msg definition of data schema ``name`` (with its dependencies), as the MCAP Schema data."""
    if name is SchemaName.STATE:
        lines = _definition(name, STATE_VALUES)
    elif name is SchemaName.WAKE:
        _, fields = _doc(name)
        items = schema_dict(name)["properties"]["generators"]["items"]["properties"]
        lines = _definition(name, WAKE_VALUES, [_line(f"{GENERATOR_TYPE}[]", "generators", fields["generators"])])
        lines += _dependency(GENERATOR_TYPE, [_line("string", "name", items["name"]["description"])] + [
            _line("float64", field_name(c), items[field_name(c)]["description"]) for c in GENERATOR_COLUMNS])
    elif name is SchemaName.AUTOPILOT:
        _, fields = _doc(name)
        lines = _definition(name, AUTOPILOT_VALUES, [_line("int32", "phase", fields["phase"]),
                                                     _line("string", "phase_name", fields["phase_name"])])
    else:
        raise ValueError(f"{name.value} is not a CDR topic")
    return ("\n".join(lines + _TIME_DEFINITION) + "\n").encode()
