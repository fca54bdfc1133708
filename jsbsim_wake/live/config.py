"""Where and how fast the live Foxglove server serves a run: parsed and checked before anything starts.

``--foxglove [HOST:]PORT`` (``PORT``, ``HOST:PORT``, ``[IPv6]:PORT`` or
``HOST`` alone; default 127.0.0.1:8765).  The server listens on loopback
unless the user asks otherwise twice: by naming a non-loopback host AND by
passing ``--foxglove-allow-remote``.  Anyone who can reach the port can
watch the run (the protocol has no authentication), hence the two steps.
"""

from __future__ import annotations

import ipaddress
import math
import socket
from dataclasses import dataclass

from jsbsim_wake.errors import InputError

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
#: Rate of the visual topics (/tf, /scene, fixes) and of the hand-off to the server, Hz of simulated time.
DEFAULT_RATE_HZ = 30.0
MAX_RATE_HZ = 1000.0


@dataclass(frozen=True)
class LiveConfig:
    """A validated live server: ``host`` and ``port`` to listen on, ``rate_hz`` of the visual topics.

    ``port`` 0 lets the system choose one (reported by
    :attr:`jsbsim_wake.live.sink.LiveSink.url`).
    """

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    rate_hz: float = DEFAULT_RATE_HZ
    allow_remote: bool = False

    @property
    def address(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"{host}:{self.port}"


def is_loopback(host: str) -> bool:
    """True when every address ``host`` names is a loopback address (127/8, ::1); False for a name that does not resolve."""
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None, proto=socket.IPPROTO_TCP)
    except (OSError, UnicodeError):
        return False
    return bool(infos) and all(ipaddress.ip_address(info[4][0].split("%")[0]).is_loopback for info in infos)


def _split(text: str, option: str) -> tuple[str, int]:
    text = text.strip()
    if not text:
        raise InputError(f"{option}: empty address (give [HOST:]PORT)")
    if text.startswith("["):                      # [IPv6]:PORT or [IPv6]
        end = text.find("]")
        if end < 0:
            raise InputError(f"{option} {text}: unclosed '[' in the address")
        host, rest = text[1:end], text[end + 1:]
        if rest and not rest.startswith(":"):
            raise InputError(f"{option} {text}: expected ':PORT' after ']'")
        port_text = rest[1:] if rest else str(DEFAULT_PORT)
    elif text.count(":") > 1:
        raise InputError(f"{option} {text}: write an IPv6 address in brackets, e.g. [::1]:{DEFAULT_PORT}")
    elif ":" in text:
        host, port_text = text.split(":")
    elif text.isdigit():
        host, port_text = DEFAULT_HOST, text
    else:
        host, port_text = text, str(DEFAULT_PORT)
    if not host:
        raise InputError(f"{option} {text}: empty host")
    try:
        port = int(port_text)
    except ValueError:
        raise InputError(f"{option} {text}: port must be an integer, got {port_text!r}") from None
    if not 0 <= port <= 65535:
        raise InputError(f"{option} {text}: port must be in 0..65535, got {port}")
    return host, port


def parse_live(address: str | None, *, allow_remote: bool = False, rate_hz: float | None = None,
               option: str = "--foxglove") -> LiveConfig:
    """A :class:`LiveConfig` from ``[HOST:]PORT`` (None: the default address); InputError naming ``option``."""
    host, port = (DEFAULT_HOST, DEFAULT_PORT) if address is None else _split(address, option)
    rate = DEFAULT_RATE_HZ if rate_hz is None else float(rate_hz)
    if not (math.isfinite(rate) and 0.0 < rate <= MAX_RATE_HZ):
        raise InputError(f"{option}-rate: must be > 0 and <= {MAX_RATE_HZ:g} Hz, got {rate_hz}")
    if not allow_remote and not is_loopback(host):
        raise InputError(f"{option} {address}: {host} is not a loopback address; anyone who can reach it "
                         f"can watch the run: pass {option}-allow-remote to serve on it")
    return LiveConfig(host=host, port=port, rate_hz=rate, allow_remote=allow_remote)
