"""How fast the Gymnasium environment steps (for ``jsbsim-wake bench``).

* :func:`env_steps_per_s`: environment steps per wall-clock second.
* :func:`env_against_loop`: the same, side by side with the bare step loop
  flying the same scenario built-in in the same process, interleaved, so that
  the environment's own cost per step is a difference of two timings taken
  under the same load.

The agent flies a zero residual (the built-in autopilot's controls, so the
episode never faults) with no recording; residual mode is the costlier path
(the controls are recomputed at every simulation step).  Only the steps are
timed, not the reset (FDM loading and trim).  A benchmark, not a test: the
numbers depend on the machine and its load.
"""

from __future__ import annotations

import time

import numpy as np

from jsbsim_wake.rl.gym_env import StationKeepingEnv
from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions


def _env_run(scenario: str, agent_hz: float, seconds: float, residual: bool) -> tuple[int, int, float]:
    """(environment steps, simulation steps, wall seconds) of one episode."""
    env = StationKeepingEnv(scenario, agent_hz=agent_hz, residual=residual, duration_s=seconds)
    try:
        env.reset(seed=0)
        info = env.flight.info(0)
        action = np.zeros(4, dtype=np.float32)
        step = env.step
        steps = 0
        done = False
        t0 = time.perf_counter()
        while not done:
            if not residual:        # hold the built-in controls of the decision's first step
                action = info["builtin_controls"].astype(np.float32)
            _, _, terminated, truncated, info = step(action)
            steps += 1
            done = terminated or truncated
        wall = time.perf_counter() - t0
        return steps, env.flight.loop.steps, wall
    finally:
        env.close()


def env_steps_per_s(scenario: str = "refueling", agent_hz: float = 30.0, seconds: float = 20.0,
                    *, residual: bool = True) -> float:
    """Environment steps per wall-clock second over ``seconds`` of simulated flight."""
    steps, _, wall = _env_run(scenario, agent_hz, seconds, residual)
    return steps / wall


def _loop_us_per_step(scenario: str, seconds: float) -> float:
    loop = StepLoop(load_scenario(scenario), RunOptions(duration_s=seconds))
    if not loop.start():
        raise RuntimeError(f"bench: {scenario} did not start: {loop.reason}")
    act = loop.act
    t0 = time.perf_counter()
    while not loop.done:
        act()
    return (time.perf_counter() - t0) / loop.steps * 1e6


def env_against_loop(scenario: str = "refueling", agent_hz: float = 30.0, seconds: float = 10.0,
                     repeats: int = 3) -> dict[str, float]:
    """Best of ``repeats`` interleaved runs of the environment and of the bare loop.

    Keys: ``env_steps_per_s``, ``env_us_per_sim_step``, ``loop_us_per_step``
    (the step loop alone, built-in, no recording), ``env_overhead_us_per_env_step``
    (what the environment adds to the simulation steps it holds).
    """
    env_us, loop_us, per_action = [], [], 1
    for _ in range(repeats):
        loop_us.append(_loop_us_per_step(scenario, seconds))
        steps, sim_steps, wall = _env_run(scenario, agent_hz, seconds, True)
        env_us.append(wall / sim_steps * 1e6)
        per_action = sim_steps / steps
    best_env, best_loop = min(env_us), min(loop_us)
    return {"env_steps_per_s": 1e6 / (best_env * per_action), "env_us_per_sim_step": best_env,
            "loop_us_per_step": best_loop,
            "env_overhead_us_per_env_step": (best_env - best_loop) * per_action}
