"""Shared pieces of the MAVLink tests: known telemetry, free ports, a receiver.

Everything runs on 127.0.0.1 with real sockets.  Waits are bounded by a
wall-clock deadline (a test fails instead of hanging), but no assertion is
about how long something took.
"""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from pymavlink.dialects.v20 import common as mavlink2

from jsbsim_wake.mavlink import MavlinkStreamer
from jsbsim_wake.telemetry import AC, Telemetry

DT_S = 1.0 / 120.0
ORIGIN_ALT_M = 1000.0
DEADLINE_S = 20.0

#: Per-aircraft known values; aircraft i adds i * step to each (see known_telemetry).
BASE = {
    AC.LAT_RAD: (math.radians(47.5), math.radians(0.01)),
    AC.LON_RAD: (math.radians(-122.3), math.radians(-0.02)),
    AC.ALT_M: (1100.0, 15.0),
    AC.N_M: (0.0, -40.0),
    AC.E_M: (0.0, 20.0),
    AC.D_M: (-100.0, -15.0),
    AC.VN_MPS: (100.0, 1.0),
    AC.VE_MPS: (-5.0, 0.5),
    AC.VD_MPS: (-2.0, 0.25),
    AC.PHI_RAD: (0.1, 0.05),
    AC.THETA_RAD: (0.05, -0.02),
    AC.PSI_RAD: (5.9, 0.1),        # > pi: ATTITUDE.yaw must wrap to negative
    AC.P_RAD_S: (0.01, 0.01),
    AC.Q_RAD_S: (-0.02, 0.01),
    AC.R_RAD_S: (0.03, 0.01),
    AC.VTAS_MPS: (101.0, 1.0),
    AC.VCAS_MPS: (95.0, 1.0),
    AC.THROTTLE_CMD: (0.7, 0.05),
    AC.WIND_BX_MPS: (0.5, 0.1),
    AC.WIND_BY_MPS: (-1.5, 0.1),
    AC.WIND_BZ_MPS: (3.25, 0.1),
    AC.P_EFF_RAD_S: (0.2, 0.01),
    AC.Q_EFF_RAD_S: (-0.03, 0.01),
    AC.R_EFF_RAD_S: (0.004, 0.01),
}


def known_telemetry(n_aircraft: int) -> Telemetry:
    """A Telemetry whose aircraft i holds BASE[col][0] + i * BASE[col][1]; t = 0."""
    names = tuple(f"ac{i}" for i in range(n_aircraft))
    roles = ("leader",) + ("trailer",) * (n_aircraft - 1)
    leaders = (-1,) + (0,) * (n_aircraft - 1)
    tel = Telemetry(names=names, roles=roles, leader_index=leaders,
                    origin_lat_rad=math.radians(47.5), origin_lon_rad=math.radians(-122.3),
                    origin_alt_m=ORIGIN_ALT_M, filament_length_m=500.0)
    tel.aircraft[:] = 0.0
    for column, (value, step) in BASE.items():
        for i in range(n_aircraft):
            tel.aircraft[i, column] = value + i * step
    return tel


def set_time(tel: Telemetry, t_s: float) -> None:
    tel.aircraft[:, AC.T_S] = t_s


def free_port(kind: int = socket.SOCK_DGRAM) -> int:
    """A port that was free on 127.0.0.1 a moment ago."""
    with socket.socket(socket.AF_INET, kind) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def drive(link: MavlinkStreamer, tel: Telemetry, t0_s: float, n_steps: int) -> float:
    """Run ``n_steps`` engine steps from ``t0_s``; return the next step's time."""
    for k in range(n_steps):
        set_time(tel, t0_s + k * DT_S)
        link.update(tel)
    return t0_s + n_steps * DT_S


def parser(key: bytes | None = None) -> mavlink2.MAVLink:
    """A receiving pymavlink MAVLink object (robust: bad data becomes BAD_DATA)."""
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    mav.robust_parsing = True
    if key is not None:
        mav.signing.secret_key = key
    return mav


def good_messages(mav: mavlink2.MAVLink, data: bytes) -> list[mavlink2.MAVLink_message]:
    """Every message of ``data`` that parsed (CRC and, if keyed, signature good)."""
    messages = mav.parse_buffer(data) or []
    return [m for m in messages if m.get_type() != "BAD_DATA"]


def wait_until(condition: Callable[[], bool], step: Callable[[], None]) -> bool:
    """Call ``step`` until ``condition`` holds or DEADLINE_S of wall time pass."""
    deadline = time.monotonic() + DEADLINE_S
    while time.monotonic() < deadline:
        if condition():
            return True
        step()
        time.sleep(0.001)
    return condition()


@contextmanager
def udp_receiver() -> Iterator[socket.socket]:
    """A non-blocking UDP socket bound to a free 127.0.0.1 port."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    try:
        yield sock
    finally:
        sock.close()


def read_datagrams(sock: socket.socket) -> tuple[bytes, tuple[str, int] | None]:
    """Everything queued on a non-blocking UDP socket, and the last sender."""
    chunks: list[bytes] = []
    sender = None
    while True:
        try:
            data, sender = sock.recvfrom(65536)
        except BlockingIOError:
            return b"".join(chunks), sender
        chunks.append(data)


def read_stream(sock: socket.socket) -> bytes:
    """Everything queued on a non-blocking TCP socket (b'' if none)."""
    chunks: list[bytes] = []
    while True:
        try:
            data = sock.recv(65536)
        except BlockingIOError:
            break
        if not data:
            break
        chunks.append(data)
    return b"".join(chunks)
