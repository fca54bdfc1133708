"""Fly your own controller in the wake, step by step: :class:`Session`.

::

    import jsbsim_wake as jw
    with jw.Session("refueling", out="run.mcap", duration_s=60) as s:
        obs = s.reset()                    # aircraft name -> Observation
        while not s.done:
            o = obs["receiver"]
            obs = s.step({"receiver": jw.Controls(aileron=0.0, elevator=-0.05, rudder=0.0, throttle=0.7)})
        print(s.reason, s.summary.text())

A session is a thin driver of the one step loop
(:class:`~jsbsim_wake.sim.loop.StepLoop`): the same trim, wake coupling,
built-in autopilots, recording, MAVLink stream and fault handling as
``jsbsim-wake run``.  ``s.step()`` or ``s.step({})`` flies every aircraft
with its built-in autopilot (or the scenario's controller), and gives exactly
the run that ``jsbsim-wake run`` flies.

Faults (divergence, a crashed FDM) never raise out of :meth:`Session.step`:
:attr:`Session.done` becomes true, :attr:`Session.reason` says why, and the
recording is finished with everything up to that moment.
"""

from __future__ import annotations

import os
import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from types import TracebackType

import numpy as np

from jsbsim_wake.control.signals import Controls, TrimPoint
from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.pool import FdmPool
from jsbsim_wake.outputs import check_file
from jsbsim_wake.scenario import Role, Scenario, load_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.observation import Observation
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.sim.summary import RunSummary
from jsbsim_wake.telemetry import AC

Actions = Mapping[str, Controls]


