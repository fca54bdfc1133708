"""``jsbsim-wake replay``: a recorded run, streamed to a pymavlink receiver on 127.0.0.1.

The runs are synthetic (tests/synthetic_run.py), so every value a packet
carries is checked against the known row of its step, found from the
packet's own time stamp.  Waits are bounded by wall-clock deadlines; no
assertion is about how long anything took.
"""

from __future__ import annotations

import argparse
import math
import signal
import socket
import subprocess
import sys
import time
from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink2
from scipy.spatial.transform import Rotation

import synthetic_run as syn
from jsbsim_wake.cli import main
from jsbsim_wake.cli.mavlink_args import add_mavlink_arguments, mavlink_config
from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink import WAKE_VALUES
from jsbsim_wake.mavlink.replay import RunReplay, sysids_metadata
from jsbsim_wake.record import Recorder, load_run
from jsbsim_wake.record.topics import AUTOPILOT_COLUMNS, STATE_COLUMNS, WAKE_COLUMNS, AircraftTopic
from jsbsim_wake.telemetry import AC
from mavlink_helpers import good_messages, parser, read_datagrams

JSBSIM_WAKE = Path(sys.executable).parent / "jsbsim-wake"
RUN_S = 3.0
N_TRAILERS = 2
DEADLINE_S = 60.0
RATE_HZ = 10.0
STATE_TYPES = {"GPS_RAW_INT", "GLOBAL_POSITION_INT", "ATTITUDE", "ATTITUDE_QUATERNION", "VFR_HUD",
               "NAMED_VALUE_FLOAT"}
ALL_TYPES = STATE_TYPES | {"HEARTBEAT", "SYS_STATUS", "EXTENDED_SYS_STATE", "BATTERY_STATUS"}


def f32(value: float) -> object:
    """Matches ``value`` to float32 precision (the MAVLink float fields)."""
    return pytest.approx(value, rel=1e-6, abs=1e-6)


def record(path: Path, seconds: float, extra: dict[str, str] | None = None) -> Path:
    """A synthetic run of ``seconds``, with ``extra`` run metadata."""
    tel = syn.make_telemetry(N_TRAILERS)
    meta = replace(syn.make_metadata(tel), extra=extra or {})
    with Recorder.open(path, telemetry=tel, metadata=meta, dt_s=syn.DT_S) as rec:
        for _ in syn.steps(tel, seconds):
            rec.record(tel)
    return path


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record(tmp_path_factory.mktemp("replay") / "run.mcap", RUN_S)


@pytest.fixture()
def receiver() -> Iterator[socket.socket]:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    try:
        yield sock
    finally:
        sock.close()


def url(sock: socket.socket) -> str:
    return f"udpout:127.0.0.1:{sock.getsockname()[1]}"


@dataclass
class Replayed:
    returncode: int
    stdout: str
    stderr: str
    data: bytes


