"""Gymnasium: one agent flies one trailer of a task in the wake, :class:`StationKeepingEnv`.

::

    import gymnasium
    import jsbsim_wake.rl   # registers the ids (or name the module in the id, see registration)
    env = gymnasium.make("jsbsim_wake/StationKeeping-v0")             # the formation task
    env = gymnasium.make("jsbsim_wake/RefuelingContact-v0", residual=True)

Observation, action and reward: :mod:`jsbsim_wake.rl.layout` (:class:`~jsbsim_wake.rl.layout.OBS`),
:mod:`jsbsim_wake.rl.reward`; the tasks: :mod:`jsbsim_wake.rl.tasks`; terminations:
:mod:`jsbsim_wake.rl.termination`.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.rl.flight import Flight
from jsbsim_wake.rl.info import InfoLevel
from jsbsim_wake.rl.layout import OBS, action_space, observation_space
from jsbsim_wake.rl.render import TRACK_S, render_frame
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.rl.tasks import Task, resolve_task
from jsbsim_wake.rl.termination import EpisodeLimits
from jsbsim_wake.scenario import Role, Scenario
from jsbsim_wake.sim.observation import N_CTRL

RENDER_MODES = ("rgb_array",)


#: the task options an environment's keywords may change (:meth:`~jsbsim_wake.rl.tasks.Task.with_options`)
TASK_OPTIONS = ("duration_s", "turbulence_severity", "start_spread")


def task_with_overrides(task: Task, options: Mapping[str, Any]) -> Task:
    """``task`` with the environments' keyword overrides (:data:`TASK_OPTIONS`) applied; None keeps the
    task's value, an unknown keyword is an :class:`InputError` naming it."""
    changes: dict[str, Any] = {}
    for key, value in options.items():
        if key not in TASK_OPTIONS:
            raise InputError(f"{key}: not an option of the environment (task options: {', '.join(TASK_OPTIONS)})")
        if value is not None:
            changes[key] = tuple(value) if key == "start_spread" else value
    return task.with_options(**changes) if changes else task


def first_trailer(task: Task) -> str:
    sc = task.build_scenario()
    name = next((a.name for a in sc.aircraft if a.role is Role.TRAILER), None)
    if name is None:
        raise InputError(f"aircraft: scenario {sc.name!r} has no trailer for an agent to fly")
    return name


def check_render_mode(render_mode: str | None) -> str | None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise InputError(f"render_mode: must be one of {', '.join(RENDER_MODES)} or None, got {render_mode!r} "
                         "(watch a flight live with out= in Foxglove, or a Session with mavlink=)")
    return render_mode


class StationKeepingEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """Hold a trailer on its station behind its leader, in the leader's wake.

    task: a bundled task name (``station-keeping``, ``refueling-contact``,
        ``echelon``; :mod:`~jsbsim_wake.rl.tasks`) or a
        :class:`~jsbsim_wake.rl.tasks.Task` (default ``station-keeping``).
    scenario: instead of a task, a bundled scenario name, TOML path or
        :class:`~jsbsim_wake.scenario.Scenario` flown as written (its own
        script, start and duration).
    aircraft: the trailer the agent flies (default: the task's first);
        every other aircraft flies its built-in autopilot.
    residual: the action is a residual around the built-in autopilot's
        controls of every simulation step (False: around the trim, no
        autopilot); :mod:`~jsbsim_wake.rl.layout`.
    authority: the action's authority, one number or one per control column,
        in (0, 1] (default: the task's for the mode).
    agent_hz: decisions per simulated second (default: the task's); must
        divide the 120 Hz step rate.  The action is held over the simulation
        steps in between.
    duration_s, turbulence_severity, start_spread: override the task's.
    reward: :class:`~jsbsim_wake.rl.reward.RewardWeights` or a mapping of
        its fields (default: the task's).
    limits: :class:`~jsbsim_wake.rl.termination.EpisodeLimits` (default:
        the task's).
    out: record every episode to MCAP: the first to ``out``, the next to
        ``<stem>-1<suffix>``, ``-2``, ... (None: no recording).
    wake: the wake coupling on (False: as if solo).
    render_mode: None or ``"rgb_array"`` (:mod:`~jsbsim_wake.rl.render`;
        ``metadata["render_fps"]`` is ``agent_hz``, a frame per step).
    info: ``"full"`` (default, the keys below) or ``"slim"`` (three floats
        per step, the termination and reason at an episode's end: for
        vector environments; :mod:`~jsbsim_wake.rl.info`).

    ``reset(seed=s)`` seeds the environment's generator, from which each
    episode's start offsets and turbulence seed are drawn; every episode
    flies FDMs reset exactly to a fresh load, so the same seed gives the same
    episode bit for bit.

    ``info`` (full): ``reason`` (the run's: "running", "completed", "diverged: ...",
    "terminated: station lost ..."), ``ok``, ``t_s`` (simulation time, s),
    ``termination`` (None, or a :class:`~jsbsim_wake.rl.termination.Termination`
    value: "station_lost", "upset", "stall", "crash", "separation", ...),
    ``observation_si`` (the observation unscaled, SI, OBS columns),
    ``station_error_m`` (|e|), ``rms_error_m`` (RMS of |e| over this
    episode's steps so far), ``reward_terms`` (the reward's terms by name,
    summing to the reward), ``builtin_controls`` (the built-in autopilot's
    controls at this observation, CTL columns), ``controls`` (those flown
    at the last simulation step), ``observation_stale`` (a state was not
    finite; those values repeat the last finite ones); at reset ``start``
    (the start offset drawn, the trailer's unit).
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 20}

    def __init__(self, task: str | Task | None = None, *,
                 scenario: str | os.PathLike[str] | Scenario | None = None, aircraft: str | None = None,
                 residual: bool = False, authority=None, agent_hz: float | None = None,
                 reward: RewardWeights | dict | None = None, limits: EpisodeLimits | None = None,
                 out: str | os.PathLike[str] | None = None, wake: bool = True,
                 render_mode: str | None = None, info: InfoLevel | str = InfoLevel.FULL,
                 **task_options: Any) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.info_level = InfoLevel.coerce(info)
        if aircraft is not None and not isinstance(aircraft, str):
            raise InputError(f"aircraft: must be a trailer's name, got {aircraft!r}")
        t = task_with_overrides(resolve_task(task, scenario, "station-keeping"), task_options)
        if aircraft is None:
            # one agent: the task's first trailer (a scenario flown as written: its first trailer);
            # every other aircraft flies built-in
            aircraft = t.agents[0] if t.agents else first_trailer(t)
        self._flight = Flight(t, [aircraft], residual=residual, agent_hz=agent_hz, authority=authority,
                              reward=reward, limits=limits, out=out, wake=wake)
        self.task = t
        self.aircraft = self._flight.names[0]
        self.residual = residual
        self.agent_hz = self._flight.agent_hz
        self.observation_space = observation_space()
        self.action_space = action_space()
        self.metadata = {**type(self).metadata, "render_fps": self.agent_hz}
        self._track: deque[np.ndarray] = deque(maxlen=max(2, int(round(TRACK_S * self.agent_hz))))

    @property
    def flight(self) -> Flight:
        """The shared core (its :class:`~jsbsim_wake.session.Session`)."""
        return self._flight

    @property
    def session(self):
        """The :class:`~jsbsim_wake.session.Session` that flies the episodes."""
        return self._flight.session

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode (see the class docstring); ``options`` are not used."""
        super().reset(seed=seed)
        obs = self._flight.reset(self.np_random)
        self._track.clear()
        self._remember_track()
        return obs[0].copy(), self._flight.info(0, level=self.info_level)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold ``action`` (CTL columns, [-1, 1]) for one agent period; see the class docstring."""
        a = np.asarray(action, dtype=float)
        if a.shape != (N_CTRL,):
            raise InputError(f"action: must have shape ({N_CTRL},) (aileron, elevator, rudder, throttle), "
                             f"got {a.shape}")
        r = self._flight.step(self._flight.clip(a.reshape(1, N_CTRL)))
        self._remember_track()
        return (r.observations[0].copy(), float(r.rewards[0]), r.terminated, r.truncated,
                self._flight.info(0, r.stale, self.info_level))

    def _remember_track(self) -> None:
        # the rendered frame's trail; nothing to keep for an environment that never renders
        if self.render_mode is not None:
            self._track.append(self._flight.observations_si[0, OBS.ERR_X_M:OBS.ERR_Z_M + 1].copy())

    def render(self) -> np.ndarray | None:
        """The current frame (``render_mode="rgb_array"``), (200, 600, 3) uint8; None without a render mode."""
        if self.render_mode is None:
            gymnasium.logger.warn("render: the environment was made without render_mode (use 'rgb_array')")
            return None
        return self._flight.render(np.array(self._track))

    def close(self) -> None:
        self._flight.close()
        super().close()
