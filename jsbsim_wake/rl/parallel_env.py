"""PettingZoo: one agent per trailer, all deciding at once, :class:`StationKeepingParallelEnv`.

Every agent has the observation, action and reward of
:class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv` (:mod:`~jsbsim_wake.rl.layout`,
:mod:`~jsbsim_wake.rl.reward`).  Agents are the trailers' names.  They share
one flight, so the episode ends for every agent at once: a termination
(any agent's: a fault of the run, a station lost, an upset) terminates every
agent (each pays the penalty; ``info["termination"]`` names it), the task's
duration truncates every agent.  An agent left out of the actions flies its
built-in autopilot for that step (its action counts as 0).

The module-level constructors in PettingZoo's style are in
:mod:`jsbsim_wake.rl.station_keeping_v0` (``parallel_env()``, ``env()``).
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from jsbsim_wake.errors import InputError
from jsbsim_wake.rl.flight import Flight
from jsbsim_wake.rl.gym_env import RENDER_MODES, check_render_mode, task_with_overrides
from jsbsim_wake.rl.info import InfoLevel
from jsbsim_wake.rl.layout import OBS, action_space, observation_space
from jsbsim_wake.rl.render import TRACK_S
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.rl.tasks import Task, resolve_task
from jsbsim_wake.rl.termination import EpisodeLimits
from jsbsim_wake.scenario import Scenario
from jsbsim_wake.sim.observation import N_CTRL


class StationKeepingParallelEnv(ParallelEnv):
    """Every trailer of a task flown by its own agent (see the module docstring).

    task: a bundled task name or a :class:`~jsbsim_wake.rl.tasks.Task`
    (default ``echelon``: ``wing1``, ``wing2``); scenario: a scenario flown as
    written instead.  aircraft: the trailers that are agents (default: the
    task's).  The other arguments are those of
    :class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv`.  ``reset(seed=s)``
    seeds the generator from which each episode's starts and turbulence seed
    are drawn: the same seed, the same episode bit for bit.
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 20,
                                "name": "jsbsim_wake_station_keeping_v0", "is_parallelizable": True}

    def __init__(self, task: str | Task | None = None, *,
                 scenario: str | os.PathLike[str] | Scenario | None = None,
                 aircraft: Sequence[str] | str | None = None, residual: bool = False, authority=None,
                 agent_hz: float | None = None,
                 reward: RewardWeights | dict | None = None, limits: EpisodeLimits | None = None,
                 out: str | os.PathLike[str] | None = None, wake: bool = True,
                 render_mode: str | None = None, info: InfoLevel | str = InfoLevel.FULL,
                 **task_options: Any) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.info_level = InfoLevel.coerce(info)
        if isinstance(aircraft, str):
            aircraft = [aircraft]
        t = task_with_overrides(resolve_task(task, scenario, "echelon"), task_options)
        self._flight = Flight(t, aircraft, residual=residual, agent_hz=agent_hz, authority=authority,
                              reward=reward, limits=limits, out=out, wake=wake)
        self.task = t
        self.possible_agents: list[str] = list(self._flight.names)
        self.agents: list[str] = []
        self.residual = residual
        self.agent_hz = self._flight.agent_hz
        self.metadata = {**type(self).metadata, "render_fps": self.agent_hz}
        self.observation_spaces = {a: observation_space() for a in self.possible_agents}
        self.action_spaces = {a: action_space() for a in self.possible_agents}
        one = observation_space()
        self.state_space = spaces.Box(low=float(one.low[0]), high=float(one.high[0]),
                                      shape=(len(self.possible_agents) * one.shape[0],), dtype=one.dtype)
        self._slot = {a: j for j, a in enumerate(self.possible_agents)}
        self._actions = np.zeros((len(self.possible_agents), N_CTRL))
        self._given = np.zeros(len(self.possible_agents), dtype=bool)
        self._rng: np.random.Generator | None = None
        self._track: deque[np.ndarray] = deque(maxlen=max(2, int(round(TRACK_S * self.agent_hz))))

    @property
    def flight(self) -> Flight:
        return self._flight

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start an episode; ``options`` are not used."""
        if seed is not None or self._rng is None:
            self._rng, _ = seeding.np_random(seed)
        obs = self._flight.reset(self._rng)
        self.agents = list(self.possible_agents)
        self._track.clear()
        self._track.append(self._flight.observations_si[0, OBS.ERR_X_M:OBS.ERR_Z_M + 1].copy())
        return ({a: obs[j].copy() for j, a in enumerate(self.agents)},
                {a: self._flight.info(j, level=self.info_level) for j, a in enumerate(self.agents)})

    def step(self, actions: dict[str, np.ndarray]):
        """Hold every agent's action for one agent period."""
        if not self.agents:
            raise InputError("step: the episode is over; call reset()")
        given = self._given
        given[:] = False
        a = self._actions
        a[:] = 0.0
        for agent, action in actions.items():
            j = self._slot.get(agent)
            if j is None or agent not in self.agents:
                raise InputError(f"step: {agent!r} is not a live agent (agents: {', '.join(self.agents)})")
            row = np.asarray(action, dtype=float)
            if row.shape != (N_CTRL,):
                raise InputError(f"action of {agent!r}: must have shape ({N_CTRL},), got {row.shape}")
            a[j] = row
            given[j] = True
        r = self._flight.step(self._flight.clip(a), given)
        self._track.append(self._flight.observations_si[0, OBS.ERR_X_M:OBS.ERR_Z_M + 1].copy())
        names = self.agents
        obs = {n: r.observations[j].copy() for j, n in enumerate(names)}
        rewards = {n: float(r.rewards[j]) for j, n in enumerate(names)}
        terminations = dict.fromkeys(names, r.terminated)
        truncations = dict.fromkeys(names, r.truncated)
        infos = {n: self._flight.info(j, r.stale, self.info_level) for j, n in enumerate(names)}
        if r.terminated or r.truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def render(self) -> np.ndarray | None:
        """The current frame (``render_mode="rgb_array"``; the station view shows the first agent)."""
        if self.render_mode is None:
            return None
        return self._flight.render(np.array(self._track))

    def state(self) -> np.ndarray:
        """Every agent's observation, concatenated in ``possible_agents`` order (float32)."""
        return self._flight.observations.reshape(-1).copy()

    def close(self) -> None:
        self._flight.close()