class Session:
    """A scenario that a script drives step by step (see the module docstring).

    scenario: a bundled name, a TOML path, or a loaded :class:`~jsbsim_wake.scenario.Scenario`.
    out: the MCAP recording (None: no recording).  A second :meth:`reset`
        records its episode to ``<stem>-1<suffix>``, the third to ``-2``, ...
    duration_s: simulated seconds of an episode (default: the scenario's).
    wake: the wake coupling on (False: every aircraft flies as if solo).
    record_rate_hz: decimate the recording (must divide the step rate).
    mavlink: a pymavlink connection string (``"udpout:127.0.0.1:14550"``)
        or a :class:`~jsbsim_wake.mavlink.config.MavlinkConfig`; streaming
        paces the session at ``speed`` (default 1).
    foxglove: serve the session live to Foxglove: ``True`` (127.0.0.1:8765),
        ``"[HOST:]PORT"`` (loopback only, unless a
        :class:`~jsbsim_wake.live.LiveConfig` with ``allow_remote`` is given);
        paces the session at ``speed`` (default 1).
    speed: wall-clock pacing factor (None: as fast as possible).
    solo: when an episode flies its solo run, the reference of the summary's
        "against solo" (:class:`~jsbsim_wake.sim.solo.SoloMode` or its value:
        ``"auto"``, the default, in turbulence only; ``"flown"``; ``"constant"``).
        The solo run is flown when the episode ends by itself or by
        :meth:`close` (not on a :meth:`reset` or an exception); an aircraft the
        caller flew through :meth:`step` flies the built-in autopilot in it.
    """

    def __init__(self, scenario: str | os.PathLike[str] | Scenario, *, out: str | os.PathLike[str] | None = None,
                 duration_s: float | None = None, wake: bool = True, record_rate_hz: float | None = None,
                 mavlink=None, foxglove=None, speed: float | None = None, verbose: bool = False,
                 solo: SoloMode | str = SoloMode.AUTO) -> None:
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(os.fspath(scenario))
        try:
            solo = SoloMode(solo)
        except ValueError:
            raise InputError(f"solo: must be one of {', '.join(m.value for m in SoloMode)}, got {solo!r}") from None
        stream = _mavlink_config(mavlink)
        live = _live_config(foxglove)
        if speed is None and (stream is not None or live is not None):
            speed = 1.0
        # the output is checked before anything flies, as the command line does (permission bits are
        # not enough: root passes them, and /proc refuses files whatever they say)
        self._out = None if out is None else check_file(out, "out")
        # episodes after the first fly the FDMs of the one before, reset bit for bit to a fresh load
        self._fdms = FdmPool()
        self._options = RunOptions(duration_s=duration_s, wake=wake, out_path=self._out,
                                   record_rate_hz=record_rate_hz, stream=stream, speed=speed, verbose=verbose,
                                   live=live, fdm_pool=self._fdms, solo=solo)
        self.names: tuple[str, ...] = tuple(a.name for a in self.scenario.aircraft)
        self._index = {n: i for i, n in enumerate(self.names)}
        self._episode = 0
        self._loop: StepLoop | None = None
        # validate everything now (bad input is an InputError before anything runs)
        self._loop = StepLoop(self.scenario, self._options)
        self._fresh = True

    # ------------------------------------------------------------ episodes
    def reset(self, seed: int | None = None, *, starts: Mapping[str, Sequence[float]] | None = None
              ) -> dict[str, Observation]:
        """Trim every aircraft and return the first observations.

        ``seed`` replaces the scenario's turbulence seed for this episode (the
        same seed gives the same episode bit for bit: an episode flies the
        previous episode's FDMs reset exactly to a fresh load's state, see
        :class:`~jsbsim_wake.jsbsim_io.pool.FdmPool`, or loads new ones after
        a fault).  ``starts`` (trailer name -> offset from its leader, x
        behind, y right, z down, in the trailer's ``unit``) replaces those
        trailers' ``start`` for this episode only: they are placed and trimmed
        there, and their script is unchanged.  A reset while an episode runs
        ends it ("reset").  A session served live to Foxglove flies one
        episode (its server keeps the port for its clients a moment after the
        episode).
        """
        assert self._loop is not None
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            raise InputError(f"seed: must be an integer >= 0, got {seed!r}")
        scenario = self.scenario if starts is None else self._with_starts(starts)
        if not self._fresh or scenario is not self.scenario:
            if self._options.live is not None and not self._fresh:
                raise InputError("reset: a session served live to Foxglove flies one episode; "
                                 "open a new Session for the next")
            # a healthy episode's FDMs fly the next one (a faulted one's were dropped when it stopped);
            # the loop built for validation and never started hands its FDMs on the same way
            self._loop.interrupt("reset", fdms_reusable=True)
            if not self._fresh:
                self._episode += 1
            self._loop = StepLoop(scenario, self._episode_options())
        self._fresh = False
        self._loop.start(seed=None if seed is None else int(seed))
        return self._observations()

    def _with_starts(self, starts: Mapping[str, Sequence[float]]) -> Scenario:
        """The scenario with these trailers' starts replaced (InputError naming a bad one)."""
        if not isinstance(starts, Mapping):
            raise InputError(f"starts: must map trailer names to offsets, got {type(starts).__name__}")
        by_name = {a.name: a for a in self.scenario.aircraft}
        replaced = {}
        for name, offset in starts.items():
            a = by_name.get(name)
            if a is None or a.role is not Role.TRAILER:
                what = "is a leader" if a is not None else "is not an aircraft of the scenario"
                raise InputError(f"starts: {name!r} {what}; only a trailer has a start")
            try:
                xyz = tuple(float(c) for c in offset)
            except (TypeError, ValueError):
                raise InputError(f"starts[{name!r}]: must be three numbers, got {offset!r}") from None
            if len(xyz) != 3 or not all(math.isfinite(c) for c in xyz):
                raise InputError(f"starts[{name!r}]: must be three finite numbers, got {offset!r}")
            replaced[name] = replace(a, start=xyz)
        return replace(self.scenario, aircraft=tuple(replaced.get(a.name, a) for a in self.scenario.aircraft))

    def _episode_options(self) -> RunOptions:
        if self._out is None or self._episode == 0:
            return self._options
        out = self._out.with_name(f"{self._out.stem}-{self._episode}{self._out.suffix}")
        return replace(self._options, out_path=out)

    def step(self, actions: Actions | None = None) -> dict[str, Observation]:
        """Fly one step.  ``actions``: aircraft name -> :class:`Controls`; the others fly built-in."""
        loop = self._require_started()
        if loop.done:
            raise InputError(f"step: the episode is over ({loop.reason}); call reset()")
        overrides = None
        if actions:
            overrides = {}
            index = self._index
            for name, c in actions.items():
                i = index.get(name)
                if i is None:
                    raise InputError(f"step: no aircraft named {name!r} (aircraft: {', '.join(self.names)})")
                if not isinstance(c, Controls):
                    raise InputError(f"step: the action for {name!r} must be Controls, got {type(c).__name__}")
                overrides[i] = (c.aileron, c.elevator, c.rudder, c.throttle)
        loop.act(overrides)
        return self._observations()

    def act(self, controls: Mapping[int, np.ndarray] | None = None) -> None:
        """Fly one step without building observations: the fast path of the RL environments.

        ``controls``: aircraft index (scenario order) -> a row of normalised
        controls (columns :class:`~jsbsim_wake.control.layout.CTL`), copied when
        the step flies; the others fly built-in, as in :meth:`step`.  Read the
        state from :attr:`telemetry` and :attr:`builtin_controls` afterwards.
        Once the episode is over this does nothing (see :attr:`done`).
        """
        self._require_started().act(controls)

    def end(self, reason: str) -> None:
        """End the episode now with this stated reason (recorded, not ok); its FDMs fly the next episode.

        For a caller whose own limits end an episode (the RL environments'
        terminations); a fault of the run ends it by itself.  Does nothing once
        the episode is over.
        """
        if not isinstance(reason, str) or not reason:
            raise InputError(f"end: the reason must be a non-empty string, got {reason!r}")
        self._require_started().interrupt(reason, fdms_reusable=True)

    def _observations(self) -> dict[str, Observation]:
        loop = self._require_started()
        tel = loop.sim.telemetry
        rows = tel.aircraft.copy()
        builtin = loop.builtin_controls.copy()
        out = {}
        for i, name in enumerate(self.names):
            rate = None if tel.leader_index[i] < 0 else rows[i, AC.REL_X_RATE_MPS:AC.REL_Z_RATE_MPS + 1].copy()
            out[name] = Observation(name, rows[i], builtin[i], rate)
        return out

    def _require_started(self) -> StepLoop:
        if self._loop is None or self._fresh:
            raise InputError("step: call reset() first")
        return self._loop

    # -------------------------------------------------------------- state
    @property
    def done(self) -> bool:
        """True once the episode has ended (completed or stopped by a fault)."""
        return self._loop is not None and self._loop.done

    @property
    def reason(self) -> str:
        """Why the episode ended ("completed", "diverged: ...", ...), or its state."""
        return "not started" if self._loop is None else self._loop.reason

    @property
    def ok(self) -> bool:
        return self._loop is not None and self._loop.ok

    @property
    def t_s(self) -> float:
        """Simulation time of the current observations (JSBSim's clock, as recorded), s."""
        if self._loop is None or self._fresh:
            return 0.0
        return float(self._loop.sim.telemetry.aircraft[0, AC.T_S])

    @property
    def trim(self) -> dict[str, TrimPoint]:
        """Each aircraft's trim point of this episode: name -> :class:`~jsbsim_wake.control.signals.TrimPoint`.

        The normalised controls JSBSim's trim found (``elevator``, ``aileron``,
        ``rudder``, ``throttle``; the pitch trim itself stays in JSBSim's
        ``fcs/pitch-trim-cmd-norm``, so ``elevator`` is usually 0), the true
        airspeed (m/s), altitude (m, JSBSim's height above sea level), pitch
        and angle of attack (rad).  Known once :meth:`reset` has trimmed.
        """
        trims = getattr(self._loop, "trims", None) if self._loop is not None and not self._fresh else None
        if trims is None:
            raise InputError("trim: call reset() first (the trim happens there)")
        return dict(trims)

    @property
    def telemetry(self) -> np.ndarray:
        """The sensed step's state of every aircraft, shape (n, len(AC)), columns :class:`~jsbsim_wake.telemetry.AC`.

        SI units and the frames the columns name.  A live view: the next step
        overwrites it (copy what you keep).
        """
        return self._require_started().sim.telemetry.aircraft

    @property
    def builtin_controls(self) -> np.ndarray:
        """What the built-in autopilots would fly at the sensed step, shape (n, N_CTRL), columns CTL (a live view)."""
        return self._require_started().builtin_controls

    @property
    def steps(self) -> int:
        """Steps flown in this episode."""
        return 0 if self._loop is None or self._fresh else self._loop.steps

    @property
    def n_steps(self) -> int:
        """Steps of a whole episode (its duration over the step)."""
        assert self._loop is not None
        return self._loop.n_steps

    @property
    def spans_m(self) -> dict[str, float]:
        """Each aircraft's wing span, m (the scenario's ``geometry.span_m``, else the model's): name -> span."""
        assert self._loop is not None
        return dict(self._loop.spans_m)

    @property
    def summary(self) -> RunSummary | None:
        """The episode's summary once it is done."""
        return None if self._loop is None else self._loop.summary

    @property
    def fdm_pool(self) -> FdmPool:
        """The FDMs kept between episodes (``loaded`` and ``reused`` count them)."""
        return self._fdms

    @property
    def loop(self) -> StepLoop:
        """The step loop itself (its co-simulation, telemetry and outputs)."""
        assert self._loop is not None
        return self._loop

    def close(self) -> RunSummary | None:
        """End the episode (if running: "stopped by the caller") and close the outputs."""
        if self._loop is None:
            return None
        if self._fresh:
            self._loop.interrupt("closed before reset")
            return self._loop.summary
        return self._loop.finish()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._loop is None:
            return
        if isinstance(exc, KeyboardInterrupt):
            self._loop.interrupt("interrupted")
        elif exc is not None:
            self._loop.interrupt(f"error: {type(exc).__name__}: {exc}")
        self.close()


def _mavlink_config(mavlink):
    if mavlink is None:
        return None
    if isinstance(mavlink, str):
        from jsbsim_wake.mavlink.endpoint import parse_endpoint
        from jsbsim_wake.mavlink.config import MavlinkConfig
        return MavlinkConfig(endpoint=parse_endpoint(mavlink))
    return mavlink


def _live_config(foxglove):
    if foxglove is None or foxglove is False:
        return None
    from jsbsim_wake.live.config import LiveConfig, parse_live
    if isinstance(foxglove, LiveConfig):
        return foxglove
    if foxglove is True:
        return parse_live(None, option="foxglove")
    return parse_live(str(foxglove), option="foxglove")
