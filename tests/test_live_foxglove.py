"""The live Foxglove view against a real client, a real run and its real recording.

The client (tests/foxglove_ws_client.py) is written with the ``websockets``
package from the protocol's specification, not with our server code.  The
CDR data messages are decoded by mcap-ros2-support's decoder, the JSON ones
by ``json``; both are compared with the MCAP file of the same run (recorded
with --out while it was served).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("foxglove")
pytest.importorskip("websockets")
from mcap.reader import make_reader  # noqa: E402
from mcap.records import Schema  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from foxglove_ws_client import (  # noqa: E402
    SUBPROTOCOLS,
    Session,
    connect_when_up,
    handshake,
    receive_until_closed,
    subscribe_all,
)
from mavlink_helpers import free_port  # noqa: E402

from jsbsim_wake.errors import InputError  # noqa: E402
from jsbsim_wake.live.config import DEFAULT_PORT, parse_live  # noqa: E402

NAMES = ("tanker", "receiver")
STATE_TOPICS = {f"/aircraft/{n}/state" for n in NAMES}
NEEDED = {"/tf", "/scene", "/events", *STATE_TOPICS}


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "jsbsim_wake", *args]


def _mcap_messages(path) -> tuple[dict[str, dict[int, list[bytes]]], dict[str, Schema]]:
    """topic -> {log ns: [data, ...]} (/tf has one message per aircraft and time) and topic -> schema of a run file."""
    out: dict[str, dict[int, list[bytes]]] = {}
    schemas: dict[str, Schema] = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            out.setdefault(channel.topic, {}).setdefault(message.log_time, []).append(message.data)
            schemas[channel.topic] = schema
    return out, schemas


def test_a_live_run_serves_the_recordings_topics_and_states(tmp_path):
    port = free_port(socket.SOCK_STREAM)
    out = tmp_path / "run.mcap"
    run = subprocess.Popen(cli("run", "refueling", "--duration", "4", "--speed", "2", "--out", str(out),
                               "--foxglove", f"127.0.0.1:{port}"),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        session = Session()
        with connect_when_up(f"ws://127.0.0.1:{port}", deadline) as ws:
            handshake(ws, session, NEEDED, deadline)
            subscriptions = subscribe_all(ws, session)
            receive_until_closed(ws, session, subscriptions, deadline)
        stdout, stderr = run.communicate(timeout=60)
    finally:
        run.kill()
    assert run.returncode == 0, stderr
    assert f"foxglove: serving ws://127.0.0.1:{port}" in stderr
    assert "dropped" in stdout and "0 dropped" in stdout, stdout

    assert session.subprotocol in SUBPROTOCOLS
    assert session.server_info is not None and session.server_info["name"] == "jsbsim-wake refueling"
    recorded, schemas = _mcap_messages(out)
    advertised = {c["topic"]: c for c in session.channels.values()}
    # the recording's closing messages (the encounter's severity, written once the run has ended) are
    # not served live: the live view ends with the run
    per_step = {t for t in recorded if not t.endswith("/severity")}
    assert set(advertised) == per_step | {"/events"} or set(advertised) == per_step
    for topic, channel in advertised.items():   # same schemas and encodings as the recording
        if topic not in schemas:
            continue
        assert channel["schemaName"] == schemas[topic].name
        assert channel["schemaEncoding"] == schemas[topic].encoding
        assert channel["schema"].encode() == schemas[topic].data
        assert channel["encoding"] == ("cdr" if schemas[topic].encoding == "ros2msg" else "json")

    factory = DecoderFactory()
    for k, topic in enumerate(sorted(STATE_TOPICS)):
        live = session.messages.get(topic, [])
        mine = recorded[topic]
        # the client joins during the trim: it sees the whole run (at least most of it on a busy machine)
        assert len(live) >= 0.8 * len(mine), (topic, len(live), len(mine))
        c = advertised[topic]
        decode = factory.decoder_for("cdr", Schema(id=k + 1, name=c["schemaName"], encoding=c["schemaEncoding"],
                                                   data=c["schema"].encode()))
        times = [t for t, _ in live]
        assert times == sorted(times) and len(set(times)) == len(times)
        for log_ns, data in live:
            assert log_ns in mine, (topic, log_ns)
            assert [data] == mine[log_ns]                   # the recording's bytes
            got, want = decode(data), decode(mine[log_ns][0])
            assert got.t_s == want.t_s and got.lat_rad == want.lat_rad and got.vtas_mps == want.vtas_mps
        # steps are consecutive: nothing was dropped for a client that reads
        dt_ns = np.diff(times)
        assert dt_ns.min() > 0 and dt_ns.max() < 1.5 * np.median(dt_ns)

    # the visual topics at the lower rate, each equal to the recorded message of its time
    tf = session.messages["/tf"]
    assert len(tf) >= 10
    for log_ns, data in tf:
        body = json.loads(data)
        assert body["parent_frame_id"] == "world" and body["child_frame_id"] in NAMES
        assert data in recorded["/tf"][log_ns]
    scene_times = [t for t, _ in session.messages["/scene"]]
    state_times = [t for t, _ in session.messages["/aircraft/tanker/state"]]
    assert 3 <= len(state_times) / len(scene_times) <= 5         # 120 Hz data, 30 Hz scene
    for log_ns, data in session.messages["/scene"]:
        entities = json.loads(data)["entities"]
        assert {e["id"] for e in entities} == {f"{n}/wake" for n in NAMES}
        assert [data] == recorded["/scene"][log_ns]
    fixes = session.messages["/aircraft/receiver/fix"]
    assert fixes and abs(json.loads(fixes[-1][1])["latitude"] - 36.0) < 0.1
    assert session.messages["/scene/aircraft"]
    # "run stopped" goes out just before the last rows; the server lingers a moment for its clients and then
    # closes, which discards what a client that lags behind has not been sent yet (only the tail can be missing)
    events = [json.loads(d)["message"] for _, d in session.messages.get("/events", [])]
    last_state = session.messages["/aircraft/tanker/state"][-1][0]
    if last_state == max(recorded["/aircraft/tanker/state"]):
        assert events and events[-1] == "run stopped: completed"
    else:
        assert not events or events[-1] == "run stopped: completed"


def test_a_port_in_use_is_one_line_and_exit_2_before_the_run(tmp_path):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        out = subprocess.run(cli("run", "formation", "--duration", "1", "--out", str(tmp_path / "x.mcap"),
                                 "--foxglove", f"127.0.0.1:{port}"),
                             capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and f"127.0.0.1:{port}" in lines[0] and "in use" in lines[0], out.stderr
    assert not (tmp_path / "x.mcap").exists()
    assert out.stdout == ""


def test_a_remote_host_must_be_asked_for_twice(tmp_path):
    out = subprocess.run(cli("run", "formation", "--duration", "1", "--no-record", "--foxglove", "0.0.0.0:0"),
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "not a loopback address" in lines[0] and "--foxglove-allow-remote" in lines[0]
    assert parse_live("0.0.0.0:9000", allow_remote=True).host == "0.0.0.0"


@pytest.mark.parametrize("text,host,port", [
    (None, "127.0.0.1", DEFAULT_PORT), ("9001", "127.0.0.1", 9001), ("localhost:9002", "localhost", 9002),
    ("[::1]:9003", "::1", 9003), ("127.0.0.2", "127.0.0.2", DEFAULT_PORT),
])
def test_addresses(text, host, port):
    config = parse_live(text)
    assert (config.host, config.port) == (host, port)


@pytest.mark.parametrize("text,needle", [
    ("127.0.0.1:http", "port must be an integer"), ("127.0.0.1:70000", "port must be in 0..65535"),
    ("::1", "in brackets"), ("[::1", "unclosed"), (":80", "empty host"), ("192.0.2.7:80", "not a loopback"),
])
def test_bad_addresses_name_the_option(text, needle):
    with pytest.raises(InputError, match="--foxglove") as err:
        parse_live(text)
    assert needle in str(err.value)


def _paced_updates(sink, tel, blocks: int) -> None:
    """``blocks`` blocks of updates at 80 % of the sink's wall-clock cap (so that none is skipped)."""
    from jsbsim_wake.live.sink import MAX_BLOCKS_PER_WALL_S

    interval_s = 1.0 / (0.8 * MAX_BLOCKS_PER_WALL_S)
    next_s = time.monotonic()
    for step in range(blocks * sink.rows_per_block):
        tel.aircraft[:, 0] = step / 120
        sink.update(tel)
        if (step + 1) % sink.rows_per_block == 0:
            next_s += interval_s
            time.sleep(max(0.0, next_s - time.monotonic()))


