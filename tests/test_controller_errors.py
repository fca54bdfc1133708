"""Controllers fail early and clearly (issue 21, item 2); Session checks its inputs first (item 3).

Real JSBSim, real MCAP files, the command line as a subprocess.  A scenario
hands the receiver of ``refueling`` to a controller in a module beside it.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import jsbsim_wake as jw
from jsbsim_wake.sim.run import RunOptions, Runner
from jsbsim_wake.errors import InputError
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.scenario import bundled_scenarios

CONTROLLERS = '''
from jsbsim_wake import Controls


def raising_factory(ctx):
    raise RuntimeError("no gains for " + ctx.aircraft)


def not_a_controller(ctx):
    return 42


def returns_tuple(ctx):
    return lambda obs: (0.0, 0.0, 0.0, 0.5)


def returns_nan(ctx):
    return lambda obs: Controls(float("nan"), 0.0, 0.0, 0.5)


def returns_too_much_throttle(ctx):
    return lambda obs: Controls(0.0, 0.0, 0.0, 1.5)


def raises_after_one_second(ctx):
    def fly(obs):
        if obs.t_s > 1.0:
            return gain_schedule(obs)
        return None
    return fly


def gain_schedule(obs):
    return {}["mach"]


def builtin(ctx):
    return lambda obs: obs.builtin_controls
'''


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "jsbsim_wake", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def scenario(tmp_path: Path, factory: str) -> Path:
    """``refueling`` with the receiver flown by ``ctl.<factory>`` (a module beside the scenario file)."""
    (tmp_path / "ctl.py").write_text(textwrap.dedent(CONTROLLERS))
    text = bundled_scenarios()["refueling"].read_text()
    text = text.replace('name = "receiver"', f'name = "receiver"\ncontroller = "ctl:{factory}"', 1)
    path = tmp_path / f"{factory}.toml"
    path.write_text(text)
    return path


def names_everything(line: str, path: Path, factory: str) -> bool:
    return str(path) in line and "aircraft 'receiver'" in line and f"controller 'ctl:{factory}'" in line


@pytest.mark.parametrize("factory, message", [
    ("raising_factory", "the factory raised RuntimeError: no gains for receiver"),
    ("not_a_controller", "the factory returned int, not a controller"),
])
def test_a_factory_that_fails_is_bad_input_before_anything_flies(tmp_path: Path, factory: str,
                                                                 message: str) -> None:
    path = scenario(tmp_path, factory)
    work = tmp_path / "work"
    work.mkdir()
    # a chosen recording, then the default runs/... (on a cold kernel cache too: tests/test_startup.py)
    for out in (["--out", "run.mcap"], []):
        r = cli("run", str(path), "--duration", "2", *out, cwd=work)
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0] and names_everything(lines[0], path, factory), r.stderr
        assert r.stdout == ""                           # no summary: nothing flew
        assert list(work.iterdir()) == []               # no recording, not even an empty runs/ folder


def test_a_failing_factory_is_an_input_error_from_the_api_and_records_nothing(tmp_path: Path) -> None:
    path = scenario(tmp_path, "raising_factory")
    out = tmp_path / "api.mcap"
    with pytest.raises(InputError, match="the factory raised RuntimeError"):
        Runner(jw.load_scenario(str(path)), RunOptions(duration_s=1.0, out_path=out)).run()
    with jw.Session(str(path), out=out, duration_s=1.0) as s:
        with pytest.raises(InputError, match="aircraft 'receiver', controller 'ctl:raising_factory'"):
            s.reset()
        assert s.done and not s.ok
    assert not out.exists()


@pytest.mark.parametrize("factory, message", [
    ("returns_tuple", "returned tuple, expected jsbsim_wake.Controls"),
    ("returns_nan", "controls.aileron: must be in [-1, 1], got nan"),
    ("returns_too_much_throttle", "controls.throttle: must be in [0, 1], got 1.5"),
])
def test_a_controller_returning_bad_controls_is_named_and_the_record_kept(tmp_path: Path, factory: str,
                                                                         message: str) -> None:
    path = scenario(tmp_path, factory)
    r = cli("run", str(path), "--duration", "2", "--out", "run.mcap", "--quiet", cwd=tmp_path)
    assert r.returncode == 3, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and names_everything(lines[0], path, factory), r.stderr
    assert "Traceback" not in r.stderr and "AttributeError" not in r.stderr
    run = load_run(tmp_path / "run.mcap")
    assert run.complete and message in run.status
    # refused at the first step, whose controls were never decided: the file is finished with no rows
    assert run.rows == 0 and run.user_code["receiver"]["controller_steps"] == 0


def test_a_controller_that_raises_mid_run_stops_cleanly_and_shows_its_traceback_with_verbose(
        tmp_path: Path) -> None:
    path = scenario(tmp_path, "raises_after_one_second")
    r = cli("run", str(path), "--duration", "3", "--out", "quiet.mcap", "--quiet", cwd=tmp_path)
    assert r.returncode == 3
    line, = r.stderr.strip().splitlines()
    assert names_everything(line, path, "raises_after_one_second")
    assert "raised KeyError: 'mach'" in line and "(--verbose shows the traceback)" in line
    run = load_run(tmp_path / "quiet.mcap")
    assert run.complete and "raised KeyError" in run.status
    t = run.topic("receiver", AircraftTopic.STATE)["t_s"]
    assert t[-1] == pytest.approx(1.0, abs=1.5 / 120)   # every step up to the faulty one is kept

    r = cli("run", str(path), "--duration", "3", "--out", "verbose.mcap", "--quiet", "--verbose", cwd=tmp_path)
    assert r.returncode == 3
    assert "Traceback (most recent call last)" in r.stderr
    assert "in gain_schedule" in r.stderr and "ctl.py" in r.stderr and "KeyError: 'mach'" in r.stderr
    assert load_run(tmp_path / "verbose.mcap").complete


def test_the_summary_and_inspect_say_which_aircraft_user_code_flew(tmp_path: Path) -> None:
    path = scenario(tmp_path, "builtin")
    r = cli("run", str(path), "--duration", "2", "--out", "run.mcap", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "flown by user   receiver: 240 steps by controller ctl:builtin (of 240)" in r.stdout
    flown = next(line for line in r.stdout.splitlines() if line.startswith("flown by user"))
    assert "tanker" not in flown
    shown = cli("inspect", "run.mcap", cwd=tmp_path)
    assert "flown by user code: receiver: 240 steps by controller ctl:builtin (of 240)" in shown.stdout
    doc = json.loads(cli("inspect", "run.mcap", "--json", cwd=tmp_path).stdout)
    assert doc["user_code"] == {"receiver": {"controller": "ctl:builtin", "controller_steps": 240,
                                             "caller_steps": 0}}
    # a Session's own controls are user code too; a run flown by the built-in autopilots names none
    out = tmp_path / "session.mcap"
    with jw.Session("refueling", out=out, duration_s=1.0) as s:
        obs = s.reset()
        for _ in range(60):
            obs = s.step({"tanker": obs["tanker"].builtin_controls})
        while not s.done:
            obs = s.step()
    assert s.summary.user_code == {"tanker": {"controller": None, "controller_steps": 0, "caller_steps": 60}}
    assert load_run(out).user_code == s.summary.user_code
    plain = cli("run", "refueling", "--duration", "0.5", "--no-record", cwd=tmp_path)
    assert plain.returncode == 0 and "flown by user" not in plain.stdout


def test_a_run_with_no_steps_says_so_instead_of_inf_and_nan(tmp_path: Path) -> None:
    text = bundled_scenarios()["formation"].read_text().replace("airspeed_mps = 19.8171", "airspeed_mps = 2.0")
    (tmp_path / "slow.toml").write_text(text)
    r = cli("run", "slow.toml", "--no-record", cwd=tmp_path)
    assert r.returncode == 3 and "0 steps" in r.stdout
    assert "min separation  n/a (no steps)" in r.stdout and "peak |W_eff|    n/a (no steps)" in r.stdout
    assert "inf" not in r.stdout and "nan" not in r.stdout


def test_session_checks_its_output_at_construction(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^out /proc/x\.mcap: cannot write in /proc"):
        jw.Session("refueling", out="/proc/x.mcap", duration_s=1.0)
    with pytest.raises(InputError, match=r"is a directory"):
        jw.Session("refueling", out=tmp_path, duration_s=1.0)


def test_library_errors_name_the_api_arguments_and_the_cli_its_flags(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^duration_s: must be > 0, got -5$"):
        jw.Session("refueling", duration_s=-5)
    with pytest.raises(InputError, match=r"^speed: must be > 0, got -1"):
        jw.Session("refueling", speed=-1)
    with pytest.raises(InputError, match=r"^duration_s: must be > 0"):
        Runner(jw.load_scenario("refueling"), RunOptions(duration_s=0.0))
    r = cli("run", "refueling", "--duration", "-5", "--no-record", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == "jsbsim-wake run: --duration: must be > 0, got -5.0"
    r = cli("run", "refueling", "--speed", "-1", "--no-record", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.strip() == "jsbsim-wake run: --speed: must be > 0, got -1.0"


def test_session_exposes_each_aircrafts_trim_point() -> None:
    with jw.Session("refueling", duration_s=0.5) as s:
        with pytest.raises(InputError, match="call reset"):
            s.trim
        obs = s.reset()
        trim = s.trim
        assert set(trim) == {"tanker", "receiver"}
        assert all(isinstance(t, jw.TrimPoint) for t in trim.values())
        rx = trim["receiver"]
        # trimmed straight and level at the scenario's 290 KTAS and 25,000 ft: the first observation agrees
        assert rx.airspeed_mps == pytest.approx(obs["receiver"].airspeed_mps, rel=1e-3)
        assert rx.airspeed_mps == pytest.approx(290 * 0.514444, rel=0.01)
        assert rx.alt_m == pytest.approx(25000 * 0.3048, abs=30.0)
        assert 0.0 < rx.throttle <= 1.0 and np.isfinite(rx.alpha_rad) and abs(rx.alpha_rad) < 0.3
        assert trim["tanker"].throttle != rx.throttle        # two models, two trims
