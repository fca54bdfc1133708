"""The open step loop from Python: Session against `jsbsim-wake run`, user controllers, bad input.

Real JSBSim, real MCAP files, real subprocesses.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

import jsbsim_wake as jw
from jsbsim_wake.sim.run import RunOptions, Runner
from jsbsim_wake.errors import InputError
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.scenario import Turbulence

DATA_TOPICS = ("/state", "/wake", "/autopilot")


def _data_messages(path: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Every data topic's (log time, raw CDR bytes), in file order."""
    out: dict[str, list[tuple[int, bytes]]] = {}
    with path.open("rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            if channel.topic.startswith("/aircraft/") and channel.topic.endswith(DATA_TOPICS):
                out.setdefault(channel.topic, []).append((message.log_time, bytes(message.data)))
    return out


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "jsbsim_wake", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("scenario", ["refueling", "echelon"])
def test_session_with_builtin_controls_equals_run_bit_for_bit(tmp_path: Path, scenario: str) -> None:
    run_path = tmp_path / "run.mcap"
    r = _cli("run", scenario, "--duration", "6", "--out", str(run_path), "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    session_path = tmp_path / "session.mcap"
    with jw.Session(scenario, out=session_path, duration_s=6) as s:
        obs = s.reset()
        steps = 0
        while not s.done:
            obs = s.step() if steps % 2 else s.step({})
            steps += 1
        assert s.reason == "completed"
        assert steps == 720
    a, b = _data_messages(run_path), _data_messages(session_path)
    n_trailers = sum(1 for x in s.scenario.aircraft if x.leader)
    assert set(a) == set(b) and len(a) == 2 * len(s.names) + n_trailers
    for topic in a:
        assert len(a[topic]) == len(b[topic]) == 720, topic
        # the header stamp is wall-clock time at the run's start: the rest of each message is equal
        # byte for byte, and so are the log times counted from the first
        assert [m[12:] for _, m in a[topic]] == [m[12:] for _, m in b[topic]], topic
        assert ([t - a[topic][0][0] for t, _ in a[topic]] == [t - b[topic][0][0] for t, _ in b[topic]])


def test_session_observation_fields_are_si_and_consistent() -> None:
    with jw.Session("refueling", duration_s=1.0) as s:
        obs = s.reset()
        assert set(obs) == {"tanker", "receiver"}
        rx, tk = obs["receiver"], obs["tanker"]
        assert rx.t_s == s.t_s < 0.1       # JSBSim's clock: the trim ran one step
        assert rx.is_trailer and not tk.is_trailer
        # the scenario starts the receiver in observation off the tanker's left wing (x behind, y right, z down)
        np.testing.assert_allclose(rx.rel_m, rx.command_rel_m, atol=0.05)
        assert np.isnan(tk.rel_m).all()
        assert 140.0 < rx.airspeed_mps < 160.0            # 290 KTAS
        assert 7500.0 < rx.altitude_m < 7700.0            # 25,000 ft
        np.testing.assert_array_equal(rx.command_rel_m, [20.0, -40.0, 5.0])
        # in trim the relative velocity is nil; outboard of the tanker's left tip vortex the air rises
        np.testing.assert_allclose(rx.rel_velocity_mps, 0.0, atol=0.05)
        assert rx.wake_wind_ned_mps[2] < -0.1             # upwash (z down)
        assert np.all(tk.wake_wind_b_mps == 0.0)          # nothing is ahead of the tanker
        c = rx.builtin_controls
        assert -1 <= c.aileron <= 1 and 0 <= c.throttle <= 1
        np.testing.assert_allclose(rx.builtin_controls_array, [c.aileron, c.elevator, c.rudder, c.throttle])
        kept = rx.position_ned_m
        obs2 = s.step({"receiver": c})
        # an observation is a snapshot: later steps do not change it
        np.testing.assert_array_equal(rx.position_ned_m, kept)
        assert obs2["receiver"].t_s - rx.t_s == pytest.approx(s.loop.scenario.dt_s, rel=1e-9)


def test_user_controls_fly_the_aircraft_and_are_recorded(tmp_path: Path) -> None:
    out = tmp_path / "own.mcap"
    with jw.Session("refueling", out=out, duration_s=2.0) as s:
        obs = s.reset()
        while not s.done:
            b = obs["receiver"].builtin_controls
            obs = s.step({"receiver": jw.Controls(b.aileron, b.elevator, b.rudder, 0.0)})   # throttle idle
    run = load_run(out)
    state = run.topic("receiver", AircraftTopic.STATE)
    # the command written at step k is read back at step k + 1
    np.testing.assert_array_equal(state["throttle_cmd"][1:], 0.0)
    tanker = run.topic("tanker", AircraftTopic.STATE)
    assert tanker["throttle_cmd"][-1] > 0.05


def test_bad_controls_are_input_errors() -> None:
    for bad in [dict(aileron=1.5), dict(throttle=-0.1), dict(elevator=float("nan")), dict(rudder="x")]:
        args = dict(aileron=0.0, elevator=0.0, rudder=0.0, throttle=0.5) | bad
        with pytest.raises(InputError, match=f"controls.{next(iter(bad))}"):
            jw.Controls(**args)
    with jw.Session("refueling", duration_s=0.5) as s:
        with pytest.raises(InputError, match="call reset"):
            s.step()
        s.reset()
        with pytest.raises(InputError, match="no aircraft named 'tonker'"):
            s.step({"tonker": jw.Controls(0, 0, 0, 0.5)})
        with pytest.raises(InputError, match="must be Controls"):
            s.step({"tanker": (0, 0, 0, 0.5)})
        while not s.done:
            s.step()
        with pytest.raises(InputError, match="episode is over"):
            s.step()


def test_a_fault_ends_the_episode_and_keeps_the_record(tmp_path: Path) -> None:
    out = tmp_path / "dive.mcap"
    with jw.Session("refueling", out=out, duration_s=60.0) as s:
        obs = s.reset()
        while not s.done:
            b = obs["receiver"].builtin_controls
            obs = s.step({"receiver": jw.Controls(b.aileron, 1.0, b.rudder, 1.0)})   # full nose-down, full power
        assert not s.ok
        assert s.reason.startswith("diverged"), s.reason
        t_end = s.t_s
    run = load_run(out)
    assert run.complete and run.status == s.reason
    t_rec = run.topic("receiver", AircraftTopic.STATE)["t_s"]
    assert t_rec[-1] == t_end          # every step up to the fault, the faulty one included


def test_reset_with_the_same_seed_repeats_the_episode_bit_for_bit() -> None:
    def episode(s: jw.Session, seed: int) -> np.ndarray:
        s.reset(seed=seed)
        while not s.done:
            s.step()
        return s.loop.sim.telemetry.aircraft.copy()

    sc = jw.load_scenario("refueling")
    turbulent = dataclasses.replace(sc, atmosphere=dataclasses.replace(
        sc.atmosphere, turbulence=Turbulence.MILSPEC, turbulence_severity=3, turbulence_wind_20ft_mps=15.0))
    with jw.Session(turbulent, duration_s=3.0) as s:
        a = episode(s, 7)
        b = episode(s, 8)
        c = episode(s, 7)
    np.testing.assert_array_equal(a, c)
    assert not np.array_equal(a, b)


README = Path(__file__).resolve().parents[1] / "README.md"


def readme_example(name: str) -> str:
    """The code block after ``<!-- example: name -->`` in the README."""
    text = README.read_text()
    start = text.index(f"<!-- example: {name} -->")
    body = text[start:].split("```python\n", 1)[1]
    return body.split("```", 1)[0]


SPY = '''
"""Wraps the README's controller and keeps what it returned, for the test."""
from my_controller import make as _make

RETURNED = []


def make(ctx):
    fly = _make(ctx)

    def spy(obs):
        c = fly(obs)
        RETURNED.append((obs.t_s, c.aileron))
        return c
    return spy
'''


def test_readme_session_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code = readme_example("session").replace("duration_s=60", "duration_s=2")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README session example", "exec"), {})
    run = load_run(tmp_path / "run.mcap")
    assert run.complete and run.status == "completed"


def _scenario_with_controller(tmp_path: Path, ref: str) -> Path:
    from jsbsim_wake.tomlfile import bundled
    text = bundled("scenarios")["refueling"].read_text()
    text = text.replace('name = "receiver"', f'name = "receiver"\ncontroller = "{ref}"', 1)
    assert ref in text
    path = tmp_path / "my.toml"
    path.write_text(text)
    return path


def test_controller_named_by_the_scenario_flies_from_the_cli_and_the_api(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "my_controller.py").write_text(readme_example("controller"))
    (tmp_path / "spy_controller.py").write_text(textwrap.dedent(SPY))
    scenario = _scenario_with_controller(tmp_path, "my_controller:make")
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    r = _cli("run", str(scenario), "--duration", "3", "--out", "cli.mcap", cwd=elsewhere)
    assert r.returncode == 0, r.stderr
    assert "receiver" in r.stdout
    # in-process: the recorded aileron is what the controller returned at the step before
    assert load_run(elsewhere / "cli.mcap").status == "completed"
    out = tmp_path / "api.mcap"
    spied = _scenario_with_controller(tmp_path, "spy_controller:make")
    monkeypatch.syspath_prepend(str(tmp_path))
    summary = Runner(jw.load_scenario(str(spied)), RunOptions(duration_s=3.0, out_path=out)).run()
    assert summary.ok, summary.reason
    import spy_controller   # loaded by the step loop from beside the scenario file
    returned = np.array(spy_controller.RETURNED)
    assert len(returned) == 360
    state = load_run(out).topic("receiver", AircraftTopic.STATE)
    np.testing.assert_array_equal(state["aileron_cmd"][1:], returned[:-1, 1])


def test_bad_controller_references_are_one_line_exit_2(tmp_path: Path) -> None:
    for ref, message in [("nosuchmodule_xyz:make", "cannot import 'nosuchmodule_xyz'"),
                         ("json:nosuchfactory", "has no attribute 'nosuchfactory'"),
                         ("not a ref", "must be \"package.module:factory\"")]:
        scenario = _scenario_with_controller(tmp_path, ref)
        r = _cli("run", str(scenario), "--duration", "1", "--no-record", cwd=tmp_path)
        assert r.returncode == 2, (ref, r.stderr)
        assert message in r.stderr and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
