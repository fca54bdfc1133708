"""A real run's outputs: MAVLink to a receiver on loopback, and a killed run's MCAP."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time


from mavlink_helpers import good_messages, parser, read_datagrams, udp_receiver

RUN = [sys.executable, "-m", "jsbsim_wake", "run"]
TYPES = {"HEARTBEAT", "SYS_STATUS", "GPS_RAW_INT", "GLOBAL_POSITION_INT", "ATTITUDE",
         "ATTITUDE_QUATERNION", "VFR_HUD", "NAMED_VALUE_FLOAT"}


def test_a_live_run_streams_every_aircraft_to_a_ground_station(tmp_path):
    with udp_receiver() as sock:
        port = sock.getsockname()[1]
        proc = subprocess.Popen(RUN + ["formation", "--duration", "3", "--no-record",
                                       "--mavlink", f"udpout:127.0.0.1:{port}"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        mav = parser()
        messages = []
        deadline = time.monotonic() + 90
        while proc.poll() is None and time.monotonic() < deadline:
            data, _ = read_datagrams(sock)
            if data:
                messages += good_messages(mav, data)
            time.sleep(0.01)
        data, _ = read_datagrams(sock)
        messages += good_messages(mav, data)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    # streaming implies wall-clock pacing: 3 simulated seconds took about 3 s
    assert "real time" in out and "(1x real time" in out
    by_sys: dict[int, set[str]] = {}
    for m in messages:
        by_sys.setdefault(m.get_srcSystem(), set()).add(m.get_type())
    assert set(by_sys) == {1, 2}
    for sysid, types in by_sys.items():
        assert TYPES <= types, (sysid, TYPES - types)
    pos = [m for m in messages if m.get_type() == "GLOBAL_POSITION_INT"]
    for m in pos:     # the scenario's origin (32.7357 N, 97.1081 W) at 150 m
        assert abs(m.lat / 1e7 - 32.7357) < 0.01 and abs(m.lon / 1e7 + 97.1081) < 0.01
        assert abs(m.alt / 1000 - 150.0) < 5.0
    att = [m for m in messages if m.get_type() == "ATTITUDE"]
    assert all(abs(math.degrees(m.pitch) - 8.3) < 2.0 for m in att)   # the paper UAV trims near 8 deg
    names = {m.name for m in messages if m.get_type() == "NAMED_VALUE_FLOAT"}
    assert {"wake_p", "wake_wz"} <= names


def test_sigkill_during_a_run_keeps_all_but_the_last_second(tmp_path):
    rec = tmp_path / "killed.mcap"
    proc = subprocess.Popen(RUN + ["formation", "--speed", "1", "--out", str(rec), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not rec.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(4.5)
        os.killpg(proc.pid, signal.SIGKILL)       # the run and its writer process
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    time.sleep(0.5)
    out = subprocess.run([sys.executable, "-m", "jsbsim_wake", "inspect", str(rec), "--json"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info["complete"] is False
    # 4.5 s passed after the file appeared (paced at real time). The writer creates the file when it has
    # started, which on a busy machine is up to a couple of seconds into the loop; at most about a second
    # of what flew is lost
    assert 2.0 <= info["duration_s"] <= 7.5, info["duration_s"]
    assert info["topics"]["/aircraft/wing/state"] >= 120 * 2
