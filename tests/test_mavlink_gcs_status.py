"""MAVSDK against a live ``refueling`` run whose receiver is flown by user code: what its status shows.

* The fuel as the battery: the percentage of the tanks' capacity that the
  aircraft's JSBSim tanks hold (against what the model files put in them),
  a time remaining, and a voltage
  that is unknown (MAVSDK sums the cells that are not UINT16_MAX: 0 V).
* The mode by name: the tanker flies its script (MISSION), the receiver is
  flown by a scenario controller (OFFBOARD).
* MAVSDK's own requests: EXTENDED_SYS_STATE and BATTERY_STATUS at 1 Hz, the
  rate in force, are accepted; another rate is refused.  Its ping and its
  timesync (``System.enable_timesync``), and a PING and a TIMESYNC sent
  through its MavlinkDirect plugin, are answered by the vehicle asked.
* A phase change ("phase 'to pre-contact'", from the receiver) and "run
  stopped: completed" (from both) arrive as STATUSTEXT.

Every wait is bounded by a wall-clock deadline.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mavlink_helpers import free_port
from model_tanks import initial_fuel

mavsdk = pytest.importorskip("mavsdk")
from mavsdk.plugins.mavlink_direct import MavlinkDirect, MavlinkMessage  # noqa: E402
from mavsdk.plugins.mission_raw import MissionRaw  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, StatusTextType, Telemetry, TelemetryError  # noqa: E402

from jsbsim_wake.scenario import bundled_scenarios  # noqa: E402

CLI = [sys.executable, "-m", "jsbsim_wake"]
RUN_S = 24.0
#: The first run after an edit to the package compiles the numba kernels into a fresh cache (tests/conftest.py).
STARTUP_S = 240.0
CONTROLLER = '''
from jsbsim_wake import Controls


def make(ctx):
    """The built-in autopilot's controls, with a little extra roll damping."""
    def fly(obs):
        b = obs.builtin_controls
        return Controls(max(-1.0, min(1.0, b.aileron - 0.05 * obs.rates_b_rad_s[0])), b.elevator, b.rudder,
                        b.throttle)
    return fly
