"""Gymnasium and PettingZoo environments: API checks, the observation and reward, seeds, residuals, faults.

Real JSBSim and real MCAP files; short episodes.
"""

from __future__ import annotations

import dataclasses
import math
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import gymnasium  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

import jsbsim_wake as jw  # noqa: E402
from jsbsim_wake.errors import InputError  # noqa: E402
from jsbsim_wake.rl import (CTL, ENV_ID, MODULE_ENV_ID, N_OBS, OBS, StationKeepingEnv,  # noqa: E402
                            StationKeepingParallelEnv)
from jsbsim_wake.record.topics import AircraftTopic  # noqa: E402
from jsbsim_wake.scenario import Turbulence  # noqa: E402
from jsbsim_wake.sim.loop import StepLoop  # noqa: E402
from jsbsim_wake.sim.run import RunOptions  # noqa: E402
from jsbsim_wake.telemetry import AC  # noqa: E402

README = Path(__file__).resolve().parents[1] / "README.md"
DATA_TOPICS = ("/state", "/wake", "/autopilot")


def _data_messages(path: Path) -> dict[str, list[bytes]]:
    """Every data topic's messages without their wall-clock header stamp (the first 12 bytes)."""
    out: dict[str, list[bytes]] = {}
    with path.open("rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            if channel.topic.startswith("/aircraft/") and channel.topic.endswith(DATA_TOPICS):
                out.setdefault(channel.topic, []).append(bytes(message.data)[12:])
    return out


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


# ---------------------------------------------------------------- API checks
def test_gymnasium_env_checker_passes() -> None:
    env = StationKeepingEnv("refueling", duration_s=1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    env.close()
    # the only advice: the Box is unbounded (the quantities have no hard limit short of a fault)
    other = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert other == []
    assert env.observation_space.shape == (N_OBS,) and env.observation_space.dtype == np.float32
    np.testing.assert_array_equal(env.action_space.low, [-1, -1, -1, 0])
    np.testing.assert_array_equal(env.action_space.high, [1, 1, 1, 1])


def test_pettingzoo_parallel_api_test_passes() -> None:
    env = StationKeepingParallelEnv("echelon", duration_s=1.0)
    assert env.possible_agents == ["wing1", "wing2"]
    parallel_api_test(env, num_cycles=100)
    env.close()


# ----------------------------------------------------------- observation
def test_observation_columns_are_the_named_quantities_in_si() -> None:
    env = StationKeepingEnv("refueling", duration_s=2.0, residual=True)
    obs, info = env.reset(seed=1)
    loop = env.flight.loop
    # trimmed on station at the start: no error, no relative motion, heading and airspeed of trim
    np.testing.assert_allclose(obs[OBS.ERR_X_M:OBS.ERR_Z_M + 1], 0.0, atol=0.05)
    np.testing.assert_allclose(obs[OBS.REL_VX_MPS:OBS.REL_VZ_MPS + 1], 0.0, atol=0.05)
    assert abs(obs[OBS.DPSI_RAD]) < 1e-3 and abs(obs[OBS.AIRSPEED_ERR_MPS]) < 0.1
    assert obs[OBS.WAKE_WIND_BZ_MPS] < -0.1          # upwash outboard of the tanker's left tip vortex
    assert info["reason"] == "running" and info["t_s"] < 0.1
    np.testing.assert_array_equal(info["builtin_controls"], loop.builtin_controls[1])
    for k in range(20):
        # every column against the step loop's Observation of the same step (an independent path)
        o, leader = loop.observe(1), loop.observe(0)
        expected = np.zeros(N_OBS)
        expected[OBS.ERR_X_M:OBS.ERR_Z_M + 1] = o.rel_error_m
        expected[OBS.REL_VX_MPS:OBS.REL_VZ_MPS + 1] = o.rel_velocity_mps
        expected[OBS.PHI_RAD], expected[OBS.THETA_RAD] = o.euler_rad[:2]
        expected[OBS.DPSI_RAD] = _wrap(o.euler_rad[2] - leader.euler_rad[2])
        expected[OBS.P_RAD_S:OBS.R_RAD_S + 1] = o.rates_b_rad_s
        expected[OBS.AIRSPEED_ERR_MPS] = o.airspeed_mps - loop.trims["receiver"].airspeed_mps
        expected[OBS.WAKE_WIND_BX_MPS:OBS.WAKE_WIND_BZ_MPS + 1] = o.wake_wind_b_mps
        expected[OBS.WAKE_P_RAD_S:OBS.WAKE_R_RAD_S + 1] = o.wake_rates_rad_s
        np.testing.assert_array_equal(obs, expected.astype(np.float32), err_msg=f"step {k}")
        obs, *_ = env.step(np.array([0.05, 0.0, 0.0, 0.0], dtype=np.float32))
        assert env.flight.loop.steps == 4 * (k + 1)      # 30 Hz: each action held over 4 steps of 1/120 s
    env.close()


def test_reward_is_the_weighted_position_error_and_control_effort() -> None:
    env = StationKeepingEnv("refueling", duration_s=1.0, position_weight_per_m=0.3, control_weight=0.0)
    env.reset(seed=0)
    for _ in range(5):
        obs, reward, *_ = env.step(np.array([0.02, -0.01, 0.0, 0.4], dtype=np.float32))
        assert reward == pytest.approx(-0.3 * np.linalg.norm(obs[OBS.ERR_X_M:OBS.ERR_Z_M + 1]), rel=1e-6)
    env.close()
    env = StationKeepingEnv("refueling", duration_s=1.0, position_weight_per_m=0.0, control_weight=2.0)
    env.reset(seed=0)
    t = env.flight.loop.trims["receiver"]
    a = np.array([0.25, -0.5, 0.125, 0.75], dtype=np.float32)
    _, reward, _, _, info = env.step(a)
    trim = np.array([t.aileron, t.elevator, t.rudder, t.throttle])
    assert reward == pytest.approx(-2.0 * np.sum((a.astype(float) - trim) ** 2), rel=1e-12)
    np.testing.assert_array_equal(info["controls"], a)
    # an action outside the space is clipped (throttle 1.7 -> 1)
    _, _, _, _, info = env.step(np.array([0.0, 0.0, 0.0, 1.7], dtype=np.float32))
    assert info["controls"][CTL.THROTTLE] == 1.0
    env.close()


def test_a_state_that_is_not_finite_repeats_the_last_observation() -> None:
    from jsbsim_wake.rl.kernels import finish_step
    last = np.zeros((2, N_OBS))
    obs = np.zeros((2, N_OBS))
    obs[:, OBS.ERR_X_M:OBS.ERR_Z_M + 1] = [[3.0, 4.0, 0.0], [0.0, 0.0, 2.0]]
    effort = np.array([0.8, 0.0])                   # summed over 4 simulation steps
    rewards = np.zeros(2)
    assert not finish_step(obs, last, effort, 4, 0.5, 2.0, rewards)
    np.testing.assert_array_equal(rewards, [-(0.5 * 5.0 + 2.0 * 0.2), -(0.5 * 2.0)])
    np.testing.assert_array_equal(last, obs)
    bad = obs.copy()
    bad[1, OBS.THETA_RAD] = np.nan
    bad[0, OBS.ERR_X_M] = 6.0
    assert finish_step(bad, last, np.zeros(2), 1, 0.5, 2.0, rewards)
    assert bad[1, OBS.THETA_RAD] == 0.0 and last[0, OBS.ERR_X_M] == 6.0
    np.testing.assert_array_equal(rewards, [-0.5 * np.hypot(6.0, 4.0), -1.0])


# ------------------------------------------------------------------ seeds
def test_reset_with_a_seed_repeats_the_episode_bit_for_bit() -> None:
    sc = jw.load_scenario("refueling")
    turbulent = dataclasses.replace(sc, atmosphere=dataclasses.replace(
        sc.atmosphere, turbulence=Turbulence.MILSPEC, turbulence_severity=3, turbulence_wind_20ft_mps=15.0))
    env = StationKeepingEnv(turbulent, residual=True, duration_s=2.0)

    def episode(seed: int) -> tuple[np.ndarray, np.ndarray, int]:
        rng = np.random.default_rng(123)            # the same residual actions in every episode
        obs, _ = env.reset(seed=seed)
        turbulence_seed = env.flight.loop.scenario.atmosphere.seed
        trace, rewards, done = [obs], [], False
        while not done:
            obs, r, terminated, truncated, _ = env.step(rng.uniform(-0.05, 0.05, 4).astype(np.float32))
            trace.append(obs)
            rewards.append(r)
            done = terminated or truncated
        assert truncated and env.flight.loop.reason == "completed"
        return np.array(trace), np.array(rewards), turbulence_seed

    a, ra, sa = episode(5)
    b, rb, sb = episode(6)
    c, rc, sc_ = episode(5)
    env.close()
    assert len(a) == 61                              # 2 s at 30 Hz, and the first observation
    np.testing.assert_array_equal(a, c)
    np.testing.assert_array_equal(ra, rc)
    assert sa == sc_ != sb                           # the turbulence seed derives from the reset seed
    assert not np.array_equal(a, b)
    pool = env.flight.session.fdm_pool
    assert (pool.loaded, pool.reused) == (2, 4)      # episodes 2 and 3 flew episode 1's two FDMs


def test_a_reset_mid_episode_gives_its_fdms_to_the_next_bit_for_bit() -> None:
    """An episode cut short by reset() hands its FDMs on; the next equals one on fresh FDMs."""

    def fly(session: jw.Session, seed: int, steps: int | None = None) -> np.ndarray:
        obs = session.reset(seed=seed)
        trace = [np.concatenate([o.position_ned_m, o.euler_rad, [o.thrust_n]]) for o in obs.values()]
        while not session.done and (steps is None or steps > 0):
            obs = session.step()
            trace += [np.concatenate([o.position_ned_m, o.euler_rad, [o.thrust_n]]) for o in obs.values()]
            steps = None if steps is None else steps - 1
        return np.array(trace)

    fresh = jw.Session("formation", duration_s=1.0)
    reference = fly(fresh, 3)
    fresh.close()
    s = jw.Session("formation", duration_s=1.0)
    fly(s, 7, steps=50)                              # cut short at 0.42 s
    again = fly(s, 3)
    s.close()
    assert s.fdm_pool.reused == 2 and s.fdm_pool.loaded == 2
    np.testing.assert_array_equal(again, reference)


# -------------------------------------------------------------- residuals
def test_a_zero_residual_flies_exactly_the_builtin_run(tmp_path: Path) -> None:
    env_out, run_out = tmp_path / "env.mcap", tmp_path / "run.mcap"
    env = StationKeepingEnv("refueling", residual=True, duration_s=3.0, out=env_out)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        done = terminated or truncated
        steps += 1
    env.close()
    assert steps == 90 and truncated and info["reason"] == "completed"
    with jw.Session("refueling", out=run_out, duration_s=3.0) as s:
        s.reset()
        while not s.done:
            s.step()
    a, b = _data_messages(env_out), _data_messages(run_out)
    assert len(a) == 5 and set(a) == set(b)
    for topic in a:
        assert len(a[topic]) == 360 and a[topic] == b[topic], topic


def test_agents_left_out_fly_builtin() -> None:
    env = StationKeepingParallelEnv("echelon", duration_s=1.0)
    env.reset(seed=0)
    while env.agents:
        env.step({})
    flown = env.flight.loop.sim.telemetry.aircraft.copy()
    env.close()
    loop = StepLoop(jw.load_scenario("echelon"), RunOptions(duration_s=1.0))
    loop.run()
    assert loop.reason == "completed"
    np.testing.assert_array_equal(flown, loop.sim.telemetry.aircraft)


def test_parallel_agents_act_on_their_own_trailer() -> None:
    # at 120 Hz an action is one simulation step: its built-in controls are those the reset reported
    env = StationKeepingParallelEnv("echelon", duration_s=1.0, residual=True, agent_hz=120)
    obs, infos = env.reset(seed=2)
    assert set(obs) == {"wing1", "wing2"} and obs["wing1"].shape == (N_OBS,)
    b1, b2 = infos["wing1"]["builtin_controls"], infos["wing2"]["builtin_controls"]
    push = np.array([0.0, 0.0, 0.0, 0.3], dtype=np.float32)      # more throttle for wing2 only
    _, rewards, _, _, infos = env.step({"wing1": np.zeros(4, dtype=np.float32), "wing2": push})
    np.testing.assert_array_equal(infos["wing1"]["controls"], b1)
    np.testing.assert_array_equal(infos["wing2"]["controls"], np.clip(b2 + push.astype(float), -1, 1))
    # the command written is read back from JSBSim at the next step
    rows = env.flight.loop.sim.telemetry.aircraft
    assert rows[2, AC.THROTTLE_CMD] == infos["wing2"]["controls"][CTL.THROTTLE]
    assert rows[1, AC.THROTTLE_CMD] == b1[CTL.THROTTLE]
    with pytest.raises(InputError, match="'lead' is not a live agent"):
        env.step({"lead": push})
    env.close()


# ------------------------------------------------------------------ faults
def test_a_fault_terminates_with_the_penalty(tmp_path: Path) -> None:
    out = tmp_path / "dive.mcap"
    env = StationKeepingEnv("refueling", duration_s=30.0, out=out)
    env.reset(seed=0)
    dive = np.zeros(4, dtype=np.float32)
    dive[CTL.ELEVATOR], dive[CTL.THROTTLE] = 1.0, 1.0            # full nose-down, full power
    terminated = truncated = False
    n = 0
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(dive)
        n += 1
    assert terminated and not truncated and not info["ok"]
    assert info["reason"].startswith("diverged"), info["reason"]
    remaining = 900 - n
    assert reward < -0.1 * 400.0 * remaining                    # the separation-limit rule
    with pytest.raises(InputError, match="episode is over"):
        env.step(dive)
    # the next episode records to its own file, ended by close()
    env.reset(seed=1)
    for _ in range(3):
        env.step(np.array([0.0, 0.0, 0.0, 0.5], dtype=np.float32))
    env.close()
    run = jw.load_run(out)
    assert run.complete and run.status == info["reason"]
    second = jw.load_run(tmp_path / "dive-1.mcap")
    assert second.complete and second.status == "stopped by the caller"
    assert len(second.topic("receiver", AircraftTopic.STATE)["t_s"]) == 12


# ------------------------------------------------------------- bad input
def test_bad_arguments_are_input_errors() -> None:
    with pytest.raises(InputError, match="agent_hz: must divide the step rate 120 Hz"):
        StationKeepingEnv("refueling", agent_hz=7)
    with pytest.raises(InputError, match="'tanker' is the leader"):
        StationKeepingEnv("refueling", aircraft="tanker")
    with pytest.raises(InputError, match="'nobody' is not an aircraft"):
        StationKeepingEnv("refueling", aircraft="nobody")
    with pytest.raises(InputError, match="control_weight"):
        StationKeepingEnv("refueling", control_weight=-1.0)
    env = StationKeepingEnv("refueling", duration_s=0.5, agent_hz=120)
    env.reset(seed=0)
    with pytest.raises(InputError, match="must be finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.5]))
    with pytest.raises(InputError, match=r"shape \(4,\)"):
        env.step(np.zeros(3))
    env.step(np.array([0.0, 0.0, 0.0, 0.5]))
    assert env.flight.loop.steps == 1                           # 120 Hz: one simulation step per action
    env.close()


# ---------------------------------------------------------- registration
def test_gymnasium_make_with_no_import_of_ours(tmp_path: Path) -> None:
    code = f"""
import sys, gymnasium
assert not [m for m in sys.modules if m.startswith("jsbsim_wake")]
env = gymnasium.make({MODULE_ENV_ID!r}, scenario="refueling", duration_s=0.25)
obs, info = env.reset(seed=3)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
print(type(env.unwrapped).__name__, env.spec.id, obs.shape, obs.dtype, info["reason"])
env.close()
"""
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["StationKeepingEnv", ENV_ID, "(19,)", "float32", "running"]


def test_gymnasium_make_after_import_and_the_entry_point() -> None:
    env = gymnasium.make(ENV_ID, scenario="refueling", duration_s=0.25, aircraft="receiver")
    assert isinstance(env.unwrapped, StationKeepingEnv) and env.unwrapped.aircraft == "receiver"
    env.close()
    from importlib.metadata import entry_points
    ours = [e for e in entry_points(group="gymnasium.envs") if e.name == "jsbsim_wake"]
    if not ours:
        pytest.skip("the installed jsbsim-wake metadata predates the gymnasium.envs entry point (reinstall)")
    # what Gymnasium 0.26-0.29 did with it: call it in the entry point's namespace
    from gymnasium.envs.registration import namespace, registry
    with namespace(ours[0].name):
        ours[0].load()()
    assert ENV_ID in registry and registry[ENV_ID].entry_point == "jsbsim_wake.rl.gym_env:StationKeepingEnv"


# ------------------------------------------------------------------ README
def _readme_examples() -> list[str]:
    text = README.read_text()
    section = text[text.index("## Reinforcement learning"):]
    section = section[:section.index("\n## ", 1)]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


@pytest.mark.parametrize("which", [0, 1])
def test_readme_examples_run(which: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    examples = _readme_examples()
    assert len(examples) == 2
    monkeypatch.chdir(tmp_path)
    exec(compile(examples[which], f"README example {which}", "exec"), {"__name__": "__readme__"})
    printed = capsys.readouterr().out
    assert "return" in printed
    if which == 1:
        assert "completed" in printed and (tmp_path / "residual.mcap").is_file()