def _telemetry_and_sink():
    from jsbsim_wake.live.sink import LiveSink
    from jsbsim_wake.record import RunMetadata
    from jsbsim_wake.telemetry import Telemetry

    tel = Telemetry(NAMES, ("leader", "trailer"), (-1, 0), 0.6, -2.0, 7620.0, 300.0)
    tel.aircraft[:] = 0.0
    return tel, LiveSink.open(parse_live("127.0.0.1:0"), telemetry=tel, metadata=RunMetadata("t", "", ""),
                              dt_s=1 / 120)


def test_a_stuck_server_drops_blocks_and_never_stalls_the_loop():
    """The server process is stopped (SIGSTOP): updates go on, what the pipe cannot hold is dropped and counted."""
    import threading

    tel, sink = _telemetry_and_sink()
    os.kill(sink._process.pid, signal.SIGSTOP)
    try:
        loop = threading.Thread(target=_paced_updates, args=(sink, tel, 120), daemon=True)
        loop.start()
        loop.join(timeout=60)          # about 1 s; a write that blocked would never return
        assert not loop.is_alive(), "an update blocked on the stopped server"
    finally:
        os.kill(sink._process.pid, signal.SIGCONT)
    stats = sink.close()
    assert stats.blocks_sent + stats.blocks_dropped == 120 and stats.blocks_skipped == 0
    assert stats.blocks_dropped >= 60 and stats.blocks_sent > 0     # the pipe holds a few blocks, no more
    assert stats.server_lost is None


