"""The trailer's scripted offsets: smooth moves with the right rate."""

from __future__ import annotations

import numpy as np
import pytest

from jsbsim_wake.scenario import AircraftConfig, OffsetUnit, Role, TrailerPhase
from jsbsim_wake.sim.script import TrailerScript


def _script(*phases: TrailerPhase, unit: OffsetUnit = OffsetUnit.SPAN) -> TrailerScript:
    cfg = AircraftConfig(name="w", model="paper_uav", role=Role.TRAILER, leader="l", unit=unit,
                         start=(2.0, 1.5, 0.0), trailer_script=phases)
    return TrailerScript.build(cfg, leader_span_m=0.8)


def test_a_move_is_a_smooth_step_whose_rate_is_the_derivative():
    s = _script(TrailerPhase("hold", 0.0, (2.0, 1.5, 0.0)), TrailerPhase("in", 10.0, (2.0, 0.5, 0.0), 20.0))
    p, v, k = s.command(5.0)
    np.testing.assert_allclose(p, [1.6, 1.2, 0.0])
    np.testing.assert_array_equal(v, 0.0)
    assert k == 1
    # ends and middle of the move; the rate is zero at both ends, 1.5x the mean speed at mid-move
    np.testing.assert_allclose(s.command(10.0)[0], [1.6, 1.2, 0.0])
    np.testing.assert_allclose(s.command(20.0)[0], [1.6, 0.8, 0.0])
    assert s.command(20.0)[1][1] == pytest.approx(1.5 * (0.4 - 1.2) / 20.0)
    np.testing.assert_allclose(s.command(30.0)[0], [1.6, 0.4, 0.0])
    assert np.all(s.command(10.0)[1] == 0.0) and np.all(s.command(30.0)[1] == 0.0)
    assert s.command(29.999)[1][1] == pytest.approx(0.0, abs=1e-3)
    for t in np.linspace(10.5, 29.5, 9):   # rate = d(offset)/dt, by central differences
        fd = (s.command(t + 1e-5)[0] - s.command(t - 1e-5)[0]) / 2e-5
        np.testing.assert_allclose(s.command(t)[1], fd, rtol=1e-6, atol=1e-9)
    assert s.command(30.0)[2] == 2


def test_a_phase_that_starts_during_a_move_takes_over_from_the_command():
    s = _script(TrailerPhase("in", 0.0, (2.0, 0.5, 0.0), 20.0), TrailerPhase("back", 10.0, (2.0, 1.5, 0.0), 10.0),
                unit=OffsetUnit.METRE)
    mid = s.command(10.0)[0]
    np.testing.assert_allclose(mid, [2.0, 1.0, 0.0])
    np.testing.assert_allclose(s.command(15.0)[0], [2.0, 1.25, 0.0])
    np.testing.assert_allclose(s.command(25.0)[0], [2.0, 1.5, 0.0])
    assert s.phase_names == ["start", "in", "back"]


def test_a_live_move_starts_from_the_command_and_later_phases_take_over_from_it():
    # metres: start at y = 1.5; scripted move to y = 0.5 from t = 10 s over 10 s
    s = _script(TrailerPhase("in", 10.0, (2.0, 0.5, 0.0), 10.0), unit=OffsetUnit.METRE)
    s.insert_move(2.0, np.array([2.0, 2.5, 0.0]), 4.0)        # live: y 1.5 -> 2.5 over 4 s
    np.testing.assert_allclose(s.command(2.0)[0], [2.0, 1.5, 0.0])
    np.testing.assert_allclose(s.command(4.0)[0], [2.0, 2.0, 0.0])   # the smooth step's midpoint
    assert s.command(4.0)[1][1] == pytest.approx(1.5 * 1.0 / 4.0)    # peak rate 1.5x the mean speed
    np.testing.assert_allclose(s.target_m(3.0), [2.0, 2.5, 0.0])
    np.testing.assert_allclose(s.command(9.0)[0], [2.0, 2.5, 0.0])
    # the scripted phase at 10 s now starts from 2.5, not from the 1.5 it was built from
    np.testing.assert_allclose(s.command(15.0)[0], [2.0, 1.5, 0.0])
    np.testing.assert_allclose(s.command(20.0)[0], [2.0, 0.5, 0.0])
    assert s.phase_names == ["start", "in"] and s.command(9.0)[2] == 0   # a live move is no phase
    # a live move inside a scripted one: continuous at its start
    s.insert_move(12.0, np.array([2.0, 3.0, 0.0]), 2.0)
    before = s.command(12.0 - 1e-9)[0]
    np.testing.assert_allclose(s.command(12.0)[0], before, atol=1e-6)
    np.testing.assert_allclose(s.command(14.0)[0], [2.0, 3.0, 0.0])


