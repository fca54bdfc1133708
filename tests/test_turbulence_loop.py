"""The shared turbulence field in the real step loop (real JSBSim, real MCAP files).

* a calm shared field (every value zero) flies exactly the field-off run:
  the turbulent kernel adds the field and nothing else;
* what JSBSim receives in the gust channel and the wake-rate inputs is the
  wake plus the turbulence, while the recording keeps the two apart;
* two F-16s on one track, 30 m apart: the trailer's recorded vertical
  turbulence is the leader's dx / V later (Taylor's frozen turbulence), read
  back from the run file;
* the field's seed and settings are in the run file's metadata.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from jsbsim_wake.record.reader import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.scenario import bundled_scenarios, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import FT_PER_M

REFUELING = bundled_scenarios()["refueling"].read_text()
ATM = '[atmosphere]\nwind_ned_mps = [0.0, 0.0, 0.0]\nturbulence = "none"\n'
SHARED = 'turbulence_field = "shared"\nturbulence_severity = 4\nturbulence_wind_20ft_mps = 15.0\nseed = 11\n'
TURBULENCE = [c for c in AC if c.name.startswith("TURBULENCE_")]
NOT_TURBULENCE = [c for c in AC if not c.name.startswith("TURBULENCE_")]


def refueling(extra: str = "", name: str = "refueling"):
    base = bundled_scenarios()[name].read_text()
    assert ATM in base
    text = base.replace(ATM, ATM + extra)
    return parse_scenario(tomllib.loads(text), name=name, source_text=text)


class CalmField(StepLoop):
    """The shared-field path with a field of zeros (same kernel, same arguments)."""

    def _build_turbulence(self):
        bridge = super()._build_turbulence()
        bridge.field.values[:] = 0.0       # _build_turbulence returns the SharedTurbulence itself (i22)
        return bridge


def rows_of(loop: StepLoop, steps: int) -> np.ndarray:
    """Telemetry rows after every sense: (steps, n, len(AC))."""
    out = []
    assert loop.start()
    for _ in range(steps):
        out.append(loop.sim.telemetry.aircraft.copy())
        loop.act()
    assert not loop.done or loop.ok, loop.reason
    return np.array(out)


def test_a_calm_shared_field_flies_exactly_the_field_off_run():
    steps = 240
    off = rows_of(StepLoop(refueling(), RunOptions(duration_s=3.0)), steps)
    calm_loop = CalmField(refueling(SHARED), RunOptions(duration_s=3.0))
    calm = rows_of(calm_loop, steps)
    assert np.isnan(off[:, :, TURBULENCE]).all()           # field off: not computed, NaN
    assert (calm[:, :, TURBULENCE] == 0.0).all()
    np.testing.assert_array_equal(calm[:, :, NOT_TURBULENCE], off[:, :, NOT_TURBULENCE])
    assert np.abs(off[:, 1, AC.WIND_D_MPS]).max() > 0.0   # the receiver does feel a wake


@pytest.mark.parametrize("name", ["refueling", "refueling-racetrack"])   # straight and path mode
def test_jsbsim_receives_wake_plus_turbulence_and_the_recording_keeps_them_apart(name):
    loop = StepLoop(refueling(SHARED, name), RunOptions(duration_s=2.0))
    assert loop.start()
    gust = ("atmosphere/gust-north-fps", "atmosphere/gust-east-fps", "atmosphere/gust-down-fps")
    rates = ("wake/p-eff-rad_sec", "wake/q-eff-rad_sec", "wake/r-eff-rad_sec")
    checked = 0
    for step in range(60):
        rows = loop.sim.telemetry.aircraft.copy()
        loop.act()
        if step % 10:
            continue
        for i, v in enumerate(loop.sim.vehicles):
            r = rows[i]
            wind = r[AC.WIND_N_MPS:AC.WIND_D_MPS + 1] + r[AC.TURBULENCE_N_MPS:AC.TURBULENCE_D_MPS + 1]
            rate = r[AC.P_EFF_RAD_S:AC.R_EFF_RAD_S + 1] + r[AC.TURBULENCE_P_RAD_S:AC.TURBULENCE_R_RAD_S + 1]
            np.testing.assert_allclose([v.fdm[g] for g in gust], wind * FT_PER_M, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose([v.fdm[p] for p in rates], rate, rtol=1e-12, atol=1e-15)
            assert np.abs(r[AC.TURBULENCE_N_MPS:AC.TURBULENCE_D_MPS + 1]).max() > 1e-3   # severity 4: gusts
            checked += 1
    assert checked == 12
    loop.finish()


TWO_F16 = """
name = "f16-pair"
duration_s = 40.0
dt_s = 0.008333333333333333
[origin]
lat_deg = 36.0
lon_deg = -115.0
alt_m = 7620.0
[coupling]
vortex = "modified_hvm"
weighting = "scaled_1"
rate_terms = 1
[atmosphere]
wind_ned_mps = [0.0, 0.0, 0.0]
turbulence_field = "shared"
turbulence_severity = 4
turbulence_wind_20ft_mps = 15.0
seed = %d
[[aircraft]]
name = "lead"
model = "f16"
role = "leader"
airspeed_mps = 150.0
heading_deg = 90.0
[[aircraft]]
name = "wing"
model = "f16"
role = "trailer"
leader = "lead"
unit = "m"
start = [%g, 0.0, 0.0]
  [[aircraft.script]]
  name = "in trail"
  at_s = 0.0
  to = [%g, 0.0, 0.0]
