"""The live server process: a Foxglove WebSocket server fed with blocks of telemetry rows.

Run as ``python -m jsbsim_wake.live.server`` by :class:`~jsbsim_wake.live.sink.LiveSink`,
which talks to it over stdin/stdout with the recorder's framing
(:mod:`jsbsim_wake.record.protocol`): HELLO (JSON: address, run layout), then
BLOCK and EVENTS frames, then FINISH or EOF (the parent has gone).  Replies
are lines: ``ready PORT`` once it listens and every channel is declared, or
``error REASON`` (e.g. the port is in use), after which it exits.

It runs the official SDK (``foxglove.start_server``) in a context of its
own, on a loopback port of its own, behind :class:`~jsbsim_wake.live.gateway.Gateway`,
which listens on the user's address, accepts both subprotocols
(``foxglove.sdk.v1``, ``foxglove.websocket.v1``, or none named) and relays.
The SDK keeps a bounded queue per client and drops the oldest data message
when it is full, so a slow client costs this process nothing but the
encoding; the engine never waits for this process either (the sink drops a
block the pipe cannot take at once).  Encoding happens here, not in the
engine's process: it costs about as much as a co-simulation step.
SIGINT is ignored (the parent decides how a run ends).

The end (FINISH or EOF) is bounded, whatever the clients do: the listener
closes; if a client is connected the server lingers :data:`FINISH_LINGER_S`
so that the SDK can send what it queues (the last block, "run stopped");
then the SDK's server is stopped, which closes every reading client with a
Close frame, and :data:`STOP_GRACE_S` later every connection still open (a
client that does not read: the SDK's stop would wait for it for ever) is
reset.  The process exits at once after that; a timer of
:data:`EXIT_DEADLINE_S` kills it should anything still block.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import sys
import threading
import time
from typing import Any, BinaryIO

from jsbsim_wake.live.gateway import Gateway, listen
from jsbsim_wake.record.protocol import Frame, Reply, read_frame

#: Messages the SDK buffers per client before it drops the oldest data message.
CLIENT_BACKLOG_MESSAGES = 1024
#: After the run's last frame the server stays up this long, s, when a client is connected, so that its clients
#: receive what is queued (stopping discards what the SDK has not sent yet).  Short, so that the next run can
#: take the port.
FINISH_LINGER_S = 1.0
#: After the SDK's stop has begun, reading clients have this long, s, to take its Close frame; then every
#: connection still open is reset.
STOP_GRACE_S = 0.3
#: The process is killed (SIGALRM, default action) this long, s, after the run's end if it has not exited.
EXIT_DEADLINE_S = 1.8
#: The SDK's server listens here; clients connect to the gateway.
SDK_HOST = "127.0.0.1"


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text.removeprefix("FoxgloveError: ")


def serve(stdin: BinaryIO, reply_fd: int) -> int:
    """Serve one run (see the module docstring); returns the exit status."""

    def reply(line: bytes) -> None:
        os.write(reply_fd, line + b"\n")

    # The process may be started before its run is known (LiveProcess): load the SDK and the kernel meanwhile.
    import foxglove

    from jsbsim_wake.record import blockfmt

    blockfmt.load_kernel()
    first = read_frame(stdin)
    if first is None or first[0] is not Frame.HELLO:
        return 1
    hello: dict[str, Any] = json.loads(first[1])

    # The SDK reports client hang-ups and the like through Python logging; they are no news to the user.
    logging.getLogger("foxglove").addHandler(logging.NullHandler())
    logging.getLogger("foxglove").propagate = False
    try:
        public = listen(hello["host"], int(hello["port"]))
    except OSError as exc:        # in use, not this machine's address, a name that does not resolve
        reply(Reply.ERROR + b" " + (exc.strerror or _one_line(exc)).encode())
        return 2
    context = foxglove.Context()
    # Every channel is declared before the server listens: a client that connects at once is advertised the
    # whole set in one message (declared later, a channel reaches it only in a later advertisement).
    channels, encoder, layout = _declare_channels(hello, context)
    try:
        server = foxglove.start_server(name=hello["server_name"], host=SDK_HOST, port=0,
                                       context=context, message_backlog_size=CLIENT_BACKLOG_MESSAGES)
    except (RuntimeError, OSError, ValueError) as exc:
        public.close()
        reply(Reply.ERROR + b" " + _one_line(exc).encode())
        return 2
    gateway = Gateway(public, server.port)
    gateway.start()
    try:
        # READY only once the encoder is ready: the first blocks must not wait in the pipe for it
        reply(Reply.READY + b" " + str(gateway.port).encode())
        return _serve_run(stdin, channels, encoder, layout)
    finally:
        _shut_down(server, gateway)


def _shut_down(server: Any, gateway: Gateway) -> None:
    """End the service within :data:`EXIT_DEADLINE_S`, whatever the clients do (see the module docstring)."""
    signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.setitimer(signal.ITIMER_REAL, EXIT_DEADLINE_S)
    gateway.close_listener()
    if gateway.client_count():
        time.sleep(FINISH_LINGER_S)   # let the clients' queues drain (the last block, "run stopped")
    # The SDK's stop sends each client a Close frame and waits for every connection task, without a deadline.
    stopper = threading.Thread(target=server.stop, name="sdk-stop", daemon=True)
    stopper.start()
    stopper.join(STOP_GRACE_S)
    gateway.drop_all()               # the clients that did not take it (nor anything else) are reset
    stopper.join(STOP_GRACE_S)


def _declare_channels(hello: dict[str, Any], context: Any) -> tuple[list[Any], Any, Any]:
    """The run's channels in ``context`` (the recording's topics and schemas), its encoder and layout."""
    import foxglove

    from jsbsim_wake.live.encoding import LiveEncoder
    from jsbsim_wake.record.channels import message_encoding, schema_record
    from jsbsim_wake.record.encode import RunLayout
    from jsbsim_wake.record.topics import SchemaName

    layout = RunLayout(
        names=tuple(hello["names"]),
        leader_index=tuple(int(i) for i in hello["leader_index"]),
        start_time_ns=int(hello["start_time_ns"]),
        spans_m={k: float(v) for k, v in hello["spans_m"].items()},
        phase_names={k: tuple(v) for k, v in hello["phase_names"].items()},
        visual_every=int(hello.get("visual_every", 1)),
    )
    channels = []
    for topic, schema in layout.topics():
        name, encoding, data = schema_record(SchemaName(schema))
        channels.append(foxglove.Channel(topic, message_encoding=message_encoding(SchemaName(schema)),
                                         schema=foxglove.Schema(name=name, encoding=encoding, data=data),
                                         context=context).base)
    # issue 23: the path wake's centrelines (path mode only, as in the recording)
    from jsbsim_wake.record import vortices
    wanted = bool(hello.get("vortices", False))
    for topic, schema in ([(vortices.vortices_topic(n), SchemaName.VORTICES) for n in layout.names]
                          + [(vortices.SCENE_VORTICES_TOPIC, SchemaName.SCENE_UPDATE)]) if wanted else []:
        name, encoding, data = schema_record(schema)
        VORTEX_CHANNELS[topic] = len(channels)
        channels.append(foxglove.Channel(topic, message_encoding=message_encoding(schema),
                                         schema=foxglove.Schema(name=name, encoding=encoding, data=data),
                                         context=context).base)
    return channels, LiveEncoder(layout), layout


#: channel index of each vortices topic (filled by :func:`_declare_channels`)
VORTEX_CHANNELS: dict[str, int] = {}


def _serve_run(stdin: BinaryIO, channels: list[Any], encoder: Any, layout: Any) -> int:
    """Encode and log every frame until FINISH or EOF."""
    import numpy as np

    from jsbsim_wake.record.channels import log_message
    from jsbsim_wake.record.protocol import split_rows
    from jsbsim_wake.telemetry import AC, PAIR

    events = channels[encoder.events_channel]
    n = layout.n_aircraft
    shapes = ((n, len(AC)), (n, n, len(PAIR)), (n, 2, 2, 3))
    while True:
        frame = read_frame(stdin)
        if frame is None:
            return 0
        if frame[0] is Frame.FINISH:
            return 0
        kind, payload = frame
        if kind is Frame.BLOCK:
            if not any(channel.has_sinks() for channel in channels):
                continue            # nobody subscribes: nothing to encode
            rows, data = split_rows(payload)
            arrays, offset = [], 0
            for shape in shapes:
                count = rows * int(np.prod(shape))
                arrays.append(np.frombuffer(data, dtype=np.float64, count=count, offset=offset)
                              .reshape((rows, *shape)))
                offset += count * 8
            for channel, t_ns, body in encoder.encode(*arrays):
                channels[channel].log(body, t_ns, None)
        elif kind is Frame.EVENTS:
            for t_s, level, message in json.loads(payload):
                t_ns = int(round(float(t_s) * 1e9)) + layout.start_time_ns
                events.log(log_message(t_ns, level, message), t_ns, None)
        elif kind is Frame.VORTICES:
            from jsbsim_wake.record import vortices
            doc = json.loads(payload)
            t_ns = int(round(float(doc["t_s"]) * 1e9)) + layout.start_time_ns
            for name, fields in doc["generators"].items():
                index = VORTEX_CHANNELS.get(vortices.vortices_topic(name))
                if index is not None:
                    channels[index].log(vortices.encode(t_ns, fields), t_ns, None)
            scene = VORTEX_CHANNELS.get(vortices.SCENE_VORTICES_TOPIC)
            if scene is not None:
                channels[scene].log(vortices.scene_update(t_ns, doc["generators"]), t_ns, None)


def main() -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Replies go to the original stdout; anything printed by accident goes to stderr instead.
    reply_fd = os.dup(1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    stdin = os.fdopen(os.dup(0), "rb", buffering=1 << 16)
    return serve(stdin, reply_fd)


if __name__ == "__main__":
    status = main()
    # The service has ended and nothing is left to flush but stderr; skip the interpreter's teardown (numba's
    # alone takes about half a second) and the SDK's threads, which may still wait for a client that is gone.
    sys.stderr.flush()
    os._exit(status)