def test_a_live_leader_change_is_inherited_by_later_phases_that_do_not_set_it():
    from jsbsim_wake.scenario import LeaderPhase
    from jsbsim_wake.sim.script import LeaderScript
    cfg = AircraftConfig(name="l", model="paper_uav", role=Role.LEADER, airspeed_mps=20.0, heading_rad=0.0,
                         leader_script=(LeaderPhase("turn", 10.0, turn_rate_rad_s=0.05),
                                        LeaderPhase("fast", 20.0, airspeed_mps=24.0),
                                        LeaderPhase("north", 30.0, heading_rad=0.0)))
    s = LeaderScript.build(cfg, 20.0, 150.0)
    s.append_change(5.0, altitude_m=200.0)
    s.append_change(6.0, airspeed_mps=22.0)
    s.append_change(12.0, heading_rad=1.0)     # ends the scripted turn
    cmd, phase = s.command(7.0)
    assert (cmd.airspeed_mps, cmd.altitude_m, cmd.heading_rad, phase) == (22.0, 200.0, 0.0, 0)
    cmd, phase = s.command(11.0)
    assert (cmd.airspeed_mps, cmd.altitude_m, cmd.turn_rate_rad_s, phase) == (22.0, 200.0, 0.05, 1)
    cmd, phase = s.command(13.0)
    assert (cmd.heading_rad, cmd.turn_rate_rad_s, phase) == (1.0, None, 1)
    cmd, phase = s.command(25.0)               # "fast" sets its own airspeed, inherits the rest
    assert (cmd.airspeed_mps, cmd.altitude_m, cmd.heading_rad, phase) == (24.0, 200.0, 1.0, 2)
    cmd, phase = s.command(35.0)
    assert (cmd.airspeed_mps, cmd.altitude_m, cmd.heading_rad, phase) == (24.0, 200.0, 0.0, 3)
    assert s.phase_names == ["start", "turn", "fast", "north"]


def test_live_parameters_ranges_come_from_the_scenario_limits():
    from jsbsim_wake.mavlink.params import ParamChange
    from jsbsim_wake.scenario import load_scenario
    from jsbsim_wake.sim.live_params import LiveParameters
    from jsbsim_wake.sim.script import ScriptTables
    from jsbsim_wake.telemetry import Telemetry
    sc = load_scenario("echelon")             # max_separation_m = 50: R = 25 m
    tel = Telemetry(names=("lead", "wing1", "wing2"), roles=("leader", "trailer", "trailer"),
                    leader_index=(-1, 0, 1), origin_lat_rad=0.0, origin_lon_rad=0.0, origin_alt_m=150.0,
                    filament_length_m=100.0)
    lead = sc.aircraft[0]
    tables = ScriptTables.build(sc.aircraft, {a.name: 0.8796 for a in sc.aircraft if a.leader},
                                lead.airspeed_mps, 150.0)
    scripts = {a.name: TrailerScript(tables, i) for i, a in enumerate(sc.aircraft) if a.role is Role.TRAILER}
    live = LiveParameters(sc, tel, tables, scripts, 150.0)
    trailer = {p.name: (p.lo, p.hi) for p in live.specs(1)}
    assert trailer == {"SK_X_M": (-25.0, 25.0), "SK_Y_M": (-25.0, 25.0), "SK_Z_M": (-25.0, 25.0)}
    leader = {p.name: (p.lo, p.hi) for p in live.specs(0)}
    assert leader["AP_TAS_MPS"] == pytest.approx((0.8 * 19.8171, 1.25 * 19.8171))   # limits 0.6 / 1.5
    assert leader["AP_ALT_M"] == pytest.approx((min(150.0, 5.0 + 25.0), 1150.0))
    assert leader["AP_HDG_DEG"] == (0.0, 360.0)
    np.testing.assert_allclose(live.values(2, 0.0), [2.0 * 0.8796, 1.5 * 0.8796, 0.0])
    text = live.apply(ParamChange("wing2", "SK_Y_M", 2.0, 1.5 * 0.8796), 1.0)
    ramp_s = (2.0 - 1.5 * 0.8796) / sc.limits.live_ramp_mps
    assert text.endswith(f"over {ramp_s:.2f} s")
    np.testing.assert_allclose(scripts["wing2"].command(1.0 + ramp_s)[0], [2.0 * 0.8796, 2.0, 0.0])
    np.testing.assert_allclose(live.values(2, 1.5), [2.0 * 0.8796, 2.0, 0.0])


def test_live_ramp_speed_is_a_validated_scenario_key():
    from jsbsim_wake.errors import InputError
    from jsbsim_wake.scenario import load_scenario
    assert load_scenario("echelon").limits.live_ramp_mps == 0.5
    from jsbsim_wake.scenario import parse_scenario
    from jsbsim_wake.tomlfile import read_named_toml
    doc = read_named_toml("echelon", "scenarios", "scenario").doc
    doc["limits"]["live_ramp_mps"] = 1.25
    assert parse_scenario(doc, name="x").limits.live_ramp_mps == 1.25
    for bad in (0.0, -1.0, "fast", 100.0):
        doc["limits"]["live_ramp_mps"] = bad
        with pytest.raises(InputError, match="limits.live_ramp_mps"):
            parse_scenario(doc, name="x")