"""


def test_the_trailer_feels_the_leaders_vertical_gust_dx_over_v_later(tmp_path):
    """Cross-correlation of the recorded turbulence_d_mps: peak at dx / V within one step, coefficient >= 0.9."""
    dx = 30.0
    peaks, coefs, expected = [], [], []
    for seed in (3, 4):
        text = TWO_F16 % (seed, dx, dx)
        sc = parse_scenario(tomllib.loads(text), name="f16-pair", source_text=text)
        out = tmp_path / f"pair{seed}.mcap"
        # the wake is off: the trailer flies straight in trail; the turbulence is what is tested
        summary = StepLoop(sc, RunOptions(wake=False, out_path=out)).run()
        assert summary.ok, summary.reason
        run = load_run(out)
        assert run.metadata["turbulence_seed"] == str(seed) and run.metadata["turbulence_field"] == "shared"
        lead, wing = run.topic("lead", AircraftTopic.WAKE), run.topic("wing", AircraftTopic.WAKE)
        state = run.topic("wing", AircraftTopic.STATE)
        ap = run.topic("wing", AircraftTopic.AUTOPILOT)
        settled = lead["t_s"] >= 5.0
        a = lead["turbulence_d_mps"][settled]
        b = wing["turbulence_d_mps"][settled]
        # the field moves with the mean wind: the trailer meets the leader's air gap / V_air later
        v_air = state["vtas_mps"][settled].mean()
        dt = run.dt_s
        gap = ap["rel_x_m"][settled].mean()
        expected.append(gap / v_air / dt)
        a, b = a - a.mean(), b - b.mean()
        n = a.size
        lags = np.arange(0, 60)
        cc = np.array([np.sum(a[: n - k] * b[k:]) / math.sqrt(np.sum(a[: n - k] ** 2) * np.sum(b[k:] ** 2))
                       for k in lags])
        peaks.append(int(lags[np.argmax(cc)]))
        coefs.append(float(cc.max()))
    print(f"peaks {peaks} steps, expected {np.round(expected, 2)}, coefficients {np.round(coefs, 4)}")
    assert all(abs(p - e) <= 1.0 for p, e in zip(peaks, expected))
    assert min(coefs) >= 0.9
    assert all(abs(e - dx / 150.0 / (1 / 120)) < 1.5 for e in expected)   # the trailer held its 30 m


def test_shared_run_on_the_command_line_records_the_field(tmp_path):
    path = tmp_path / "shared.toml"
    path.write_text(REFUELING.replace(ATM, ATM + 'turbulence_field = "shared"\nturbulence_severity = 3\n'))
    out = tmp_path / "x.mcap"
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", str(path), "--duration", "1",
                           "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    run = load_run(out)
    meta = run.metadata
    # no seed in the scenario: one is drawn, and recorded so that the run can be repeated
    assert meta["turbulence_field"] == "shared" and int(meta["turbulence_seed"]) >= 0
    assert meta["turbulence_spectrum"] == "von_karman"
    assert float(meta["turbulence_period_m"]) > 0 and float(meta["turbulence_memory_mb"]) > 0
    wake = run.topic("receiver", AircraftTopic.WAKE)
    assert np.isfinite(wake["turbulence_d_mps"]).all() and np.std(wake["turbulence_d_mps"]) > 0.0
