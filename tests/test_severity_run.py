"""Severity of a real encounter: the refuelling receiver crossing the tanker's left vortex on its join-up.

The figures accumulated step by step from the live telemetry (as the run loop
will) equal those recomputed from the recorded MCAP with the project's reader;
the kinematic load factor agrees with JSBSim's own; the messages of the
``jsbsim_wake.EncounterSeverity`` topic validate against its schema and read
back.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields

import numpy as np
import pytest
from jsonschema import Draft202012Validator
from mcap.writer import Writer

import jsbsim_wake as jw
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.roll_authority import condition_from_trim, identify_roll_authority
from jsbsim_wake.metrics.severity import ReferenceMode, SeverityAccumulator, SeverityThresholds, load_factor_z
from jsbsim_wake.record.reader import load_run
from jsbsim_wake.record.severity import (MESSAGE_ENCODING, ROLL_AUTHORITY_METADATA_KEY, SCHEMA_NAME, FollowerSeries,
                                         encode_message, message_dict, read_severity_messages, recompute_severity,
                                         schema_text, severity_topic)

#: the receiver leaves its observation post off the tanker's left wing at 15 s and reaches pre-contact at 45 s
DURATION_S = 48.0


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    out = tmp_path_factory.mktemp("severity") / "refueling.mcap"
    with jw.Session("refueling", out=out, duration_s=DURATION_S) as s:
        s.reset()
        loop = s._loop                      # the live arrays, as the run loop's own call will see them
        tel = loop.sim.telemetry
        receiver = tel.names.index("receiver")
        authority = identify_roll_authority("f16", condition_from_trim(s.trim["receiver"])).authority
        spans = {v.name: v.geometry.span_m for v in loop.sim.vehicles}
        acc = SeverityAccumulator(tel.names, ["receiver"], {"receiver": authority}, spans, SeverityThresholds(),
                                  s.scenario.dt_s)
        fdm = loop.sim.vehicles[receiver].fdm
        jsbsim_nz = []
        while not s.done:
            acc.update(tel.aircraft, tel.pairs)
            jsbsim_nz.append(fdm[P.NZ.name])
            s.step()
        assert s.ok, s.reason
    return out, acc, authority, np.array(jsbsim_nz)


def test_live_figures_equal_the_recomputation_from_the_recording(flown) -> None:
    out, acc, authority, _ = flown
    run = load_run(out)
    assert run.complete
    live = acc.encounters()
    recorded = recompute_severity(run, authorities={"receiver": authority})
    assert [(e.follower, e.generator) for e in live] == [(e.follower, e.generator) for e in recorded] == [
        ("receiver", "tanker")]
    a, b = live[0], recorded[0]
    for part in ("figures", "pair"):
        for f in fields(getattr(a, part)):
            x, y = getattr(getattr(a, part), f.name), getattr(getattr(b, part), f.name)
            assert x == pytest.approx(y, rel=1e-12, abs=1e-12, nan_ok=True), f"{part}.{f.name}"
    assert a.exceeds == b.exceeds and a.t_s == b.t_s

    # what the join-up does: it passes under the vortex, RCR beyond the 0.2 limit for a moment, nothing else
    fig = a.figures
    assert fig.samples == round((DURATION_S - 1.0) / run.dt_s)
    assert 0.2 < fig.peak_rcr < 0.4
    assert 25.0 < fig.t_peak_rcr_s < 45.0 and fig.vortex_moment_at_peak_rcr_nm != 0.0
    assert 3.0 < fig.time_in_encounter_s < 20.0
    assert fig.encounter_start_s < fig.t_peak_rcr_s < fig.encounter_end_s
    assert fig.peak_bank_rad < math.radians(5.0) and fig.peak_delta_n_z < 0.1 and fig.altitude_loss_m < 2.0
    assert a.exceeds == {"bank": False, "rcr": True, "delta_n_z": False, "roll_rate": None, "altitude_loss": None}
    assert 5.0 < a.pair.min_distance_m < 20.0


def test_recomputation_against_an_undisturbed_run_and_without_reference(flown, tmp_path) -> None:
    out, _, authority, _ = flown
    run = load_run(out)
    solo_path = tmp_path / "solo.mcap"
    with jw.Session("refueling", out=solo_path, duration_s=DURATION_S, wake=False) as s:
        s.reset()
        while not s.done:
            s.step()
    solo = load_run(solo_path)
    [against_solo] = recompute_severity(run, authorities={"receiver": authority}, reference=solo)
    [against_command] = recompute_severity(run, authorities={"receiver": authority})
    [none] = recompute_severity(run, authorities={"receiver": authority}, reference=ReferenceMode.NONE)
    assert against_solo.reference is ReferenceMode.PATH and math.isnan(none.figures.altitude_loss_m)
    # the RCR depends on the wake alone; bank and load factor are now against the undisturbed join-up
    assert against_solo.figures.peak_rcr == against_command.figures.peak_rcr
    # against the commanded path the peak bank is the join-up manoeuvre's (15-17 s); against the undisturbed
    # join-up it is the wake's, smaller and inside the encounter
    fs, fc = against_solo.figures, against_command.figures
    assert fs.peak_bank_rad < 0.5 * fc.peak_bank_rad and fc.t_peak_bank_s < 20.0
    assert fs.encounter_start_s - 2.0 < fs.t_peak_bank_s < fs.encounter_end_s + 2.0
    assert fs.peak_roll_rate_rad_s < fc.peak_roll_rate_rad_s
    assert against_solo.figures.altitude_loss_m < 2.0
    # the undisturbed run has no wake: no generator is ever coupled to the receiver, so no pair
    assert recompute_severity(solo, authorities={"receiver": authority}) == []


def test_kinematic_load_factor_matches_jsbsim(flown) -> None:
    out, _, _, jsbsim_nz = flown
    s = FollowerSeries(load_run(out), "receiver")
    n_z = load_factor_z(s.t_s, s.v_ned_mps, s.phi_rad, s.theta_rad, s.psi_rad)
    settled = s.t_s > s.t_s[0] + 1.0
    difference = n_z[settled] - jsbsim_nz[settled]
    # a constant offset: JSBSim's gravity at 25 kft and the Earth's rotation (local NED is not inertial)
    assert abs(difference.mean()) < 0.01
    assert np.abs(difference - difference.mean()).max() < 2e-3


def test_severity_messages_validate_and_read_back(flown, tmp_path) -> None:
    out, acc, authority, _ = flown
    run = load_run(out)
    start_ns = int(run.metadata["start_time_ns"])
    path = tmp_path / "severity.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema_id = writer.register_schema(SCHEMA_NAME, "jsonschema", schema_text())
        channel = writer.register_channel(severity_topic("receiver"), MESSAGE_ENCODING, schema_id)
        writer.add_metadata("jsbsim_wake.run", {ROLL_AUTHORITY_METADATA_KEY: json.dumps(
            {"receiver": authority.as_dict()})})
        for e in acc.encounters():
            stamp = start_ns + round(e.t_s * 1e9)
            writer.add_message(channel, log_time=stamp, publish_time=stamp, data=encode_message(e, start_ns))
        writer.finish()
    messages = read_severity_messages(path)
    validator = Draft202012Validator(json.loads(schema_text()))
    Draft202012Validator.check_schema(validator.schema)
    assert len(messages) == 1
    for m in messages:
        validator.validate(m)
    expected = message_dict(acc.encounters()[0], start_ns)
    assert messages[0] == json.loads(json.dumps(expected))
    assert messages[0]["follower"] == "receiver" and messages[0]["generator"] == "tanker"
    assert messages[0]["exceeds"]["rcr"] is True and messages[0]["altitude_loss_m"] is not None
