"""MAVLink 2 message signing: the key and its sources.

A signing key is 32 bytes.  It comes from a key file (32 raw bytes, or 64 hex
digits with optional surrounding whitespace) or from a passphrase, hashed the
way MAVProxy's ``signing setup PASSPHRASE`` does it (the key is the SHA-256
digest of the passphrase's UTF-8 bytes), so a GCS configured with the same
passphrase accepts the stream.

The signature timestamp counts 10 microsecond units since 2015-01-01 00:00:00
UTC (MAVLink 2 signing specification); :func:`signing_timestamp_now` gives it.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path

from jsbsim_wake.errors import InputError

KEY_BYTES = 32
#: 2015-01-01T00:00:00Z as a Unix time, s (the MAVLink signing epoch).
SIGNING_EPOCH_UNIX_S = 1420070400
#: Signature timestamp ticks per second (units of 10 microseconds).
SIGNING_TICKS_PER_S = 100_000


@dataclass(frozen=True)
class SigningConfig:
    """Signing: the 32-byte secret key and the link id (0..255) of outgoing packets; incoming
    requests must be signed with the same key."""

    key: bytes
    link_id: int = 0

    def __post_init__(self) -> None:
        if len(self.key) != KEY_BYTES:
            raise InputError(f"mavlink signing key: must be {KEY_BYTES} bytes, got {len(self.key)}")
        if not 0 <= self.link_id <= 255:
            raise InputError(f"mavlink signing link_id: must be in 0..255, got {self.link_id}")

    def __repr__(self) -> str:  # keep the secret out of logs and tracebacks
        return f"SigningConfig(key=<{KEY_BYTES} bytes>, link_id={self.link_id})"

    @classmethod
    def from_passphrase(cls, passphrase: str, link_id: int = 0) -> SigningConfig:
        """Key = SHA-256(passphrase), as MAVProxy's ``signing setup`` derives it."""
        if not passphrase:
            raise InputError("mavlink signing passphrase: must not be empty")
        return cls(hashlib.sha256(passphrase.encode("utf-8")).digest(), link_id)

    @classmethod
    def from_key_file(cls, path: Path | str, link_id: int = 0) -> SigningConfig:
        """Read a key file: exactly 32 raw bytes, or 64 hex digits (whitespace ignored)."""
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise InputError(f"mavlink signing key file {str(path)!r}: {exc.strerror}") from None
        if len(data) == KEY_BYTES:
            return cls(data, link_id)
        try:
            key = bytes.fromhex(data.decode("ascii").strip())
        except (UnicodeDecodeError, ValueError):
            key = b""
        if len(key) != KEY_BYTES:
            raise InputError(
                f"mavlink signing key file {str(path)!r}: expected {KEY_BYTES} raw bytes "
                f"or {2 * KEY_BYTES} hex digits, got {len(data)} bytes")
        return cls(key, link_id)


def signing_timestamp_now(unix_time_s: float | None = None) -> int:
    """Signature timestamp for a Unix time (default: now), 10 us ticks since 2015."""
    now_s = time.time() if unix_time_s is None else unix_time_s
    return max(0, int((now_s - SIGNING_EPOCH_UNIX_S) * SIGNING_TICKS_PER_S))
