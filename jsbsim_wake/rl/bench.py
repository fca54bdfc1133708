"""How fast the environments step (for ``jsbsim-wake bench`` and ``jsbsim-wake bench --rl``).

* :func:`env_steps_per_s`: one environment, in this process, environment
  steps per wall-clock second (the default bench's line).
* :func:`vector_throughput` (``bench --rl``): Gymnasium's
  :class:`~gymnasium.vector.AsyncVectorEnv` with one and with two
  environments (each in its own process), interleaved in blocks with the
  machine's **parallel ceiling**: one process stepping an environment alone,
  then two such processes at once; the ceiling is their summed rate over the
  lone one's (2.0 on two idle cores, less when other work shares them).  The
  speed-up of two async environments over one is reported beside it.  The
  environments give the slim info (``info="slim"``,
  :mod:`~jsbsim_wake.rl.info`), the setting for vector use; one more
  AsyncVectorEnv with one environment and the full info shows what the
  full dict costs on that path.  The machine's load average is read before
  and after.

The agents fly a zero residual (the built-in autopilot's controls, so the
episodes never fault) with no recording; residual mode is the costlier path
(the controls are recomputed at every simulation step).  Only steps are timed,
never a reset (FDM loading and trim): the episodes are longer than the timed
blocks.  A benchmark, not a test: the numbers depend on the machine and its load.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import time
from dataclasses import asdict, dataclass

import numpy as np

from jsbsim_wake.rl.gym_env import StationKeepingEnv


def _env_run(scenario: str, agent_hz: float, seconds: float) -> tuple[int, int, float]:
    """(environment steps, simulation steps, wall seconds) of one episode of ``scenario`` as written."""
    env = StationKeepingEnv(scenario=scenario, agent_hz=agent_hz, residual=True, duration_s=seconds)
    try:
        env.reset(seed=0)
        action = np.zeros(4, dtype=np.float32)
        step = env.step
        steps = 0
        done = False
        t0 = time.perf_counter()
        while not done:
            _, _, terminated, truncated, _ = step(action)
            steps += 1
            done = terminated or truncated
        wall = time.perf_counter() - t0
        return steps, env.session.steps, wall
    finally:
        env.close()


def env_steps_per_s(scenario: str = "refueling", agent_hz: float = 30.0, seconds: float = 20.0) -> float:
    """Environment steps per wall-clock second over ``seconds`` of simulated flight."""
    steps, _, wall = _env_run(scenario, agent_hz, seconds)
    return steps / wall


# ----------------------------------------------------------- bench --rl
@dataclass(frozen=True)
class VectorThroughput:
    """``bench --rl``: medians over the interleaved repeats, environment steps per wall-clock second."""

    task: str
    agent_hz: float
    steps_per_block: int            #: environment steps timed per block (per environment)
    repeats: int
    inprocess_steps_per_s: float    #: one environment stepped in this process, no vector wrapper
    async1_steps_per_s: float       #: AsyncVectorEnv, one environment (its own process)
    async2_steps_per_s: float       #: AsyncVectorEnv, two environments (two processes), both counted
    async1_full_steps_per_s: float  #: AsyncVectorEnv, one environment giving the full info
    solo_steps_per_s: float         #: one process stepping its own environment alone
    pair_steps_per_s: float         #: two such processes at once, summed
    cpu_count: int
    load_before: float              #: the 1-minute load average before the first block
    load_after: float               #: and after the last

    @property
    def speedup(self) -> float:
        """Two async environments over one."""
        return self.async2_steps_per_s / self.async1_steps_per_s

    @property
    def ceiling(self) -> float:
        """The machine's parallel ceiling: two lone processes at once over one alone."""
        return self.pair_steps_per_s / self.solo_steps_per_s

    def as_dict(self) -> dict:
        return {**asdict(self), "speedup": self.speedup, "ceiling": self.ceiling,
                "speedup_of_ceiling": self.speedup / self.ceiling}


def _make(task: str, info: str = "slim"):
    def make():
        return StationKeepingEnv(task, residual=True, duration_s=3600.0, info=info)
    return make


