"""The lockstep co-simulation: one object owns every FDM and steps them together.

A step, data flowing one way (:mod:`~jsbsim_wake.sim.step_kernel`)::

    sense   read every state (cached nodes) -> SI telemetry and frames ->
            couple (the wake on every receiver from every generator ahead:
            straight filaments or the flown path) -> shared turbulence ->
            script and built-in autopilots -> the flat writes
    act     write the controls, the gusts and the wake rates -> run every FDM once

:meth:`CoSimulation.sense` and :meth:`CoSimulation.act` are the only code that
reads, writes and runs the FDMs: ``run``, :class:`~jsbsim_wake.session.Session`,
the environments, the sweeps, the solo reference and every benchmark step
through them (the step loop, :mod:`~jsbsim_wake.sim.loop`, drives them).

The effective wind goes into the additive ``atmosphere/gust-*-fps`` channel
so that a scenario's ambient wind stays in ``wind-*-fps`` (README, Conventions),
where :meth:`CoSimulation.initialise` puts it after trimming every aircraft in
it (:mod:`jsbsim_wake.jsbsim_io.wind`: JSBSim's trim would erase it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from jsbsim_wake.control.pack import Pilot
from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.jsbsim_io.loader import LoadedModel, load_model
from jsbsim_wake.jsbsim_io.placement import set_ic_geodetic_height  # i11
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.jsbsim_io.wind import (check_trimmed_in_wind, level_velocities_ned, set_ic_level_in_wind,
                                        wind_after_trim, wind_for_trim)
from jsbsim_wake.physics.coupling import CouplingModel, ReceiverTables
from jsbsim_wake.physics.geodesy import GeodeticPoint, R_ned_from_ecef, ecef_from_geodetic, geodetic_from_ecef
from jsbsim_wake.physics.geometry import effective_tips_b
from jsbsim_wake.physics.path_wake import PathWakeConfig, WakeHistory
from jsbsim_wake.sim.couple import new_path_wake
from jsbsim_wake.sim.io_layout import IoLayout, unpack_wake
from jsbsim_wake.sim.script import ScriptArrays
from jsbsim_wake.sim.step_kernel import STAGE, sense
from jsbsim_wake.sim.structures import SWITCH, Receivers, Run, Step, StepParts, Tel, new_frames, new_wake_out
from jsbsim_wake.sim.turbulence_stage import TurbulenceStage, no_turbulence
from jsbsim_wake.sim.vehicle import Vehicle, geometry_from_metrics
from jsbsim_wake.telemetry import Telemetry
from jsbsim_wake.units import FT_PER_M

DEFAULT_DT_S = 1.0 / 120.0


@dataclass(frozen=True)
class AircraftSetup:
    """One aircraft's model and initial condition.

    position_ned_m: initial c.m. relative to the run's origin (NED axes at the
        origin), m; airspeed_mps true airspeed; heading_rad true heading; level
        flight, trimmed with JSBSim's full trim.
    geometry: coupling-geometry overrides (SI field names of
        :class:`~jsbsim_wake.physics.geometry.Geometry`); defaults from metrics.
    """

    name: str
    model: str
    position_ned_m: tuple[float, float, float]
    airspeed_mps: float
    heading_rad: float = 0.0
    role: str = "leader"
    leader: str | None = None
    geometry: dict = field(default_factory=dict)


class CoSimulation:
    """N >= 2 JSBSim FDMs in one process sharing one time step (see the module docstring).

    setups: the aircraft; model: the coupling model (Secs. IV-V); origin: the run's VL
    origin; dt_s: the step, s; wake: whether the wake couples; path: the path wake's
    options (None: the paper's straight filaments); filament_length_m: drawn length of
    each filament in the telemetry (default six spans); aircraft_dir: a folder of the
    user's JSBSim models; verbose: JSBSim's own output; load: how a model is loaded
    (an :class:`~jsbsim_wake.jsbsim_io.pool.FdmPool`'s ``acquire``).
    """

    def __init__(self, setups: Sequence[AircraftSetup], model: CouplingModel, origin: GeodeticPoint, *,
                 dt_s: float = DEFAULT_DT_S, wake: bool = True, path: PathWakeConfig | None = None,
                 filament_length_m: float | None = None, aircraft_dir: Path | str | None = None,
                 verbose: bool = False, load: Callable[..., LoadedModel] = load_model) -> None:
        if len(setups) < 2:
            raise InputError("aircraft: a co-simulation needs at least two aircraft")
        names = [s.name for s in setups]
        if len(set(names)) != len(names):
            raise InputError(f"aircraft: names must be unique, got {names}")
        self.dt_s = dt_s
        self._dt_s = float(dt_s)
        self.model = model
        self.origin = GeodeticPoint(*origin)
        self.origin_ecef_m = ecef_from_geodetic(*self.origin)
        self.R_ned0_from_ecef = R_ned_from_ecef(self.origin.lat_rad, self.origin.lon_rad)
        self.vehicles: list[Vehicle] = []
        for s in setups:
            self.vehicles.append(Vehicle(s.name, load(s.model, user_dir=aircraft_dir, dt_s=dt_s,
                                                      verbose=verbose)))
        self.setups = tuple(setups)
        self._verbose = verbose
        n = len(setups)
        span_m = max(P.SPAN_FT.to_si(v.fdm[P.SPAN_FT.name]) for v in self.vehicles)
        self.io = IoLayout(self.vehicles)
        self._getters = self.io.getters
        self._reads = self.io.arrays.reads
        self._setters = self.io.setters
        self._writes = self.io.arrays.writes
        self._runs = [v.fdm.run for v in self.vehicles]
        self._wake_values = np.zeros(len(self.io.wake_setters))
        index = {s.name: i for i, s in enumerate(setups)}
        self.telemetry = Telemetry(
            names=tuple(names), roles=tuple(s.role for s in setups),
            leader_index=[index.get(s.leader, -1) if s.leader else -1 for s in setups],
            origin_lat_rad=self.origin.lat_rad, origin_lon_rad=self.origin.lon_rad, origin_alt_m=self.origin.alt_m,
            filament_length_m=filament_length_m or 6.0 * span_m)
        tel = self.telemetry
        self._tel = Tel(tel.aircraft, tel.pairs, tel.filaments_ned_m)
        #: every aircraft's position and rotations at the sensed step (the read stage's)
        self.frames = new_frames(n)
        #: the wake inputs written to JSBSim at the next act (gusts, local NED, ft/s; p, q, r_eff, rad/s)
        self.wake_out = new_wake_out(n)
        self._switches = np.zeros(len(SWITCH), dtype=np.int64)
        self._run = Run(self.origin_ecef_m, self.R_ned0_from_ecef, tel.leader_index, np.ones(n),
                        np.zeros((n, 2, 3)), np.array([tel.filament_length_m]), self._switches)
        self._wind_ned_mps = np.zeros(3)
        self.wake = wake
        self.path_config: PathWakeConfig | None = None
        #: the path wake's histories (path mode, after :meth:`initialise`)
        self.history: WakeHistory | None = None
        self._receivers: Receivers | None = None
        self._script: ScriptArrays | None = None
        self._pilot: Pilot | None = None
        self._turbulence: TurbulenceStage | None = None
        self._step: Step | None = None
        self._entry = None
        self.set_path(path)

    # ----------------------------------------------------------------- set-up
    def set_path(self, config: PathWakeConfig | None) -> None:
        """Straight filaments (None: the paper's) or the path wake with ``config``.

        Path mode starts a fresh history at the next coupled :meth:`sense` (seeded as a
        straight, steady past, so call it after :meth:`initialise`'s trim).
        """
        self.path_config = config
        self._switches[SWITCH.PATH] = int(config is not None)
        if self._receivers is not None:
            self._new_path()

    def initialise(self, wind_ned_mps: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """Place every aircraft, start its engines and trim it straight and level in the wind.

        wind_ned_mps: the ambient wind W (velocity of the air over the ground,
        local NED, m/s).  Every aircraft is trimmed at its true airspeed
        relative to the air, level over the ground, at its heading with no
        sideslip (ground velocity = air velocity + W), and W stays in
        ``atmosphere/wind-*-fps`` for the whole run: the way is in
        :mod:`jsbsim_wake.jsbsim_io.wind`, and the trimmed state is checked.
        Ends with the states read (:meth:`sense` with no stage).
        """
        self._wind_ned_mps[:] = wind_ned_mps     # in place: the path wake holds this array
        wind = self._wind_ned_mps.tolist()
        for s in self.setups:                    # InputError (a vertical wind too strong) before any trim
            level_velocities_ned(s.airspeed_mps, s.heading_rad, wind)
        for v, s in zip(self.vehicles, self.setups):
            ecef = self.origin_ecef_m + self.R_ned0_from_ecef.T @ np.asarray(s.position_ned_m, float)
            lat, lon, h = geodetic_from_ecef(ecef)
            fdm = v.fdm
            fdm[P.IC_LAT_GEOD_RAD.name] = lat
            fdm[P.IC_LON_RAD.name] = lon
            set_ic_geodetic_height(fdm, h)        # i11: WGS-84 geodetic, not above JSBSim's sea-level radius
            set_ic_level_in_wind(fdm, s.airspeed_mps, s.heading_rad, wind)
            with captured_fds(self._verbose):
                fdm.run_ic()
                for i in range(v.n_engines):
                    fdm[P.ENGINE_SET_RUNNING.at(i).name] = 1
                    fdm[P.THROTTLE_CMD.at(i).name] = 0.6
                pm = fdm.get_property_manager()
                if pm.hasNode(P.GEAR_CMD.name):
                    fdm[P.GEAR_CMD.name] = 0.0     # cruise configuration (the gains are tuned gear-up)
                if pm.hasNode(P.MAGNETO_CMD.name):
                    fdm[P.MAGNETO_CMD.name] = 3
                for i in range(v.n_engines):
                    if pm.hasNode(P.MIXTURE_CMD.at(i).name):
                        fdm[P.MIXTURE_CMD.at(i).name] = 1.0
                wind_for_trim(fdm, wind)
                fdm.run()
                try:
                    fdm[P.DO_SIMPLE_TRIM.name] = 1
                    ok = True
                except RuntimeError:
                    ok = False
            if not ok or fdm[P.TRIM_COMPLETED.name] != 1:
                raise RunFault(f"trim failed for aircraft {v.name!r} ({s.model} at "
                               f"{s.airspeed_mps:.1f} m/s, {h:.0f} m)", 0.0)
            wind_after_trim(fdm, wind)
            check_trimmed_in_wind(fdm, v.name, s.airspeed_mps, wind)
        self._build_tables()
        self.sense(0.0, 0)

    def _build_tables(self) -> None:
        """Coupling geometry (it needs the c.g., known after run_ic) and the kernels' tables."""
        for v, s in zip(self.vehicles, self.setups):
            v.geometry = geometry_from_metrics(v.fdm, **s.geometry)
        tables = [ReceiverTables.build(v.geometry, self.model) for v in self.vehicles]
        self._receivers = Receivers(np.stack([t.segments_b for t in tables]), np.stack([t.w_alpha for t in tables]),
                                    np.stack([t.w_beta for t in tables]), np.stack([t.lengths_m for t in tables]),
                                    tables[0].model)
        self._run.tips_b[:] = np.stack([effective_tips_b(v.geometry) for v in self.vehicles])
        self._run.span_eff_m[:] = [v.geometry.effective_span_m for v in self.vehicles]
        self._new_path()

    def _new_path(self) -> None:
        """A fresh path wake (empty in straight mode): seeded at the next coupled step."""
        self._path, self.history = new_path_wake(self.path_config, len(self.vehicles), self.dt_s,
                                                 self._run.span_eff_m, self._wind_ned_mps)
        self._step = self._entry = None

    def attach(self, *, script: ScriptArrays | None = None, pilot: Pilot | None = None,
               turbulence: TurbulenceStage | None = None) -> None:
        """Give the step its script and autopilots (the control stage) and the shared field (turbulence).

        Each argument given replaces the one held; until a script and a pilot are attached
        the control stage must stay off.  ``pilot.R_ned_from_ecef`` should be
        :attr:`frames`' (the rotation the read stage computes).
        """
        if script is not None:
            self._script = script
        if pilot is not None:
            self._pilot = pilot
        if turbulence is not None:
            self._turbulence = turbulence
            self._switches[SWITCH.TURBULENCE] = 1
        self._step = self._entry = None

    def _build_step(self) -> Step:
        if self._receivers is None:
            raise RuntimeError("CoSimulation: initialise() first")
        n = len(self.vehicles)
        script, pilot = self._script, self._pilot
        if script is None or pilot is None:
            from jsbsim_wake.sim.script import empty_script_arrays
            from jsbsim_wake.control.pack import empty_pilot
            script = script or empty_script_arrays(n)
            pilot = pilot or empty_pilot(n)
        turbulence = self._turbulence if self._turbulence is not None else no_turbulence(n)
        self._parts = StepParts(self.io.arrays, self._tel, self.frames, self._run, self.wake_out, self._receivers,
                                self._path, turbulence, script, pilot)
        self._step = Step(*self._parts)
        self._entry = None
        return self._step

    @property
    def parts(self) -> StepParts:
        """The step's structures (the arrays the compiled step works on, not copies)."""
        if self._step is None:
            self._build_step()
        return self._parts

    def set_turbulence(self, type_code: int, severity: int, wind_20ft_mps: float,
                       seed: int | None) -> None:
        """Switch on JSBSim's own turbulence (after the trim).  Aircraft i gets seed + i."""
        for i, v in enumerate(self.vehicles):
            fdm = v.fdm
            if seed is not None:
                fdm[P.RANDOM_SEED.name] = seed + i
            fdm[P.TURB_TYPE.name] = type_code
            fdm[P.TURB_SEVERITY.name] = severity
            fdm[P.TURB_WIND_20FT_FPS.name] = wind_20ft_mps * FT_PER_M

    @property
    def wind_ned_mps(self) -> np.ndarray:
        """The ambient wind every aircraft flies in (set by :meth:`initialise`), NED, m/s, (3,); a copy."""
        return self._wind_ned_mps.copy()

    @property
    def wake(self) -> bool:
        """Whether the wake coupling is on (off: a solo-equivalent run)."""
        return bool(self._switches[SWITCH.WAKE])

    @wake.setter
    def wake(self, on: bool) -> None:
        self._switches[SWITCH.WAKE] = int(bool(on))

    @property
    def path_evaluations(self) -> int:
        """Field evaluations of the path wake at the last coupled step (0 in straight mode)."""
        return int(self._path.evaluations[0])

    # ------------------------------------------------------------------ a step
    def sense(self, t_s: float, stages: int = STAGE.ALL) -> int:
        """Read every state and run the compiled step's ``stages`` (:class:`~jsbsim_wake.sim.step_kernel.STAGE`).

        Returns the :class:`~jsbsim_wake.sim.step_kernel.SENSE` flags.
        """
        self._reads[:] = [g() for g in self._getters]
        entry = self._entry
        if entry is None:
            step = self._step or self._build_step()
            args = (step, float(t_s), float(self.dt_s), int(stages))
            flags = sense(*args)
            # later calls skip the dispatcher's type checks: the argument types never change
            self._entry = sense.overloads[tuple(sense.typeof_pyval(a) for a in args)].entry_point
            return flags
        return entry(self._step, t_s, self._dt_s, int(stages))

    def act(self, t_s: float, *, controls: bool = True) -> None:
        """Write the sensed step's controls (unless ``controls`` is False: the FDMs keep theirs),
        gusts and wake rates, then run every FDM once.

        Raises :class:`~jsbsim_wake.errors.RunFault` naming an aircraft whose FDM stops.
        """
        if controls:
            for setter, value in zip(self._setters, self._writes.tolist()):
                setter(value)
        else:
            self._write_wake()
        self.run_fdms(t_s)

    def _write_wake(self) -> None:
        unpack_wake(self.io.arrays, self._wake_values)
        for setter, value in zip(self.io.wake_setters, self._wake_values.tolist()):
            setter(value)

    def run_fdms(self, t_s: float) -> None:
        """Run every FDM once, nothing else (the benchmarks' floor; :meth:`act` ends with it)."""
        for k, run in enumerate(self._runs):
            if not run():
                raise RunFault(f"JSBSim stopped aircraft {self.vehicles[k].name!r}", t_s)

    def probe_solo(self) -> None:
        """One step of every FDM with every wake input zero, its clock set back; then couple.

        The solo reference (:mod:`~jsbsim_wake.sim.solo`): the FDMs' own state moves on by
        one step (the trim's stale fuel flow settles), the run's t = 0 stays, and the
        telemetry holds that state with the wake computed (the path wake seeded).
        """
        self.wake_out.gust_ned_fps[:] = 0.0
        self.wake_out.rates_eff[:] = 0.0
        self.sense(0.0, 0)         # reads again and packs the zero wake
        self._write_wake()
        for v in self.vehicles:
            t0 = v.fdm.get_sim_time()
            if not v.run():
                raise RunFault(f"JSBSim stopped aircraft {v.name!r} in its first solo step", 0.0)
            v.fdm.set_sim_time(t0)
        self.sense(0.0, STAGE.COUPLE)