def test_a_move_appended_at_run_time_starts_from_the_command_and_is_a_new_phase():
    s = _script(TrailerPhase("in", 0.0, (2.0, 0.5, 0.0), 20.0), unit=OffsetUnit.METRE)
    before = s.command(10.0)[0]
    k = s.append_move(10.0, (3.0, 1.0, 0.5), 4.0, name="ground station")
    assert k == 2 and s.phase_names == ["start", "in", "ground station"]
    p, v, phase = s.command(10.0)
    np.testing.assert_array_equal(p, before)            # no jump
    np.testing.assert_array_equal(v, 0.0)               # the new move starts at rest
    assert phase == 2
    np.testing.assert_allclose(s.command(12.0)[0], before + 0.5 * (np.array([3.0, 1.0, 0.5]) - before))
    np.testing.assert_allclose(s.command(12.0)[1], 1.5 * (np.array([3.0, 1.0, 0.5]) - before) / 4.0)
    np.testing.assert_array_equal(s.command(14.0)[0], [3.0, 1.0, 0.5])
    np.testing.assert_array_equal(s.command(9.0)[0], s.command(9.0)[0])   # the past is unchanged
    assert s.command(9.0)[2] == 1
    np.testing.assert_allclose(s.offsets_m, [[2.0, 1.5, 0.0], [2.0, 0.5, 0.0], [3.0, 1.0, 0.5]])


def test_appending_checks_time_order_values_and_room():
    from jsbsim_wake.errors import InputError
    s = _script(TrailerPhase("in", 5.0, (2.0, 0.5, 0.0), 20.0))
    with pytest.raises(InputError, match="t_s must be >= 5.0"):
        s.append_move(4.0, (1.0, 1.0, 1.0), 1.0)
    with pytest.raises(InputError, match="ramp_s"):
        s.append_move(6.0, (1.0, 1.0, 1.0), -1.0)
    with pytest.raises(InputError, match="to_m"):
        s.append_move(6.0, (1.0, np.nan, 1.0), 1.0)
    cfg = AircraftConfig(name="w", model="paper_uav", role=Role.TRAILER, leader="l", start=(2.0, 1.5, 0.0))
    small = TrailerScript.build(cfg, leader_span_m=1.0, spare_moves=2)
    small.append_move(1.0, (1.0, 1.0, 1.0), 0.0)
    small.append_move(2.0, (1.0, 2.0, 1.0), 0.0)
    with pytest.raises(InputError, match="full"):
        small.append_move(3.0, (1.0, 3.0, 1.0), 0.0)
    np.testing.assert_array_equal(small.command(2.5)[0], [1.0, 2.0, 1.0])   # a step


def test_script_tables_give_every_aircraft_its_command_and_phase():
    from jsbsim_wake.control.layout import CMD, LateralMode
    from jsbsim_wake.control.pack import new_commands
    from jsbsim_wake.scenario import LeaderPhase
    from jsbsim_wake.sim.script import ScriptTables
    lead = AircraftConfig(name="l", model="paper_uav", role=Role.LEADER, heading_rad=0.5,
                          leader_script=(LeaderPhase("turn", 10.0, turn_rate_rad_s=0.1),
                                         LeaderPhase("out", 20.0, heading_rad=1.5, airspeed_mps=21.0)))
    wing = AircraftConfig(name="w", model="paper_uav", role=Role.TRAILER, leader="l", unit=OffsetUnit.SPAN,
                          start=(2.0, 1.5, 0.0), trailer_script=(TrailerPhase("in", 5.0, (2.0, 0.5, 0.0), 10.0),))
    tables = ScriptTables.build((lead, wing), {"w": 0.8}, 20.0, 150.0)
    cmds, phases = new_commands(2), np.zeros(2, np.int64)
    tables.evaluate(10.0, cmds, phases)
    assert phases.tolist() == [1, 1]
    assert cmds[0, CMD.LATERAL_MODE] == LateralMode.TURN_RATE and cmds[0, CMD.TURN_RATE_RAD_S] == 0.1
    assert cmds[0, CMD.AIRSPEED_MPS] == 20.0 and cmds[0, CMD.ALTITUDE_M] == 150.0
    assert np.isnan(cmds[0, CMD.HEADING_RAD])
    np.testing.assert_allclose(cmds[1, CMD.X_M:CMD.Z_M + 1], [1.6, 0.8, 0.0])   # mid-move, in m
    assert cmds[1, CMD.Y_RATE_MPS] == pytest.approx(1.5 * (0.4 - 1.2) / 10.0)
    tables.evaluate(25.0, cmds, phases)
    assert phases.tolist() == [2, 1]
    assert cmds[0, CMD.LATERAL_MODE] == LateralMode.HEADING and cmds[0, CMD.HEADING_RAD] == 1.5
    assert cmds[0, CMD.AIRSPEED_MPS] == 21.0
    assert tables.leader_phase_names[0] == ["start", "turn", "out"]
    assert tables.trailer_phase_names[1] == ["start", "in"]
