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
from collections.abc import Callable, Mapping, Sequence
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
from jsbsim_wake.sim.procedures import Procedures, load_aircraft_gains
from jsbsim_wake.sim.severity_stage import build_run_severity
from jsbsim_wake.sim.io_layout import pack_controls
from jsbsim_wake.sim.live_params import LiveParameters
from jsbsim_wake.sim.observation import N_CTRL, Observation
from jsbsim_wake.metrics.history import History
from jsbsim_wake.metrics.solo import SoloReference
from jsbsim_wake.sim.run_summary import RunOptions, model_text
from jsbsim_wake.sim.solo import SoloRun, flies_solo_run, fly_solo_run, measure_solo_reference, turbulent
from jsbsim_wake.run_outputs import Output, OutputEnd, close_outputs
from jsbsim_wake.sim.summary import RunEnd, RunSummary, SoloReferences, summarise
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
                 writer=None, shared_turbulence=None,
                 replay: Mapping[int, Sequence[ParamChange]] | None = None) -> None:
        """``writer``: the recorder's writer process, started earlier.  ``shared_turbulence`` and
        ``replay`` are the solo run's (:func:`~jsbsim_wake.sim.solo.fly_solo_run`): the run's
        :class:`~jsbsim_wake.physics.turbulence.shared.SharedTurbulence`, flown again instead of
        generating the field, and the ground station's parameter changes by step."""
        self.scenario = scenario
        self.options = options
        #: whether this run flies its solo run when it stops (RunOptions.solo, jsbsim_wake.sim.solo)
        self.flies_solo_run = flies_solo_run(options.solo, scenario)
        # the solo run reuses the run's FDMs through a pool: the run's own, else one of this loop's
        self._pool = options.fdm_pool
        if self._pool is None and self.flies_solo_run:
            from jsbsim_wake.jsbsim_io.pool import FdmPool
            self._pool = FdmPool()
        self._given_turbulence = shared_turbulence
        self._replay = dict(replay) if replay else None
        #: the ground station's parameter changes applied, by step (the solo run replays them)
        self.live_changes: dict[int, list[ParamChange]] = {}
        #: the solo run, once flown (None: not flown, the constant reference applies)
        self.solo_run: SoloRun | None = None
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
            # a guided aircraft's default is its model's approach gains, and it needs a [guidance] section
            self.gains[a.name] = load_aircraft_gains(a, f"aircraft[{i}].gains")
            if a.controller is not None:
                self._factories[i] = load_factory(a.controller, f"aircraft[{i}].controller", search_dir)
        self._controller_labels = {i: controller_label(scenario, i) for i in self._factories}
        self._recorder = None
        self._stream = None
        #: the open outputs (jsbsim_wake.run_outputs): recorder, MAVLink stream, live view, in that order
        self._outputs: list[Output] = []
        self.scenario_sysids = {a.name: (a.sysid or i + 1) for i, a in enumerate(scenario.aircraft)}
        self.sysids = tuple(self.scenario_sysids.values())
        if options.stream is not None:
            # validates --sysid against the aircraft now, before anything runs
            self.sysids = options.stream.sysids([a.name for a in scenario.aircraft], self.scenario_sysids)
        if options.out_path is not None:
            from jsbsim_wake.record.recorder import check_recording
            check_recording(options.out_path, scenario.dt_s, options.record_rate_hz, options.visual_rate_hz)
            check_file(options.out_path, "out_path")   # permission bits are not enough (root, /proc)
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
        #: [encounter]: the follower's severity (built at the start, after the trims)
        self.severity = None
        self._severity_step = None       #: its per-step call over the telemetry (bound at the start)
        if options.live is not None:
            self._open_live()
        self._list_outputs()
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
        #: the constant solo references (thrust and fuel flow one step after the trim, wake off), set by start()
        self.solo: dict[str, SoloReference] = {}
        self.solo_reference: dict[str, dict[str, float]] = {}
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
        pool = self._pool
        by_name = {a.name: a for a in sc.aircraft}
        lead = next(a for a in sc.aircraft if a.role is Role.LEADER)
        alt0 = lead.altitude_m if lead.altitude_m is not None else sc.origin_alt_m
        # the guided aircraft's starts, trims and paths (approach, departure, crossing: sim.procedures)
        self.procedures = Procedures.build(sc, alt0, sc.atmosphere.wind_ned_mps)
        starts = self.procedures.starts
        if lead.name in starts:
            alt0 = starts[lead.name].height_m
        heading = lead.heading_rad
        setups = [AircraftSetup(a.name, a.model, (0.0, 0.0, 0.0), lead.airspeed_mps, heading,
                                role=a.role.value, leader=a.leader, geometry=a.geometry,
                                configuration=a.configuration,
                                terrain_elevation_m=None if sc.runway is None else sc.runway.elevation_m)
                  if a.name not in starts else
                  AircraftSetup(a.name, a.model, starts[a.name].position_ned_m, starts[a.name].target.airspeed_mps,
                                starts[a.name].target.track_rad, role=a.role.value, leader=a.leader,
                                geometry=a.geometry, configuration=a.configuration,
                                track_rad=starts[a.name].target.track_rad,
                                flight_path_rad=starts[a.name].target.flight_path_rad,
                                terrain_elevation_m=None if sc.runway is None else sc.runway.elevation_m)
                  for a in sc.aircraft]
        for st in setups:               # a wind that cannot be flown: InputError before anything runs
            try:
                st.trim_target.check_wind(sc.atmosphere.wind_ned_mps)
            except InputError as exc:
                raise InputError(f"atmosphere.{exc} (aircraft {st.name!r})") from None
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
        positions.update({name: np.array(st.position_ned_m) for name, st in starts.items()})
        self.script_tables = ScriptTables.build(
            self.procedures.with_stations(sc.aircraft, positions, heading),
            {a.name: spans[a.leader] for a in sc.aircraft if a.leader}, lead.airspeed_mps, alt0)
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

    def _list_outputs(self) -> None:
        self._outputs = [o for o in (self._recorder, self._stream, self._live) if o is not None]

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
                solo_reference=self.solo_reference,
                extra={"dt_s": repr(sc.dt_s), "wake": "on" if opts.wake else "off",
                       "user_controllers": json.dumps({a.name: a.controller for a in sc.aircraft
                                                       if a.controller is not None}),
                       "solo": "flown" if self.flies_solo_run else "constant",
                       **sysids_metadata(tel.names, self.sysids),
                       **(self.severity.metadata() if self.severity is not None else {}),
                       **(turbulence_metadata(self.turbulence) if self.turbulence is not None
                          else {"turbulence_field": sc.atmosphere.turbulence_field.value})})
            self._recorder = Recorder.open(opts.out_path, telemetry=tel, metadata=meta, dt_s=sc.dt_s,
                                           record_rate_hz=opts.record_rate_hz,
                                           visual_rate_hz=opts.visual_rate_hz, writer=self._writer)
            self._writer = None
        self._list_outputs()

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
            # [encounter]: the follower's roll authority at its trim point, and the accumulator
            self.severity = build_run_severity(sc, self.trims, self.spans_m, sc.aircraft_dir, self.options.verbose)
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
                                            sim.telemetry, sim.frames.R_ned_from_ecef, self.procedures)
        self.builtin_controls = self.autopilots.controls
        sim.attach(script=self.autopilots.script, pilot=self.autopilots.pilot,
                   turbulence=None if self.turbulence is None else turbulence_stage(self.turbulence))
        self._pacer = None
        if self.options.speed is not None:
            from jsbsim_wake.mavlink import Pacer
            self._pacer = Pacer(self.options.speed)
        self._init_speed = np.array([t.airspeed_mps for t in self.trims.values()])
        ok = self._guarded(self._sense)
        # the kernels the loop calls beyond the step's own, compiled (or loaded) now, not in the loop
        tel = sim.telemetry
        self._severity_step = self.severity.bind(tel.aircraft, tel.pairs) if self.severity is not None else None
        self.history.prepare(tel.aircraft)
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
            self._stop(reason, False, fdms_reusable=fdms_reusable, solo=False)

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
            self._stop("interrupted", False, solo=False)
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
        if self._given_turbulence is not None:      # the solo run: the run's own field, flown again
            return self._given_turbulence.restarted()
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
        ap, sim = self.autopilots, self.sim
        for i in range(len(ap.phases)):
            phase = int(ap.phases[i])
            if phase != ap.prev_phases[i]:
                ap.prev_phases[i] = phase
                if self.steps > 0 and self._outputs:
                    v = sim.vehicles[i]
                    names = (self.trailer_scripts[v.name].phase_names if v.name in self.trailer_scripts
                             else self.leader_script.phase_names)
                    for out in self._outputs:
                        out.event(t, LogLevel.INFO, f"{v.name}: phase {names[phase]!r}", i)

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
        if self._severity_step is not None:
            self._severity_step()
        for out in self._outputs:
            out.update(tel)
        if self._stream is not None:        # the ground stations' parameter changes, from the next step on
            for change in self._stream.take_changes():
                self._apply_live_change(change, t)
        if self._replay is not None and self.steps in self._replay:
            for change in self._replay[self.steps]:
                self.live_parameters.apply(change, t)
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
        self.live_changes.setdefault(self.steps, []).append(change)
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
    def _stop(self, reason: str, ok: bool, fdms_reusable: bool = False, solo: bool = True) -> None:
        """Finish the outputs, fly the solo run (``solo``: unless the caller interrupted) and make the summary (once).

        The ground stations and the live view end with the run; the solo run
        (:mod:`jsbsim_wake.sim.solo`) is flown after them, on the run's FDMs
        given back to the pool, and before the recording is finished, which
        carries its thrust and fuel flow (``/aircraft/<name>/solo``).
        """
        if self.done:
            return
        self.done = True
        dt = self.scenario.dt_s
        t_end = max(0, self.history.n - 1) * dt
        if self._writer is not None:       # never used (the run stopped before recording)
            self._writer.close()
            self._writer = None
        # the ground stations and the live view end with the run (their clients see it at once)
        close_outputs(self._outputs, OutputEnd(reason, ok, t_end), serving_clients=True)
        live = self._live.close() if self._live is not None else None     # idempotent: its statistics
        self._stream = self._live = None
        if self._live_process is not None:
            self._live_process.close()          # a no-op once the live view has taken it
        self.reason, self.ok = reason, ok
        pool = self._pool
        if pool is not None:      # a clean run's FDMs fly again (its solo run first); a faulted run's are dropped
            for v in self.sim.vehicles:
                (pool.release if ok or fdms_reusable else pool.discard)(v.model)
        if solo and self.flies_solo_run and self.history.n:
            self.solo_run = self._fly_solo_run()
        recorded = None
        if self._recorder is not None:
            closing = (self.severity.messages(int(round(self._start_time_utc.timestamp() * 1e6)) * 1000)
                       if self.severity is not None and self.steps > 0 else None)
            end = OutputEnd(reason, ok, t_end, status={"steps": str(self.steps),
                                                        "user_steps": json.dumps(self.user_code()),
                                                        "solo": self.solo_text()}, solo=self.solo_history,
                            closing_messages=closing)
            try:
                close_outputs(self._outputs, end, serving_clients=False)
                recorded = self.options.out_path
            except WakeError as exc:       # the recording failed late: say so, the run is not ok
                reason, ok = (f"{reason}; {exc}" if not ok else str(exc)), False
        self._outputs = []
        self.reason, self.ok = reason, ok
        # the run's own wall time (its stepping and its outputs), without its solo run
        wall_time_s = time.perf_counter() - self._wall0 - (self.solo_run.wall_time_s if self.solo_run else 0.0)
        end = RunEnd(self.scenario.name, reason, ok, wall_time_s, out_path=recorded,
                     backpressure=self._recorder.backpressure if self._recorder is not None else None,
                     live=live, user_code=self.user_code(), traceback=self.traceback,
                     severity=tuple(self.severity.encounters()) if self.severity is not None and self.steps > 0 else ())
        self.summary = summarise(end, self.history, self.sim.telemetry.names,
                                 {n: s.phase_names for n, s in self.trailer_scripts.items()}, dt,
                                 SoloReferences(self.solo, self.solo_history, self.solo_text()))

    def _fly_solo_run(self) -> SoloRun:
        """The solo run over the steps this run flew (the run itself when it is one: wake off, no caller)."""
        steps = self.history.n
        if not self.options.wake and not any(self.caller_steps):
            # wake off and every aircraft flown by the scenario's own autopilots or controllers: flying it
            # again (deterministic, same seed, same air) would give these very steps
            return SoloRun(self.history, steps, self.reason, self.ok, 0.0, same_run=True)
        return fly_solo_run(self.scenario, replace(self.options, fdm_pool=self._pool), steps,
                            turbulence=self.turbulence, changes=self.live_changes)

    @property
    def solo_history(self) -> History | None:
        """The solo run's full-rate history (one entry per step it flew), None when none was flown."""
        return self.solo_run.history if self.solo_run is not None and self.solo_run.steps else None

    def solo_text(self) -> str:
        """What the run's "against solo" is measured against, one line (the summary's and the recording's)."""
        if self.solo_run is not None:
            return self.solo_run.text()
        if self.flies_solo_run:
            return ("constant (one step after the trim, wake off): the solo run was not flown "
                    f"({'no steps' if not self.history.n else self.reason})")
        if turbulent(self.scenario):
            return "constant (one step after the trim, wake off): biased in turbulence (solo = constant)"
        return "constant (one step after the trim, wake off; calm air)"

    def user_code(self) -> dict[str, dict[str, object]]:
        """The aircraft flown by user code: name -> its scenario ``controller`` (or None) and the steps
        flown by it (``controller_steps``) and by the caller's overrides (``caller_steps``, Session.step)."""
        out: dict[str, dict[str, object]] = {}
        for i, a in enumerate(self.scenario.aircraft):
            if a.controller is not None or self.caller_steps[i]:
                out[a.name] = {"controller": a.controller, "controller_steps": self.controller_steps[i],
                               "caller_steps": self.caller_steps[i]}
        return out
