"""How fast the Gymnasium environment steps: :func:`env_steps_per_s` (for ``jsbsim-wake bench``).

The agent flies a zero residual (the built-in autopilot's controls, so the
episode never faults) with no recording; only :meth:`step` is timed, not the
reset (FDM loading and trim).  Residual mode is the costlier path per
simulation step (the controls are recomputed at every step).  A benchmark,
not a test: numbers depend on the machine and its load.
"""

from __future__ import annotations

import time

import numpy as np

from jsbsim_wake.rl.gym_env import StationKeepingEnv


def env_steps_per_s(scenario: str = "refueling", agent_hz: float = 30.0, seconds: float = 20.0,
                    *, residual: bool = True) -> float:
    """Environment steps per wall-clock second over ``seconds`` of simulated flight."""
    env = StationKeepingEnv(scenario, agent_hz=agent_hz, residual=residual, duration_s=seconds)
    try:
        env.reset(seed=0)
        if residual:
            action = np.zeros(4, dtype=np.float32)
        else:
            action = None
        info = env.flight.info(0)
        steps = 0
        step = env.step
        t0 = time.perf_counter()
        done = False
        while not done:
            a = action if action is not None else info["builtin_controls"].astype(np.float32)
            _, _, terminated, truncated, info = step(a)
            steps += 1
            done = terminated or truncated
        wall = time.perf_counter() - t0
    finally:
        env.close()
    return steps / wall