'''


def _scenario(tmp_path: Path) -> Path:
    """The bundled refueling scenario, its receiver flown by ``controller.py`` beside it."""
    text = bundled_scenarios()["refueling"].read_text()
    marker = 'name = "receiver"\n'
    assert marker in text
    (tmp_path / "controller.py").write_text(CONTROLLER)
    path = tmp_path / "refueling-flown.toml"
    path.write_text(text.replace(marker, marker + 'controller = "controller:make"\n', 1))
    return path


def _wait(condition, deadline_s: float) -> bool:
    end = time.monotonic() + deadline_s
    while not condition() and time.monotonic() < end:
        time.sleep(0.1)
    return condition()


@pytest.fixture(scope="module")
def seen(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("status")
    port = free_port()
    system = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION))
    assert system.add_any_connection(f"udpin://127.0.0.1:{port}") == mavsdk.ConnectionResult.SUCCESS
    proc = subprocess.Popen(CLI + ["run", str(_scenario(tmp)), "--duration", str(RUN_S), "--no-record",
                                   "--quiet", "--mavlink", f"udpout:127.0.0.1:{port}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    got: dict = {"texts": [], "direct": []}      # appended to by MAVSDK's threads
    try:
        assert _wait(lambda: system.system_count() == 2 or proc.poll() is not None, STARTUP_S)
        systems = {s.get_system_id(): s for s in system.get_systems()}
        assert sorted(systems) == [1, 2], (sorted(systems), proc.poll())
        for sysid, vehicle in systems.items():
            telemetry = Telemetry(vehicle)
            telemetry.subscribe_status_text(
                lambda text, _, sysid=sysid: got["texts"].append((sysid, text.type, text.text)))
            assert _wait(lambda: telemetry.battery().remaining_percent >= 0
                         and telemetry.flight_mode() != FlightMode.UNKNOWN, 30.0)
            got[sysid] = {"battery": telemetry.battery(), "mode": telemetry.flight_mode()}
            mission = MissionRaw(vehicle)
            got[sysid]["geofence"] = mission.download_geofence()
            got[sysid]["rally"] = mission.download_rallypoints()
            got[sysid]["landed_1hz"] = telemetry.set_rate_landed_state(1.0)
            got[sysid]["battery_1hz"] = telemetry.set_rate_battery(1.0)
            try:
                telemetry.set_rate_landed_state(4.0)
                got[sysid]["landed_4hz"] = "accepted"
            except TelemetryError as exc:
                got[sysid]["landed_4hz"] = str(exc)
        receiver = systems[2]
        direct = MavlinkDirect(receiver)
        for name in ("PING", "TIMESYNC"):
            direct.subscribe_message(name, lambda m, _: got["direct"].append(
                (m.message_name, m.system_id, json.loads(m.fields_json))))
        receiver.enable_timesync()
        direct.send_message(MavlinkMessage("PING", 0, 0, 0, 0, json.dumps(
            {"time_usec": 424242, "seq": 4242, "target_system": 0, "target_component": 0})))
        direct.send_message(MavlinkMessage("TIMESYNC", 0, 0, 2, 1, json.dumps(
            {"tc1": 0, "ts1": 777_000_000_000, "target_system": 2, "target_component": 1})))

        def answered() -> bool:
            names = {(n, f.get("seq"), f.get("ts1")) for n, _, f in list(got["direct"])}
            return ("PING", 4242, None) in names and ("TIMESYNC", None, 777_000_000_000) in names

        _wait(answered, 20.0)
        stdout, stderr = proc.communicate(timeout=STARTUP_S)
        _wait(lambda: any("run stopped" in t for _, _, t in got["texts"]), 10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        system.destroy()
    assert proc.returncode == 0, stderr
    return got


def test_the_fuel_left_is_the_battery_and_the_voltage_is_unknown(seen):
    for sysid, model in ((1, "737"), (2, "f16")):     # tanker, receiver
        battery = seen[sysid]["battery"]
        # a few seconds of flight burn a fraction of a percent: what the model's file puts in its tanks, to 1 %
        assert battery.remaining_percent == pytest.approx(100.0 * initial_fuel(model)[0], abs=1.0), model
        assert battery.time_remaining_s > 60.0          # fuel mass over the fuel flow
        assert battery.voltage_v == 0.0                # no cell voltage known (UINT16_MAX): MAVSDK sums none
        assert math.isnan(battery.current_battery_a) and math.isnan(battery.temperature_degc)


def test_the_modes_name_the_script_and_the_user_code(seen):
    assert seen[1]["mode"] == FlightMode.MISSION          # the tanker flies its script
    assert seen[2]["mode"] == FlightMode.OFFBOARD         # the receiver: the scenario's controller


def test_geofence_and_rally_points_are_empty_lists(seen):
    for sysid in (1, 2):
        assert seen[sysid]["geofence"] == [] and seen[sysid]["rally"] == []


def test_the_1_hz_group_at_its_own_rate_is_accepted_another_refused(seen):
    for sysid in (1, 2):
        assert seen[sysid]["landed_1hz"] is not None and seen[sysid]["battery_1hz"] is not None
        assert "COMMAND_DENIED" in seen[sysid]["landed_4hz"]


def test_ping_and_timesync_are_answered_by_the_vehicle_asked(seen):
    answers = seen["direct"]
    pings = [f for name, sysid, f in answers if name == "PING" and f["seq"] == 4242]
    assert pings and all(f["time_usec"] == 424242 for f in pings)
    syncs = [(sysid, f) for name, sysid, f in answers if name == "TIMESYNC"]
    mine = [f for sysid, f in syncs if f["ts1"] == 777_000_000_000]
    assert mine and all(f["tc1"] > 0 for f in mine)                   # the vehicle's clock, ns
    assert all(sysid == 2 for sysid, _ in syncs)                        # the receiver answers for itself
    # MAVSDK's own timesync requests (every 5 s once enabled) are answered too, addressed to MAVSDK
    assert all(f["target_system"] != 0 for _, f in syncs)


def test_a_phase_change_and_the_end_of_the_run_arrive_as_statustext(seen):
    # the receiver's script: "to pre-contact" from 15 s on (said by the receiver itself)
    assert (2, StatusTextType.INFO, "phase 'to pre-contact'") in seen["texts"], seen["texts"]
    stops = [(sysid, kind, text) for sysid, kind, text in seen["texts"] if text.startswith("run stopped")]
    assert {sysid for sysid, _, _ in stops} == {1, 2}
    assert all(text == "run stopped: completed" and kind == StatusTextType.INFO for _, kind, text in stops)
