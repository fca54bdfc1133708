"""The lockstep co-simulation: one object owns every FDM and steps them together.

A step, data flowing one way::

    read raw states (cached nodes) -> bridge_step (wake on every receiver from
    every generator ahead, telemetry) -> write gusts and wake rates ->
    run every FDM once

In path mode (``wake_mode=WakeMode.PATH``) the bridge is
:class:`~jsbsim_wake.sim.path_bridge.PathBridge` instead: the wakes follow the
flown paths (:mod:`jsbsim_wake.physics.path_wake`); straight mode is untouched.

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

from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.loader import LoadedModel, load_model
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, check_configuration
from jsbsim_wake.jsbsim_io.placement import set_ic_geodetic_height  # i11
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.trim import TrimTarget, trim_aircraft
from jsbsim_wake.physics.coupling import CouplingModel, ReceiverTables
from jsbsim_wake.physics.geodesy import R_ned_from_ecef, ecef_from_geodetic, geodetic_from_ecef
from jsbsim_wake.physics.geometry import effective_tips_b
from jsbsim_wake.physics.path_wake import PathWakeConfig
from jsbsim_wake.scenario import WakeMode
from jsbsim_wake.sim.bridge import N_RAW, bridge_step
from jsbsim_wake.sim.io_layout import IoLayout, raw_from_reads
from jsbsim_wake.sim.telemetry import Telemetry
from jsbsim_wake.sim.vehicle import Vehicle, geometry_from_metrics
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
    """N >= 2 JSBSim FDMs in one process sharing one time step."""

    def __init__(self, setups: Sequence[AircraftSetup], model: CouplingModel, *,
                 origin_lat_rad: float, origin_lon_rad: float, origin_alt_m: float,
                 dt_s: float = DEFAULT_DT_S, wake: bool = True, verbose: bool = False,
                 filament_length_m: float | None = None, aircraft_dir: Path | str | None = None,
                 wake_mode: WakeMode = WakeMode.STRAIGHT,
                 path_config: PathWakeConfig | None = None,
                 load: Callable[..., LoadedModel] = load_model) -> None:
        if len(setups) < 2:
            raise InputError("aircraft: a co-simulation needs at least two aircraft")
        names = [s.name for s in setups]
        if len(set(names)) != len(names):
            raise InputError(f"aircraft: names must be unique, got {names}")
        self.dt_s = dt_s
        self.wake = wake
        self.model = model
        self.origin_ecef_m = ecef_from_geodetic(origin_lat_rad, origin_lon_rad, origin_alt_m)
        self.R_ned0_from_ecef = R_ned_from_ecef(origin_lat_rad, origin_lon_rad)
        self.vehicles: list[Vehicle] = []
        for s in setups:
            self.vehicles.append(Vehicle(s.name, load(s.model, user_dir=aircraft_dir, dt_s=dt_s,
                                                      verbose=verbose)))
            check_configuration(self.vehicles[-1].fdm, s.name, s.configuration)
        self.setups = tuple(setups)
        self._verbose = verbose
        n = len(setups)
        span_m = max(P.SPAN_FT.to_si(v.fdm[P.SPAN_FT.name]) for v in self.vehicles)
        self._k = model.vortex.k_or_nan
        self._nu = model.vortex.nu_or_nan
        self._code = model.vortex.code
        self.raw = np.zeros((n, N_RAW))
        self.io = IoLayout(self.vehicles)
        self._runs = [v.fdm.run for v in self.vehicles]
        self._wake_setters = [v.wake_setters for v in self.vehicles]
        self.gust_ned_fps = np.zeros((n, 3))
        self.rates_eff = np.zeros((n, 3))
        index = {s.name: i for i, s in enumerate(setups)}
        self.telemetry = Telemetry(
            names=tuple(names), roles=tuple(s.role for s in setups),
            leader_index=tuple(index.get(s.leader, -1) if s.leader else -1 for s in setups),
            origin_lat_rad=origin_lat_rad, origin_lon_rad=origin_lon_rad, origin_alt_m=origin_alt_m,
            filament_length_m=filament_length_m or 6.0 * span_m)
        self._leader_index = np.array(self.telemetry.leader_index, dtype=np.int64)
        self.steps = 0
        self._wind_ned_mps = np.zeros(3)
        self._path = None
        self.set_wake_mode(wake_mode, path_config)

    def set_wake_mode(self, mode: WakeMode, path_config: PathWakeConfig | None = None) -> None:
        """Straight (the paper's filaments) or path mode (wakes along the flown paths).

        Path mode starts a fresh history at the next :meth:`couple` (seeded as a
        straight, steady past, so call it after :meth:`initialise`'s trim).
        """
        self.wake_mode = WakeMode(mode)
        self.path_config = path_config or PathWakeConfig()
        self._path = None

    # ----------------------------------------------------------------- set-up
    def initialise(self, wind_ned_mps: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """Place every aircraft, configure it, start its engines and trim it in the wind.

        wind_ned_mps: the ambient wind W (velocity of the air over the ground,
        local NED, m/s).  Every aircraft is trimmed at its true airspeed
        relative to the air, level over the ground at its heading, or along
        its ground track and flight-path angle (:class:`AircraftSetup`), with no
        sideslip (ground velocity = air velocity + W), in its configuration
        (:func:`~jsbsim_wake.jsbsim_io.trim.trim_aircraft`), and W stays in
        ``atmosphere/wind-*-fps`` for the whole run: the way is in
        :mod:`jsbsim_wake.jsbsim_io.wind`, and the trimmed state is checked.
        """
        self._wind_ned_mps[:] = wind_ned_mps     # in place: path mode's cached call holds this array
        wind = self._wind_ned_mps.tolist()
        for s in self.setups:                    # InputError (a vertical wind too strong) before any trim
            s.trim_target.check_wind(wind)
        self._path = None      # path mode: a fresh history from the trimmed state
        for v, s in zip(self.vehicles, self.setups):
            ecef = self.origin_ecef_m + self.R_ned0_from_ecef.T @ np.asarray(s.position_ned_m, float)
            lat, lon, h = geodetic_from_ecef(ecef)
            fdm = v.fdm
            fdm[P.IC_LAT_GEOD_RAD.name] = lat
            fdm[P.IC_LON_RAD.name] = lon
            set_ic_geodetic_height(fdm, h)        # i11: WGS-84 geodetic, not above JSBSim's sea-level radius
            # the gains are tuned in the configuration given (default: cruise, gear up)
            if s.terrain_elevation_m is not None:
                fdm[P.IC_TERRAIN_FT.name] = s.terrain_elevation_m * FT_PER_M
            trim_aircraft(fdm, v.name, s.model, v.n_engines, s.trim_target, wind, s.configuration,
                          height_m=h, verbose=self._verbose)
        self._build_tables()
        self.read_states()

    def _build_tables(self) -> None:
        """Coupling geometry (it needs the c.g., known after run_ic) and the kernels' tables."""
        for v, s in zip(self.vehicles, self.setups):
            v.geometry = geometry_from_metrics(v.fdm, **s.geometry)
        tables = [ReceiverTables.build(v.geometry, self.model) for v in self.vehicles]
        self._segments = np.stack([t.segments_b for t in tables])
        self._w_alpha = np.stack([t.w_alpha for t in tables])
        self._w_beta = np.stack([t.w_beta for t in tables])
        self._lengths = np.stack([t.lengths_m for t in tables])
        self._tips = np.stack([effective_tips_b(v.geometry) for v in self.vehicles])
        self._span_eff = np.array([v.geometry.effective_span_m for v in self.vehicles])
        self._bridge_args = None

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

    # ------------------------------------------------------------------ a step
    def read_states(self) -> None:
        """Every aircraft's raw state (JSBSim units) into :attr:`raw`."""
        io = self.io
        io.reads[:] = [g() for g in io.getters]
        raw_from_reads(io.reads, io.read_map, self.raw)

    def couple(self) -> None:
        """Bridge: wake on every receiver (and the telemetry), from the raw states."""
        if self.wake_mode is WakeMode.PATH:
            if self._path is None:
                from jsbsim_wake.sim.path_bridge import PathBridge
                self._path = PathBridge(self.path_config, len(self.vehicles), self.dt_s,
                                        self._span_eff, self._wind_ned_mps)
            self._path.couple(self)
            return
        if self._bridge_args is None:
            tel = self.telemetry
            # every argument is a persistent array or a constant: build the call once
            self._bridge_args = (
                self.raw, self.origin_ecef_m, self.R_ned0_from_ecef, self._tips, self._span_eff,
                self._segments, self._w_alpha, self._w_beta, self._lengths,
                self.model.rate_terms, self._code, self._k, self._nu, self._wake,
                tel.filament_length_m, self._leader_index, self.gust_ned_fps, self.rates_eff,
                tel.aircraft, tel.pairs, tel.filaments_ned_m)
        bridge_step(*self._bridge_args)

    @property
    def wake(self) -> bool:
        """Whether the wake coupling is on (off: a solo-equivalent run)."""
        return self._wake

    @wake.setter
    def wake(self, on: bool) -> None:
        self._wake = bool(on)
        self._bridge_args = None

    def write_wake(self) -> None:
        """Write every aircraft's effective wind (gust channel) and rates (wake-rate inputs)."""
        # one flat list of values for one flat list of setters: no numpy scalar indexing
        values = self.gust_ned_fps.tolist()
        rates = self.rates_eff.tolist()
        for setters, g, r in zip(self._wake_setters, values, rates):
            setters[0](g[0]); setters[1](g[1]); setters[2](g[2])
            setters[3](r[0]); setters[4](r[1]); setters[5](r[2])

    def step_bare(self) -> None:
        """The FDMs alone, nothing else (the benchmark's reference; a run steps through
        :class:`~jsbsim_wake.sim.loop.StepLoop`)."""
        for run in self._runs:
            run()
