"""One scenario flown by k learning agents (trailers) at ``agent_hz``; every other aircraft flies built-in.

The core that :class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv` (one agent)
and :class:`~jsbsim_wake.rl.parallel_env.StationKeepingParallelEnv` (one
agent per trailer) share.  It drives a :class:`~jsbsim_wake.session.Session`
(the one step loop, with its trim, wake coupling, recording and fault
handling) and steps its :class:`~jsbsim_wake.sim.loop.StepLoop` directly: an
environment step holds the agents' actions over ``steps_per_action``
simulation steps and builds the observations once, from the telemetry
arrays (:mod:`~jsbsim_wake.rl.kernels`).

Residual mode: at every simulation step the controls flown are the built-in
autopilot's controls of that step plus the held action, clipped to the
control ranges.  A zero residual therefore flies exactly the built-in run.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.rl.kernels import clip_actions, fill_observations, finish_step, held_controls
from jsbsim_wake.rl.layout import ACTION_HIGH, ACTION_LOW, N_OBS, OBS
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.session import Session
from jsbsim_wake.control.layout import CTL
from jsbsim_wake.sim.observation import N_CTRL
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.telemetry import AC

_REL_V = slice(OBS.REL_VX_MPS, OBS.REL_VZ_MPS + 1)

#: turbulence seeds are drawn below this (JSBSim adds the aircraft index to the seed)
SEED_LIMIT = 2**31 - 1024


@dataclass
class StepResult:
    """What one environment step gives, per agent (rows in agent order)."""

    observations: np.ndarray    #: (k, N_OBS) float64, OBS columns (the flight's buffer: valid until the next step)
    rewards: np.ndarray         #: (k,) (the flight's buffer)
    terminated: bool            #: a fault ended the episode
    truncated: bool             #: the episode reached its duration
    stale: bool                 #: the state was not finite: the observations are the last finite ones
    controls: np.ndarray        #: (k, N_CTRL) the controls flown at the last simulation step (the buffer)


def steps_per_action(agent_hz: float, dt_s: float) -> int:
    """Simulation steps per agent decision; InputError unless ``agent_hz`` divides the step rate."""
    step_hz = 1.0 / dt_s
    if isinstance(agent_hz, bool) or not isinstance(agent_hz, (int, float)) or not math.isfinite(agent_hz) \
            or not 0 < agent_hz <= step_hz * (1 + 1e-9):
        raise InputError(f"agent_hz: must be a number in (0, {step_hz:g}] (the step rate), got {agent_hz!r}")
    n = round(step_hz / agent_hz)
    if abs(n * agent_hz * dt_s - 1.0) > 1e-9:
        raise InputError(f"agent_hz: must divide the step rate {step_hz:g} Hz "
                         f"(e.g. {step_hz:g}, {step_hz / 2:g}, {step_hz / 4:g}), got {agent_hz!r}")
    return n


class Flight:
    """k agents flying trailers of one scenario (see the module docstring).

    agents: trailer names (None: every trailer, in scenario order).
    """

    def __init__(self, scenario: str | os.PathLike[str] | Scenario, agents: Sequence[str] | None, *,
                 agent_hz: float = 30.0, residual: bool = False, weights: RewardWeights = RewardWeights(),
                 duration_s: float | None = None, out: str | os.PathLike[str] | None = None,
                 wake: bool = True, record_rate_hz: float | None = None) -> None:
        if not isinstance(residual, bool):
            raise InputError(f"residual: must be true or false, got {residual!r}")
        # an environment reports nothing against solo: no solo run after an episode
        self.session = Session(scenario, out=out, duration_s=duration_s, wake=wake,
                               record_rate_hz=record_rate_hz, solo=SoloMode.CONSTANT)
        sc = self.scenario = self.session.scenario
        trailers = [a.name for a in sc.aircraft if a.role is Role.TRAILER]
        if agents is None:
            agents = trailers
        agents = list(agents)
        for name in agents:
            if name not in trailers:
                what = "is the leader" if name in self.session.names else "is not an aircraft of the scenario"
                raise InputError(f"aircraft: {name!r} {what}; an agent flies a trailer "
                                 f"(trailers: {', '.join(trailers) or 'none'})")
        if not agents:
            raise InputError(f"aircraft: scenario {sc.name!r} has no trailer for an agent to fly")
        if len(set(agents)) != len(agents):
            raise InputError(f"aircraft: an agent is named twice in {agents}")
        self.names = tuple(agents)
        self.index = np.array([sc.index(n) for n in agents], dtype=np.intp)
        self.leaders = np.array([sc.index(sc.aircraft[i].leader) for i in self.index], dtype=np.intp)
        self.residual = residual
        self.weights = weights
        self.agent_hz = float(agent_hz)
        self.steps_per_action = steps_per_action(agent_hz, sc.dt_s)
        self.n_sim_steps = self.session.loop.n_steps
        #: environment steps of a full episode
        self.n_env_steps = -(-self.n_sim_steps // self.steps_per_action)
        self.env_steps = 0
        self._low = -ACTION_HIGH if residual else ACTION_LOW
        self._idx = self.index.tolist()
        self._pairs = list(zip(self._idx, self.leaders.tolist()))
        k = len(agents)
        self._obs = np.zeros((k, N_OBS))
        self._last = np.zeros((k, N_OBS))
        self._effort = np.zeros(k)
        self._rewards = np.zeros(k)
        self._actions = np.zeros((k, N_CTRL))
        self._zero = np.zeros((k, N_CTRL))
        self._all = np.ones(k, dtype=bool)
        #: the controls the agents fly at the current simulation step (k, N_CTRL), columns CTL
        self._u = np.zeros((k, N_CTRL))
        # the loop copies the rows when it acts: the views follow _u
        self._overrides: dict[int, np.ndarray] = {i: self._u[j] for j, i in enumerate(self._idx)}
        self._started = False

    @property
    def loop(self) -> StepLoop:
        """The step loop of the current episode."""
        return self.session.loop

    # ---------------------------------------------------------------- episodes
    def reset(self, turbulence_seed: int) -> np.ndarray:
        """Start an episode with this turbulence seed; returns the first observations (k, N_OBS), a copy."""
        self.session.reset(seed=turbulence_seed)
        loop = self.session.loop
        if loop.done:
            raise RunFault(f"the episode could not start: {loop.reason}")
        trims = [loop.trims[n] for n in self.names]
        trim_u = self._trim_u = np.zeros((len(trims), N_CTRL))
        for j, t in enumerate(trims):
            trim_u[j, CTL.AILERON], trim_u[j, CTL.ELEVATOR] = t.aileron, t.elevator
            trim_u[j, CTL.RUDDER], trim_u[j, CTL.THROTTLE] = t.rudder, t.throttle
        self._trim_v = np.array([t.airspeed_mps for t in trims])
        obs = self._observe()
        if not np.isfinite(obs).all():
            raise RunFault("the episode could not start: the first observation is not finite")
        self._last[:] = obs
        self._u[:] = loop.builtin_controls[self.index]
        self.env_steps = 0
        self._started = True
        return obs.copy()

    def clip(self, actions: np.ndarray) -> np.ndarray:
        """Actions (k, N_CTRL) clipped to the action space, into the step's buffer; InputError if not finite."""
        a = np.asarray(actions, dtype=float)
        if a.shape != self._zero.shape:
            raise InputError(f"action: must have shape {self._zero.shape}, got {a.shape}")
        if not clip_actions(a, self._low, ACTION_HIGH, self._actions):
            raise InputError(f"action: must be finite, got {a.tolist()}")
        return self._actions

    def step(self, actions: np.ndarray, given: np.ndarray | None = None) -> StepResult:
        """One environment step.

        actions: (k, N_CTRL), already within the action space (:meth:`clip`).
        given: (k,) bool, the agents that act (None: all); the others fly
        built-in for this step (in residual mode: a zero residual).
        """
        loop = self.session.loop
        if not self._started or loop.done:
            raise InputError(f"step: the episode is over ({loop.reason}); call reset()")
        if given is None:
            given = self._all
        elif self.residual:
            actions = np.where(given[:, None], actions, 0.0)
        overrides, u, effort = self._overrides, self._u, self._effort
        effort[:] = 0.0
        act, builtin, index, residual = loop.act, loop.builtin_controls, self.index, self.residual
        trim = self._trim_u
        n = 0
        while n < self.steps_per_action:
            held_controls(builtin, index, actions, residual, given, ACTION_LOW, ACTION_HIGH, trim, u, effort)
            act(overrides)
            n += 1
            if loop.done:
                break
        self.env_steps += 1
        obs = self._observe()
        w = self.weights
        rewards = self._rewards
        stale = finish_step(obs, self._last, effort, n, w.position_weight_per_m, w.control_weight, rewards)
        terminated = loop.done and not loop.ok
        truncated = loop.done and loop.ok
        if terminated:
            rewards -= w.fault_cost(self.scenario.limits.max_separation_m, self.n_env_steps - self.env_steps)
        return StepResult(obs, rewards, terminated, truncated, stale, u)

    def _observe(self) -> np.ndarray:
        """The agents' observations from the telemetry (float64, the internal buffer)."""
        loop = self.session.loop
        out = self._obs
        fill_observations(loop.sim.telemetry.aircraft, self.index, self.leaders, self._trim_v, out)
        rows = loop.sim.telemetry.aircraft
        for j, (i, _L) in enumerate(self._pairs):
            out[j, _REL_V] = rows[i, AC.REL_X_RATE_MPS:AC.REL_Z_RATE_MPS + 1]
        return out

    # ------------------------------------------------------------------ state
    def info(self, j: int, stale: bool = False) -> dict:
        """The info dict of agent j: the loop's state and the built-in autopilot's controls at this observation."""
        loop = self.session.loop
        i = self._idx[j]
        return {"reason": loop.reason, "ok": loop.ok,
                "t_s": float(loop.sim.telemetry.aircraft[i, AC.T_S]),
                "builtin_controls": loop.builtin_controls[i].copy(),
                "controls": self._u[j].copy(),
                "observation_stale": stale}

    def close(self) -> None:
        self.session.close()


assert N_OBS == len(OBS)
