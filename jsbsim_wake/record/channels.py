"""Schema records and message encodings of the run's channels, shared by every sink.

The MCAP writer (:mod:`~jsbsim_wake.record.writer`) and the live Foxglove
server (:mod:`jsbsim_wake.live`) declare the same channels from here: the
data topics as CDR under their ``ros2msg`` schemas (:mod:`~jsbsim_wake.record.cdr`),
the ``foxglove.*`` topics as JSON under their JSON Schemas.
"""

from __future__ import annotations

import json

from jsbsim_wake.record import cdr
from jsbsim_wake.record.schemas import schema_text
from jsbsim_wake.record.topics import SchemaName

_LOG_TEMPLATE = ('{"timestamp":{"sec":%d,"nsec":%d},"level":%d,"message":%s,'
                 '"name":"jsbsim_wake","file":"","line":0}')


def schema_record(name: SchemaName) -> tuple[str, str, bytes]:
    """(name, encoding, data) of the schema of ``name``: ros2msg for the data topics, else JSON Schema."""
    if name in cdr.ROS2_TYPE:
        return cdr.ROS2_TYPE[name], cdr.SCHEMA_ENCODING, cdr.schema_text(name)
    if name is SchemaName.VORTICES:
        from jsbsim_wake.record import vortices
        return vortices.ROS2_VORTICES_TYPE, cdr.SCHEMA_ENCODING, vortices.schema_text()
    return name.value, "jsonschema", schema_text(name)


def message_encoding(name: SchemaName) -> str:
    """Message encoding of a channel under schema ``name``: ``cdr`` or ``json``."""
    return cdr.MESSAGE_ENCODING if (name in cdr.ROS2_TYPE or name is SchemaName.VORTICES) else "json"


def log_message(log_ns: int, level: int, message: str) -> bytes:
    """A ``foxglove.Log`` JSON body (the ``/events`` topic) stamped ``log_ns`` (absolute, ns)."""
    return (_LOG_TEMPLATE % (*divmod(int(log_ns), 1_000_000_000), int(level), json.dumps(str(message)))).encode()
