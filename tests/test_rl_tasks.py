"""The RL tasks: their scenarios, seeded starts and turbulence, and the named terminations.

Real JSBSim, short episodes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

from jsbsim_wake.errors import InputError  # noqa: E402
from jsbsim_wake.physics.turbulence.shared import TurbulenceFieldMode  # noqa: E402
from jsbsim_wake.rl import TASKS, EpisodeLimits, StationKeepingEnv, Task, Termination  # noqa: E402
from jsbsim_wake.rl.termination import classify_fault  # noqa: E402
from jsbsim_wake.scenario import Turbulence, load_scenario  # noqa: E402
from jsbsim_wake.telemetry import AC  # noqa: E402

FREE = EpisodeLimits(max_station_error_m=1e6, max_roll_rad=10.0, max_pitch_error_rad=10.0)


def test_bundled_tasks_build_their_scenarios() -> None:
    assert set(TASKS) == {"station-keeping", "refueling-contact", "echelon"}
    sk = TASKS["station-keeping"].build_scenario()
    wing = next(a for a in sk.aircraft if a.name == "wing")
    assert [(p.at_s, p.to) for p in wing.trailer_script] == [(0.0, (2.0, 0.9, 0.0))]
    assert sk.duration_s == 30.0 and sk.atmosphere.turbulence is Turbulence.NONE
    rc = TASKS["refueling-contact"].build_scenario()
    assert rc.atmosphere.turbulence_field is TurbulenceFieldMode.SHARED and rc.atmosphere.turbulence_severity == 3
    receiver = next(a for a in rc.aircraft if a.name == "receiver")
    assert receiver.trailer_script[0].to == (28.0, 0.0, 10.0) and receiver.unit.value == "m"
    # everything else is the bundled scenario's
    base = load_scenario("refueling")
    assert rc.aircraft[0] == base.aircraft[0] and rc.limits == base.limits and rc.coupling == base.coupling
    calm = TASKS["refueling-contact"].with_options(turbulence_severity=0).build_scenario()
    assert calm.atmosphere.shared_turbulence() is None and calm.atmosphere.turbulence is Turbulence.NONE
    with pytest.raises(InputError, match="not a trailer"):
        Task(name="x", description="", scenario="formation", stations=(("lead", (1.0, 0.0, 0.0)),)).build_scenario()
    with pytest.raises(InputError, match="start_spread"):
        Task(name="x", description="", scenario="formation", start_spread=(1.0, -1.0, 0.0))


def test_each_episode_starts_off_station_as_its_seed_draws() -> None:
    env = StationKeepingEnv("station-keeping", duration_s=0.5)
    span = env.session.spans_m["lead"]
    starts = {}
    for seed in (3, 4, 3):
        obs, info = env.reset(seed=seed)
        start = np.array(info["start"])
        assert np.all(np.abs(start - (2.0, 0.9, 0.0)) <= (0.25, 0.25, 0.1))
        # placed and trimmed there: the error is the offset drawn, in metres (the scenario's unit is spans)
        np.testing.assert_allclose(info["observation_si"][:3], (start - (2.0, 0.9, 0.0)) * span, atol=1e-6)
        starts.setdefault(seed, []).append(start)
    env.close()
    np.testing.assert_array_equal(starts[3][0], starts[3][1])
    assert not np.array_equal(starts[3][0], starts[4][0])


def test_the_contact_task_flies_a_new_shared_field_each_episode() -> None:
    env = StationKeepingEnv("refueling-contact", residual=True, duration_s=1.0, start_spread=(0, 0, 0))
    gusts = []
    for seed in (0, 1):
        env.reset(seed=seed)
        for _ in range(5):
            env.step(np.zeros(4, dtype=np.float32))
        rows = env.session.telemetry
        gusts.append(rows[:, AC.TURBULENCE_N_MPS:AC.TURBULENCE_D_MPS + 1].copy())
    env.close()
    assert np.all(np.isfinite(gusts[0])) and np.abs(gusts[0]).max() > 0.01       # the field is on
    assert not np.allclose(gusts[0], gusts[1])                                    # another field


@pytest.mark.parametrize("task, action, limits, kind, reason", [
    ("refueling-contact", (0, 1, 0, 1), None, Termination.STATION_LOST, "terminated: station lost"),
    ("station-keeping", (0, 1, 0, 1), None, Termination.UPSET, "terminated: upset"),
    ("refueling-contact", (0, 1, 0, 1), FREE, Termination.SEPARATION, "diverged: receiver is"),
    ("station-keeping", (0, -1, 0, -1), FREE, Termination.STALL, "diverged: wing stalled"),
    ("station-keeping", (0, 1, 0, 1), FREE, Termination.TOO_SLOW, "diverged: wing too slow"),
])
def test_terminations_are_named(task: str, action, limits, kind: Termination, reason: str) -> None:
    env = StationKeepingEnv(task, turbulence_severity=0, authority=1.0, limits=limits, start_spread=(0, 0, 0))
    env.reset(seed=0)
    done = False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.array(action, dtype=np.float32))
        done = terminated or truncated
    env.close()
    assert terminated and info["termination"] == kind.value and info["reason"].startswith(reason), info
    assert info["reward_terms"]["fault"] < 0


def test_the_loops_stated_reasons_are_classified() -> None:
    # the reasons as sim/loop.py states them
    for reason, kind in (("diverged: f16 stalled (alpha 25.5 deg) at t = 3.000 s", Termination.STALL),
                         ("diverged: wing too slow (10.6 m/s) at t = 0.700 s", Termination.TOO_SLOW),
                         ("diverged: wing overspeed (40.1 m/s) at t = 9.000 s", Termination.OVERSPEED),
                         ("diverged: wing hit the ground at t = 12.000 s", Termination.CRASH),
                         ("diverged: wing is 51 m from its leader (limit 50 m) at t = 8.000 s",
                          Termination.SEPARATION),
                         ("diverged: a state is not a number at t = 1.000 s", Termination.DIVERGED),
                         ("JSBSim stopped aircraft 'wing' at t = 2.000 s", Termination.FDM_FAULT),
                         ("error: RuntimeError: boom", Termination.FDM_FAULT),
                         ("something else", Termination.FAULT)):
        assert classify_fault(reason) is kind, reason


def test_episode_limits_and_their_reasons() -> None:
    lim = EpisodeLimits(max_station_error_m=4.0, max_roll_rad=math.radians(60), max_pitch_error_rad=0.5)
    assert lim.check(3.9, 1.0, 0.4) is None
    assert lim.check(4.1, 0.0, 0.0) is Termination.STATION_LOST
    assert lim.check(math.nan, 0.0, 0.0) is Termination.STATION_LOST
    assert lim.check(1.0, -1.1, 0.0) is Termination.UPSET and lim.check(1.0, 0.0, -0.6) is Termination.UPSET
    assert "limit 4 m" in lim.reason(Termination.STATION_LOST, 4.1, 0.0, 0.0)
    with pytest.raises(InputError, match="max_station_error_m"):
        EpisodeLimits(max_station_error_m=0.0)
