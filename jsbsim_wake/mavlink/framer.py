"""Find MAVLink 1 and 2 packets in a byte stream that may hold garbage.

pymavlink's own robust parser skips the whole length a corrupt header claims,
so one stray 0xFD byte followed by a large length swallows the real packets
behind it.  :class:`Framer` resynchronises the way the C library does: a
candidate that fails (bad CRC, bad signature, unknown message, impossible
flags) costs one byte, and the scan resumes at the next start marker.
Decoding, CRC and signature checks are pymavlink's (``MAVLink.decode``), so
every message comes out exactly as pymavlink would give it.

The buffer is bounded: bytes beyond :data:`MAX_BUFFER_BYTES` that form no
packet are dropped.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink2

from jsbsim_wake.mavlink.signing import SigningConfig

_V1, _V2 = 0xFE, 0xFD
_V1_OVERHEAD = 6 + 2           # header + CRC
_V2_OVERHEAD = 10 + 2
_SIGNATURE_BYTES = 13
_SIGNED = 0x01
#: Largest possible packet (MAVLink 2, 255-byte payload, signed).
MAX_PACKET_BYTES = _V2_OVERHEAD + 255 + _SIGNATURE_BYTES
#: Unparsed bytes kept between feeds.
MAX_BUFFER_BYTES = 4 * MAX_PACKET_BYTES


class Framer:
    """Incremental packet finder for one source (one UDP peer, one TCP connection)."""

    def __init__(self, signing: SigningConfig | None = None) -> None:
        self._mav = mavlink2.MAVLink(None, srcSystem=0, srcComponent=0)
        if signing is not None:
            # a signed link takes only correctly signed packets (pymavlink checks in decode)
            self._mav.signing.secret_key = signing.key
        self._buf = bytearray()
        self.bad_bytes = 0      #: bytes skipped as garbage or corrupt packets

    def feed(self, data: bytes, datagram: bool = False) -> list[mavlink2.MAVLink_message]:
        """Every complete, valid message of the buffer after appending ``data``.

        ``datagram`` True: ``data`` is one whole UDP datagram, in which a packet
        never continues into the next one, so an incomplete candidate is garbage
        (its first byte is skipped and the scan goes on inside it), and nothing
        is kept for the next feed.
        """
        buf = self._buf
        buf += data
        out: list[mavlink2.MAVLink_message] = []
        pos = 0
        n = len(buf)
        while pos < n:
            v2 = buf.find(_V2, pos)
            v1 = buf.find(_V1, pos)
            start = min(i for i in (v1, v2, n) if i >= 0)
            self.bad_bytes += start - pos
            pos = start
            if pos >= n:
                break
            if pos + 3 > n:
                if datagram:
                    self.bad_bytes += n - pos
                    pos = n
                break                             # header not complete yet
            length = buf[pos + 1]
            if buf[pos] == _V2:
                flags = buf[pos + 2]
                if flags & ~_SIGNED:
                    self.bad_bytes += 1
                    pos += 1
                    continue
                size = _V2_OVERHEAD + length + (_SIGNATURE_BYTES if flags & _SIGNED else 0)
            else:
                size = _V1_OVERHEAD + length
            if pos + size > n:
                if datagram:
                    self.bad_bytes += 1
                    pos += 1
                    continue
                break                             # wait for the rest
            try:
                msg = self._mav.decode(bytearray(buf[pos:pos + size]))
            except Exception:                     # MAVError, struct.error: not a packet here
                msg = None
            if msg is None or isinstance(msg, mavlink2.MAVLink_unknown):
                # an unknown id cannot be CRC-checked (no CRC extra): not trusted as a packet
                self.bad_bytes += 1
                pos += 1
                continue
            out.append(msg)
            pos += size
        del buf[:pos]
        if len(buf) > MAX_BUFFER_BYTES:
            # a claimed length that never completes: keep only what a packet could still need
            self.bad_bytes += len(buf) - MAX_PACKET_BYTES
            del buf[:len(buf) - MAX_PACKET_BYTES]
        return out
