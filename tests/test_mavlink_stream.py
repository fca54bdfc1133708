"""A pymavlink receiver on 127.0.0.1 gets every message of every vehicle, with the telemetry's values."""

from __future__ import annotations

import math
import time
from collections import defaultdict

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink2
from scipy.spatial.transform import Rotation

from jsbsim_wake.mavlink import MavlinkStreamer, quaternion_from_euler_321
from jsbsim_wake.mavlink.status import UNKNOWN_FUEL, Fuel
from jsbsim_wake.record.metadata import LogLevel
from jsbsim_wake.telemetry import AC
from mavlink_helpers import (ORIGIN_ALT_M, drive, good_messages, known_telemetry, parser,
                             read_datagrams, udp_receiver)

STATE_TYPES = {"GPS_RAW_INT", "GLOBAL_POSITION_INT", "ATTITUDE", "ATTITUDE_QUATERNION", "VFR_HUD"}
STATUS_TYPES = {"HEARTBEAT", "SYS_STATUS", "EXTENDED_SYS_STATE", "BATTERY_STATUS"}
WAKE_NAMES = {"wake_wx": AC.WIND_BX_MPS, "wake_wy": AC.WIND_BY_MPS, "wake_wz": AC.WIND_BZ_MPS,
              "wake_p": AC.P_EFF_RAD_S, "wake_q": AC.Q_EFF_RAD_S, "wake_r": AC.R_EFF_RAD_S}
SYSIDS = (3, 1, 42)


@pytest.fixture(scope="module")
def received():
    """Stream 2.5 s of sim time of 3 aircraft with custom sysids; collect by (sysid, type)."""
    tel = known_telemetry(3)
    by_key: dict[tuple[int, str], list] = defaultdict(list)
    headers = []
    with udp_receiver() as rx:
        port = rx.getsockname()[1]
        with MavlinkStreamer.open(f"udpout:127.0.0.1:{port}", telemetry=tel, sysids=SYSIDS) as link:
            mav = parser()
            t_s = 0.0
            wall0_s = time.monotonic()
            for _ in range(30):   # read between chunks so the receive buffer never overflows
                t_s = drive(link, tel, t_s, 10)
                data, _ = read_datagrams(rx)
                for msg in good_messages(mav, data):
                    by_key[(msg.get_srcSystem(), msg.get_type())].append(msg)
                    headers.append(msg.get_header())
            stats = link.stats
            wall_s = time.monotonic() - wall0_s
    return tel, by_key, headers, stats, wall_s


def test_every_type_from_every_sysid(received):
    _, by_key, _, stats, _ = received
    for sysid in SYSIDS:
        for kind in STATE_TYPES | STATUS_TYPES | {"NAMED_VALUE_FLOAT"}:
            assert by_key[(sysid, kind)], f"no {kind} from sysid {sysid}"
    assert stats.packets_dropped == 0
    assert stats.packets_sent == sum(len(v) for v in by_key.values())


def test_state_follows_simulation_time_status_the_wall_clock(received):
    _, by_key, _, _, wall_s = received
    # 300 unpaced steps of 1/120 s = 2.5 s of simulation time: state at 0.0, 0.1, ..., 2.4;
    # the 1 Hz status group at the first update and then once per wall-clock second
    n_status = 1 + math.floor(wall_s)
    for sysid in SYSIDS:
        for kind in STATUS_TYPES:
            assert len(by_key[(sysid, kind)]) in (n_status, n_status + 1), (kind, wall_s)
        times = [m.time_boot_ms for m in by_key[(sysid, "ATTITUDE")]]
        assert len(times) == 25
        assert all(b - a in (100, 101, 99) for a, b in zip(times, times[1:]))  # whole steps of 8.33 ms
        assert len(by_key[(sysid, "NAMED_VALUE_FLOAT")]) == 25 * len(WAKE_NAMES)


def test_header_is_mavlink2_compid1(received):
    _, _, headers, _, _ = received
    assert headers
    for header in headers:
        assert header.srcComponent == 1
        assert header.mlen >= 1 and header.msgId >= 0
        assert header.incompat_flags == 0  # unsigned


