"""Evaluate a policy on given seeds, side by side with the built-in autopilot: :func:`evaluate`.

A policy is any callable ``observation (N_OBS,) float32 -> action (N_CTRL,)``.
Each seed is one episode of :class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv`
(``reset(seed=s)``: the seed fixes the start offset and the turbulence, so two
policies evaluated on the same seeds fly the same episodes).  The built-in
autopilot is the residual environment with a zero action, which flies exactly
the built-in run (:func:`builtin_results`).

RMS station error: the root mean square of ``|e|`` sampled at the end of every
environment step of the episode (``info["rms_error_m"]`` at its end).  An
episode that terminates early is reported with its termination and its RMS
up to then (so compare ``termination`` first).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from jsbsim_wake.rl.gym_env import StationKeepingEnv

Policy = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluation episode."""

    seed: int
    rms_error_m: float          #: RMS of |e| over the episode's environment steps, m
    max_error_m: float          #: the largest |e| at those steps, m
    episode_return: float
    steps: int                  #: environment steps flown
    duration_s: float           #: simulated seconds flown
    termination: str | None     #: None: the episode ran its whole duration
    reason: str                 #: the run's stated reason

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_episode(env: StationKeepingEnv, policy: Policy, seed: int) -> EpisodeResult:
    """Fly one episode of ``env`` with ``policy`` from ``reset(seed=seed)``."""
    obs, info = env.reset(seed=int(seed))
    total, steps, worst, done = 0.0, 0, 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.asarray(policy(obs), dtype=np.float32))
        total += reward
        steps += 1
        worst = max(worst, info["station_error_m"])
        done = terminated or truncated
    return EpisodeResult(seed=int(seed), rms_error_m=float(info["rms_error_m"]), max_error_m=float(worst),
                         episode_return=float(total), steps=steps, duration_s=float(info["t_s"]),
                         termination=info["termination"], reason=info["reason"])


def evaluate(policy: Policy, seeds: Iterable[int], **env_kwargs) -> list[EpisodeResult]:
    """One episode per seed of ``StationKeepingEnv(**env_kwargs)`` flown by ``policy``."""
    env = StationKeepingEnv(**env_kwargs)
    try:
        return [run_episode(env, policy, s) for s in seeds]
    finally:
        env.close()


def zero_policy(obs: np.ndarray) -> np.ndarray:
    """The zero action: the trim (absolute mode) or exactly the built-in autopilot (residual mode)."""
    return np.zeros(4, dtype=np.float32)


def builtin_results(seeds: Iterable[int], **env_kwargs) -> list[EpisodeResult]:
    """The built-in autopilot on these seeds (residual mode, zero action; other keywords as given)."""
    kwargs = {**env_kwargs, "residual": True}
    kwargs.pop("authority", None)
    return evaluate(zero_policy, seeds, **kwargs)


def summarise(results: list[EpisodeResult]) -> dict[str, Any]:
    """Mean, worst and spread of the RMS error; terminations counted."""
    rms = np.array([r.rms_error_m for r in results])
    done = [r for r in results if r.termination is None]
    return {"episodes": len(results), "completed": len(done),
            "terminations": sorted({r.termination for r in results if r.termination is not None}),
            "rms_error_m_mean": float(rms.mean()) if len(rms) else math.nan,
            "rms_error_m_max": float(rms.max()) if len(rms) else math.nan,
            "rms_error_m_min": float(rms.min()) if len(rms) else math.nan,
            "return_mean": float(np.mean([r.episode_return for r in results])) if results else math.nan,
            "duration_s_mean": float(np.mean([r.duration_s for r in results])) if results else math.nan}
