"""The bundled encounter scenarios, flown for a few seconds with real JSBSim (CI: short durations).

Each one trims (the configurations of README "Approach and departure"), flies
its built-in path guidance, and reports the follower's severity figures in
the summary and on the recorded topic; the recorded figures are those
recomputed from the recorded states.  The generator's circulation is the
weight's: Gamma0 = M g / (rho V b0) within 3 %.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from jsonschema import Draft202012Validator

import jsbsim_wake as jw
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.record.reader import load_run
from jsbsim_wake.record.severity import read_severity_messages, recompute_severity, schema_text
from jsbsim_wake.telemetry import AC

G0 = 9.80665


@pytest.mark.parametrize("name,follower,duration_s", [("approach-encounter", "follower", 4.0),
                                                       ("departure-encounter", "follower", 4.0),
                                                       ("cruise-crossing", "crosser", 4.0)])
def test_scenario_runs_and_reports_severity(name, follower, duration_s, tmp_path) -> None:
    out = tmp_path / f"{name}.mcap"
    with jw.Session(name, out=out, duration_s=duration_s) as s:
        s.reset()
        while not s.done:
            s.step()
        assert s.ok, s.reason
        summary = s._loop.summary
    assert [e.follower for e in summary.severity] == [follower]
    # a guided follower's station is its path (a crossing's: its height), so "RMS pos" is the path
    # deviation: metres, not the distance to the formation station it never had (was 5508 m)
    assert all(r.position_rms_m < 20.0 for r in summary.phases[follower]), summary.phases[follower]
    live = summary.severity[0]
    run = load_run(out)
    messages = read_severity_messages(out)
    assert len(messages) == 1
    Draft202012Validator(json.loads(schema_text())).validate(messages[0])
    [again] = [e for e in recompute_severity(run, followers=[follower]) if e.generator == live.generator]
    # the live figures sample every step, the recording every step too (default rate): the same numbers
    for field in ("peak_rcr", "peak_bank_rad", "peak_roll_rate_rad_s", "peak_delta_n_z", "altitude_loss_m"):
        assert getattr(again.figures, field) == pytest.approx(getattr(live.figures, field), rel=1e-9, abs=1e-12)


def test_generator_circulation_is_the_weight_over_rho_v_b0() -> None:
    with jw.Session("approach-encounter", duration_s=1.0) as s:
        s.reset()
        s.step()
        loop = s._loop
        i = loop.sim.telemetry.names.index("heavy")
        row = loop.sim.telemetry.aircraft[i]
        v = loop.sim.vehicles[i]
        mass_kg = v.fdm[P.WEIGHT_LBF.name] * 0.45359237      # inertia/weight-lbs: the mass in lb
        b0 = v.geometry.effective_span_m
        expected = mass_kg * G0 / (row[AC.RHO_KG_M3] * row[AC.VTAS_MPS] * b0)
        assert 240_000 < mass_kg < 260_000          # the scenario's 250 t
        assert row[AC.GAMMA_M2_S] == pytest.approx(expected, rel=0.03)


def test_follower_rolls_the_way_the_vortex_pushes() -> None:
    with jw.Session("approach-encounter", duration_s=15.0) as s:
        s.reset()
        loop = s._loop
        i = loop.sim.telemetry.names.index("follower")
        p_eff, p = [], []
        while not s.done:
            s.step()
            p_eff.append(loop.sim.telemetry.aircraft[i, AC.P_EFF_RAD_S])
            p.append(loop.sim.telemetry.aircraft[i, AC.P_RAD_S])
        assert s.ok, s.reason
    p_eff, p = np.array(p_eff), np.array(p)
    # the vortex's rolling moment is -L_p p_eff (L_p < 0): the same sign as p_eff; in the first
    # second of a strong encounter, before the autopilot's aileron catches up, the roll follows it
    k = np.argmax(np.abs(p_eff) > 0.5 * np.abs(p_eff).max())
    window = slice(k, k + 120)
    assert np.abs(p_eff).max() > 0.01
    assert np.sign(np.mean(p[window])) == np.sign(np.mean(p_eff[window]))


def test_cruise_crossing_passes_through_a_vortex_and_is_felt() -> None:
    """The whole bundled crossing (170 s): the A320 crosses the B747's 140-second-old wake 600 ft
    below, where the pair has sunk to, within a span of a core, with non-trivial figures."""
    with jw.Session("cruise-crossing") as s:
        s.reset()
        while not s.done:
            s.step()
        assert s.ok, s.reason
        loop = s._loop
        summary = loop.summary
        span_m = loop.sim.vehicles[loop.sim.telemetry.names.index("crosser")].geometry.span_m
    [e] = summary.severity
    assert e.generator == "heavy"
    assert 30.0 < span_m < 40.0                              # the A320's 34 m
    assert e.pair.min_distance_m < span_m, e.pair            # through the wake, not 200 m above it
    assert e.pair.time_within_s > 0.0
    # the crossing is at 150 s; the wake is met there, not before
    assert abs(e.pair.t_min_distance_s - 150.0) < 2.0, e.pair
    f = e.figures
    assert abs(f.t_peak_rcr_s - 150.0) < 2.0, f
    assert f.peak_rcr > 0.1, f                               # a crossing at 230 m/s: a short, sharp jolt
    assert f.peak_delta_n_z > 0.1, f                         # g
    assert f.time_in_encounter_s > 0.0, f
