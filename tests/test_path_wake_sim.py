"""Path mode in the co-simulation: scenario options, the bridge, a racetrack run (real JSBSim)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.path_wake import DecayLaw, NearField
from jsbsim_wake.scenario import WakeMode, load_scenario, parse_scenario
from jsbsim_wake.sim.run import RunOptions, Runner
from jsbsim_wake.telemetry import AC, PAIR


def test_racetrack_scenario_selects_path_mode_and_its_options():
    sc = load_scenario("refueling-racetrack")
    assert sc.wake is WakeMode.PATH
    assert sc.wake_path.history_s == 3.0 and sc.wake_path.decay is DecayLaw.P2P
    assert sc.wake_path.near_field is NearField.LIFTING_LINE
    turns = [p for p in sc.aircraft[0].leader_script if p.turn_rate_rad_s is not None]
    assert len(turns) == 2 and turns[0].turn_rate_rad_s == pytest.approx(math.radians(1.5))
    assert load_scenario("refueling").wake is WakeMode.STRAIGHT      # the default stays the paper's


def test_bad_wake_path_keys_are_input_errors():
    import tomllib
    from importlib import resources
    text = (resources.files("jsbsim_wake") / "scenarios" / "refueling-racetrack.toml").read_text()
    doc = tomllib.loads(text)
    doc["wake_path"]["decay"] = "sarpkaya"
    with pytest.raises(InputError, match="wake_path.decay"):
        parse_scenario(doc, name="x")
    doc = tomllib.loads(text)
    doc["wake_path"]["history_seconds"] = 3
    with pytest.raises(InputError, match="wake_path"):
        parse_scenario(doc, name="x")


def _runner(duration_s: float, mode: WakeMode) -> Runner:
    sc = load_scenario("refueling-racetrack")
    runner = Runner(sc, RunOptions(duration_s=duration_s))
    runner.sim.set_path(sc.wake_path if mode is WakeMode.PATH else None)
    return runner


def test_path_mode_matches_straight_mode_in_straight_flight_and_lays_the_wake_on_the_path():
    """At contact on the first (straight) leg the two modes give nearly the same
    wake; the history follows the tanker and the telemetry is complete."""
    path, straight = _runner(6.0, WakeMode.PATH), _runner(6.0, WakeMode.STRAIGHT)
    sp, ss = path.run(), straight.run()
    assert sp.ok and ss.ok, (sp.reason, ss.reason)
    tp, ts = path.sim.telemetry, straight.sim.telemetry
    # receiver 45 m behind the tanker (pre-contact): the downwash and the age agree
    assert tp.aircraft[1, AC.WIND_BZ_MPS] == pytest.approx(ts.aircraft[1, AC.WIND_BZ_MPS], rel=0.1)
    assert tp.pairs[1, 0, PAIR.TAU_S] == pytest.approx(ts.pairs[1, 0, PAIR.TAU_S], rel=0.05)
    assert np.isnan(tp.pairs[0, 1]).all()                 # the tanker is ahead: nothing
    assert np.isfinite(tp.aircraft[:, AC.WIND_BX_MPS:AC.R_EFF_RAD_S + 1]).all()
    # the tanker's history: 3 s of nodes every 0.1 s, newest at its tips, oldest ~450 m back
    h = path.sim.history
    nodes, t_emit, _, _ = h.nodes(0)
    assert 30 <= len(nodes) <= 31
    span = np.linalg.norm(nodes[0, 0] - nodes[-1, 0])
    assert span == pytest.approx((t_emit[0] - t_emit[-1]) * tp.aircraft[0, AC.VTAS_MPS], rel=0.02)
    assert t_emit[0] - t_emit[-1] >= 2.9 - 1e-9
    fil = tp.filaments_ned_m[0]
    assert np.linalg.norm(fil[0, 1] - fil[0, 0]) > 0.5 * tp.filament_length_m


def test_receiver_holds_contact_through_the_first_turn_in_path_mode():
    runner = _runner(90.0, WakeMode.PATH)
    summary = runner.run()
    assert summary.ok, summary.reason
    tel = runner.sim.telemetry
    rel = tel.aircraft[1, AC.REL_X_M:AC.REL_Z_M + 1]
    np.testing.assert_allclose(rel, [28.0, 0.0, 10.0], atol=3.0)
    assert tel.aircraft[0, AC.PHI_RAD] > math.radians(15)          # the tanker is banked in the turn
