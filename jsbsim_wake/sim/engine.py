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
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, check_configuration
from jsbsim_wake.jsbsim_io.placement import set_ic_geodetic_height  # i11
from jsbsim_wake.jsbsim_io.properties import MEAN_WIND_NED, P, bind
from jsbsim_wake.jsbsim_io.trim import TrimTarget, trim_aircraft
from jsbsim_wake.physics.coupling import CouplingModel, ReceiverTables
from jsbsim_wake.physics.geodesy import GeodeticPoint, R_ned_from_ecef, ecef_from_geodetic, geodetic_from_ecef
from jsbsim_wake.physics.geometry import effective_tips_b
from jsbsim_wake.physics.path_wake import Ambient, PathWakeConfig, WakeHistory, still_air
from jsbsim_wake.physics.wind_profile import ProfileCode, WindProfileConfig, wind_ned_at_heights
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
    configuration: flaps, gear and mass (default: the cruise configuration).
    track_rad: None trims level at heading_rad; a ground track trims along it
        at flight_path_rad over the ground, crabbed into the wind
        (:class:`~jsbsim_wake.jsbsim_io.trim.TrimTarget`).
    """

    name: str
    model: str
    position_ned_m: tuple[float, float, float]
    airspeed_mps: float
    heading_rad: float = 0.0
    role: str = "leader"
    leader: str | None = None
    geometry: dict = field(default_factory=dict)
    configuration: AircraftConfiguration = AircraftConfiguration()
    track_rad: float | None = None
    flight_path_rad: float = 0.0
    terrain_elevation_m: float | None = None   #: JSBSim's terrain height under the aircraft (None: leave it)

    @property
    def trim_target(self) -> TrimTarget:
        return TrimTarget(self.airspeed_mps, self.heading_rad, self.track_rad, self.flight_path_rad)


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
            check_configuration(self.vehicles[-1].fdm, s.name, s.configuration)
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
        #: the air of the path wake (mean-wind profile, ground, eps, N; set by :meth:`initialise`)
        self.ambient: Ambient = still_air()
        self._profile_varies = False
        self._wind_setters: list = []
        self._heights_m = np.zeros(n)
        self._wind_at_aircraft = np.zeros((n, 3))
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

    def initialise(self, wind_ned_mps: Sequence[float] = (0.0, 0.0, 0.0), *,
                   profile: WindProfileConfig | None = None, ground_height_m: float = 0.0,
                   edr_m2_s3: float = 0.0, brunt_vaisala_per_s: float = 0.0) -> None:
        """Place every aircraft, configure it, start its engines and trim it in the wind.

        wind_ned_mps: the ambient wind W (velocity of the air over the ground,
        local NED, m/s).  Every aircraft is trimmed at its true airspeed
        relative to the air, level over the ground at its heading, or along
        its ground track and flight-path angle (:class:`AircraftSetup`), with no
        sideslip (ground velocity = air velocity + W), in its configuration
        (:func:`~jsbsim_wake.jsbsim_io.trim.trim_aircraft`), and W stays in
        ``atmosphere/wind-*-fps`` for the whole run: the way is in
        :mod:`jsbsim_wake.jsbsim_io.wind`, and the trimmed state is checked.
        Ends with the states read (:meth:`sense` with no stage).

        profile: the mean wind against height above the ground at
        ``ground_height_m`` (WGS-84, m) (:mod:`~jsbsim_wake.physics.wind_profile`;
        None: W at every height).  Each aircraft is then trimmed in the profile's
        wind at its own height, and, when the profile varies with height, every
        :meth:`act` writes the wind at each aircraft's current height into its
        ``atmosphere/wind-*-fps``.  The path wake moves in the same profile;
        edr_m2_s3 and brunt_vaisala_per_s are eps and N of its weather decay.
        """
        self._wind_ned_mps[:] = wind_ned_mps     # in place: the path wake holds this array
        cfg = profile if profile is not None else WindProfileConfig(wind_ned_mps=tuple(float(w) for w in
                                                                                  self._wind_ned_mps))
        self.ambient = Ambient(cfg.kernel(), float(ground_height_m), float(edr_m2_s3), float(brunt_vaisala_per_s))
        self._profile_varies = int(self.ambient.profile.code) != int(ProfileCode.CONSTANT)
        places = []
        for s in self.setups:
            ecef = self.origin_ecef_m + self.R_ned0_from_ecef.T @ np.asarray(s.position_ned_m, float)
            places.append(geodetic_from_ecef(ecef))
        if self._profile_varies:
            heights = np.array([h for _, _, h in places]) - float(ground_height_m)
            winds = np.empty((len(places), 3))
            wind_ned_at_heights(self.ambient.profile, heights, winds)
            aircraft_winds = [w.tolist() for w in winds]
        else:
            aircraft_winds = [self._wind_ned_mps.tolist()] * len(places)
        for s, wind in zip(self.setups, aircraft_winds):   # InputError (a vertical wind too strong) before any trim
            s.trim_target.check_wind(wind)
        for v, s, (lat, lon, h), wind in zip(self.vehicles, self.setups, places, aircraft_winds):
            fdm = v.fdm
            fdm[P.IC_LAT_GEOD_RAD.name] = lat
            fdm[P.IC_LON_RAD.name] = lon
            set_ic_geodetic_height(fdm, h)        # i11: WGS-84 geodetic, not above JSBSim's sea-level radius
            # the gains are tuned in the configuration given (default: cruise, gear up)
            if s.terrain_elevation_m is not None:
                fdm[P.IC_TERRAIN_FT.name] = s.terrain_elevation_m * FT_PER_M
            trim_aircraft(fdm, v.name, s.model, v.n_engines, s.trim_target, wind, s.configuration,
                          height_m=h, verbose=self._verbose)
        self._wind_setters = [node.set_double_value for v in self.vehicles
                              for node in bind(v.fdm, MEAN_WIND_NED).values()] if self._profile_varies else []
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
                                                 self._run.span_eff_m, self._wind_ned_mps, self.ambient)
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
        if self._wind_setters:
            self._write_profile_wind()
        self.run_fdms(t_s)

    def _write_profile_wind(self) -> None:
        """The profile's mean wind at each aircraft's sensed height into its ``atmosphere/wind-*-fps``."""
        from jsbsim_wake.telemetry import AC
        self._heights_m[:] = self.telemetry.aircraft[:, AC.ALT_M]
        self._heights_m -= self.ambient.ground_height_m
        wind_ned_at_heights(self.ambient.profile, self._heights_m, self._wind_at_aircraft)
        for setter, value in zip(self._wind_setters, (self._wind_at_aircraft * FT_PER_M).ravel().tolist()):
            setter(value)

    def wind_at_aircraft_ned_mps(self) -> np.ndarray:
        """The mean wind at each aircraft's sensed height (n, 3), NED, m/s (a copy)."""
        from jsbsim_wake.telemetry import AC
        heights = self.telemetry.aircraft[:, AC.ALT_M] - self.ambient.ground_height_m
        out = np.empty((len(self.vehicles), 3))
        wind_ned_at_heights(self.ambient.profile, np.ascontiguousarray(heights), out)
        return out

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