def _time_vector(venv, steps: int) -> float:
    """Environment steps per second of ``venv`` (all its environments) over ``steps`` vector steps."""
    actions = np.zeros((venv.num_envs, 4), dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        venv.step(actions)
    return venv.num_envs * steps / (time.perf_counter() - t0)


def _solo(task: str, warm: int, steps: int, start, out) -> None:
    """A lone process: its own environment, ``warm`` untimed steps, then ``steps`` timed once ``start`` is set."""
    env = _make(task)()
    env.reset(seed=0)
    action = np.zeros(4, dtype=np.float32)
    for _ in range(warm):
        env.step(action)
    start.wait()
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    out.put(steps / (time.perf_counter() - t0))
    env.close()


def _solo_rates(ctx, task: str, n: int, steps: int) -> list[float]:
    """Rates of ``n`` lone processes started together (their set-up is not timed)."""
    start, out = ctx.Event(), ctx.Queue()
    procs = [ctx.Process(target=_solo, args=(task, 20, steps, start, out), daemon=True) for _ in range(n)]
    for p in procs:
        p.start()
    time.sleep(0.0)
    # every process loads, trims and warms up before the common start
    deadline = time.perf_counter() + 600
    while not all(p.is_alive() for p in procs) and time.perf_counter() < deadline:
        time.sleep(0.01)
    time.sleep(2.0)
    start.set()
    rates = [out.get(timeout=600) for _ in range(n)]
    for p in procs:
        p.join(timeout=60)
    return rates


def vector_throughput(task: str = "station-keeping", steps: int = 400, repeats: int = 3) -> VectorThroughput:
    """One against two async environments, interleaved with the parallel ceiling (see the module docstring)."""
    import gymnasium

    ctx = mp.get_context("fork")
    inproc = _make(task)()
    inproc.reset(seed=0)
    agent_hz = inproc.agent_hz
    a1 = gymnasium.vector.AsyncVectorEnv([_make(task)], context="fork")
    a2 = gymnasium.vector.AsyncVectorEnv([_make(task), _make(task)], context="fork")
    a1_full = gymnasium.vector.AsyncVectorEnv([_make(task, "full")], context="fork")
    load_before = os.getloadavg()[0]
    try:
        for venv in (a1, a2, a1_full):
            venv.reset(seed=list(range(venv.num_envs)))
            _time_vector(venv, 20)                         # load the compiled kernels, warm the caches
        zero = np.zeros(4, dtype=np.float32)
        for _ in range(20):
            inproc.step(zero)
        t_in, t1, t2, t1_full, t_solo, t_pair = [], [], [], [], [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(steps):
                inproc.step(zero)
            t_in.append(steps / (time.perf_counter() - t0))
            t1.append(_time_vector(a1, steps))
            t2.append(_time_vector(a2, steps))
            t1_full.append(_time_vector(a1_full, steps))
            t_solo.append(_solo_rates(ctx, task, 1, steps)[0])
            t_pair.append(sum(_solo_rates(ctx, task, 2, steps)))
    finally:
        a1.close()
        a2.close()
        a1_full.close()
        inproc.close()
    med = lambda x: float(np.median(x))  # noqa: E731
    return VectorThroughput(task=task, agent_hz=agent_hz, steps_per_block=steps, repeats=repeats,
                            inprocess_steps_per_s=med(t_in), async1_steps_per_s=med(t1),
                            async2_steps_per_s=med(t2), async1_full_steps_per_s=med(t1_full),
                            solo_steps_per_s=med(t_solo), pair_steps_per_s=med(t_pair),
                            cpu_count=os.cpu_count() or 1, load_before=load_before,
                            load_after=os.getloadavg()[0])


def report(r: VectorThroughput) -> str:
    lines = [f"RL environments, task {r.task!r} at {r.agent_hz:g} Hz (zero residual, no recording), "
             f"median of {r.repeats} interleaved repeats of {r.steps_per_block} steps per environment, "
             f"slim info; load average {r.load_before:.1f} before, {r.load_after:.1f} after",
             f"  one environment in this process   {r.inprocess_steps_per_s:8.0f} env steps/s",
             f"  AsyncVectorEnv, 1 environment     {r.async1_steps_per_s:8.0f} env steps/s",
             f"  AsyncVectorEnv, 2 environments    {r.async2_steps_per_s:8.0f} env steps/s   "
             f"speed-up {r.speedup:.2f}x over 1",
             f"  AsyncVectorEnv, 1 env, full info  {r.async1_full_steps_per_s:8.0f} env steps/s",
             f"  parallel ceiling of this machine  {r.ceiling:8.2f}x   (two lone processes at once "
             f"{r.pair_steps_per_s:.0f} against one alone {r.solo_steps_per_s:.0f} env steps/s, "
             f"{r.cpu_count} CPUs)",
             f"  2 async environments reach {r.speedup / r.ceiling:.0%} of the ceiling"]
    if not math.isfinite(r.speedup):
        lines.append("  (a timing failed)")
    return "\n".join(lines)
