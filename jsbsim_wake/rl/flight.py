"""One task flown by k learning agents (trailers) at ``agent_hz``; every other aircraft flies built-in.

The core that :class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv` (one agent)
and :class:`~jsbsim_wake.rl.parallel_env.StationKeepingParallelEnv` (one
agent per trailer) share.  It drives a :class:`~jsbsim_wake.session.Session`
through its public API only (the one step loop, with its trim, wake
coupling, recording and fault handling): an environment step holds the
agents' actions over ``steps_per_action`` simulation steps
(:meth:`Session.act <jsbsim_wake.session.Session.act>`), then builds the
observations, rewards and terminations once, from the session's telemetry
(:mod:`~jsbsim_wake.rl.kernels`).

Residual mode: at every simulation step the controls flown are the built-in
autopilot's controls of that step plus the authority times the held
action, clipped to the control ranges.  A zero residual therefore flies
exactly the built-in run.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.control.layout import CTL
from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.rl.info import InfoLevel
from jsbsim_wake.rl.kernels import (N_TRIM, TRIM, clip_actions, fill_observations, held_controls,
                                    reward_terms, scale_observations)
from jsbsim_wake.rl.layout import (CONTROL_HIGH, CONTROL_LOW, ERR_INT_TAU_S, N_OBS, OBS, OBS_BOUND, OBS_DTYPE,
                                   OBS_SCALE, ActionMode, authority_array)
from jsbsim_wake.rl.render import render_frame
from jsbsim_wake.rl.reward import TERM, TERM_NAMES, RewardWeights
from jsbsim_wake.rl.tasks import Task
from jsbsim_wake.rl.termination import EpisodeLimits, Termination, classify_fault
from jsbsim_wake.scenario import Role
from jsbsim_wake.session import Session
from jsbsim_wake.sim.observation import N_CTRL
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.telemetry import AC

#: turbulence seeds are drawn below this (JSBSim adds the aircraft index to the seed)
SEED_LIMIT = 2**31 - 1024


@dataclass
class StepResult:
    """What one environment step gives, per agent (rows in agent order)."""

    observations: np.ndarray    #: (k, N_OBS) float32, scaled and clipped (the flight's buffer)
    rewards: np.ndarray         #: (k,) (the flight's buffer)
    terminated: bool            #: a termination ended the episode (:attr:`Flight.termination` says which)
    truncated: bool             #: the episode reached its duration
    stale: bool                 #: a state was not finite: those values repeat the last finite ones


def steps_per_action(agent_hz: float, dt_s: float) -> int:
    """Simulation steps per agent decision; InputError unless ``agent_hz`` divides the step rate."""
    step_hz = 1.0 / dt_s
    if isinstance(agent_hz, bool) or not isinstance(agent_hz, (int, float)) or not math.isfinite(agent_hz) \
            or not 0 < agent_hz <= step_hz * (1 + 1e-9):
        raise InputError(f"agent_hz: must be a number in (0, {step_hz:g}] (the step rate), got {agent_hz!r}")
    n = round(step_hz / agent_hz)
    if abs(n * agent_hz * dt_s - 1.0) > 1e-9:
        raise InputError(f"agent_hz: must divide the step rate {step_hz:g} Hz "
                         f"(e.g. {step_hz:g}, {step_hz / 4:g}, {step_hz / 6:g}, {step_hz / 12:g}), "
                         f"got {agent_hz!r}")
    return n


class Flight:
    """k agents flying trailers of one task (see the module docstring).

    agents: trailer names (None: the task's stations' trailers, or every
    trailer of a scripted task).  residual: the action mode.  authority:
    one number or one per control column in (0, 1] (None: the task's
    default for the mode).  agent_hz, reward, limits: None takes the task's.
    """

    def __init__(self, task: Task, agents: Sequence[str] | None, *, residual: bool = False,
                 agent_hz: float | None = None, authority=None, reward: RewardWeights | dict | None = None,
                 limits: EpisodeLimits | None = None, out: str | os.PathLike[str] | None = None,
                 wake: bool = True, record_rate_hz: float | None = None) -> None:
        if not isinstance(residual, bool):
            raise InputError(f"residual: must be true or false, got {residual!r}")
        self.task = task
        # an environment reports nothing against solo: no solo run after an episode
        self.session = Session(task.build_scenario(), out=out, wake=wake, record_rate_hz=record_rate_hz,
                               solo=SoloMode.CONSTANT)
        sc = self.scenario = self.session.scenario
        trailers = [a.name for a in sc.aircraft if a.role is Role.TRAILER]
        if agents is None:
            agents = list(task.agents) or trailers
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
        self.mode = ActionMode.RESIDUAL if residual else ActionMode.ABSOLUTE
        self.residual = residual
        if authority is None:
            authority = task.authority_residual if residual else task.authority_absolute
        self.authority = authority_array(authority)
        self.weights = task.reward if reward is None else RewardWeights.coerce(reward)
        self.limits = task.limits if limits is None else limits
        if not isinstance(self.limits, EpisodeLimits):
            raise InputError(f"limits: must be an EpisodeLimits, got {type(self.limits).__name__}")
        self.agent_hz = float(task.agent_hz if agent_hz is None else agent_hz)
        self.steps_per_action = steps_per_action(self.agent_hz if agent_hz is None else agent_hz, sc.dt_s)
        self.period_s = self.steps_per_action * sc.dt_s
        self._int_decay = math.exp(-self.period_s / ERR_INT_TAU_S)
        self.n_sim_steps = self.session.n_steps
        #: environment steps of a full episode
        self.n_env_steps = -(-self.n_sim_steps // self.steps_per_action)
        self.env_steps = 0
        k = len(agents)
        self._si = np.zeros((k, N_OBS))
        self._last_si = np.zeros((k, N_OBS))
        self._obs = np.zeros((k, N_OBS), dtype=OBS_DTYPE)
        self._terms = np.zeros((k, len(TERM)))
        self._rewards = np.zeros(k)
        self._actions = np.zeros((k, N_CTRL))
        self._previous = np.zeros((k, N_CTRL))
        self._cmd_prev = np.zeros((k, 3))
        self._err_int = np.zeros((k, 3))
        self._trim = np.zeros((k, N_TRIM))
        self._trim_u = np.zeros((k, N_CTRL))
        self._sq_error = np.zeros(k)
        self._all = np.ones(k, dtype=bool)
        self._given = self._all
        #: the controls the agents fly at the current simulation step (k, N_CTRL), columns CTL
        self._u = np.zeros((k, N_CTRL))
        # the loop copies the rows when it acts: the views follow _u
        self._overrides = {int(i): self._u[j] for j, i in enumerate(self.index)}
        self._started = False
        # what a rendered frame needs: the formation leader, every aircraft's leader, the spans
        self._leader_of = [-1 if a.leader is None else sc.index(a.leader) for a in sc.aircraft]
        lead = int(self.index[0])
        while self._leader_of[lead] >= 0:
            lead = self._leader_of[lead]
        self._lead = lead
        spans = self.session.spans_m
        self._spans = [spans[a.name] for a in sc.aircraft]
        self.termination: Termination | None = None
        self.starts: dict[str, tuple[float, float, float]] | None = None

    # ---------------------------------------------------------------- episodes
    def reset(self, rng: np.random.Generator) -> np.ndarray:
        """Start an episode: its start offsets and turbulence seed drawn from ``rng``.

        Returns the first observations (k, N_OBS), float32, the flight's buffer.
        """
        self.starts = self.task.draw_starts(rng)
        seed = int(rng.integers(0, SEED_LIMIT))
        s = self.session
        s.reset(seed=seed, starts=self.starts)
        if s.done:
            raise RunFault(f"the episode could not start: {s.reason}")
        trims = s.trim
        for j, name in enumerate(self.names):
            t = trims[name]
            self._trim[j, TRIM.THETA_RAD], self._trim[j, TRIM.ALPHA_RAD] = t.theta_rad, t.alpha_rad
            self._trim[j, TRIM.AIRSPEED_MPS] = t.airspeed_mps
            u = self._trim_u[j]
            u[CTL.AILERON], u[CTL.ELEVATOR], u[CTL.RUDDER], u[CTL.THROTTLE] = \
                t.aileron, t.elevator, t.rudder, t.throttle
        self._u[:] = s.builtin_controls[self.index]
        self._previous[:] = 0.0
        self._err_int[:] = 0.0
        self._sq_error[:] = 0.0
        self._given = self._all
        self.env_steps = 0
        self.termination = None
        self._observe(0.0)
        if not np.isfinite(self._si).all():
            raise RunFault("the episode could not start: the first observation is not finite")
        self._last_si[:] = self._si
        scale_observations(self._si, self._last_si, OBS_SCALE, OBS_BOUND, self._obs)
        self._started = True
        return self._obs

    def clip(self, actions: np.ndarray) -> np.ndarray:
        """Actions (k, N_CTRL) clipped to [-1, 1], into the step's buffer; InputError if not finite."""
        a = np.asarray(actions, dtype=float)
        if a.shape != self._actions.shape:
            raise InputError(f"action: must have shape {self._actions.shape}, got {a.shape}")
        if not clip_actions(a, self._actions):
            raise InputError(f"action: must be finite, got {a.tolist()}")
        return self._actions

    def step(self, actions: np.ndarray, given: np.ndarray | None = None) -> StepResult:
        """One environment step.

        actions: (k, N_CTRL), already within [-1, 1] (:meth:`clip`).
        given: (k,) bool, the agents that act (None: all); the others fly
        built-in for this step (their action counts as 0).
        """
        s = self.session
        if not self._started or s.done:
            raise InputError(f"step: the episode is over ({s.reason}); call reset()")
        given = self._all if given is None else given
        self._given = given
        act, builtin, u, overrides = s.act, s.builtin_controls, self._u, self._overrides
        index, residual, authority, trim_u = self.index, self.residual, self.authority, self._trim_u
        n = 0
        while n < self.steps_per_action:
            held_controls(builtin, index, actions, residual, given, authority, CONTROL_LOW, CONTROL_HIGH,
                          trim_u, u)
            act(overrides)
            n += 1
            if s.done:
                break
        self.env_steps += 1
        self._observe(self.period_s if n == self.steps_per_action else n * self.scenario.dt_s, actions, given)
        stale = scale_observations(self._si, self._last_si, OBS_SCALE, OBS_BOUND, self._obs)
        w = self.weights
        rewards, terms = self._rewards, self._terms
        reward_terms(self._si, actions, self._previous, given, w.position, w.velocity, w.action, w.smooth,
                     w.position_scale_m, w.velocity_scale_mps, terms, rewards)
        for j in range(len(self.names)):
            self._previous[j] = actions[j] if given[j] else 0.0
        si = self._si
        e2 = si[:, OBS.ERR_X_M] ** 2 + si[:, OBS.ERR_Y_M] ** 2 + si[:, OBS.ERR_Z_M] ** 2
        self._sq_error += e2
        termination = None
        if s.done:
            if not s.ok:
                termination = classify_fault(s.reason)
        else:
            lim = self.limits
            for j in range(len(self.names)):
                error = math.sqrt(e2[j])
                kind = lim.check(error, si[j, OBS.PHI_RAD], si[j, OBS.THETA_ERR_RAD])
                if kind is not None:
                    termination = kind
                    s.end(f"{lim.reason(kind, error, si[j, OBS.PHI_RAD], si[j, OBS.THETA_ERR_RAD])} "
                          f"({self.names[j]}, t = {s.t_s:.2f} s)")
                    break
        self.termination = termination
        if termination is not None:
            penalty = w.fault_cost(self.n_env_steps - self.env_steps)
            terms[:, TERM.FAULT] = -penalty
            rewards -= penalty
        terminated = termination is not None
        truncated = s.done and not terminated
        return StepResult(self._obs, rewards, terminated, truncated, stale)

    def _observe(self, period_s: float, actions: np.ndarray | None = None, given: np.ndarray | None = None
                 ) -> None:
        last = self._previous if actions is None else actions
        if given is not None and not given.all():
            last = np.where(given[:, None], actions, 0.0)
        fill_observations(self.session.telemetry, self.index, self.leaders, self._trim, self._cmd_prev,
                          period_s, self._int_decay if period_s > 0 else 1.0, self._err_int, last, self._u,
                          self._trim_u, self._si)

    # ------------------------------------------------------------------ state
    @property
    def observations(self) -> np.ndarray:
        """The last observations, scaled and clipped (k, N_OBS) float32 (the buffer)."""
        return self._obs

    @property
    def observations_si(self) -> np.ndarray:
        """The last observations in SI units (k, N_OBS), OBS columns, unscaled (the buffer)."""
        return self._si

    def rms_error_m(self, j: int) -> float:
        """RMS station error of agent j over the environment steps of this episode so far, m (NaN before one)."""
        return math.sqrt(self._sq_error[j] / self.env_steps) if self.env_steps else math.nan

    def info(self, j: int, stale: bool = False, level: InfoLevel = InfoLevel.FULL) -> dict:
        """The info dict of agent j at ``level`` (:mod:`~jsbsim_wake.rl.info`; the environments' docstrings)."""
        s = self.session
        si = self._si[j]
        error = math.sqrt(si[OBS.ERR_X_M] ** 2 + si[OBS.ERR_Y_M] ** 2 + si[OBS.ERR_Z_M] ** 2)
        if level is InfoLevel.SLIM:
            info: dict = {"t_s": s.t_s, "station_error_m": error, "rms_error_m": self.rms_error_m(j)}
            if s.done:
                info["termination"] = None if self.termination is None else self.termination.value
                info["reason"] = s.reason
        else:
            i = int(self.index[j])
            info = {"reason": s.reason, "ok": s.ok, "t_s": s.t_s,
                    "termination": None if self.termination is None else self.termination.value,
                    "observation_si": si.copy(),
                    "station_error_m": error,
                    "rms_error_m": self.rms_error_m(j),
                    "reward_terms": dict(zip(TERM_NAMES, self._terms[j].tolist())),
                    "builtin_controls": s.builtin_controls[i].copy(),
                    "controls": self._u[j].copy(),
                    "observation_stale": stale}
        if self.env_steps == 0 and self.starts is not None:
            info["start"] = self.starts.get(self.names[j])
        return info

    def render(self, track_m: np.ndarray | None = None) -> np.ndarray:
        """The current frame, (200, 600, 3) uint8 (:func:`~jsbsim_wake.rl.render.render_frame`).

        track_m: the first agent's recent errors from its station (m, 3), oldest first.
        """
        if not self._started:
            raise InputError("render: call reset() first")
        return render_frame(self.session.telemetry, self._lead, self._leader_of, self.index.tolist(),
                            self.leaders.tolist(), self._spans, track_m)

    def close(self) -> None:
        self.session.close()


assert N_OBS == len(OBS)
assert OBS.LAST_THROTTLE - OBS.LAST_AILERON + 1 == N_CTRL and OBS.CTL_THROTTLE - OBS.CTL_AILERON + 1 == N_CTRL