def test_far_faster_than_real_time_blocks_are_skipped_not_copied():
    tel, sink = _telemetry_and_sink()
    for step in range(120 * 600):
        tel.aircraft[:, 0] = step / 120
        sink.update(tel)
    stats = sink.close()
    blocks = 120 * 600 // sink.rows_per_block
    assert stats.blocks_sent + stats.blocks_dropped + stats.blocks_skipped == blocks
    assert stats.blocks_skipped > 0.9 * blocks and stats.blocks_sent > 0
    assert "skipped (faster than 120 blocks per second of wall time)" in stats.text()


def test_a_paced_loop_hands_over_every_block():
    """At 4x real time and below (the cap is 120 blocks per wall second) no block is skipped or dropped."""
    tel, sink = _telemetry_and_sink()
    _paced_updates(sink, tel, 100)
    stats = sink.close()
    assert (stats.blocks_sent, stats.blocks_dropped, stats.blocks_skipped) == (100, 0, 0)


def test_a_server_killed_during_the_run_ends_the_view_not_the_run():
    from jsbsim_wake.live.sink import LiveSink
    from jsbsim_wake.record import RunMetadata
    from jsbsim_wake.telemetry import Telemetry

    tel = Telemetry(NAMES, ("leader", "trailer"), (-1, 0), 0.6, -2.0, 7620.0, 300.0)
    tel.aircraft[:] = 0.0
    sink = LiveSink.open(parse_live("127.0.0.1:0"), telemetry=tel, metadata=RunMetadata("t", "", ""),
                         dt_s=1 / 120)
    for step in range(400):
        if step == 100:
            sink._process.kill()
            sink._process.wait()
        tel.aircraft[:, 0] = step / 120
        sink.update(tel)
    stats = sink.close()
    assert stats.server_lost == "exit status -9"
    assert stats.blocks_sent > 0
    assert stats.blocks_sent + stats.blocks_dropped + stats.blocks_skipped == 400 // sink.rows_per_block
    assert stats.blocks_sent <= 100 // sink.rows_per_block                   # nothing after the kill
    assert "the server stopped during the run: exit status -9" in stats.text()


def test_without_foxglove_nothing_of_it_is_imported():
    code = ("import sys\n"
            "from jsbsim_wake.scenario import load_scenario\n"
            "from jsbsim_wake.sim.run import Runner, RunOptions\n"
            "s = Runner(load_scenario('formation'), RunOptions(duration_s=0.1)).run()\n"
            "assert s.ok and s.live is None, s.reason\n"
            "bad = [m for m in sys.modules if m.startswith(('foxglove', 'jsbsim_wake.live', 'websockets'))]\n"
            "assert not bad, bad\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr


def test_a_live_path_mode_run_serves_the_vortices_as_recorded(tmp_path):
    """Issue 23: /aircraft/<name>/vortices and /scene/vortices, live, byte for byte the recording's."""
    port = free_port(socket.SOCK_STREAM)
    out = tmp_path / "approach.mcap"
    run = subprocess.Popen(cli("run", "approach", "--duration", "4", "--speed", "2", "--out", str(out),
                               "--foxglove", f"127.0.0.1:{port}"),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        session = Session()
        with connect_when_up(f"ws://127.0.0.1:{port}", deadline) as ws:
            handshake(ws, session, {"/scene/vortices", "/aircraft/heavy/vortices"}, deadline)
            subscriptions = subscribe_all(ws, session)
            receive_until_closed(ws, session, subscriptions, deadline)
        stdout, stderr = run.communicate(timeout=60)
    finally:
        run.kill()
    assert run.returncode == 0, stderr
    recorded, schemas = _mcap_messages(out)
    advertised = {c["topic"]: c for c in session.channels.values()}
    for topic in ("/aircraft/heavy/vortices", "/aircraft/follower/vortices", "/scene/vortices"):
        assert topic in advertised and topic in recorded
        assert advertised[topic]["schemaName"] == schemas[topic].name
        live = session.messages.get(topic, [])
        assert len(live) >= 2, topic
        for log_ns, data in live:
            assert [data] == recorded[topic][log_ns]
    scene = json.loads(session.messages["/scene/vortices"][-1][1])
    lines = [line for e in scene["entities"] for line in e["lines"]]
    assert len(lines) == 4 and all(len(line["colors"]) == len(line["points"]) > 100 for line in lines)
