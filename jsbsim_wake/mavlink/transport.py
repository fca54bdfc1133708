"""Non-blocking byte transports for the MAVLink stream.

Every socket here is non-blocking and every call returns at once: the physics
must never wait for the network.  A packet that cannot be handed to the kernel
right now is dropped and counted (telemetry is perishable; the next tick
carries fresher values).  Incoming bytes are returned by :meth:`service`,
at most ``max_bytes`` per call, tagged with where they came from (one
MAVLink parser per source keeps each stream's framing); what is left stays
in the kernel's buffer (UDP drops the excess there), so a flooding peer
can take no more than that budget from a step.

:func:`open_transport` builds the transport for an :class:`Endpoint`; it raises
:class:`~jsbsim_wake.errors.InputError` when a listening address cannot be
bound.  A TCP server that is not up yet is not an input error: the client
keeps trying, rate-limited, without blocking.
"""

from __future__ import annotations

import errno
import socket
from collections.abc import Hashable
from dataclasses import dataclass
from typing import Protocol

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.endpoint import Endpoint, Scheme

_RECV_CHUNK_BYTES = 65536
#: Reads per service call (with the byte budget, bounds the time a flooding peer can take).
_MAX_READS_PER_SERVICE = 32
#: Received bytes, tagged with their source (a UDP peer address, a TCP connection).
Received = list[tuple[Hashable, bytes]]
#: Remembered udpin peers; the oldest is forgotten beyond this.
_MAX_UDP_PEERS = 8
#: A dead peer must give EPIPE, never a SIGPIPE that kills the run (embedders may reset SIG_IGN).
_SEND_FLAGS = getattr(socket, "MSG_NOSIGNAL", 0)
_IN_PROGRESS = (errno.EINPROGRESS, errno.EALREADY, errno.EWOULDBLOCK)


@dataclass(frozen=True)
class LinkOptions:
    """Tuning of the transports (defaults suit a GCS on a LAN)."""

    reconnect_interval_s: float = 1.0   #: wall-clock time between TCP connection attempts, s
    connect_timeout_s: float = 3.0      #: a TCP connect still pending after this is abandoned, s
    tcp_buffer_bytes: int = 65536       #: per-connection backlog before packets are dropped
    max_datagram_bytes: int = 1400      #: packets are batched into UDP datagrams up to this size

    def __post_init__(self) -> None:
        if not self.reconnect_interval_s > 0.0:
            raise InputError(f"reconnect_interval_s: must be > 0, got {self.reconnect_interval_s}")
        if not self.connect_timeout_s > 0.0:
            raise InputError(f"connect_timeout_s: must be > 0, got {self.connect_timeout_s}")
        if self.tcp_buffer_bytes < 280:  # one maximal MAVLink 2 packet must fit
            raise InputError(f"tcp_buffer_bytes: must be >= 280, got {self.tcp_buffer_bytes}")
        if self.max_datagram_bytes < 280:
            raise InputError(f"max_datagram_bytes: must be >= 280, got {self.max_datagram_bytes}")


class Transport(Protocol):
    """What the streamer needs from a transport."""

    @property
    def bytes_received(self) -> int:
        """Incoming bytes read so far."""
        ...

    @property
    def connections(self) -> int:
        """TCP connections established so far (0 for UDP)."""
        ...

    @property
    def datagrams(self) -> bool:
        """True when each received chunk is one whole datagram (UDP), False for a stream (TCP)."""
        ...

    def send(self, packets: list[bytes]) -> int:
        """Queue/send whole packets now; return how many were dropped."""
        ...

    def service(self, now_s: float, max_bytes: int) -> Received:
        """Read up to about ``max_bytes`` of input, accept/reconnect, flush backlog.

        ``now_s`` is monotonic wall time, s.  Returns what was read, by source.
        """
        ...

    def close(self) -> None: ...


def open_transport(endpoint: Endpoint, options: LinkOptions) -> Transport:
    """Create the transport for ``endpoint`` (raises InputError if it cannot bind)."""
    scheme = endpoint.scheme
    if scheme is Scheme.TCP:
        return TcpClientTransport(endpoint, options)
    if scheme is Scheme.TCP_IN:
        return TcpServerTransport(endpoint, options)
    return UdpTransport(endpoint, options)


