"""PROTOCOL_VERSION (message id 300), which pymavlink 2.4.50's common dialect lacks.

The definition is MAVLink's ``message_definitions`` (``PROTOCOL_VERSION``, id
300; in common.xml, later moved to minimal.xml), transcribed field by field::

    uint16_t    version               active MAVLink version * 100 (200 = v2.0)
    uint16_t    min_version           lowest version supported
    uint16_t    max_version           highest version supported
    uint8_t[8]  spec_version_hash     first 8 bytes of the spec's git hash
    uint8_t[8]  library_version_hash  first 8 bytes of the library's git hash

MAVLink 2 puts the fields on the wire sorted by type size (stable), which is
the declared order here, and has no extension fields for this message.  The
CRC extra byte is derived from the definition exactly as mavgen does
(:func:`crc_extra`), and a test checks it against an independent
computation.  :class:`ProtocolVersionMessage` is a pymavlink message, so any
``MAVLink.send`` packs, frames and signs it like a generated one.
"""

from __future__ import annotations

import struct

from pymavlink.dialects.v20 import common as mavlink2
from pymavlink.generator.mavcrc import x25crc

MSG_ID = 300
NAME = "PROTOCOL_VERSION"
#: (C type, field name, array length or 0), in wire order.
FIELDS: tuple[tuple[str, str, int], ...] = (
    ("uint16_t", "version", 0),
    ("uint16_t", "min_version", 0),
    ("uint16_t", "max_version", 0),
    ("uint8_t", "spec_version_hash", 8),
    ("uint8_t", "library_version_hash", 8),
)
_FORMAT = "<HHH8s8s"


def crc_extra(name: str = NAME, fields: tuple[tuple[str, str, int], ...] = FIELDS) -> int:
    """mavgen's CRC extra: X.25 over "NAME " and "type name " per field (+ array length byte)."""
    crc = x25crc()
    crc.accumulate_str(name + " ")
    for c_type, field_name, length in fields:
        crc.accumulate_str(c_type + " ")
        crc.accumulate_str(field_name + " ")
        if length:
            crc.accumulate([length])
    return (crc.crc & 0xFF) ^ (crc.crc >> 8)


CRC_EXTRA = crc_extra()


class ProtocolVersionMessage(mavlink2.MAVLink_message):
    """One PROTOCOL_VERSION message (pymavlink message interface)."""

    id = MSG_ID
    msgname = NAME
    fieldnames = [f for _, f, _ in FIELDS]
    ordered_fieldnames = fieldnames
    fieldtypes = [t for t, _, _ in FIELDS]
    fielddisplays_by_name: dict[str, str] = {}
    fieldenums_by_name: dict[str, str] = {}
    fieldunits_by_name: dict[str, str] = {}
    native_format = bytearray(b"<HHHBB")
    orders = [0, 1, 2, 3, 4]
    lengths = [1, 1, 1, 8, 8]
    array_lengths = [0, 0, 0, 8, 8]
    crc_extra = CRC_EXTRA
    unpacker = struct.Struct(_FORMAT)
    instance_field = None
    instance_offset = -1

    def __init__(self, version: int, min_version: int, max_version: int,
                 spec_version_hash: bytes = bytes(8), library_version_hash: bytes = bytes(8)) -> None:
        super().__init__(MSG_ID, NAME)
        self._fieldnames = self.fieldnames
        self._instance_field = None
        self._instance_offset = -1
        self.version = version
        self.min_version = min_version
        self.max_version = max_version
        self.spec_version_hash = bytes(spec_version_hash)
        self.library_version_hash = bytes(library_version_hash)

    def pack(self, mav: mavlink2.MAVLink, force_mavlink1: bool = False) -> bytes:
        payload = struct.pack(_FORMAT, self.version, self.min_version, self.max_version,
                              self.spec_version_hash, self.library_version_hash)
        return self._pack(mav, CRC_EXTRA, payload, force_mavlink1=force_mavlink1)


def decode(payload: bytes) -> tuple[int, int, int, bytes, bytes]:
    """(version, min_version, max_version, spec hash, library hash) of a (zero-trimmed) payload."""
    size = struct.calcsize(_FORMAT)
    return struct.unpack(_FORMAT, bytes(payload[:size]).ljust(size, b"\0"))
