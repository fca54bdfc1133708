"""Gymnasium and PettingZoo environments: API checks, the observation and reward, seeds, residuals, faults.

Real JSBSim and real MCAP files; short episodes.  The conventions of the RL libraries (rendering,
vector environments, SB3, PettingZoo's AEC form) are in test_rl_conventions.py, the tasks and
terminations in test_rl_tasks.py.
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
from jsbsim_wake.rl import (CTL, ENV_ID, MODULE_ENV_ID, N_OBS, OBS, OBS_BOUND, OBS_SCALE,  # noqa: E402
                            REFUELING_ENV_ID, StationKeepingEnv, StationKeepingParallelEnv)
from jsbsim_wake.rl.kernels import scale_observations  # noqa: E402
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
    for task in ("station-keeping", "refueling-contact"):
        env = StationKeepingEnv(task, duration_s=1.0, render_mode="rgb_array")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env)
        env.close()
        # the only advice: made without gymnasium.make, no spec to try other render modes with
        other = [str(w.message) for w in caught if "spec" not in str(w.message)]
        assert other == [], task
        assert env.observation_space.shape == (N_OBS,) and env.observation_space.dtype == np.float32
        np.testing.assert_array_equal(env.observation_space.low, -OBS_BOUND)
        np.testing.assert_array_equal(env.observation_space.high, OBS_BOUND)
        np.testing.assert_array_equal(env.action_space.low, [-1, -1, -1, -1])
        np.testing.assert_array_equal(env.action_space.high, [1, 1, 1, 1])


def test_pettingzoo_parallel_api_test_passes() -> None:
    env = StationKeepingParallelEnv(duration_s=1.0)
    assert env.possible_agents == ["wing1", "wing2"]
    parallel_api_test(env, num_cycles=100)
    env.close()


# ----------------------------------------------------------- observation
def test_observation_columns_are_the_named_quantities_scaled() -> None:
    # the bundled refuelling scenario as written: the receiver trimmed on its observation station
    env = StationKeepingEnv(scenario="refueling", duration_s=2.0, residual=True, agent_hz=30)
    obs, info = env.reset(seed=1)
    session = env.session
    loop = session.loop
    si = info["observation_si"]
    np.testing.assert_array_equal(obs, np.clip(si / OBS_SCALE, -OBS_BOUND, OBS_BOUND).astype(np.float32))
    # trimmed on station at the start: no error, no relative motion, heading, airspeed, alpha of trim
    np.testing.assert_allclose(si[OBS.ERR_X_M:OBS.ERR_Z_M + 1], 0.0, atol=0.05)
    np.testing.assert_allclose(si[OBS.ERR_VX_MPS:OBS.ERR_VZ_MPS + 1], 0.0, atol=0.05)
    assert abs(si[OBS.DPSI_RAD]) < 1e-3 and abs(si[OBS.AIRSPEED_ERR_MPS]) < 0.1
    assert abs(si[OBS.THETA_ERR_RAD]) < 1e-3 and abs(si[OBS.ALPHA_ERR_RAD]) < 2e-3
    assert si[OBS.WAKE_WIND_BZ_MPS] < -0.1          # upwash outboard of the tanker's left tip vortex
    np.testing.assert_array_equal(si[OBS.ERR_INT_X_M_S:OBS.ERR_INT_Z_M_S + 1], 0.0)
    np.testing.assert_array_equal(si[OBS.LAST_AILERON:OBS.LAST_THROTTLE + 1], 0.0)
    assert info["reason"] == "running" and info["t_s"] < 0.1 and info["termination"] is None
    np.testing.assert_array_equal(info["builtin_controls"], session.builtin_controls[1])
    trim = session.trim["receiver"]
    trim_u = np.array([trim.aileron, trim.elevator, trim.rudder, trim.throttle])
    integral = np.zeros(3)
    decay = math.exp(-(4 / 120) / 10.0)
    action = np.array([0.5, 0.0, 0.0, -0.25], dtype=np.float32)
    for k in range(20):
        # every column against the step loop's Observation of the same step (an independent path)
        o, leader = loop.observe(1), loop.observe(0)
        expected = np.zeros(N_OBS)
        expected[OBS.ERR_X_M:OBS.ERR_Z_M + 1] = o.rel_error_m
        expected[OBS.ERR_VX_MPS:OBS.ERR_VZ_MPS + 1] = o.rel_velocity_mps      # a held station: its rate is 0
        expected[OBS.PHI_RAD] = o.euler_rad[0]
        expected[OBS.THETA_ERR_RAD] = o.euler_rad[1] - trim.theta_rad
        expected[OBS.DPSI_RAD] = _wrap(o.euler_rad[2] - leader.euler_rad[2])
        expected[OBS.P_RAD_S:OBS.R_RAD_S + 1] = o.rates_b_rad_s
        expected[OBS.AIRSPEED_ERR_MPS] = o.airspeed_mps - trim.airspeed_mps
        expected[OBS.ALPHA_ERR_RAD] = o.alpha_rad - trim.alpha_rad
        expected[OBS.BETA_RAD] = o.beta_rad
        expected[OBS.WAKE_WIND_BX_MPS:OBS.WAKE_WIND_BZ_MPS + 1] = o.wake_wind_b_mps
        expected[OBS.WAKE_P_RAD_S:OBS.WAKE_R_RAD_S + 1] = o.wake_rates_rad_s
        if k:
            integral = integral * decay + o.rel_error_m * (4 / 120)
            expected[OBS.LAST_AILERON:OBS.LAST_THROTTLE + 1] = action
            # the controls of the last simulation step, read back from JSBSim at this one
            expected[OBS.CTL_AILERON:OBS.CTL_THROTTLE + 1] = o.row[AC.AILERON_CMD:AC.THROTTLE_CMD + 1] - trim_u
        else:
            expected[OBS.CTL_AILERON:OBS.CTL_THROTTLE + 1] = o.builtin_controls_array - trim_u
        expected[OBS.ERR_INT_X_M_S:OBS.ERR_INT_Z_M_S + 1] = integral
        np.testing.assert_allclose(si, expected, rtol=1e-12, atol=1e-12, err_msg=f"step {k}")
        obs, _, _, _, info = env.step(action)
        si = info["observation_si"]
        np.testing.assert_array_equal(obs, np.clip(si / OBS_SCALE, -OBS_BOUND, OBS_BOUND).astype(np.float32))
        assert session.steps == 4 * (k + 1)             # 30 Hz: each action held over 4 steps of 1/120 s
    env.close()


def test_reward_is_the_bounded_weighted_sum_of_its_terms() -> None:
    weights = {"position": 0.6, "velocity": 0.2, "action": 0.1, "smooth": 0.1, "position_scale_m": 0.5,
               "velocity_scale_mps": 0.25}
    env = StationKeepingEnv(duration_s=2.0, reward=weights)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    previous = np.zeros(4)
    for _ in range(30):
        a = rng.uniform(-1.4, 1.4, 4).astype(np.float32)     # partly outside the space: clipped
        _, reward, terminated, truncated, info = env.step(a)
        si = info["observation_si"]
        flown = np.clip(a.astype(float), -1, 1)
        e = np.linalg.norm(si[OBS.ERR_X_M:OBS.ERR_Z_M + 1])
        v = np.linalg.norm(si[OBS.ERR_VX_MPS:OBS.ERR_VZ_MPS + 1])
        terms = info["reward_terms"]
        assert terms["position"] == pytest.approx(-0.6 * math.tanh(e / 0.5), rel=1e-12)
        assert terms["velocity"] == pytest.approx(-0.2 * math.tanh(v / 0.25), rel=1e-12)
        assert terms["action"] == pytest.approx(-0.1 * np.mean(flown ** 2), rel=1e-12)
        assert terms["smooth"] == pytest.approx(-0.1 * np.mean(((flown - previous) / 2) ** 2), rel=1e-12)
        assert reward == pytest.approx(sum(terms.values()), rel=1e-12)
        np.testing.assert_array_equal(si[OBS.LAST_AILERON:OBS.LAST_THROTTLE + 1], flown)
        previous = flown
        if terminated or truncated:
            break
        assert terms["fault"] == 0.0 and -1.0 <= reward <= 0.0
    env.close()


def test_actions_map_to_the_authority_around_trim_or_the_autopilot() -> None:
    env = StationKeepingEnv(duration_s=1.0, agent_hz=120, authority=(0.2, 0.1, 0.05, 0.4))
    env.reset(seed=0)
    t = env.session.trim["wing"]
    trim = np.array([t.aileron, t.elevator, t.rudder, t.throttle])
    _, _, _, _, info = env.step(np.array([1.0, -0.5, 0.25, 1.0], dtype=np.float32))
    np.testing.assert_allclose(info["controls"], np.clip(trim + [0.2, -0.05, 0.0125, 0.4], [-1, -1, -1, 0], 1),
                               rtol=0, atol=1e-15)
    env.close()
    env = StationKeepingEnv(duration_s=1.0, agent_hz=120, residual=True)     # the task's 0.1 each
    _, info = env.reset(seed=0)
    builtin = info["builtin_controls"]
    _, _, _, _, info = env.step(np.array([1.0, -1.0, 0.5, -2.0], dtype=np.float32))
    np.testing.assert_allclose(info["controls"], np.clip(builtin + [0.1, -0.1, 0.05, -0.1], [-1, -1, -1, 0], 1),
                               rtol=0, atol=1e-15)
    env.close()


def test_a_state_that_is_not_finite_repeats_the_last_observation() -> None:
    si = np.ones((2, N_OBS))
    last = np.zeros((2, N_OBS))
    out = np.zeros((2, N_OBS), dtype=np.float32)
    si[1, OBS.THETA_ERR_RAD] = np.nan
    si[0, OBS.ERR_X_M] = 50.0                          # beyond the bound: clipped
    assert scale_observations(si, last, OBS_SCALE, OBS_BOUND, out)
    assert si[1, OBS.THETA_ERR_RAD] == 0.0 and out[1, OBS.THETA_ERR_RAD] == 0.0
    assert out[0, OBS.ERR_X_M] == OBS_BOUND and last[0, OBS.ERR_X_M] == 50.0
    np.testing.assert_allclose(out[0, 1:], np.minimum(1.0 / OBS_SCALE[1:], OBS_BOUND).astype(np.float32))
    assert not scale_observations(np.ones((2, N_OBS)), last, OBS_SCALE, OBS_BOUND, out)


# ------------------------------------------------------------------ seeds
def test_reset_with_a_seed_repeats_the_episode_bit_for_bit() -> None:
    sc = jw.load_scenario("refueling")
    turbulent = dataclasses.replace(sc, atmosphere=dataclasses.replace(
        sc.atmosphere, turbulence=Turbulence.MILSPEC, turbulence_severity=3, turbulence_wind_20ft_mps=15.0))
    env = StationKeepingEnv(scenario=turbulent, residual=True, duration_s=2.0, agent_hz=30)

    def episode(seed: int) -> tuple[np.ndarray, np.ndarray, int]:
        rng = np.random.default_rng(123)            # the same residual actions in every episode
        obs, _ = env.reset(seed=seed)
        turbulence_seed = env.session.loop.scenario.atmosphere.seed
        trace, rewards, done = [obs], [], False
        while not done:
            obs, r, terminated, truncated, _ = env.step(rng.uniform(-0.05, 0.05, 4).astype(np.float32))
            trace.append(obs)
            rewards.append(r)
            done = terminated or truncated
        assert truncated and env.session.reason == "completed"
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
    pool = env.session.fdm_pool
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
    env = StationKeepingEnv(scenario="refueling", residual=True, duration_s=3.0, out=env_out, agent_hz=30)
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
    env = StationKeepingParallelEnv(scenario="echelon", duration_s=1.0)
    env.reset(seed=0)
    while env.agents:
        env.step({})
    flown = env.flight.session.telemetry.copy()
    env.close()
    loop = StepLoop(jw.load_scenario("echelon"), RunOptions(duration_s=1.0))
    loop.run()
    assert loop.reason == "completed"
    np.testing.assert_array_equal(flown, loop.sim.telemetry.aircraft)


def test_parallel_agents_act_on_their_own_trailer() -> None:
    # at 120 Hz an action is one simulation step: its built-in controls are those the reset reported
    env = StationKeepingParallelEnv(scenario="echelon", duration_s=1.0, residual=True, agent_hz=120,
                                    authority=0.5)
    obs, infos = env.reset(seed=2)
    assert set(obs) == {"wing1", "wing2"} and obs["wing1"].shape == (N_OBS,)
    b1, b2 = infos["wing1"]["builtin_controls"], infos["wing2"]["builtin_controls"]
    push = np.array([0.0, 0.0, 0.0, 0.3], dtype=np.float32)      # more throttle for wing2 only
    _, rewards, _, _, infos = env.step({"wing1": np.zeros(4, dtype=np.float32), "wing2": push})
    np.testing.assert_array_equal(infos["wing1"]["controls"], b1)
    np.testing.assert_array_equal(infos["wing2"]["controls"], np.clip(b2 + 0.5 * push.astype(float), -1, 1))
    # the command written is read back from JSBSim at the next step
    rows = env.flight.session.telemetry
    assert rows[2, AC.THROTTLE_CMD] == infos["wing2"]["controls"][CTL.THROTTLE]
    assert rows[1, AC.THROTTLE_CMD] == b1[CTL.THROTTLE]
    with pytest.raises(InputError, match="'lead' is not a live agent"):
        env.step({"lead": push})
    env.close()


def test_the_slim_info_is_the_full_infos_floats_and_its_end() -> None:
    from jsbsim_wake.rl.evaluate import evaluate
    full = StationKeepingEnv("refueling-contact", turbulence_severity=0)
    slim = StationKeepingEnv("refueling-contact", turbulence_severity=0, info="slim")
    (_, a), (_, b) = full.reset(seed=4), slim.reset(seed=4)
    assert set(b) == {"t_s", "station_error_m", "rms_error_m", "start"} and b["start"] == a["start"]
    dive = np.zeros(4, dtype=np.float32)
    dive[CTL.ELEVATOR], dive[CTL.THROTTLE] = 1.0, 1.0            # loses the station: a termination
    done = False
    while not done:
        *_, term_a, trunc_a, a = full.step(dive)
        *_, term_b, trunc_b, b = slim.step(dive)
        assert (term_a, trunc_a) == (term_b, trunc_b)
        done = term_b or trunc_b
        assert set(b) == ({"t_s", "station_error_m", "rms_error_m"} | ({"termination", "reason"} if done else set()))
        assert all(type(b[k]) is float for k in ("t_s", "station_error_m", "rms_error_m"))
        assert {k: b[k] for k in b} == {k: a[k] for k in b}
    assert b["termination"] == "station_lost" and b["reason"].startswith("terminated: station lost")
    full.close()
    slim.close()
    # the evaluation reads only the slim keys: both fly the same episodes to the same results
    kw = {"task": "station-keeping", "duration_s": 2.0}
    assert evaluate(lambda o: np.zeros(4), [1, 2], **kw) == evaluate(lambda o: np.zeros(4), [1, 2], info="slim", **kw)
    with pytest.raises(InputError, match="info: must be one of full, slim, got 'tiny'"):
        StationKeepingEnv(info="tiny")
    # the PettingZoo form: each agent's info slim, its floats the full info's
    par_full = StationKeepingParallelEnv(duration_s=0.5)
    par_slim = StationKeepingParallelEnv(duration_s=0.5, info="slim")
    par_full.reset(seed=3)
    par_slim.reset(seed=3)
    for n in range(10):
        push = {a: np.full(4, 0.1, dtype=np.float32) for a in par_full.agents}
        *_, trunc_f, infos_f = par_full.step(push)
        *_, trunc_s, infos_s = par_slim.step(push)
        end = {"termination", "reason"} if trunc_s["wing1"] else set()
        for agent, info in infos_s.items():
            assert set(info) == {"t_s", "station_error_m", "rms_error_m"} | end
            assert info == {k: infos_f[agent][k] for k in info}
    assert end and infos_s["wing2"]["termination"] is None and infos_s["wing2"]["reason"] == "completed"
    par_full.close()
    par_slim.close()


# ------------------------------------------------------------------ faults
def test_a_termination_ends_the_episode_with_the_penalty_and_its_reason_recorded(tmp_path: Path) -> None:
    out = tmp_path / "dive.mcap"
    env = StationKeepingEnv("refueling-contact", turbulence_severity=0, start_spread=(0, 0, 0), out=out)
    env.reset(seed=0)
    dive = np.zeros(4, dtype=np.float32)
    dive[CTL.ELEVATOR], dive[CTL.THROTTLE] = 1.0, 1.0            # nose down, more power
    terminated = truncated = False
    n = 0
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(dive)
        n += 1
    assert terminated and not truncated and not info["ok"]
    assert info["termination"] == "station_lost" and info["station_error_m"] > 10.0
    assert info["reason"].startswith("terminated: station lost"), info["reason"]
    remaining = 300 - n                                         # 30 s at 10 Hz
    # the remaining steps at the worst cost, discounted at 0.99
    assert info["reward_terms"]["fault"] == pytest.approx(-(1 - 0.99 ** remaining) / 0.01, rel=1e-12)
    assert reward == pytest.approx(sum(info["reward_terms"].values())) and reward < -90
    with pytest.raises(InputError, match="episode is over"):
        env.step(dive)
    # the next episode records to its own file, ended by close()
    env.reset(seed=1)
    for _ in range(3):
        env.step(np.zeros(4, dtype=np.float32))
    env.close()
    run = jw.load_run(out)
    assert run.complete and run.status == info["reason"]
    second = jw.load_run(tmp_path / "dive-1.mcap")
    assert second.complete and second.status == "stopped by the caller"
    assert len(second.topic("receiver", AircraftTopic.STATE)["t_s"]) == 36      # 3 steps of 12


# ------------------------------------------------------------- bad input
def test_bad_arguments_are_input_errors() -> None:
    with pytest.raises(InputError, match="agent_hz: must divide the step rate 120 Hz"):
        StationKeepingEnv(agent_hz=7)
    with pytest.raises(InputError, match="'tanker' is the leader"):
        StationKeepingEnv("refueling-contact", aircraft="tanker")
    with pytest.raises(InputError, match="'nobody' is not an aircraft"):
        StationKeepingEnv(scenario="refueling", aircraft="nobody")
    with pytest.raises(InputError, match="reward.action"):
        StationKeepingEnv(reward={"action": -1.0})
    with pytest.raises(InputError, match="sum to at most 1"):
        StationKeepingEnv(reward={"position": 1.0, "velocity": 0.5})
    with pytest.raises(InputError, match="unknown key 'weight'"):
        StationKeepingEnv(reward={"weight": 1.0})
    with pytest.raises(InputError, match="authority"):
        StationKeepingEnv(authority=(0.5, 0.5, 0.5))
    with pytest.raises(InputError, match="authority"):
        StationKeepingEnv(authority=0.0)
    with pytest.raises(InputError, match="no task named 'hover'"):
        StationKeepingEnv("hover")
    with pytest.raises(InputError, match="task, scenario: give one"):
        StationKeepingEnv("station-keeping", scenario="formation")
    with pytest.raises(InputError, match="render_mode"):
        StationKeepingEnv(render_mode="human")
    with pytest.raises(InputError, match="turbulence_severity"):
        StationKeepingEnv(turbulence_severity=9)
    env = StationKeepingEnv(scenario="refueling", duration_s=0.5, agent_hz=120)
    env.reset(seed=0)
    with pytest.raises(InputError, match="must be finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.5]))
    with pytest.raises(InputError, match=r"shape \(4,\)"):
        env.step(np.zeros(3))
    env.step(np.array([0.0, 0.0, 0.0, 0.5]))
    assert env.session.steps == 1                               # 120 Hz: one simulation step per action
    env.close()


# ---------------------------------------------------------- registration
def test_gymnasium_make_with_no_import_of_ours(tmp_path: Path) -> None:
    code = f"""
