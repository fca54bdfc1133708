"""The long-lived wake in real runs (JSBSim, the step loop, real MCAP files): the bundled B747's Gamma0
on approach against M g / (rho V b0) with the model's own mass, the aircraft trimmed in and flown
through the profile wind at their own heights, and the vortices recorded and reported by ``inspect``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from jsonschema import Draft202012Validator

from jsbsim_wake.cli.inspect import REPORT_AGES_S, summary
from jsbsim_wake.jsbsim_io.properties import MEAN_WIND_NED, P
from jsbsim_wake.physics.wind_profile import wind_ned_at_height
from jsbsim_wake.record import load_run
from jsbsim_wake.record.schemas import schema_dict
from jsbsim_wake.record.topics import SchemaName
from jsbsim_wake.record.vortices import VORTEX_FIELDS, vortices_topic
from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import M_PER_FT

G0_MPS2 = 9.80665


@pytest.fixture(scope="module")
def approach_loop():
    sc = load_scenario("approach")
    loop = StepLoop(sc, RunOptions(duration_s=2.0))
    assert loop.start(), loop.reason
    yield loop
    loop.finish()


def test_b747_gamma0_on_approach_is_weight_over_rho_v_b0(approach_loop):
    """Kutta-Joukowski in level flight: Gamma0 = M g / (rho V b0), b0 = (pi/4) b, the model's mass."""
    sim = approach_loop.sim
    k = [v.name for v in sim.vehicles].index("heavy")
    fdm = sim.vehicles[k].fdm
    mass_kg = P.MASS_LB.to_si(fdm[P.MASS_LB.name])
    assert 240e3 < mass_kg < 260e3                      # the bundled B747: 250 t
    span_m = P.SPAN_FT.to_si(fdm[P.SPAN_FT.name])
    assert span_m == pytest.approx(64.5, abs=0.5)
    row = sim.telemetry.aircraft[k]
    b0 = math.pi / 4.0 * span_m
    expected = mass_kg * G0_MPS2 / (row[AC.RHO_KG_M3] * row[AC.VTAS_MPS] * b0)
    assert row[AC.GAMMA_M2_S] == pytest.approx(expected, rel=0.03)


def test_each_aircraft_flies_in_the_profile_wind_at_its_own_height(approach_loop):
    loop = approach_loop
    sim = loop.sim
    profile = sim.ambient.profile
    for _ in range(30):
        loop.act()
    winds = []
    for k, v in enumerate(sim.vehicles):
        h = sim.telemetry.aircraft[k, AC.ALT_M] - sim.ambient.ground_height_m
        want = np.array(wind_ned_at_height(profile, h))
        held = np.array([v.fdm[p.name] * M_PER_FT for p in MEAN_WIND_NED])
        # written at the previous step's height: within a step's climb of the profile's shear
        np.testing.assert_allclose(held, want, atol=1e-3)
        winds.append(held)
    # the follower is 70 m lower: a log profile gives it a weaker wind
    assert winds[1][1] < winds[0][1] - 0.05


def test_vortices_are_recorded_and_inspected(tmp_path):
    sc = load_scenario("approach")
    out = tmp_path / "approach.mcap"
    loop = StepLoop(sc, RunOptions(duration_s=3.0, out_path=out))
    loop.run()
    run = load_run(out)
    validator = Draft202012Validator(schema_dict(SchemaName.VORTICES))
    for name in ("heavy", "follower"):
        assert run.counts[vortices_topic(name)] >= 3               # at least once per simulated second
        t_s, fields = run.vortices[name][-1]
        assert set(fields) == set(VORTEX_FIELDS)
        validator.validate({"timestamp": {"sec": 0, "nsec": 0}, **{k: v.tolist() for k, v in fields.items()}})
        lengths = {len(v) for v in fields.values()}
        assert len(lengths) == 1 and lengths.pop() > 100
        assert fields["age_s"][0] == 0.0
        assert np.all(np.diff(fields["age_s"]) > 0)
        ratio = fields["gamma_right_m2_s"][-1] / fields["gamma_right_m2_s"][0]
        if name == "heavy":
            # the heavy's wake is still strong at 180 s (eps* 0.11: rapid decay from about 84 s)
            assert fields["age_s"][-1] >= 179.0 and ratio > 0.1
        else:
            # the 737's (eps* 0.09 on its own t0 of 15 s) falls below 1 % well before: dropped there
            assert 60.0 < fields["age_s"][-1] < 179.0 and ratio >= 0.01
        assert np.all(np.isfinite(fields["core_radius_m"])) and np.all(fields["core_radius_m"][1:] > 0)
        # older vortices lie lower (they sank)
        assert fields["right_d_m"][-1] > fields["right_d_m"][0] + 10.0
    assert run.counts["/scene/vortices"] >= 3
    doc = summary(run)["wake_vortices"]
    heavy = doc["heavy"]
    assert heavy["b0_m"] == pytest.approx(math.pi / 4 * 64.5, rel=0.01)
    assert heavy["w0_mps"] == pytest.approx(heavy["gamma0_m2_s"] / (2 * math.pi * heavy["b0_m"]))
    assert set(heavy["gamma_at_age_m2_s"]) == {f"{a:g}" for a in REPORT_AGES_S}
    g = [heavy["gamma_at_age_m2_s"][f"{a:g}"] for a in REPORT_AGES_S]
    assert all(x is not None for x in g) and g[0] >= g[-1]


def test_the_short_wake_scenarios_keep_the_rigid_motion():
    """Today's path-mode scenario sets none of the long-wake keys: its nodes move as before."""
    sc = load_scenario("refueling-racetrack")
    assert not sc.wake_path.pair_motion(False)
    assert sc.wake_path.history_s == 3.0
    assert replace(sc.wake_path, ground=True).pair_motion(False)
    assert load_scenario("approach").wake_path.history_s == 180.0


def test_with_the_shared_field_on_and_no_edr_the_wake_decays_with_the_fields_eps():
    """eps of the weather decay from the shared field's intensity (eps = 0.7118 sigma^3 / L, the
    von Karman inertial subrange) when the scenario gives no edr_m2_s3, at the formation's altitude."""
    import tomllib

    from jsbsim_wake.physics.edr import VON_KARMAN_EDR_FACTOR
    from jsbsim_wake.scenario import bundled_scenarios, parse_scenario
    text = bundled_scenarios()["approach"].read_text()
    assert "edr_m2_s3 = 1e-4" in text
    text = text.replace("edr_m2_s3 = 1e-4", 'turbulence_field = "shared"\nturbulence_severity = 3\n'
                                           "turbulence_wind_20ft_mps = 15.0\nseed = 5")
    text = text.replace('turbulence = "none"\n', "")
    sc = parse_scenario(tomllib.loads(text), name="approach-shared")
    assert sc.atmosphere.edr_m2_s3 is None
    loop = StepLoop(sc, RunOptions(duration_s=0.5))
    assert loop.start(), loop.reason
    try:
        eps = loop.sim.ambient.edr_m2_s3
        intensity = sc.atmosphere.shared_turbulence().intensity(sc.origin_alt_m)
        want = sum(VON_KARMAN_EDR_FACTOR * s ** 3 / L for s, L in zip(intensity.sigma_mps, intensity.length_m)) / 3
        assert eps > 0.0 and eps == pytest.approx(want, rel=1e-12)
        assert loop.sim._path.transport.decay_code == 2          # the weather law, driven by it
    finally:
        loop.finish()