def test_heartbeat_and_sys_status(received):
    _, by_key, _, _, _ = received
    for sysid in SYSIDS:
        hb = by_key[(sysid, "HEARTBEAT")][-1]
        assert hb.type == mavlink2.MAV_TYPE_FIXED_WING
        assert hb.autopilot == mavlink2.MAV_AUTOPILOT_PX4      # its mode numbering (see the modes test)
        assert hb.system_status == mavlink2.MAV_STATE_ACTIVE
        assert hb.base_mode & mavlink2.MAV_MODE_FLAG_SAFETY_ARMED
        assert hb.mavlink_version == 3
        status = by_key[(sysid, "SYS_STATUS")][-1]
        assert status.onboard_control_sensors_present & mavlink2.MAV_SYS_STATUS_SENSOR_GPS
        # every present subsystem is healthy, and so is every absent one (no false fence breach)
        health = status.onboard_control_sensors_health
        assert health & status.onboard_control_sensors_enabled == status.onboard_control_sensors_enabled
        assert health & mavlink2.MAV_SYS_STATUS_GEOFENCE
        assert not status.onboard_control_sensors_present & mavlink2.MAV_SYS_STATUS_GEOFENCE
        ext = by_key[(sysid, "EXTENDED_SYS_STATE")][-1]
        assert ext.landed_state == mavlink2.MAV_LANDED_STATE_IN_AIR
        assert ext.vtol_state == mavlink2.MAV_VTOL_STATE_UNDEFINED   # a fixed wing, not a VTOL
        # no fuel source: nothing known about the energy left, and nothing measures a voltage or a current
        assert (status.voltage_battery, status.current_battery, status.battery_remaining) == (65535, -1, -1)
        battery = by_key[(sysid, "BATTERY_STATUS")][-1]
        assert list(battery.voltages) == [65535] * 10 and battery.battery_remaining == -1
        assert (battery.current_battery, battery.current_consumed, battery.energy_consumed) == (-1, -1, -1)
        assert (battery.temperature, battery.time_remaining) == (32767, 0)


def test_the_mode_names_what_each_vehicle_does_as_pymavlink_reads_it(received):
    """pymavlink's mode_string_v10 is what MAVProxy shows: the leader flies its script, the trailers follow."""
    _, by_key, _, _, _ = received
    modes = {sysid: mavutil.mode_string_v10(by_key[(sysid, "HEARTBEAT")][-1]) for sysid in SYSIDS}
    assert modes == {3: "MISSION", 1: "FOLLOWME", 42: "FOLLOWME"}      # ac0 leads, ac1 and ac2 trail


def test_position_values_match_telemetry(received):
    tel, by_key, _, _, _ = received
    for i, sysid in enumerate(SYSIDS):
        row = tel.aircraft[i]
        gpi = by_key[(sysid, "GLOBAL_POSITION_INT")][-1]
        assert gpi.lat == round(math.degrees(row[AC.LAT_RAD]) * 1e7)
        assert gpi.lon == round(math.degrees(row[AC.LON_RAD]) * 1e7)
        assert gpi.alt == round(row[AC.ALT_M] * 1e3)
        assert gpi.relative_alt == round((row[AC.ALT_M] - ORIGIN_ALT_M) * 1e3)
        assert (gpi.vx, gpi.vy, gpi.vz) == tuple(round(row[c] * 100) for c in (AC.VN_MPS, AC.VE_MPS, AC.VD_MPS))
        assert gpi.hdg == round(math.degrees(row[AC.PSI_RAD]) * 100) % 36000
        assert gpi.time_boot_ms == 2400
        gps = by_key[(sysid, "GPS_RAW_INT")][-1]
        assert (gps.lat, gps.lon, gps.alt) == (gpi.lat, gpi.lon, gpi.alt)
        assert gps.fix_type == mavlink2.GPS_FIX_TYPE_3D_FIX
        assert gps.vel == round(math.hypot(row[AC.VN_MPS], row[AC.VE_MPS]) * 100)
        course_deg = math.degrees(math.atan2(row[AC.VE_MPS], row[AC.VN_MPS])) % 360.0
        assert gps.cog == round(course_deg * 100) % 36000
        assert gps.time_usec == 2_400_000