def _datagrams(packets: list[bytes], limit_bytes: int) -> list[tuple[bytes, int]]:
    """Join packets into datagrams of at most ``limit_bytes``; (payload, packet count)."""
    out: list[tuple[bytes, int]] = []
    chunk: list[bytes] = []
    size = 0
    for packet in packets:
        if chunk and size + len(packet) > limit_bytes:
            out.append((b"".join(chunk), len(chunk)))
            chunk, size = [], 0
        chunk.append(packet)
        size += len(packet)
    if chunk:
        out.append((b"".join(chunk), len(chunk)))
    return out


class UdpTransport:
    """udpout / udpbcast (send to one address) and udpin / udp (reply to peers)."""

    datagrams = True

    def __init__(self, endpoint: Endpoint, options: LinkOptions) -> None:
        self._options = options
        self._listening = endpoint.scheme.is_listening
        self._peers: dict[tuple[str, int], None] = {}   # insertion-ordered set
        self.bytes_received = 0
        self.connections = 0
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.setblocking(False)
            if self._listening:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                sock.bind(endpoint.address)
            else:
                if endpoint.scheme is Scheme.UDP_BCAST:
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
                self._peers[endpoint.address] = None
        except OSError as exc:
            sock.close()
            raise InputError(f"mavlink url {endpoint.url!r}: cannot bind ({exc.strerror})") from None
        self._sock = sock

    def send(self, packets: list[bytes]) -> int:
        if not self._peers:
            return len(packets)  # udpin before any GCS has spoken
        dropped = 0
        for payload, count in _datagrams(packets, self._options.max_datagram_bytes):
            failed = False
            for peer in self._peers:
                try:
                    self._sock.sendto(payload, peer)
                except OSError:
                    # EAGAIN (full buffer), ENOBUFS, ENETUNREACH, ...: drop, never wait
                    failed = True
            dropped += count if failed else 0
        return dropped

    def service(self, now_s: float, max_bytes: int) -> Received:
        received: Received = []
        budget = max_bytes
        for _ in range(_MAX_READS_PER_SERVICE):
            if budget <= 0:
                break
            try:
                data, peer = self._sock.recvfrom(_RECV_CHUNK_BYTES)
            except OSError:
                # EAGAIN: nothing more; ECONNREFUSED from an ICMP error: ignore too
                break
            self.bytes_received += len(data)
            budget -= len(data)
            received.append((peer, data))
            if self._listening and peer not in self._peers:
                self._peers[peer] = None
                if len(self._peers) > _MAX_UDP_PEERS:
                    del self._peers[next(iter(self._peers))]
        return received

    def close(self) -> None:
        self._sock.close()


class _TcpConnection:
    """One established TCP stream with a bounded backlog of whole packets."""

    def __init__(self, sock: socket.socket, limit_bytes: int) -> None:
        self.sock = sock
        self._limit_bytes = limit_bytes
        self._backlog = bytearray()
        self.alive = True
        self.bytes_received = 0

    def send(self, packets: list[bytes]) -> int:
        dropped = 0
        for packet in packets:
            # a packet is queued whole or not at all, so the stream stays framed
            if len(self._backlog) + len(packet) > self._limit_bytes:
                dropped += 1
            else:
                self._backlog += packet
        self.flush()
        return dropped

    def flush(self) -> None:
        while self._backlog and self.alive:
            try:
                sent = self.sock.send(self._backlog, _SEND_FLAGS)
            except BlockingIOError:
                return
            except OSError:
                self.alive = False
                return
            del self._backlog[:sent]

    def drain(self, max_bytes: int) -> bytes:
        """Up to ``max_bytes`` of what the peer sent (b'' if nothing)."""
        chunks: list[bytes] = []
        budget = max_bytes
        for _ in range(_MAX_READS_PER_SERVICE):
            if budget <= 0:
                break
            try:
                data = self.sock.recv(min(budget, _RECV_CHUNK_BYTES))
            except BlockingIOError:
                break
            except OSError:
                self.alive = False
                break
            if not data:  # orderly shutdown by the peer
                self.alive = False
                break
            self.bytes_received += len(data)
            budget -= len(data)
            chunks.append(data)
        return b"".join(chunks)

    def close(self) -> None:
        self.alive = False
        self.sock.close()


