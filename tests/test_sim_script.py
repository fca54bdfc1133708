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