def test_attitude_values_match_telemetry(received):
    tel, by_key, _, _, _ = received
    for i, sysid in enumerate(SYSIDS):
        row = tel.aircraft[i]
        att = by_key[(sysid, "ATTITUDE")][-1]
        assert att.roll == pytest.approx(row[AC.PHI_RAD], abs=1e-6)
        assert att.pitch == pytest.approx(row[AC.THETA_RAD], abs=1e-6)
        assert att.yaw == pytest.approx(row[AC.PSI_RAD] - 2.0 * math.pi, abs=1e-6)  # wrapped
        assert (att.rollspeed, att.pitchspeed, att.yawspeed) == pytest.approx(
            (row[AC.P_RAD_S], row[AC.Q_RAD_S], row[AC.R_RAD_S]), abs=1e-7)
        quat = by_key[(sysid, "ATTITUDE_QUATERNION")][-1]
        x, y, z, w = Rotation.from_euler(
            "ZYX", [row[AC.PSI_RAD], row[AC.THETA_RAD], row[AC.PHI_RAD]]).as_quat()
        sign = 1.0 if w * quat.q1 > 0 else -1.0   # q and -q are the same rotation
        assert (quat.q1, quat.q2, quat.q3, quat.q4) == pytest.approx(
            (sign * w, sign * x, sign * y, sign * z), abs=1e-6)


def test_hud_values_match_telemetry(received):
    tel, by_key, _, _, _ = received
    for i, sysid in enumerate(SYSIDS):
        row = tel.aircraft[i]
        hud = by_key[(sysid, "VFR_HUD")][-1]
        assert hud.airspeed == pytest.approx(row[AC.VCAS_MPS], rel=1e-6)
        assert hud.groundspeed == pytest.approx(math.hypot(row[AC.VN_MPS], row[AC.VE_MPS]), rel=1e-6)
        assert hud.heading == round(math.degrees(row[AC.PSI_RAD])) % 360
        assert hud.throttle == round(row[AC.THROTTLE_CMD] * 100)
        assert hud.alt == pytest.approx(row[AC.ALT_M], rel=1e-6)
        assert hud.climb == pytest.approx(-row[AC.VD_MPS], rel=1e-6)


def test_wake_named_values_match_telemetry(received):
    tel, by_key, _, _, _ = received
    for i, sysid in enumerate(SYSIDS):
        last = {m.name: m for m in by_key[(sysid, "NAMED_VALUE_FLOAT")]}
        assert set(last) == set(WAKE_NAMES)
        for name, column in WAKE_NAMES.items():
            assert last[name].value == pytest.approx(tel.aircraft[i, column], rel=1e-6)
            assert last[name].time_boot_ms == 2400


@pytest.mark.parametrize("angles", [(0.0, 0.0, 0.0), (0.3, -0.2, 1.0), (-1.2, 0.7, 4.0), (3.0, 1.5, 6.2)])
def test_quaternion_from_euler_321_known_answers(angles):
    phi, theta, psi = angles
    x, y, z, w = Rotation.from_euler("ZYX", [psi, theta, phi]).as_quat()
    q = quaternion_from_euler_321(phi, theta, psi)
    sign = 1.0 if w * q[0] + x * q[1] + y * q[2] + z * q[3] > 0 else -1.0
    assert q == pytest.approx((sign * w, sign * x, sign * y, sign * z), abs=1e-12)


def test_nan_and_out_of_range_values_do_not_raise():
    tel = known_telemetry(1)
    tel.aircraft[0, AC.LAT_RAD] = math.nan
    tel.aircraft[0, AC.VN_MPS] = 1e6          # beyond int16 cm/s
    tel.aircraft[0, AC.PSI_RAD] = math.inf
    tel.aircraft[0, AC.WIND_BX_MPS] = math.nan
    with udp_receiver() as rx:
        port = rx.getsockname()[1]
        with MavlinkStreamer.open(f"udpout:127.0.0.1:{port}", telemetry=tel) as link:
            drive(link, tel, 0.0, 2)
            data, _ = read_datagrams(rx)
    messages = good_messages(parser(), data)
    got = {m.get_type(): m for m in messages}
    wake = {m.name: m.value for m in messages if m.get_type() == "NAMED_VALUE_FLOAT"}
    assert got["GLOBAL_POSITION_INT"].lat == 0
    assert got["GLOBAL_POSITION_INT"].vx == 32767
    assert got["GLOBAL_POSITION_INT"].hdg == 65535
    assert math.isnan(wake["wake_wx"]) and wake["wake_wy"] == pytest.approx(-1.5)


