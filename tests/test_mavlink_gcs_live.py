"""Real ground-station clients against a live ``echelon`` run and its replay, on 127.0.0.1.

* MAVSDK (pip ``mavsdk``): for every system the version, a non-empty parameter
  list, home, a mission download of 0 items, and its mode by name (the
  leader MISSION, the trailers FOLLOW_ME); ``SK_Y_M`` set on a trailer
  moves it (the command and the flown offset in the MCAP, and an event).
* ``replay --speed 0.25``: heartbeats at 1 Hz of wall time; parameters are
  the recorded ones and read-only.
* A garbage-and-request flooding ground station does not change the physics:
  the recorded states are identical with and without it.

Every wait is bounded by a wall-clock deadline.
"""

from __future__ import annotations

import math
import socket
import subprocess
import sys
import threading
import time
from collections import defaultdict

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink2

from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from mavlink_helpers import free_port, good_messages, parser, read_datagrams, udp_receiver

mavsdk = pytest.importorskip("mavsdk")
from mavsdk.plugins.info import Info            # noqa: E402
from mavsdk.plugins.mission_raw import MissionRaw  # noqa: E402
from mavsdk.plugins.param import Param          # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, Telemetry  # noqa: E402

CLI = [sys.executable, "-m", "jsbsim_wake"]
RUN_S = 16.0                 # wing2's scripted "close in" starts at 15 s: the live move comes first
SPEED = "2"                  # paced at twice the wall clock (heartbeats stay 1 Hz of wall time)
SYSIDS = {"lead": 1, "wing1": 2, "wing2": 3}
DEADLINE_S = 90.0
#: The first run after an edit to the package compiles the numba kernels into a fresh cache
#: (tests/conftest.py): on a loaded machine that alone can take a minute or more.
STARTUP_S = 240.0
MOVE_M = 0.5                 # the receiver (wing2) moves 0.5 m further right