def replay_cli(args: Sequence[str], sock: socket.socket, interrupt: bool = False) -> Replayed:
    """Run the installed command, reading the receiver meanwhile; SIGINT at the first datagram if asked."""
    proc = subprocess.Popen([str(JSBSIM_WAKE), "replay", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    data = bytearray()
    interrupted = False
    try:
        deadline = time.monotonic() + DEADLINE_S
        while proc.poll() is None and time.monotonic() < deadline:
            chunk, _ = read_datagrams(sock)
            data += chunk
            if interrupt and chunk and not interrupted:
                proc.send_signal(signal.SIGINT)
                interrupted = True
            time.sleep(0.002)
        assert proc.poll() is not None, "replay did not finish before the deadline"
        out, err = proc.communicate(timeout=DEADLINE_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    data += read_datagrams(sock)[0]
    return Replayed(proc.returncode, out, err, bytes(data))


def by_sysid(data: bytes, key: bytes | None = None) -> dict[int, dict[str, list[mavlink2.MAVLink_message]]]:
    """Good messages of ``data``, grouped by source system and type."""
    groups: dict[int, dict[str, list[mavlink2.MAVLink_message]]] = defaultdict(lambda: defaultdict(list))
    for msg in good_messages(parser(key), data):
        assert msg.get_srcComponent() == mavlink2.MAV_COMP_ID_AUTOPILOT1
        groups[msg.get_srcSystem()][msg.get_type()].append(msg)
    return groups


def known_row(step: int, index: int) -> np.ndarray:
    tel = syn.make_telemetry(N_TRAILERS)
    syn.fill(tel, step)
    return tel.aircraft[index].copy()


def step_of(time_ms: float) -> int:
    step = round(time_ms * 1e-3 / syn.DT_S)
    assert abs(step * syn.DT_S * 1e3 - time_ms) < 1.0, time_ms   # a step's own time, to the ms
    return step


def expected_tick_ms(last_t_s: float) -> set[int]:
    """Times (ms) of the 10 Hz state ticks up to ``last_t_s``: the first step of each 0.1 s slot."""
    return {100 * k for k in range(int(math.floor(last_t_s * RATE_HZ + 1e-6)) + 1)}


def check_vehicle(messages: dict[str, list[mavlink2.MAVLink_message]], index: int, last_t_s: float) -> None:
    """Every message type is there and every value is the known one of its step."""
    assert set(messages) == ALL_TYPES
    assert all(m.type == mavlink2.MAV_TYPE_FIXED_WING for m in messages["HEARTBEAT"])
    # the status group runs on the wall clock (a replay at speed 0 takes well under a second)
    assert len(messages["HEARTBEAT"]) == len(messages["SYS_STATUS"]) == len(messages["EXTENDED_SYS_STATE"]) >= 1
    # a recording holds the fuel flow, not the fuel left: the energy left is unknown in a replay
    assert all(m.battery_remaining == -1 for m in messages["BATTERY_STATUS"] + messages["SYS_STATUS"])
    for m in messages["GLOBAL_POSITION_INT"]:
        row = known_row(step_of(m.time_boot_ms), index)
        assert m.lat == round(math.degrees(row[AC.LAT_RAD]) * 1e7)
        assert m.lon == round(math.degrees(row[AC.LON_RAD]) * 1e7)
        assert m.alt == round(row[AC.ALT_M] * 1e3)
        assert m.relative_alt == round((row[AC.ALT_M] - syn.ORIGIN_ALT_M) * 1e3)
        assert (m.vx, m.vy, m.vz) == tuple(round(row[c] * 100) for c in (AC.VN_MPS, AC.VE_MPS, AC.VD_MPS))
        assert m.hdg == round(math.degrees(row[AC.PSI_RAD]) * 100) % 36000
    for m in messages["GPS_RAW_INT"]:
        row = known_row(step_of(m.time_usec * 1e-3), index)
        assert m.lat == round(math.degrees(row[AC.LAT_RAD]) * 1e7)
        assert m.alt == round(row[AC.ALT_M] * 1e3)
    for m in messages["ATTITUDE"]:
        row = known_row(step_of(m.time_boot_ms), index)
        psi_wrapped = (row[AC.PSI_RAD] + math.pi) % (2 * math.pi) - math.pi
        assert (m.roll, m.pitch, m.yaw) == (f32(row[AC.PHI_RAD]),
                                            f32(row[AC.THETA_RAD]),
                                            f32(psi_wrapped))
        assert m.rollspeed == f32(row[AC.P_RAD_S])
    for m in messages["ATTITUDE_QUATERNION"]:
        row = known_row(step_of(m.time_boot_ms), index)
        x, y, z, w = Rotation.from_euler("ZYX", [row[AC.PSI_RAD], row[AC.THETA_RAD], row[AC.PHI_RAD]]).as_quat()
        got = np.array([m.q1, m.q2, m.q3, m.q4])
        want = np.array([w, x, y, z]) * np.sign(w)
        np.testing.assert_allclose(got * np.sign(m.q1), want, atol=1e-6)
    for m in messages["VFR_HUD"]:
        # VFR_HUD has no time stamp: check the values every step shares, and altitude's range
        assert m.airspeed == f32(0.85 * syn.SPEED_MPS)
        assert syn.ORIGIN_ALT_M - 5.0 < m.alt < syn.ORIGIN_ALT_M + 5.0
    wake_column = dict(WAKE_VALUES)
    for m in messages["NAMED_VALUE_FLOAT"]:
        row = known_row(step_of(m.time_boot_ms), index)
        assert m.value == f32(row[wake_column[m.name]])
    assert {m.name for m in messages["NAMED_VALUE_FLOAT"]} == set(wake_column)
    for kind in STATE_TYPES - {"VFR_HUD", "GPS_RAW_INT", "NAMED_VALUE_FLOAT"}:
        # every 10 Hz tick of the whole recording arrived, once
        times = [m.time_boot_ms for m in messages[kind]]
        assert sorted(times) == sorted(expected_tick_ms(last_t_s)), kind


def test_replay_streams_every_vehicle_with_the_recorded_values(run_file: Path, receiver: socket.socket) -> None:
    result = replay_cli([str(run_file), "--mavlink", url(receiver), "--speed", "0"], receiver)
    assert result.returncode == 0, result.stderr
    assert "incomplete" not in result.stderr
    groups = by_sysid(result.data)
    assert sorted(groups) == [1, 2, 3]
    for index, sysid in enumerate((1, 2, 3)):
        check_vehicle(groups[sysid], index, RUN_S)
    assert "replayed 361 steps to t = 3.000 s" in result.stdout


def test_recorded_sysids_with_an_override_and_signing(tmp_path: Path, receiver: socket.socket) -> None:
    names = syn.make_telemetry(N_TRAILERS).names
    path = record(tmp_path / "ids.mcap", 1.5, extra=sysids_metadata(names, (11, 12, 13)))
    key = bytes(range(7, 39))
    key_file = tmp_path / "key.bin"
    key_file.write_bytes(key.hex().encode() + b"\n")
    result = replay_cli([str(path), "--mavlink", url(receiver), "--speed", "20", "--sysid", "wing2=40",
                         "--mavlink-key", str(key_file), "--mavlink-rate", "10"], receiver)
    assert result.returncode == 0, result.stderr
    assert "lead=11, wing1=12, wing2=40" in result.stderr
    groups = by_sysid(result.data, key)
    assert sorted(groups) == [11, 12, 40]
    for index, sysid in enumerate((11, 12, 40)):
        check_vehicle(groups[sysid], index, 1.5)
    assert by_sysid(result.data, bytes(32)) == {}      # signed: a receiver with another key rejects it all


def test_incomplete_run_streams_what_was_recovered(tmp_path: Path, receiver: socket.socket) -> None:
    whole = record(tmp_path / "whole.mcap", 6.0).read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole[: len(whole) * 6 // 10])     # as a kill leaves it: no summary, a torn last record
    recovered = load_run(cut)
    assert not recovered.complete
    last_t_s = min(float(recovered.topic(n, AircraftTopic.STATE)["t_s"][-1]) for n in recovered.names)
    assert 1.0 <= last_t_s < 6.0
    result = replay_cli([str(cut), "--mavlink", url(receiver), "--speed", "0"], receiver)
    assert result.returncode == 0, result.stderr
    assert "incomplete" in result.stderr
    groups = by_sysid(result.data)
    assert sorted(groups) == [1, 2, 3]
    for index, sysid in enumerate((1, 2, 3)):
        check_vehicle(groups[sysid], index, last_t_s)


def test_ctrl_c_stops_the_stream_cleanly(run_file: Path, receiver: socket.socket) -> None:
    result = replay_cli([str(run_file), "--mavlink", url(receiver), "--speed", "0.05"], receiver, interrupt=True)
    assert result.returncode == 130
    assert "interrupted at t = " in result.stderr and "Traceback" not in result.stderr
    attitude = [m.time_boot_ms for m in by_sysid(result.data)[1]["ATTITUDE"]]
    assert attitude and max(attitude) < RUN_S * 1e3     # stopped before the end (60 s of wall time at 0.05x)


def test_frames_rebuild_the_recorded_rows_across_blocks(run_file: Path) -> None:
    replay = RunReplay(load_run(run_file))
    assert replay.telemetry.names == ("lead", "wing1", "wing2")
    assert replay.telemetry.origin_alt_m == syn.ORIGIN_ALT_M
    assert replay.telemetry.origin_lat_rad == syn.ORIGIN_LAT_RAD
    assert replay.n_steps == 361 and replay.duration_s == RUN_S
    columns = list(STATE_COLUMNS + WAKE_COLUMNS + AUTOPILOT_COLUMNS + (AC.PHASE,))
    known = syn.make_telemetry(N_TRAILERS)
    count = 0
    for step, tel in enumerate(replay.frames(block_steps=50)):
        syn.fill(known, step)
        np.testing.assert_array_equal(tel.aircraft[:, columns], known.aircraft[:, columns])
        count += 1
    assert count == 361
    assert np.isnan(tel.pairs).all()          # not carried by the stream, not rebuilt


# ---------------------------------------------------------------------------- bad input

def bad_key_file(tmp_path: Path) -> str:
    path = tmp_path / "short.key"
    path.write_bytes(b"0123456789")
    return str(path)


BAD_INPUTS: dict[str, tuple[list[str], str]] = {
    # case: (arguments after RUN.mcap with URL placeholder {url}, text the one line must contain)
    "speed negative": (["--speed", "-1"], "--speed"),
    "speed nan": (["--speed", "nan"], "--speed"),
    "speed word": (["--speed", "fast"], "--speed"),
    "speed inf": (["--speed", "inf"], "--speed"),
    "url no port": (["--mavlink", "udpout:127.0.0.1"], "mavlink url"),
    "url scheme": (["--mavlink", "serial:/dev/ttyS0:57600"], "unsupported scheme"),
    "url port range": (["--mavlink", "udpout:127.0.0.1:70000"], "outside 1..65535"),
    "rate zero": (["--mavlink-rate", "0"], "--mavlink-rate"),
    "rate word": (["--mavlink-rate", "often"], "--mavlink-rate"),
    "key missing": (["--mavlink-key", "/nonexistent/dir/key.bin"], "signing key file"),
    "passphrase empty": (["--mavlink-passphrase", ""], "passphrase"),
    "sysid unknown name": (["--sysid", "ghost=3"], "ghost"),
    "sysid zero": (["--sysid", "wing1=0"], "1..255"),
    "sysid too big": (["--sysid", "wing1=256"], "1..255"),
    "sysid no id": (["--sysid", "wing1"], "NAME=ID"),
    "sysid clash": (["--sysid", "lead=2"], "share system id 2"),
    "sysid twice": (["--sysid", "wing1=5", "--sysid", "wing1=6"], "more than once"),
}


def call(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    try:
        status = main(argv)
    except SystemExit as exc:   # argparse usage errors
        status = int(exc.code or 0)
    return status, capsys.readouterr().err


def assert_rejected(status: int, err: str, needle: str, receiver: socket.socket) -> None:
    assert status == 2, err
    assert err.endswith("\n") and "\n" not in err[:-1], err    # one line
    assert needle in err, err
    assert read_datagrams(receiver)[0] == b""                  # nothing was streamed


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_option_exits_2_before_streaming(case: str, run_file: Path, receiver: socket.socket,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    extra, needle = BAD_INPUTS[case]
    argv = ["replay", str(run_file)]
    if "--mavlink" not in extra:
        argv += ["--mavlink", url(receiver)]
    status, err = call(argv + extra, capsys)
    assert_rejected(status, err, needle, receiver)


def test_bad_files_exit_2_before_streaming(tmp_path: Path, run_file: Path, receiver: socket.socket,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"not a recording at all\n" * 10)
    torn_header = tmp_path / "torn.mcap"
    torn_header.write_bytes(run_file.read_bytes()[:40])   # magic and a torn header: no run metadata
    cases = {
        str(tmp_path / "missing.mcap"): "no such file",
        str(garbage): "not an MCAP file",
        str(torn_header): "not a jsbsim-wake run",
    }
    for path, needle in cases.items():
        status, err = call(["replay", path, "--mavlink", url(receiver), "--speed", "0"], capsys)
        assert_rejected(status, err, needle, receiver)
    status, err = call(["replay", str(run_file), "--mavlink", url(receiver),
                        "--mavlink-key", bad_key_file(tmp_path)], capsys)
    assert_rejected(status, err, "expected 32 raw bytes", receiver)
    status, err = call(["replay", str(run_file)], capsys)          # no --mavlink at all
    assert_rejected(status, err, "--mavlink", receiver)
    status, err = call(["replay", str(run_file), "--mavlink", url(receiver), "--mavlink-key", "k",
                        "--mavlink-passphrase", "p"], capsys)
    assert_rejected(status, err, "not allowed with", receiver)


def test_mavlink_config_rules() -> None:
    p = argparse.ArgumentParser()
    add_mavlink_arguments(p)
    assert mavlink_config(p.parse_args([])) is None
    with pytest.raises(InputError, match="--sysid: needs --mavlink"):
        mavlink_config(p.parse_args(["--sysid", "a=1"]))
    config = mavlink_config(p.parse_args(["--mavlink", "udpout:localhost:14550", "--mavlink-passphrase", "x"]))
    assert config is not None and config.endpoint.address == ("127.0.0.1", 14550)
    assert config.rate_hz == 10.0 and config.signing is not None
    assert config.sysids(("a", "b", "c")) == (1, 2, 3)
    assert config.sysids(("a", "b"), recorded={"a": 7, "b": 9}) == (7, 9)