class TcpClientTransport:
    """``tcp:HOST:PORT``: connect without blocking, reconnect after a loss."""

    datagrams = False

    def __init__(self, endpoint: Endpoint, options: LinkOptions) -> None:
        self._address = endpoint.address
        self._options = options
        self._conn: _TcpConnection | None = None
        self._pending: socket.socket | None = None
        self._pending_since_s = 0.0
        self._next_attempt_s = float("-inf")   # first attempt at the first service call
        self._received_closed = 0
        self.connections = 0

    @property
    def bytes_received(self) -> int:
        live = self._conn.bytes_received if self._conn is not None else 0
        return self._received_closed + live

    def send(self, packets: list[bytes]) -> int:
        if self._conn is None or not self._conn.alive:
            return len(packets)
        return self._conn.send(packets)

    def service(self, now_s: float, max_bytes: int) -> Received:
        if self._conn is not None:
            conn = self._conn
            data = conn.drain(max_bytes)
            conn.flush()
            if not conn.alive:
                self._drop_connection(now_s)
            return [(conn, data)] if data else []
        if self._pending is not None:
            self._poll_pending(now_s)
        elif now_s >= self._next_attempt_s:
            self._start_attempt(now_s)
        return []

    def _start_attempt(self, now_s: float) -> None:
        self._next_attempt_s = now_s + self._options.reconnect_interval_s
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._pending = sock
        self._pending_since_s = now_s
        self._poll_pending(now_s)

    def _poll_pending(self, now_s: float) -> None:
        # Repeating connect on a non-blocking socket reports progress without
        # select(), which fails for descriptors above FD_SETSIZE.
        sock = self._pending
        assert sock is not None
        code = sock.connect_ex(self._address)
        if code in (0, errno.EISCONN):
            self._pending = None
            self._conn = _TcpConnection(sock, self._options.tcp_buffer_bytes)
            self.connections += 1
        elif code in _IN_PROGRESS and now_s - self._pending_since_s <= self._options.connect_timeout_s:
            return
        else:   # refused, unreachable, timed out: try again after the interval
            self._pending = None
            sock.close()

    def _drop_connection(self, now_s: float) -> None:
        assert self._conn is not None
        self._received_closed += self._conn.bytes_received
        self._conn.close()
        self._conn = None
        self._next_attempt_s = now_s + self._options.reconnect_interval_s

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._pending is not None:
            self._pending.close()
            self._pending = None


class TcpServerTransport:
    """``tcpin:HOST:PORT``: accept any number of GCS clients, stream to all."""

    datagrams = False

    def __init__(self, endpoint: Endpoint, options: LinkOptions) -> None:
        self._options = options
        self._clients: list[_TcpConnection] = []
        self._received_closed = 0
        self.connections = 0
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind(endpoint.address)
            sock.listen(8)
            sock.setblocking(False)
        except OSError as exc:
            sock.close()
            raise InputError(f"mavlink url {endpoint.url!r}: cannot listen ({exc.strerror})") from None
        self._listener = sock

    @property
    def bytes_received(self) -> int:
        return self._received_closed + sum(c.bytes_received for c in self._clients)

    def send(self, packets: list[bytes]) -> int:
        if not self._clients:
            return len(packets)
        return max(client.send(packets) for client in self._clients)

    def service(self, now_s: float, max_bytes: int) -> Received:
        while True:
            try:
                sock, _ = self._listener.accept()
            except OSError:
                break
            sock.setblocking(False)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self._clients.append(_TcpConnection(sock, self._options.tcp_buffer_bytes))
            self.connections += 1
        received: Received = []
        budget = max(1, max_bytes // max(1, len(self._clients)))   # shared fairly
        for client in self._clients:
            data = client.drain(budget)
            client.flush()
            if data:
                received.append((client, data))
        dead = [c for c in self._clients if not c.alive]
        for client in dead:
            self._received_closed += client.bytes_received
            client.close()
            self._clients.remove(client)
        return received

    def close(self) -> None:
        for client in self._clients:
            client.close()
        self._clients.clear()
        self._listener.close()
