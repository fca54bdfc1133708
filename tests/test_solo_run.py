"""Against solo in turbulence (issue 20, item 5): the solo run, flown through the same air.

Real JSBSim runs of the refuelling pair, 5-20 s:

* a wake-free leader (the tanker) reads exactly 0 ± 0 against solo in the
  shared field and in JSBSim's own turbulence, because its run and its solo
  run are the same bit for bit (before, against the calm-air constant, it
  read the gusts themselves, here +2.0 ± 3.9 % thrust in milspec turbulence);
* every "against solo" figure carries its ± in the run summary, ``inspect``
  (text and ``--json``) and ``export`` (CSV and Parquet) of a recorded run,
  through the command line, and the file gives the live summary's numbers;
* in calm air the constant reference stays, with the ± of the run's own mean;
* what the solo run flies: the scripts, the ground station's changes
  (replayed), a scenario controller (made again), the built-in autopilot for
  an aircraft the caller flew; an interrupted episode flies none;
* a file written before solo runs still loads: the constant reference, ±
  from its own series.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jsbsim_wake.metrics.solo import SoloKind, window_stats
from jsbsim_wake.mavlink.params import ParamChange
from jsbsim_wake.record.metrics import phase_tables
from jsbsim_wake.record.reader import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.scenario import bundled_scenarios, load_scenario
from jsbsim_wake.session import Session
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run import RunOptions, Runner
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.telemetry import AC

DATA = Path(__file__).parent / "data"
CALM = '[atmosphere]\nwind_ned_mps = [0.0, 0.0, 0.0]\nturbulence = "none"\n'
TURBULENCE = {
    "shared": 'turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_wind_20ft_mps = 15.0\nseed = 3\n',
    "milspec": 'turbulence = "milspec"\nturbulence_severity = 3\nturbulence_wind_20ft_mps = 15.0\nseed = 11\n',
}


def scenario_file(directory: Path, turbulence: str | None, base: str = "refueling") -> Path:
    """The bundled scenario ``base`` in ``turbulence`` (a key of TURBULENCE; None: calm air)."""
    text = bundled_scenarios()[base].read_text()
    assert CALM in text
    if turbulence is not None:
        text = text.replace(CALM, CALM.replace('turbulence = "none"\n', "") + TURBULENCE[turbulence])
    path = directory / f"{base}-{turbulence or 'calm'}.toml"
    path.write_text(text)
    return path


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "jsbsim_wake", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


@pytest.mark.parametrize("turbulence, base, duration_s", [("shared", "refueling", 20.0),
                                                          ("milspec", "refueling", 20.0),
                                                          ("shared", "refueling-racetrack", 10.0)])
def test_a_wake_free_leader_reads_zero_against_solo_in_turbulence(tmp_path: Path, turbulence: str, base: str,
                                                                  duration_s: float) -> None:
    """Straight mode (refueling) and path mode (refueling-racetrack: the wakes follow the flown paths)."""
    runner = Runner(load_scenario(str(scenario_file(tmp_path, turbulence, base))),
                    RunOptions(duration_s=duration_s))
    summary = runner.run()
    assert summary.ok, summary.reason
    steps = int(round(duration_s * 120))
    solo = runner.solo_history
    assert solo is not None and solo.n == runner.history.n == steps
    assert summary.solo.startswith("flown again") and f"{steps} steps" in summary.solo
    # the tanker feels no wake: its run and its solo run are the same, bit for bit, every column
    np.testing.assert_array_equal(runner.history.data[:, 0], solo.data[:, 0])
    (tanker,) = summary.phases["tanker"]
    assert tanker.solo == SoloKind.FLOWN.value
    assert (tanker.thrust_change_pct, tanker.thrust_change_pm_pct) == (0.0, 0.0)
    assert (tanker.fuel_flow_change_pct, tanker.fuel_flow_change_pm_pct) == (0.0, 0.0)
    # the receiver flies in the wake and in the same gusts as its solo run: a change with a finite ±
    for row in summary.phases["receiver"]:
        assert math.isfinite(row.thrust_change_pct) and 0.0 < row.thrust_change_pm_pct < 2.0, row
        assert math.isfinite(row.fuel_flow_change_pct) and 0.0 < row.fuel_flow_change_pm_pct < 2.0, row
    if base == "refueling":   # the receiver in observation sits in the upwash outboard of the tanker's tip
        observation = summary.phases["receiver"][0]
        assert observation.label == "observation"
        assert observation.thrust_change_pct < -observation.thrust_change_pm_pct
    # the calm-air constant, the reference before, reads the turbulence itself on the tanker
    constant = window_stats(runner.history.series(0), np.ones(runner.history.n, bool), runner.solo["tanker"],
                            runner.scenario.dt_s)
    assert constant.solo == SoloKind.CONSTANT.value and constant.thrust_change_pct != 0.0
    print(f"{turbulence}: tanker against the constant {constant.thrust_change_pct:+.2f} "
          f"±{constant.thrust_change_pm_pct:.2f} %, fuel {constant.fuel_flow_change_pct:+.2f} "
          f"±{constant.fuel_flow_change_pm_pct:.2f} %")


def test_calm_air_keeps_the_constant_reference_with_the_error_of_the_run_s_own_mean(tmp_path: Path) -> None:
    path = scenario_file(tmp_path, None)
    runner = Runner(load_scenario(str(path)), RunOptions(duration_s=10.0))
    summary = runner.run()
    assert summary.ok and runner.solo_history is None and "calm air" in summary.solo
    (tanker,) = summary.phases["tanker"]
    assert tanker.solo == SoloKind.CONSTANT.value
    # the fuel it burns lightens it: a little less thrust than right after the trim, a small ±
    assert -0.2 < tanker.thrust_change_pct < 0.0 and 0.0 < tanker.thrust_change_pm_pct < 0.1
    # flown solo in calm air too, on request: exactly 0 ± 0, and the receiver's numbers move only by the drift
    flown = Runner(load_scenario(str(path)), RunOptions(duration_s=10.0, solo=SoloMode.FLOWN))
    again = flown.run()
    (tanker_flown,) = again.phases["tanker"]
    assert (tanker_flown.thrust_change_pct, tanker_flown.thrust_change_pm_pct) == (0.0, 0.0)
    rx, rx_flown = summary.phases["receiver"][0], again.phases["receiver"][0]
    assert rx.label == rx_flown.label == "observation"
    assert abs(rx.thrust_change_pct - rx_flown.thrust_change_pct) < 0.5


def test_the_recorded_run_gives_the_summary_s_numbers_with_their_error_everywhere(tmp_path: Path) -> None:
    """``run`` -> ``inspect`` (text, --json) -> ``export`` (CSV, Parquet), each a subprocess."""
    path = scenario_file(tmp_path, "shared")
    out = tmp_path / "run.mcap"
    ran = _cli("run", str(path), "--duration", "20", "--out", str(out), cwd=tmp_path)
    assert ran.returncode == 0, ran.stderr
    lines = ran.stdout.splitlines()
    assert any(line.startswith("solo            flown again") for line in lines), ran.stdout
    printed = {}
    for line in lines:
        parts = line.split()
        if parts and parts[0] in ("tanker", "receiver") and "±" in line:
            cells = line.split("±")
            printed[(parts[0], line[13:31].strip())] = (float(cells[0].split()[-1]), float(cells[1].split()[0]))
    assert printed[("tanker", "(whole run)")] == (0.0, 0.0)
    assert len(printed) == 3

    doc = json.loads(_cli("inspect", str(out), "--json", cwd=tmp_path).stdout)
    solo = doc["metrics"]["change_against_solo"]
    assert solo["receiver"]["solo_run"].startswith("flown again")
    for name, entry in solo.items():
        for row in entry["phases"]:
            assert row["solo"] == "flown"
            for key in ("thrust_change_pm_pct", "fuel_flow_change_pm_pct"):
                assert isinstance(row[key], float) and math.isfinite(row[key]), (name, row)
            # the file gives the live summary's numbers (printed to two decimals)
            assert (round(row["thrust_change_pct"], 2), round(row["thrust_change_pm_pct"], 2)) == \
                pytest.approx(printed[(name, row["label"])], abs=0.0051)
    (tanker,) = solo["tanker"]["phases"]
    assert tanker["thrust_change_pct"] == 0.0 and tanker["thrust_change_pm_pct"] == 0.0
    assert doc["topics"]["/aircraft/tanker/solo"] == doc["topics"]["/aircraft/tanker/state"] == 2400

    text = _cli("inspect", str(out), cwd=tmp_path).stdout
    assert "solo: flown again" in text and text.count("±") >= 6

    csv_dir, parquet_dir = tmp_path / "csv", tmp_path / "parquet"
    exported = _cli("export", str(out), "--csv", str(csv_dir), "--parquet", str(parquet_dir), cwd=tmp_path)
    assert exported.returncode == 0, exported.stderr
    with (csv_dir / "phases.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3
    for row in rows:
        for key in ("thrust_change_pm_pct", "fuel_flow_change_pm_pct", "thrust_solo_mean_n"):
            assert math.isfinite(float(row[key])), row
        assert row["solo"] == "flown"
    import pyarrow.parquet as pq
    table = pq.read_table(parquet_dir / "phases.parquet").to_pydict()
    assert table["thrust_change_pm_pct"] == [float(r["thrust_change_pm_pct"]) for r in rows]
    assert (csv_dir / "aircraft_receiver_solo.csv").is_file()
    assert json.loads((csv_dir / "metadata.json").read_text())["solo_run"].startswith("flown again")


def test_the_live_summary_and_the_file_agree_exactly_and_a_decimated_file_keeps_the_pairing(tmp_path: Path) -> None:
    scenario = load_scenario(str(scenario_file(tmp_path, "milspec")))
    full = tmp_path / "full.mcap"
    runner = Runner(scenario, RunOptions(duration_s=16.0, out_path=full))
    summary = runner.run()
    recorded = phase_tables(load_run(full))
    for name, rows in summary.phases.items():
        for mine, theirs in zip(rows, recorded[name], strict=True):
            for field, a in mine.as_dict().items():
                b = getattr(theirs, field)
                assert a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)), (name, field)
    decimated = tmp_path / "decimated.mcap"
    assert Runner(scenario, RunOptions(duration_s=16.0, out_path=decimated, record_rate_hz=20.0)).run().ok
    run = load_run(decimated)
    for name in run.names:
        state, solo = run.topic(name, AircraftTopic.STATE), run.topic(name, AircraftTopic.SOLO)
        assert solo["t_s"].size == state["t_s"].size == 320
        np.testing.assert_array_equal(solo["t_s"], state["t_s"])
    (tanker,) = phase_tables(run)["tanker"]
    assert (tanker.thrust_change_pct, tanker.thrust_change_pm_pct) == (0.0, 0.0)


def test_the_solo_run_replays_the_ground_station_s_changes(tmp_path: Path) -> None:
    loop = StepLoop(load_scenario(str(scenario_file(tmp_path, "shared"))), RunOptions(duration_s=12.0))
    assert loop.start()
    while not loop.done:
        if loop.steps == 240:           # as the MAVLink streamer hands a validated PARAM_SET to the loop
            loop._apply_live_change(ParamChange("receiver", "SK_Y_M", -35.0, -40.0), loop.t_s)
        loop.act()
    assert loop.ok and loop.live_changes and loop.solo_run is not None and loop.solo_run.complete
    main, solo = loop.history, loop.solo_run.history
    cmd = main.column(1, AC.CMD_Y_M)
    assert cmd[230] == pytest.approx(-40.0) and cmd[-1] > -39.0            # the move was flown
    np.testing.assert_array_equal(solo.column(1, AC.CMD_Y_M), cmd)        # and flown again solo
    (tanker,) = loop.summary.phases["tanker"]
    assert (tanker.thrust_change_pct, tanker.thrust_change_pm_pct) == (0.0, 0.0)


CONTROLLER = '''
from pathlib import Path


def make(ctx):
    with Path(__file__).with_name("calls.txt").open("a") as f:
        f.write(ctx.aircraft + "\\n")
    return lambda obs: obs.builtin_controls
'''


def test_a_scenario_controller_is_made_again_for_the_solo_run_and_the_caller_s_aircraft_flies_built_in(
        tmp_path: Path) -> None:
    (tmp_path / "solo_counter.py").write_text(CONTROLLER)
    text = scenario_file(tmp_path, "shared").read_text()
    controlled = tmp_path / "controlled.toml"
    controlled.write_text(text.replace('name = "receiver"\n', 'name = "receiver"\ncontroller = "solo_counter:make"\n'))
    runner = Runner(load_scenario(str(controlled)), RunOptions(duration_s=5.0))
    summary = runner.run()
    assert summary.ok and (tmp_path / "calls.txt").read_text().split() == ["receiver", "receiver"]
    assert summary.user_code["receiver"]["controller_steps"] == 600      # the run's steps, not the solo run's
    # the controller returns the built-in controls, so the receiver's solo run is the built-in one
    with Session(scenario_file(tmp_path, "shared"), duration_s=5.0) as s:
        obs = s.reset()
        while not s.done:
            b = obs["receiver"].builtin_controls
            obs = s.step({"receiver": type(b)(b.aileron, b.elevator, b.rudder, min(1.0, b.throttle + 0.05))})
        loop = s.loop
        assert loop.caller_steps[1] == 600 and loop.solo_run is not None and loop.solo_run.complete
        np.testing.assert_array_equal(loop.solo_run.history.column(1, AC.THRUST_N),
                                      runner.solo_history.column(1, AC.THRUST_N))
        assert not np.array_equal(loop.history.column(1, AC.THRUST_N), loop.solo_run.history.column(1, AC.THRUST_N))
        (tanker,) = s.summary.phases["tanker"]
        assert (tanker.thrust_change_pct, tanker.thrust_change_pm_pct) == (0.0, 0.0)
        # a reset ends the episode early: no solo run for it
        s.reset()
        for _ in range(120):
            s.step()
        first = s.loop
        s.reset()
        assert first.solo_run is None and "not flown" in first.summary.solo
        assert first.summary.phases["tanker"][0].solo == SoloKind.CONSTANT.value


def test_a_run_without_the_wake_is_its_own_solo_run(tmp_path: Path) -> None:
    runner = Runner(load_scenario(str(scenario_file(tmp_path, "shared"))), RunOptions(duration_s=5.0, wake=False))
    summary = runner.run()
    assert runner.loop.solo_run.same_run and runner.loop.solo_run.wall_time_s == 0.0
    assert summary.solo.startswith("the run itself")
    for rows in summary.phases.values():
        for row in rows:
            assert (row.thrust_change_pct, row.thrust_change_pm_pct) == (0.0, 0.0)


def test_a_file_written_before_solo_runs_still_loads_with_the_constant_reference(tmp_path: Path) -> None:
    path = DATA / "pre_solo_refueling_milspec.mcap"
    run = load_run(path)
    assert "solo" not in run.metadata and "solo" not in run.status_record and run.rows == 30
    assert not run.topic("tanker", AircraftTopic.SOLO)
    doc = json.loads(_cli("inspect", str(path), "--json", cwd=tmp_path).stdout)
    solo = doc["metrics"]["change_against_solo"]
    for name in ("tanker", "receiver"):
        assert solo[name]["solo_run"].startswith("constant")
        (row,) = solo[name]["phases"]
        assert row["solo"] == "constant" and row["samples"] == 30
        assert math.isfinite(row["thrust_change_pct"]) and row["thrust_change_pm_pct"] > 0.0
        assert row["thrust_solo_mean_n"] == solo[name]["solo"]["thrust_n"]
    text = _cli("inspect", str(path), cwd=tmp_path)
    assert text.returncode == 0 and "solo: constant" in text.stdout and "±" in text.stdout
    exported = _cli("export", str(path), "--csv", str(tmp_path / "csv"), cwd=tmp_path)
    assert exported.returncode == 0, exported.stderr
    with (tmp_path / "csv" / "phases.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["solo"] for r in rows] == ["constant", "constant"]
    assert all(math.isfinite(float(r["thrust_change_pm_pct"])) for r in rows)


def test_a_sweep_reports_each_change_against_solo_with_its_error(tmp_path: Path) -> None:
    from jsbsim_wake.sweep import ExecOptions, load_sweep, read_table, run_sweep
    scenario_file(tmp_path, "shared")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('name = "solo"\nscenario = "refueling-shared.toml"\n[set]\nduration_s = 6.0\n'
                     '[grid]\nturbulence_seed = [1, 2]\n'
                     '[[metrics]]\nname = "tanker_thrust"\nkind = "thrust_change_pct"\naircraft = "tanker"\n'
                     '[[metrics]]\nname = "receiver_fuel"\nkind = "fuel_flow_change_pct"\nphase = "observation"\n'
                     '[[metrics]]\nkind = "max_abs_roll_rad"\n')
    spec = load_sweep(str(sweep))
    result = run_sweep(spec, ExecOptions(out_dir=tmp_path / "out", workers=0))
    assert result.counts == {"completed": 2}
    cols = read_table(tmp_path / "out" / "results.parquet")
    assert cols["tanker_thrust"] == [0.0, 0.0] and cols["tanker_thrust_pm"] == [0.0, 0.0]
    assert all(math.isfinite(x) and x < 0 for x in cols["receiver_fuel"])
    assert all(0.0 < x < 2.0 for x in cols["receiver_fuel_pm"])
    assert "max_abs_roll_rad_pm" not in cols