def retry(call, deadline_s: float = 10.0):
    """``call()`` until it stops raising (MAVSDK answers "not yet" before the first reply)."""
    end = time.monotonic() + deadline_s
    while True:
        try:
            return call()
        except Exception:
            if time.monotonic() > end:
                raise
            time.sleep(0.1)


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """A live echelon run streamed to MAVSDK; what MAVSDK saw, and the MCAP."""
    tmp = tmp_path_factory.mktemp("live")
    out = tmp / "echelon.mcap"
    port = free_port()
    system = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION))
    assert system.add_any_connection(f"udpin://127.0.0.1:{port}") == mavsdk.ConnectionResult.SUCCESS
    proc = subprocess.Popen(CLI + ["run", "echelon", "--duration", str(RUN_S), "--speed", SPEED, "--out", str(out),
                                   "--quiet", "--mavlink", f"udpout:127.0.0.1:{port}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen: dict[int, dict] = defaultdict(dict)
    try:
        deadline = time.monotonic() + STARTUP_S
        while system.system_count() < len(SYSIDS) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.1)
        systems = {s.get_system_id(): s for s in system.get_systems()}
        for sysid, vehicle in sorted(systems.items()):
            got = seen[sysid]
            got["version"] = retry(Info(vehicle).get_version)
            params = Param(vehicle)
            got["params"] = {p.name: p.value for p in retry(params.get_all_params).float_params}
            telemetry = Telemetry(vehicle)
            end = time.monotonic() + 10.0
            while not math.isfinite(telemetry.home().latitude_deg) and time.monotonic() < end:
                time.sleep(0.1)
            got["home"] = telemetry.home()
            while telemetry.flight_mode() == FlightMode.UNKNOWN and time.monotonic() < end:
                time.sleep(0.1)
            got["mode"] = telemetry.flight_mode()
            t0 = time.monotonic()
            got["mission"] = MissionRaw(vehicle).download_mission()
            got["mission_s"] = time.monotonic() - t0
            got["plugin"] = params
        receiver = seen[SYSIDS["wing2"]]["plugin"]
        before = receiver.get_param_float("SK_Y_M")
        receiver.set_param_float("SK_Y_M", before + MOVE_M)
        seen[SYSIDS["wing2"]]["set_to"] = before + MOVE_M
        seen[SYSIDS["wing2"]]["read_back"] = receiver.get_param_float("SK_Y_M")
        try:
            receiver.set_param_float("SK_X_M", math.nan)     # refused: MAVSDK retries, then gives up
            seen[SYSIDS["wing2"]]["nan_refused"] = False
        except mavsdk.MavsdkError:
            seen[SYSIDS["wing2"]]["nan_refused"] = True
        seen[SYSIDS["wing2"]]["x_after_nan"] = receiver.get_param_float("SK_X_M")
        stdout, stderr = proc.communicate(timeout=DEADLINE_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        system.destroy()
    assert proc.returncode == 0, stderr
    return seen, load_run(out), out


def test_mavsdk_gets_version_parameters_home_and_an_empty_mission_of_every_system(live):
    seen, run, _ = live
    assert sorted(seen) == sorted(SYSIDS.values())
    for sysid, got in seen.items():
        version = got["version"]
        assert (version.flight_sw_major, version.flight_sw_minor, version.flight_sw_patch) == (0, 1, 0)
        expected = {"AP_TAS_MPS", "AP_ALT_M", "AP_HDG_DEG"} if sysid == 1 else {"SK_X_M", "SK_Y_M", "SK_Z_M"}
        assert set(got["params"]) == expected
        home = got["home"]        # the scenario's origin: 32.7357 N, 97.1081 W, 150 m
        assert home.latitude_deg == pytest.approx(32.7357, abs=1e-6)
        assert home.longitude_deg == pytest.approx(-97.1081, abs=1e-6)
        assert home.absolute_altitude_m == pytest.approx(150.0, abs=1e-3)
        assert got["mission"] == []
        assert got["mode"] == (FlightMode.MISSION if sysid == 1 else FlightMode.FOLLOW_ME)
    lead = seen[1]["params"]
    assert lead["AP_TAS_MPS"] == pytest.approx(19.8171, rel=1e-6)
    assert lead["AP_ALT_M"] == pytest.approx(150.0) and lead["AP_HDG_DEG"] == pytest.approx(0.0)
    span_m = run.span_m("wing1")          # the echelon starts 2 b behind, 1.5 b right
    assert seen[3]["params"]["SK_Y_M"] == pytest.approx(1.5 * span_m, rel=1e-6)


def test_setting_sk_y_m_moves_the_receiver_in_the_recording(live):
    seen, run, _ = live
    got = seen[SYSIDS["wing2"]]
    assert got["read_back"] == pytest.approx(got["set_to"], abs=1e-6)
    assert got["nan_refused"] and got["x_after_nan"] == pytest.approx(got["params"]["SK_X_M"], abs=1e-6)
    changes = [(t, m) for t, m in zip(run.events["t_s"], run.events["message"]) if "ground station" in m]
    assert len(changes) == 1 and changes[0][1].startswith("wing2: ground station set SK_Y_M")
    t_set = changes[0][0]
    ramp_s = MOVE_M / 0.5                  # limits.live_ramp_mps default
    assert t_set + ramp_s + 4.0 < 15.0, "the set came too late to watch it settle before the script"
    auto = run.topic("wing2", AircraftTopic.AUTOPILOT)
    t = auto["t_s"]
    target = got["set_to"]
    assert np.all(np.abs(auto["cmd_y_m"][t < t_set] - got["params"]["SK_Y_M"]) < 1e-6)
    held = (t >= t_set + ramp_s) & (t < 15.0)
    assert np.allclose(auto["cmd_y_m"][held], target, atol=1e-6)
    ramp = (t > t_set) & (t < t_set + ramp_s)
    assert np.all(np.diff(auto["cmd_y_m"][ramp]) >= 0.0)      # a monotonic ramp, no jump
    settled = (t >= t_set + ramp_s + 4.0) & (t < 15.0)
    assert np.max(np.abs(auto["rel_y_m"][settled] - target)) < 0.1   # flown there, m
    assert np.allclose(auto["cmd_x_m"], got["params"]["SK_X_M"], atol=1e-6)   # the NaN was refused


def test_replay_at_quarter_speed_keeps_wall_clock_heartbeats_and_read_only_parameters(live):
    _, run, path = live
    with udp_receiver() as sock:
        port = sock.getsockname()[1]
        proc = subprocess.Popen(CLI + ["replay", str(path), "--speed", "0.25", "--mavlink",
                                       f"udpout:127.0.0.1:{port}"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        mav = parser()
        gcs = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        heartbeats: dict[int, list[float]] = defaultdict(list)
        answers = []
        sent = False
        first_s = None
        try:
            deadline = time.monotonic() + DEADLINE_S
            while time.monotonic() < deadline and proc.poll() is None:
                data, sender = read_datagrams(sock)
                now = time.monotonic()
                for m in good_messages(mav, data):
                    if m.get_type() == "HEARTBEAT":
                        first_s = first_s or now
                        heartbeats[m.get_srcSystem()].append(now)
                    elif m.get_type() == "PARAM_VALUE":
                        answers.append(m)
                if first_s is not None and not sent:
                    sock.sendto(gcs.param_set_encode(3, 1, b"SK_Y_M", 9.0, 9).pack(gcs)
                                + gcs.param_request_read_encode(3, 1, b"SK_X_M", -1).pack(gcs)
                                + gcs.param_set_encode(1, 1, b"AP_ALT_M", 160.0, 9).pack(gcs), sender)
                    sent = True
                if first_s is not None and now - first_s > 4.5:
                    break
                time.sleep(0.01)
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    # 4.5 s of wall time is ~1.1 s of simulated time at 0.25x: still a heartbeat every second
    for sysid in SYSIDS.values():
        beats = heartbeats[sysid]
        assert len(beats) >= 4, (sysid, beats)
        assert max(np.diff(beats)) < 1.5
    start = run.topic("wing2", AircraftTopic.AUTOPILOT)
    by_name = {m.param_id: m.param_value for m in answers}
    assert by_name["AP_ALT_M"] == pytest.approx(150.0)        # the recorded scenario's command, unchanged
    assert by_name["SK_Y_M"] == pytest.approx(start["cmd_y_m"][0], abs=1e-5)    # unchanged: read-only
    assert by_name["SK_X_M"] == pytest.approx(start["cmd_x_m"][0], abs=1e-5)


def test_a_flooding_ground_station_does_not_change_the_physics(tmp_path):
    quiet, flooded = tmp_path / "quiet.mcap", tmp_path / "flooded.mcap"
    run = CLI + ["run", "echelon", "--duration", "2", "--quiet"]
    done = subprocess.run(run + ["--out", str(quiet)], capture_output=True, text=True, timeout=STARTUP_S)
    assert done.returncode == 0, done.stderr
    port = free_port()
    proc = subprocess.Popen(run + ["--out", str(flooded), "--speed", "20", "--mavlink", f"udpin:127.0.0.1:{port}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stop = threading.Event()
    sent, answered = [0], [0]

    def flood() -> None:
        gcs = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        rng = np.random.default_rng(7)
        requests = b"".join([
            gcs.param_request_list_encode(0, 0).pack(gcs),
            gcs.param_set_encode(2, 1, b"SK_Y_M", math.nan, 9).pack(gcs),
            gcs.param_set_encode(3, 1, b"SK_Z_M", 1e6, 9).pack(gcs),
            gcs.param_set_encode(1, 1, b"AP_TAS_MPS", -5.0, 9).pack(gcs),
            gcs.param_set_encode(1, 1, b"NO_SUCH", 1.0, 9).pack(gcs),
            gcs.command_long_encode(0, 0, mavlink2.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0).pack(gcs),
            gcs.command_long_encode(1, 1, mavlink2.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 30, 1, 0, 0, 0, 0, 0).pack(gcs),
            gcs.mission_request_list_encode(0, 0, 0).pack(gcs),
        ])
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            while not stop.is_set():
                garbage = rng.integers(0, 256, 1200, dtype=np.uint8).tobytes()
                for chunk in (garbage, requests, b"\xfd\xff\x00" * 100, garbage[:13] + requests):
                    try:
                        sock.sendto(chunk, ("127.0.0.1", port))
                        sent[0] += 1
                    except OSError:
                        pass
                try:   # read and count the answers so the socket never fills up
                    sock.setblocking(False)
                    while True:
                        answered[0] += len(sock.recv(65536))
                except OSError:
                    pass
                time.sleep(0.0005)

    flooder = threading.Thread(target=flood, daemon=True)
    flooder.start()
    try:
        _, stderr = proc.communicate(timeout=STARTUP_S)
    finally:
        stop.set()
        flooder.join(timeout=10)
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert sent[0] > 1000 and answered[0] > 0      # it was heard, and answered
    a, b = load_run(quiet), load_run(flooded)
    assert a.names == b.names
    for name in a.names:
        for kind in (AircraftTopic.STATE, AircraftTopic.AUTOPILOT):
            ta, tb = a.topic(name, kind), b.topic(name, kind)
            for column, values in ta.items():
                if values.dtype.kind == "f":
                    assert np.array_equal(values, tb[column], equal_nan=True), (name, kind, column)
    assert not [m for m in b.events["message"] if "ground station" in m]