import sys, gymnasium
assert not [m for m in sys.modules if m.startswith("jsbsim_wake")]
env = gymnasium.make({MODULE_ENV_ID!r}, duration_s=0.25)
obs, info = env.reset(seed=3)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
print(type(env.unwrapped).__name__, env.spec.id, obs.shape, obs.dtype, info["reason"])
env.close()
"""
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["StationKeepingEnv", ENV_ID, f"({N_OBS},)", "float32", "running"]


def test_gymnasium_make_after_import_and_no_entry_point() -> None:
    env = gymnasium.make(ENV_ID, scenario="refueling", duration_s=0.25, aircraft="receiver")
    assert isinstance(env.unwrapped, StationKeepingEnv) and env.unwrapped.aircraft == "receiver"
    env.close()
    env = gymnasium.make(REFUELING_ENV_ID, duration_s=0.25)
    assert env.unwrapped.task.name == "refueling-contact" and env.unwrapped.aircraft == "receiver"
    assert env.unwrapped.agent_hz == 10.0 and env.metadata["render_fps"] == 10.0
    env.close()
    # Gymnasium >= 1.0 reads no plugin entry points: the package declares none
    from importlib.metadata import entry_points
    assert [e for e in entry_points(group="gymnasium.envs") if e.name == "jsbsim_wake"] == []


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
