"""The one step loop: ``run``, ``bench``, sweeps, :class:`~jsbsim_wake.session.Session` and the RL environments all step here.

A step is split where the controls are decided, so that the caller's own
controller can fly in the wake::

    sense   read every state -> wake bridge (effective wind and rates, the
            telemetry) -> script commands -> built-in autopilots (their
            controls, not yet written)
            ... the caller may look at the observations and decide controls ...
    act     write the controls (the caller's where given, else the built-in
            autopilot's) -> record, stream -> statistics and fault checks ->
            write the wake into JSBSim -> run every FDM once -> pace

:meth:`StepLoop.start` trims and senses the first step; every :meth:`act`
ends by sensing the next one.  :meth:`run` is ``start`` then ``act`` until
done, with no overrides: exactly what ``jsbsim-wake run`` flies.

Everything bad input can break is checked in ``__init__``, before anything
runs or is written (:class:`~jsbsim_wake.errors.InputError`); the scenario's
controller factories, which need the trim, are called by :meth:`start` before
any output opens, and one that fails is an InputError too.  A fault during
the run (trim failure, divergence, a crashed FDM, a user's controller that
raises or returns bad controls: :class:`~jsbsim_wake.errors.ControllerFault`)
never escapes: the loop stops cleanly, states the reason in :attr:`reason`
(and an exception's traceback in :attr:`traceback`), finishes the recording
and sets :attr:`done`.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from datetime import datetime, timezone
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from jsbsim_wake.control import load_gains
from jsbsim_wake.control.trim import capture_trim
from jsbsim_wake.control.signals import Controls
from jsbsim_wake.errors import ControllerFault, InputError, RunFault, WakeError
from jsbsim_wake.jsbsim_io.loader import find_model, load_model
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.wind import level_velocities_ned
from jsbsim_wake.mavlink.params import ParamChange
from jsbsim_wake.record.metadata import LogLevel
from jsbsim_wake.scenario import Role, Scenario, Turbulence, WakeMode
from jsbsim_wake.sim.autopilots import BuiltinAutopilots
from jsbsim_wake.outputs import check_file
from jsbsim_wake.sim.controllers import ControllerContext, build_controller, controller_label, load_factory
from jsbsim_wake.physics.geodesy import GeodeticPoint
from jsbsim_wake.sim.engine import AircraftSetup, CoSimulation
from jsbsim_wake.sim.fuel import FuelGauge
from jsbsim_wake.sim.io_layout import pack_controls
from jsbsim_wake.sim.live_params import LiveParameters
from jsbsim_wake.sim.observation import N_CTRL, Observation
from jsbsim_wake.metrics.history import History
from jsbsim_wake.sim.run_summary import RunOptions, model_text
from jsbsim_wake.sim.solo import measure_solo_reference
from jsbsim_wake.sim.summary import RunSummary, summarise
from jsbsim_wake.sim.script import ScriptTables, TrailerScript
from jsbsim_wake.sim.step_kernel import SENSE
from jsbsim_wake.sim.turbulence_stage import turbulence_metadata, turbulence_stage
from jsbsim_wake.telemetry import AC

#: Checks other than NaN (limits, the progress callback) run at this fraction of the steps.
CHECK_EVERY_STEPS = 12

Progress = Callable[[float, float], None]


class StepLoop:
    """One episode of one scenario, stepped by whoever drives it (see the module docstring)."""

    def __init__(self, scenario: Scenario, options: RunOptions = RunOptions(), *,
                 writer=None) -> None:
        self.scenario = scenario
        self.options = options
        self.duration_s = options.duration_s if options.duration_s is not None else scenario.duration_s
        # library errors name the API's arguments; the command line maps them to its flags
        if not (self.duration_s > 0):
            raise InputError(f"duration_s: must be > 0, got {self.duration_s}")
        if options.speed is not None and not options.speed > 0:
            raise InputError(f"speed: must be > 0, got {options.speed}")
        leaders = [a for a in scenario.aircraft if a.role is Role.LEADER]
        if len(leaders) != 1:
            raise InputError(f"aircraft: exactly one leader is supported, got {len(leaders)}")
        try:      # every aircraft trims level at the leader's airspeed in the wind
            level_velocities_ned(leaders[0].airspeed_mps, leaders[0].heading_rad,
                                 scenario.atmosphere.wind_ned_mps)
        except InputError as exc:
            raise InputError(f"atmosphere.{exc}") from None
        self.gains = {}
        search_dir = Path(scenario.source_path).resolve().parent if scenario.source_path else None
        self._factories = {}
        for i, a in enumerate(scenario.aircraft):
            find_model(a.model, scenario.aircraft_dir)   # InputError naming an unknown aircraft
            try:
                self.gains[a.name] = load_gains(a.gains or a.model)
            except InputError as exc:
                raise InputError(f"aircraft[{i}].gains: {exc}") from None
            if a.controller is not None:
                self._factories[i] = load_factory(a.controller, f"aircraft[{i}].controller", search_dir)
        self._controller_labels = {i: controller_label(scenario, i) for i in self._factories}
        self._recorder = None
        self._stream = None
        self.scenario_sysids = {a.name: (a.sysid or i + 1) for i, a in enumerate(scenario.aircraft)}
        self.sysids = tuple(self.scenario_sysids.values())
        if options.stream is not None:
            # validates --sysid against the aircraft now, before anything runs
            self.sysids = options.stream.sysids([a.name for a in scenario.aircraft], self.scenario_sysids)
        if options.out_path is not None:
            from jsbsim_wake.record import recorder
            recorder._check_path(Path(options.out_path))
            check_file(options.out_path, "out_path")   # permission bits are not enough (root, /proc)
            every = recorder._decimation(scenario.dt_s, options.record_rate_hz)
            recorder.visual_decimation(scenario.dt_s, every, options.visual_rate_hz)
        self._live = None
        self._live_process = None
        if options.live is not None:
            # the live server's start-up (SDK, compiled kernel) overlaps the FDM loading
            from jsbsim_wake.live.sink import LiveProcess
            self._live_process = LiveProcess()
        try:
            self._build()
        except BaseException:
            if self._live_process is not None:
                self._live_process.close()
            raise
        self._writer = None
        if options.out_path is not None:
            # take the recorder's writer process now (the CLI started it first thing): its start-up overlaps the trim
            if writer is None:
                from jsbsim_wake.record.process import WriterProcess
                writer = (options.writer_factory or WriterProcess)()
            self._writer = writer
        if options.stream is not None:
            self._stream = options.stream.open_streamer(self.sim.telemetry, self.scenario_sysids,
                                                        self.live_parameters, FuelGauge(self.sim.vehicles))
        # one start time for every sink: live and recorded messages carry the same log times
        self._start_time_utc = datetime.now(timezone.utc)
        if options.live is not None:
            self._open_live()
        n = len(scenario.aircraft)
        #: the built-in autopilots' controls of the step being sensed, (n, N_CTRL), columns CTL
        self.builtin_controls = np.zeros((n, N_CTRL))
        self._controls = np.zeros((n, N_CTRL))
        self.steps = 0
        self.n_steps = int(round(self.duration_s / scenario.dt_s))
        self.done = False
        self.ok = True
        self.reason = "not started"
        self.summary: RunSummary | None = None
        #: full-rate copies of the columns the summary and the metrics need (one entry per step)
        self.history = History(n, self.n_steps, options.history_columns)
        self._not_finite = False
        self.turbulence = None      # the shared field (SharedTurbulence), built by start() (issue 14)
        self._controllers: dict[int, Callable] = {}
        #: steps each aircraft was flown by its scenario controller / by the caller's overrides (Session.step)
        self.controller_steps = [0] * n
        self.caller_steps = [0] * n
        #: the traceback of the exception that stopped the run, if one did (a controller's, a crash's)
        self.traceback: str | None = None
        #: wall time spent in the sensed half of the steps since start (with ``RunOptions.profile``), s
        self.sense_seconds = 0.0
        self._wall0 = time.perf_counter()

    # --------------------------------------------------------------- set-up
    def _build(self) -> None:
        sc = self.scenario
        pool = self.options.fdm_pool
        by_name = {a.name: a for a in sc.aircraft}
        lead = next(a for a in sc.aircraft if a.role is Role.LEADER)
        alt0 = lead.altitude_m if lead.altitude_m is not None else sc.origin_alt_m
        heading = lead.heading_rad
        setups = [AircraftSetup(a.name, a.model, (0.0, 0.0, 0.0), lead.airspeed_mps, heading,
                                role=a.role.value, leader=a.leader, geometry=a.geometry, flaps=a.flaps)
                  for a in sc.aircraft]
        self.sim = CoSimulation(setups, sc.coupling,
                                GeodeticPoint(sc.origin_lat_rad, sc.origin_lon_rad, sc.origin_alt_m),
                                dt_s=sc.dt_s, wake=self.options.wake,
                                path=sc.wake_path if sc.wake is WakeMode.PATH else None,
                                aircraft_dir=sc.aircraft_dir, verbose=self.options.verbose,
                                load=load_model if pool is None else pool.acquire)
        # metres per span of each aircraft: the override, else the model's metrics
        spans = {a.name: a.geometry.get("span_m", P.SPAN_FT.to_si(v.fdm[P.SPAN_FT.name]))
                 for a, v in zip(sc.aircraft, self.sim.vehicles)}
        positions: dict[str, np.ndarray] = {lead.name: np.array([0.0, 0.0, sc.origin_alt_m - alt0])}
        self.script_tables = ScriptTables.build(
            sc.aircraft, {a.name: spans[a.leader] for a in sc.aircraft if a.leader}, lead.airspeed_mps, alt0)
        self.trailer_scripts: dict[str, TrailerScript] = {
            a.name: TrailerScript(self.script_tables, i) for i, a in enumerate(sc.aircraft) if a.leader}

        def place(name: str) -> np.ndarray:
            if name in positions:
                return positions[name]
            cfg = by_name[name]
            off = self.trailer_scripts[name].offsets_m[0]
            base = place(cfg.leader)
            c, s = math.cos(heading), math.sin(heading)
            positions[name] = base + np.array([-c * off[0] - s * off[1], -s * off[0] + c * off[1], off[2]])
            return positions[name]

        for a in sc.aircraft:
            place(a.name)
        self.sim.setups = tuple(replace(st, position_ned_m=tuple(positions[st.name]))  # type: ignore[arg-type]
                                for st in self.sim.setups)
        self.lead_index = sc.index(lead.name)
        self.leader_script = self.script_tables.leader_scripts[self.lead_index]
        self.spans_m = spans
        # what ground stations see and set (PARAM_*); changes arrive through the streamer's queue
        self.live_parameters = LiveParameters(sc, self.sim.telemetry, self.script_tables,
                                              self.trailer_scripts, alt0)

    def _open_live(self) -> None:
        """Start the live Foxglove server (InputError if it cannot listen); stop the other outputs if so."""
        from jsbsim_wake.live import LiveSink
        from jsbsim_wake.record import RunMetadata
        sc = self.scenario
        meta = RunMetadata(scenario_name=sc.name, scenario_text=sc.source_text,
                           coupling_model=model_text(sc, self.options), start_time_utc=self._start_time_utc,
                           spans_m=dict(self.spans_m),
                           phase_names={n: tuple(s.phase_names) for n, s in self.trailer_scripts.items()})
        try:
            self._live = LiveSink.open(self.options.live, telemetry=self.sim.telemetry, metadata=meta,
                                       dt_s=sc.dt_s, process=self._live_process,
                                       vortices=self.sim.path_config is not None)
        except BaseException:
            if self._writer is not None:
                self._writer.close()
                self._writer = None
            if self._stream is not None:
                self._stream.close()
                self._stream = None
            raise

    @property
    def live_url(self) -> str | None:
        """The address of the live Foxglove server (``ws://host:port``), if the run is served live."""
        return self._live.url if self._live is not None else None

    def _open_outputs(self) -> None:
        opts, sc, tel = self.options, self.scenario, self.sim.telemetry
        if opts.stream is not None and self._stream is None:
            self._stream = opts.stream.open_streamer(tel, self.scenario_sysids, self.live_parameters,
                                                     FuelGauge(self.sim.vehicles))
        if opts.out_path is not None:
            from jsbsim_wake.mavlink.replay import sysids_metadata
            from jsbsim_wake.record import Recorder, RunMetadata
            phase_names = {name: tuple(s.phase_names) for name, s in self.trailer_scripts.items()}
            meta = RunMetadata(
                scenario_name=sc.name, scenario_text=sc.source_text, coupling_model=model_text(sc, opts),
                start_time_utc=self._start_time_utc, spans_m=dict(self.spans_m), phase_names=phase_names,
                solo_reference=getattr(self, "solo_reference", {}),
                extra={"dt_s": repr(sc.dt_s), "wake": "on" if opts.wake else "off",
                       "user_controllers": json.dumps({a.name: a.controller for a in sc.aircraft
                                                       if a.controller is not None}),
                       **sysids_metadata(tel.names, self.sysids),
                       **(turbulence_metadata(self.turbulence) if self.turbulence is not None
                          else {"turbulence_field": sc.atmosphere.turbulence_field.value})})
            self._recorder = Recorder.open(opts.out_path, telemetry=tel, metadata=meta, dt_s=sc.dt_s,
                                           record_rate_hz=opts.record_rate_hz,
                                           visual_rate_hz=opts.visual_rate_hz, writer=self._writer)
            self._writer = None

    def _open_outputs_safely(self) -> None:
        try:
            self._open_outputs()
        except WakeError:
            pass

    # ------------------------------------------------------------ life cycle
    def start(self, progress: Progress | None = None, seed: int | None = None) -> bool:
        """Trim every aircraft, open the outputs and sense the first step.

        ``seed`` replaces the scenario's turbulence seed for this episode.
        Returns False (and :attr:`done` is set, with the reason) if the run
        could not start, for example because a trim failed.  Raises
        :class:`InputError` (after closing the outputs opened so far, with
        nothing recorded) when a scenario controller's factory raises or
        returns no controller.
        """
        if self.reason != "not started":
            raise RuntimeError("StepLoop.start: an episode is started once")
        self.reason = "running"
        self._progress = progress
        if seed is not None:
            # this episode's turbulence (JSBSim's per aircraft, or the shared field) draws from it
            self.scenario = replace(self.scenario, atmosphere=replace(self.scenario.atmosphere, seed=int(seed)))
        sc, sim = self.scenario, self.sim
        self._wall0 = time.perf_counter()
        try:
            atm = sc.atmosphere
            lead = sc.aircraft[self.lead_index]
            # eps of the wake's weather decay: the scenario's, else the shared field's at the formation's height
            sim.initialise(atm.wind_ned_mps, profile=atm.wind_profile, ground_height_m=atm.ground_height_m,
                           edr_m2_s3=atm.wake_edr_m2_s3(lead.altitude_m if lead.altitude_m is not None
                                                        else sc.origin_alt_m),
                           brunt_vaisala_per_s=atm.brunt_vaisala_per_s)
            self.trims = {v.name: capture_trim(v.fdm) for v in sim.vehicles}
            # thrust and fuel flow of a settled solo state (the trim's fuel flow is stale: README, Conventions)
            self.solo = measure_solo_reference(sim)
            self.solo_reference = {name: ref.as_dict() for name, ref in self.solo.items()}
        except RunFault as exc:
            self._open_outputs_safely()
            self._stop(f"trim failed: {exc.reason}", False)
            return False
        try:
            # the factories need the trim; a factory that fails is bad input, so they are called before
            # any output is opened: nothing is recorded, streamed or served, and the caller gets InputError
            for i, factory in self._factories.items():
                a = sc.aircraft[i]
                ctx = ControllerContext(aircraft=a.name, role=a.role.value, leader=a.leader,
                                        dt_s=sc.dt_s, trim=self.trims[a.name], scenario=sc)
                self._controllers[i] = build_controller(factory, ctx, self._controller_labels[i])
        except InputError as exc:
            self._stop(f"bad input: {exc}", False)
            raise
        if self.options.before_build is not None:
            # every input is checked now (the factories included): the command line's first-run notice
            # comes before the kernels compile (the solo reference and the first step), never before an error
            self.options.before_build()
        try:
            self.turbulence = self._build_turbulence()     # issue 14: the shared field (None: off)
            self._open_outputs()
        except WakeError as exc:
            self._stop(str(exc), False)
            return False
        if sc.atmosphere.jsbsim_turbulence is not Turbulence.NONE:
            sim.set_turbulence(sc.atmosphere.jsbsim_turbulence.jsbsim_code, sc.atmosphere.turbulence_severity,
                               sc.atmosphere.turbulence_wind_20ft_mps, sc.atmosphere.seed)
        self.autopilots = BuiltinAutopilots(sc, self.gains, self.trims, self.script_tables,
                                            sim.telemetry, sim.frames.R_ned_from_ecef)
        self.builtin_controls = self.autopilots.controls
        sim.attach(script=self.autopilots.script, pilot=self.autopilots.pilot,
                   turbulence=None if self.turbulence is None else turbulence_stage(self.turbulence))
        self._pacer = None
        if self.options.speed is not None:
            from jsbsim_wake.mavlink import Pacer
            self._pacer = Pacer(self.options.speed)
        self._init_speed = np.array([t.airspeed_mps for t in self.trims.values()])
        ok = self._guarded(self._sense)
        # the real-time factor is that of the stepping loop (the first sense loads the compiled kernels)
        self._wall0 = time.perf_counter()
        return ok

    def run(self, progress: Progress | None = None) -> RunSummary:
        """Start and step to the end with the built-in autopilots (and the scenario's controllers)."""
        try:
            if self.start(progress):
                act = self.act
                while not self.done:
                    act()
        except KeyboardInterrupt:
            self.interrupt()
        return self.finish()

    def interrupt(self, reason: str = "interrupted", *, fdms_reusable: bool = False) -> None:
        """Stop now (e.g. on Ctrl-C), keeping everything recorded.

        ``fdms_reusable``: the FDMs are sound (the caller ends a healthy episode early,
        as a reset does), so an :class:`~jsbsim_wake.jsbsim_io.pool.FdmPool` may hand
        them out again; otherwise an interrupted run's FDMs are dropped like a faulted one's.
        """
        if not self.done:
            self._stop(reason, False, fdms_reusable=fdms_reusable)

    def finish(self) -> RunSummary:
        """Stop (if still running: "stopped by the caller") and return the summary."""
        if not self.done:
            self._stop("completed" if self.steps >= self.n_steps else "stopped by the caller",
                       self.steps >= self.n_steps)
        assert self.summary is not None
        return self.summary

    # ------------------------------------------------------------------ a step
    @property
    def t_s(self) -> float:
        """Simulation time of the step being sensed, s."""
        return self.steps * self.scenario.dt_s

    def act(self, overrides: Mapping[int, np.ndarray] | None = None) -> None:
        """Fly the sensed step: ``overrides`` maps aircraft index -> controls row (columns CTL).

        Aircraft without an override are flown by their scenario controller,
        if they have one, else by the built-in autopilot.  Then the next step
        is sensed.  Does nothing once :attr:`done`.
        """
        if not self.done:
            self._guarded(self._step, overrides)

    def _step(self, overrides: Mapping[int, np.ndarray] | None) -> None:
        self._act(overrides)
        if self.steps >= self.n_steps:
            self._stop("completed", True)
        elif self.options.profile:
            t0 = time.perf_counter()
            self._sense()
            self.sense_seconds += time.perf_counter() - t0
        else:
            self._sense()

    def flush(self) -> None:
        """Wait until the recorder's writer has put every step so far in the file (no-op unrecorded)."""
        if self._recorder is not None:
            self._recorder.sync()

    def _guarded(self, fn, *args) -> bool:
        """``fn(*args)``; a fault stops the run cleanly with its reason (Ctrl-C stops it and is re-raised)."""
        try:
            fn(*args)
            return True
        except RunFault as exc:
            if exc.__cause__ is not None:
                self.traceback = "".join(traceback.format_exception(exc.__cause__))
            self._stop(str(exc), False)
        except KeyboardInterrupt:
            self._stop("interrupted", False)
            raise
        except Exception as exc:  # a crash inside one FDM: stop cleanly, keep the record
            self.traceback = "".join(traceback.format_exception(exc))
            self._stop(f"error: {type(exc).__name__}: {exc}", False)
        return False

    def _build_turbulence(self):
        """The shared turbulence field (issue 14), generated once from the trimmed geometry; None when off."""
        sc, sim = self.scenario, self.sim
        config = sc.atmosphere.shared_turbulence()
        if config is None:
            return None
        from jsbsim_wake.physics.turbulence.shared import SharedTurbulence
        lead = sc.aircraft[self.lead_index]
        altitude_m = lead.altitude_m if lead.altitude_m is not None else sc.origin_alt_m
        # advected with the very wind the aircraft hold in JSBSim (CoSimulation.initialise)
        # (with a wind profile: the mean wind at the leader's height)
        return SharedTurbulence.build(config, altitude_m, sim.wind_at_aircraft_ned_mps()[self.lead_index],
                                      [v.geometry.span_m for v in sim.vehicles],
                                      [self.trims[v.name].airspeed_mps for v in sim.vehicles], sc.dt_s)

    def _sense(self) -> None:
        t = self.steps * self.scenario.dt_s
        flags = self.sim.sense(t)
        if flags:
            self._not_finite = bool(flags & SENSE.NOT_FINITE)
            if flags & SENSE.PHASE_CHANGED:
                self._phase_events(t)

    def _phase_events(self, t: float) -> None:
        ap, rec, sim = self.autopilots, self._recorder, self.sim
        for i in range(len(ap.phases)):
            phase = int(ap.phases[i])
            if phase != ap.prev_phases[i]:
                ap.prev_phases[i] = phase
                if self.steps > 0 and (rec is not None or self._live is not None or self._stream is not None):
                    v = sim.vehicles[i]
                    names = (self.trailer_scripts[v.name].phase_names if v.name in self.trailer_scripts
                             else self.leader_script.phase_names)
                    message = f"{v.name}: phase {names[phase]!r}"
                    if rec is not None:
                        rec.event(t, LogLevel.INFO, message)
                    if self._live is not None:
                        self._live.event(t, LogLevel.INFO, message)
                    if self._stream is not None:     # the vehicle itself says it: no name needed
                        self._stream.announce(i, f"phase {names[phase]!r}")

    def _act(self, overrides: Mapping[int, np.ndarray] | None) -> None:
        sim, tel = self.sim, self.sim.telemetry
        t = self.steps * self.scenario.dt_s
        if overrides or self._controllers:
            controls = self._controls
            controls[:] = self.builtin_controls
            flown = set(overrides) if overrides else set()
            for i, ctl in self._controllers.items():
                if overrides and i in overrides:
                    continue
                try:
                    c = ctl(self.observe(i))
                except Exception as exc:  # the user's code: a clean stop that names it, its traceback kept
                    label = self._controller_labels[i]
                    what = str(exc) if isinstance(exc, InputError) else f"raised {type(exc).__name__}: {exc}"
                    raise ControllerFault(f"error: {label}: {what}", t) from exc
                if c is not None:
                    if not isinstance(c, Controls):
                        raise ControllerFault(
                            f"error: {self._controller_labels[i]}: returned {type(c).__name__}, "
                            "expected jsbsim_wake.Controls (or None to let the built-in autopilot fly)", t)
                    controls[i] = (c.aileron, c.elevator, c.rudder, c.throttle)
                    flown.add(i)
                    self.controller_steps[i] += 1
            if overrides:
                for i, row in overrides.items():
                    controls[i] = row
                    self.caller_steps[i] += 1
            pack_controls(controls, sim.io.arrays)
            if self._stream is not None:         # ground stations see them as OFFBOARD
                self._stream.flown_by_user(flown)
        if self._recorder is not None:
            self._recorder.record(tel)
        if self._stream is not None:
            self._stream.update(tel)
            for change in self._stream.take_changes():
                self._apply_live_change(change, t)
        if self._live is not None:
            self._live.update(tel)
        if (self.sim.path_config is not None and (self._recorder is not None or self._live is not None)
                and self.steps % max(1, int(round(1.0 / self.scenario.dt_s))) == 0):
            self._record_vortices(t)       # issue 23: once per simulated second
        self.history.append(tel.aircraft)
        if self._not_finite:
            raise RunFault("diverged: a state is not a number", t)
        if self.steps % CHECK_EVERY_STEPS == 0:
            self._check_limits(t)
            if self._progress is not None:
                self._progress(t, self.duration_s)
        sim.act(t)
        self.steps += 1
        if self._pacer is not None:
            self._pacer.pace(t + self.scenario.dt_s)

    def _record_vortices(self, t: float) -> None:
        """Every generator's vortex centrelines to the recorder and the live view (path mode)."""
        from jsbsim_wake.record import vortices
        payload = vortices.payload(t, vortices.sample_vortices(self.sim))
        if self._recorder is not None:
            self._recorder.vortices(payload)
        if self._live is not None:
            self._live.vortices(payload)

    def _apply_live_change(self, change: ParamChange, t: float) -> None:
        """A ground station's validated PARAM_SET: edit the script from the next step on, record it."""
        text = self.live_parameters.apply(change, t)
        if self._recorder is not None:
            self._recorder.event(t, LogLevel.INFO, text)

    def observe(self, i: int):
        """The observation of aircraft ``i`` at the sensed step (a snapshot)."""
        tel = self.sim.telemetry
        rows = tel.aircraft
        L = tel.leader_index[i]
        rel_rate = None if L < 0 else rows[i, AC.REL_X_RATE_MPS:AC.REL_Z_RATE_MPS + 1].copy()
        return Observation(tel.names[i], rows[i].copy(), self.builtin_controls[i].copy(), rel_rate)

    def _check_limits(self, t: float) -> None:
        rows, sim, limits = self.sim.telemetry.aircraft, self.sim, self.scenario.limits
        init_speed = self._init_speed
        for i, v in enumerate(sim.vehicles):
            r = rows[i]
            if r[AC.ALPHA_RAD] > limits.max_alpha_rad:
                raise RunFault(f"diverged: {v.name} stalled (alpha {math.degrees(r[AC.ALPHA_RAD]):.1f} deg)", t)
            if r[AC.VTAS_MPS] < limits.min_airspeed_fraction * init_speed[i]:
                raise RunFault(f"diverged: {v.name} too slow ({r[AC.VTAS_MPS]:.1f} m/s)", t)
            if r[AC.VTAS_MPS] > limits.max_airspeed_fraction * init_speed[i]:
                raise RunFault(f"diverged: {v.name} overspeed ({r[AC.VTAS_MPS]:.1f} m/s)", t)
            if v.agl_m() < limits.min_agl_m:
                raise RunFault(f"diverged: {v.name} hit the ground", t)
            L = sim.telemetry.leader_index[i]
            if L >= 0:
                d = math.dist(r[AC.N_M:AC.D_M + 1], rows[L, AC.N_M:AC.D_M + 1])
                if d > limits.max_separation_m:
                    raise RunFault(f"diverged: {v.name} is {d:.0f} m from its leader "
                                   f"(limit {limits.max_separation_m:.0f} m)", t)

    # ------------------------------------------------------------------ stop
    def _stop(self, reason: str, ok: bool, fdms_reusable: bool = False) -> None:
        """Finish the outputs and make the summary (once)."""
        if self.done:
            return
        self.done = True
        dt = self.scenario.dt_s
        t_end = max(0, self.history.n - 1) * dt
        if self._writer is not None:       # never used (the run stopped before recording)
            self._writer.close()
            self._writer = None
        recorded = None
        if self._recorder is not None:
            try:
                self._recorder.event(t_end, LogLevel.INFO if ok else LogLevel.ERROR, f"run stopped: {reason}")
                self._recorder.finish(reason, status={"steps": str(self.steps),
                                                      "user_steps": json.dumps(self.user_code())})
                recorded = self.options.out_path
            except WakeError as exc:       # the recording failed late: say so, the run is not ok
                reason, ok = (f"{reason}; {exc}" if not ok else str(exc)), False
        if self._stream is not None:
            self._stream.announce(None, f"run stopped: {reason}", LogLevel.INFO if ok else LogLevel.ERROR)
            self._stream.close()
        live = None
        if self._live is not None:
            self._live.event(t_end, LogLevel.INFO if ok else LogLevel.ERROR, f"run stopped: {reason}")
            live = self._live.close()
            self._live = None
        elif self._live_process is not None:
            self._live_process.close()
        self.reason, self.ok = reason, ok
        pool = self.options.fdm_pool
        if pool is not None:      # a clean run's FDMs fly again; a faulted run's are dropped
            for v in self.sim.vehicles:
                (pool.release if ok or fdms_reusable else pool.discard)(v.model)
        self.summary = summarise(
            scenario=self.scenario.name, reason=reason, ok=ok, wall_time_s=time.perf_counter() - self._wall0,
            dt_s=dt, history=self.history, names=self.sim.telemetry.names, solo=getattr(self, "solo", {}),
            phase_names={n: s.phase_names for n, s in self.trailer_scripts.items()}, out_path=recorded,
            backpressure=self._recorder.backpressure if self._recorder is not None else None, live=live,
            user_code=self.user_code(), traceback=self.traceback)

    def user_code(self) -> dict[str, dict[str, object]]:
        """The aircraft flown by user code: name -> its scenario ``controller`` (or None) and the steps
        flown by it (``controller_steps``) and by the caller's overrides (``caller_steps``, Session.step)."""
        out: dict[str, dict[str, object]] = {}
        for i, a in enumerate(self.scenario.aircraft):
            if a.controller is not None or self.caller_steps[i]:
                out[a.name] = {"controller": a.controller, "controller_steps": self.controller_steps[i],
                               "caller_steps": self.caller_steps[i]}
        return out