def test_time_before_first_step_sends_nothing_and_restart_resends():
    tel = known_telemetry(1)
    with udp_receiver() as rx:
        port = rx.getsockname()[1]
        with MavlinkStreamer.open(f"udpout:127.0.0.1:{port}", telemetry=tel) as link:
            tel.aircraft[:, AC.T_S] = math.nan      # engine not started yet
            link.update(tel)
            assert link.stats.packets_sent == 0
            drive(link, tel, 0.0, 60)              # 0.5 s: 1 status + 5 state ticks
            first = link.stats.packets_sent
            drive(link, tel, 0.0, 1)               # a replay restarting at t = 0
            second = link.stats.packets_sent
            data, _ = read_datagrams(rx)
    per_state_tick = len(STATE_TYPES) + len(WAKE_NAMES)
    n_status = sum(m.get_type() == "HEARTBEAT" for m in good_messages(parser(), data))
    assert n_status >= 1     # the wall-clock status group: at the first update (and once a second)
    n_group = len(STATUS_TYPES)
    assert first + (second - first) == n_group * n_status + 6 * per_state_tick
    assert second - first in (per_state_tick, per_state_tick + n_group)   # the state schedule restarted


def test_value_beyond_float32_skips_the_vehicle_not_the_run():
    tel = known_telemetry(2)
    tel.aircraft[1, AC.WIND_BZ_MPS] = 1e39      # cannot be packed as a float32
    with udp_receiver() as rx:
        port = rx.getsockname()[1]
        with MavlinkStreamer.open(f"udpout:127.0.0.1:{port}", telemetry=tel) as link:
            drive(link, tel, 0.0, 24)               # two state ticks
            data, _ = read_datagrams(rx)
            stats = link.stats
    messages = good_messages(parser(), data)
    assert {m.get_type() for m in messages if m.get_srcSystem() == 1} >= STATE_TYPES
    assert stats.packets_dropped == 2               # aircraft 2, once per tick


class _Tanks:
    """What the loop's fuel gauge gives the streamer: one Fuel per aircraft (here, set by the test)."""

    def __init__(self, fuel):
        self.now = list(fuel)

    def fuel(self):
        return self.now


def test_fuel_is_the_battery_user_code_is_offboard_and_news_is_statustext():
    tel = known_telemetry(3)
    tel.aircraft[:, AC.FUEL_FLOW_KG_S] = (0.8, 0.25, math.nan)
    tanks = _Tanks([Fuel(0.4263, 1360.0), Fuel(1.0, 900.0), UNKNOWN_FUEL])
    with udp_receiver() as rx:
        port = rx.getsockname()[1]
        with MavlinkStreamer.open(f"udpout:127.0.0.1:{port}", telemetry=tel, fuel=tanks) as link:
            link.flown_by_user({2})
            drive(link, tel, 0.0, 2)
            link.announce(1, "phase 'to pre-contact'")
            link.announce(None, "run stopped: diverged: receiver is 300 m from its leader (limit 250 m), "
                                "which is a long reason", LogLevel.ERROR)
            data, _ = read_datagrams(rx)
    got = defaultdict(list)
    for msg in good_messages(parser(), data):
        got[(msg.get_srcSystem(), msg.get_type())].append(msg)
    assert [got[(s, "SYS_STATUS")][-1].battery_remaining for s in (1, 2, 3)] == [43, 100, -1]
    assert [got[(s, "BATTERY_STATUS")][-1].battery_remaining for s in (1, 2, 3)] == [43, 100, -1]
    # time left at the current fuel flow: 1360 kg / 0.8 kg/s, 900 / 0.25; unknown without a fuel flow
    assert [got[(s, "BATTERY_STATUS")][-1].time_remaining for s in (1, 2, 3)] == [1700, 3600, 0]
    assert all(got[(s, "SYS_STATUS")][-1].voltage_battery == 65535 for s in (1, 2, 3))
    assert [mavutil.mode_string_v10(got[(s, "HEARTBEAT")][-1]) for s in (1, 2, 3)] == [
        "MISSION", "FOLLOWME", "OFFBOARD"]
    (phase,) = got[(2, "STATUSTEXT")][:1]
    assert (phase.text, phase.severity, phase.id) == ("phase 'to pre-contact'", mavlink2.MAV_SEVERITY_INFO, 0)
    for sysid in (1, 2, 3):       # a text longer than 50 characters: chunks under one id, in order
        chunks = [m for m in got[(sysid, "STATUSTEXT")] if m.text.startswith("run") or m.chunk_seq > 0]
        assert [m.chunk_seq for m in chunks] == [0, 1] and len({m.id for m in chunks}) == 1 and chunks[0].id
        assert all(m.severity == mavlink2.MAV_SEVERITY_ERROR for m in chunks)
        assert "".join(m.text for m in chunks) == ("run stopped: diverged: receiver is 300 m from its leader "
                                                   "(limit 250 m), which is a long reason")
