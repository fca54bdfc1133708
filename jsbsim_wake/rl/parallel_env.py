"""PettingZoo: one agent per trailer, all deciding at once, :class:`StationKeepingParallelEnv`.

Every agent has the observation, action and reward of
:class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv` (:mod:`~jsbsim_wake.rl.layout`,
:mod:`~jsbsim_wake.rl.reward`).  Agents are the trailers' names.  They share
one flight, so the episode ends for every agent at once: a fault terminates
every agent (each pays the fault penalty), the scenario's duration truncates
every agent.  An agent left out of the actions flies its built-in autopilot
for that step (in residual mode: a zero residual).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from jsbsim_wake.errors import InputError
from jsbsim_wake.rl.flight import SEED_LIMIT, Flight
from jsbsim_wake.rl.layout import OBS_DTYPE, action_space, observation_space
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.scenario import Scenario
from jsbsim_wake.sim.observation import N_CTRL


class StationKeepingParallelEnv(ParallelEnv):
    """Every trailer of a scenario flown by its own agent (see the module docstring).

    aircraft: the trailers that are agents (default: every trailer); the
    other arguments are those of :class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv`.
    ``reset(seed=s)`` seeds the generator from which each episode's
    turbulence seed is drawn: the same seed, the same episode bit for bit.
    """

    metadata: dict[str, Any] = {"render_modes": [], "name": "jsbsim_wake_station_keeping_v0"}

    def __init__(self, scenario: str | os.PathLike[str] | Scenario = "echelon", *,
                 aircraft: Sequence[str] | None = None, agent_hz: float = 30.0, residual: bool = False,
                 position_weight_per_m: float = 0.1, control_weight: float = 1.0,
                 fault_penalty: float | None = None, duration_s: float | None = None,
                 out: str | os.PathLike[str] | None = None, wake: bool = True,
                 render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise InputError(f"render_mode: this environment does not render, got {render_mode!r}")
        if isinstance(aircraft, str):
            aircraft = [aircraft]
        weights = RewardWeights(position_weight_per_m, control_weight, fault_penalty)
        self._flight = Flight(scenario, aircraft, agent_hz=agent_hz, residual=residual, weights=weights,
                              duration_s=duration_s, out=out, wake=wake)
        self.possible_agents: list[str] = list(self._flight.names)
        self.agents: list[str] = []
        self.residual = residual
        self.agent_hz = float(agent_hz)
        self.render_mode = None
        self.observation_spaces = {a: observation_space() for a in self.possible_agents}
        self.action_spaces = {a: action_space(residual) for a in self.possible_agents}
        self._slot = {a: j for j, a in enumerate(self.possible_agents)}
        self._actions = np.zeros((len(self.possible_agents), N_CTRL))
        self._given = np.zeros(len(self.possible_agents), dtype=bool)
        self._rng: np.random.Generator | None = None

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
        obs = self._flight.reset(int(self._rng.integers(0, SEED_LIMIT)))
        self.agents = list(self.possible_agents)
        return ({a: obs[j].astype(OBS_DTYPE) for j, a in enumerate(self.agents)},
                {a: self._flight.info(j) for j, a in enumerate(self.agents)})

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
        names = self.agents
        obs = {n: r.observations[j].astype(OBS_DTYPE) for j, n in enumerate(names)}
        rewards = {n: float(r.rewards[j]) for j, n in enumerate(names)}
        terminations = dict.fromkeys(names, r.terminated)
        truncations = dict.fromkeys(names, r.truncated)
        infos = {n: self._flight.info(j, r.stale) for j, n in enumerate(names)}
        if r.terminated or r.truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def close(self) -> None:
        self._flight.close()
