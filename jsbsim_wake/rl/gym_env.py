"""Gymnasium: one agent flies one trailer in the wake, :class:`StationKeepingEnv`.

::

    import gymnasium
    import jsbsim_wake.rl   # registers the id (or name the module in the id, see registration)
    env = gymnasium.make("jsbsim_wake/StationKeeping-v0", scenario="refueling")

Observation, action and reward: :mod:`jsbsim_wake.rl.layout` (:class:`~jsbsim_wake.rl.layout.OBS`)
and :mod:`jsbsim_wake.rl.reward`.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.rl.flight import SEED_LIMIT, Flight
from jsbsim_wake.rl.layout import OBS_DTYPE, action_space, observation_space
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.scenario import Role, Scenario, load_scenario
from jsbsim_wake.sim.observation import N_CTRL


class StationKeepingEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """Hold a trailer on its scripted station behind its leader, in the leader's wake.

    scenario: a bundled name, a TOML path or a :class:`~jsbsim_wake.scenario.Scenario`.
    aircraft: the trailer the agent flies (default: the scenario's first
        trailer); every other aircraft flies its built-in autopilot.
    agent_hz: decisions per simulated second; must divide the step rate
        (120 Hz in the bundled scenarios).  The action is held over the
        simulation steps in between.
    residual: the action is added to the built-in autopilot's controls at
        every simulation step (action space [-1, 1]^4; the sum is clipped to
        the control ranges).  False: the action is the controls
        ([-1, 1]^3 x [0, 1]).  Actions outside the space are clipped; a
        non-finite action is an :class:`~jsbsim_wake.errors.InputError`.
    position_weight_per_m, control_weight, fault_penalty: the reward
        (:mod:`jsbsim_wake.rl.reward`).
    duration_s: episode length in simulated seconds (default the
        scenario's); reaching it truncates the episode.  A fault (divergence,
        a crashed FDM) terminates it.
    out: record every episode to MCAP: the first to ``out``, the next to
        ``<stem>-1<suffix>``, ``-2``, ... (None: no recording).

    ``reset(seed=s)`` seeds the environment's generator, from which the
    episode's turbulence seed is drawn (it replaces the scenario's
    ``atmosphere.seed``); every episode loads its FDMs afresh, so the same
    seed gives the same episode bit for bit.

    ``info``: ``reason`` (the loop's: "running", "completed", "diverged:
    ..."), ``ok``, ``t_s`` (simulation time of the observation, s),
    ``builtin_controls`` (the built-in autopilot's controls at this
    observation, CTL columns), ``controls`` (those flown at the last
    simulation step), ``observation_stale`` (the state was not finite; the
    observation repeats the last finite one).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, scenario: str | os.PathLike[str] | Scenario = "refueling", *,
                 aircraft: str | None = None, agent_hz: float = 30.0, residual: bool = False,
                 position_weight_per_m: float = 0.1, control_weight: float = 1.0,
                 fault_penalty: float | None = None, duration_s: float | None = None,
                 out: str | os.PathLike[str] | None = None, wake: bool = True,
                 render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise InputError(f"render_mode: this environment does not render (watch it with out= in "
                             f"Foxglove, or a Session with mavlink=), got {render_mode!r}")
        if aircraft is not None and not isinstance(aircraft, str):
            raise InputError(f"aircraft: must be a trailer's name, got {aircraft!r}")
        weights = RewardWeights(position_weight_per_m, control_weight, fault_penalty)
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(os.fspath(scenario))
        if aircraft is None:
            aircraft = next((a.name for a in sc.aircraft if a.role is Role.TRAILER), None)
            if aircraft is None:
                raise InputError(f"aircraft: scenario {sc.name!r} has no trailer for an agent to fly")
        self._flight = Flight(sc, [aircraft], agent_hz=agent_hz, residual=residual, weights=weights,
                              duration_s=duration_s, out=out, wake=wake)
        self.aircraft = aircraft
        self.residual = residual
        self.agent_hz = float(agent_hz)
        self.weights = weights
        self.observation_space = observation_space()
        self.action_space = action_space(residual)
        self.render_mode = None

    @property
    def flight(self) -> Flight:
        """The shared core (its :class:`~jsbsim_wake.session.Session` and step loop)."""
        return self._flight

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode (see the class docstring); ``options`` are not used."""
        super().reset(seed=seed)
        obs = self._flight.reset(int(self.np_random.integers(0, SEED_LIMIT)))
        return obs[0].astype(OBS_DTYPE), self._flight.info(0)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold ``action`` (CTL columns) for one agent period; see the class docstring."""
        a = np.asarray(action, dtype=float)
        if a.shape != (N_CTRL,):
            raise InputError(f"action: must have shape ({N_CTRL},) (aileron, elevator, rudder, throttle), "
                             f"got {a.shape}")
        r = self._flight.step(self._flight.clip(a.reshape(1, N_CTRL)))
        return (r.observations[0].astype(OBS_DTYPE), float(r.rewards[0]), r.terminated, r.truncated,
                self._flight.info(0, r.stale))

    def close(self) -> None:
        self._flight.close()
        super().close()
