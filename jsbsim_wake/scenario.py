"""Scenarios: frozen dataclasses loaded from TOML and validated on load.

A scenario gives the aircraft (each with its JSBSim model, role, coupling
geometry overrides and gains), the origin and initial condition, the
coupling-model options, ambient wind and JSBSim's own turbulence, the script
of commanded relative positions and leader manoeuvres, limits, duration and
dt.  Unknown keys, wrong types and out-of-range values are
:class:`~jsbsim_wake.errors.InputError` naming the key, raised before
anything runs.  Bundled scenarios live in ``jsbsim_wake/scenarios/`` and run
by name.

Relative positions are in the leader's heading frame: x behind, y right,
z down; in metres, or in spans of the leader (``unit = "span"``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any

from jsbsim_wake import validation as v
from jsbsim_wake.coupling_case import parse_model
from jsbsim_wake.encounter import EncounterConfig, parse_encounter
from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration
from jsbsim_wake.physics.coupling import CouplingModel
from jsbsim_wake.physics.edr import edr_from_intensity
from jsbsim_wake.physics.path_wake import DecayLaw, DecayParameters, NearField, PathWakeConfig, VortexMotion
from jsbsim_wake.physics.path_wake.config import DEFAULT_GROUND_HISTORY_S, DEFAULT_HISTORY_S
from jsbsim_wake.physics.turbulence.milspec import Spectrum
from jsbsim_wake.physics.turbulence.shared import SharedTurbulenceConfig, TurbulenceFieldMode
from jsbsim_wake.physics.wind_profile import WindProfileConfig, WindProfileKind, parse_wind_profile
from jsbsim_wake.procedure import (CONFIGURATION_KEYS, PROCEDURE_KEYS, Autopilot, ProcedureConfig, Runway,
                                   parse_configuration, parse_procedure, parse_runway)
from jsbsim_wake.tomlfile import bundled, read_named_toml

DEFAULT_DT_S = 1.0 / 120.0


class Role(str, Enum):
    LEADER = "leader"
    TRAILER = "trailer"


class OffsetUnit(str, Enum):
    METRE = "m"
    SPAN = "span"


class Reference(str, Enum):
    """What a trailer's station is measured from (``reference``; see the README, "String-stable chains")."""

    PREDECESSOR = "predecessor"   #: its ``leader`` only (the original law; the default behind the formation leader)
    LEADER = "leader"             #: the formation leader, at the chain's summed offsets
    BLEND = "blend"               #: both, the gains' ``predecessor_weight`` on the predecessor (the default in a chain)


class Turbulence(str, Enum):
    """JSBSim's own turbulence models (``atmosphere/turb-type``)."""

    NONE = "none"
    STANDARD = "standard"
    CULP = "culp"
    MILSPEC = "milspec"
    TUSTIN = "tustin"

    @property
    def jsbsim_code(self) -> int:
        return {"none": 0, "standard": 1, "culp": 2, "milspec": 3, "tustin": 4}[self.value]


class WakeMode(str, Enum):
    STRAIGHT = "straight"   #: the paper's filaments along the generator's current velocity
    PATH = "path"           #: filaments along the flown path, descending and decaying (``[wake_path]``)


@dataclass(frozen=True)
class TrailerPhase:
    """From ``at_s`` on, ramp the commanded offset to ``to`` over ``ramp_s``, then hold."""

    name: str
    at_s: float
    to: tuple[float, float, float]
    ramp_s: float = 0.0


@dataclass(frozen=True)
class LeaderPhase:
    """From ``at_s`` on, the leader's targets (None: keep the previous one).

    A turn rate overrides the heading hold until a later phase sets a heading.
    """

    name: str
    at_s: float
    heading_rad: float | None = None
    turn_rate_rad_s: float | None = None
    airspeed_mps: float | None = None
    altitude_m: float | None = None


@dataclass(frozen=True)
class AircraftConfig:
    name: str
    model: str
    role: Role
    leader: str | None = None
    sysid: int | None = None
    gains: str | None = None                    #: bundled gains name or TOML path; default model
    airspeed_mps: float | None = None           #: leaders: initial true airspeed
    heading_rad: float = 0.0                    #: leaders: initial true heading
    altitude_m: float | None = None             #: leaders: initial altitude MSL (default origin)
    unit: OffsetUnit = OffsetUnit.SPAN          #: trailers: unit of start and script offsets
    start: tuple[float, float, float] | None = None   #: trailers: initial offset
    geometry: dict[str, float] = field(default_factory=dict)
    trailer_script: tuple[TrailerPhase, ...] = ()
    leader_script: tuple[LeaderPhase, ...] = ()
    #: trailers: the station's reference (predecessor, formation leader, or a blend).  Left out of
    #: the scenario, it is ``predecessor`` behind the formation leader (where all three are the same
    #: station) and ``blend`` behind another trailer (string-stable: see :func:`default_reference`)
    reference: Reference = Reference.PREDECESSOR
    #: ``"package.module:factory"`` of a Python controller that flies this aircraft
    #: instead of the built-in autopilot (see :mod:`jsbsim_wake.sim.controllers`)
    controller: str | None = None
    #: flaps, gear and mass for the trim and the run (``flaps``, ``gear``, ``mass_kg``)
    configuration: AircraftConfiguration = AircraftConfiguration()
    #: the formation autopilots, or a procedure flown by the path guidance (:mod:`jsbsim_wake.procedure`)
    procedure: ProcedureConfig = ProcedureConfig()

    @property
    def guided(self) -> bool:
        """Flown by the path guidance (``autopilot`` = approach, departure or track)."""
        return self.procedure.autopilot.guided


@dataclass(frozen=True)
class Limits:
    """Divergence: outside these the run stops with a stated reason."""

    max_separation_m: float = 2000.0     #: trailer to its leader
    max_alpha_rad: float = math.radians(25.0)   #: stall
    min_airspeed_fraction: float = 0.6   #: of the initial airspeed
    max_airspeed_fraction: float = 1.5   #: overspeed
    min_agl_m: float = 5.0               #: ground contact
    #: mean speed of a live (ground-station PARAM_SET) move of a trailer's commanded offset, m/s
    live_ramp_mps: float = 0.5


@dataclass(frozen=True)
class Atmosphere:
    """Mean wind and turbulence.

    ``turbulence_field`` chooses the source of the turbulence: ``jsbsim`` (the
    default) runs JSBSim's own model ``turbulence`` in every FDM (seed + i);
    ``shared`` generates one frozen field for the whole formation
    (:mod:`jsbsim_wake.physics.turbulence`) from the same severity, 20 ft wind
    and seed, with ``turbulence_spectrum`` and ``turbulence_resolution_m``
    (finest grid spacing, m; default the smallest span / 6).

    The weather of the long-lived wake (:mod:`jsbsim_wake.physics.path_wake.decay`):
    ``edr_m2_s3`` the eddy dissipation rate (None: from the shared field's
    intensity when it is on, else 0, quiescent air), ``brunt_vaisala_per_s``
    the Brunt-Vaisala frequency (0: neutral), ``ground_height_m`` the
    elevation of the flat ground (MSL; heights of the wind profile are above
    it), ``wind_profile`` the mean wind against height
    (:mod:`jsbsim_wake.physics.wind_profile`; None: ``wind_ned_mps`` at every height).
    """

    wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence: Turbulence = Turbulence.NONE
    turbulence_severity: int = 0         #: milspec/tustin probability-of-exceedance index 0..7
    turbulence_wind_20ft_mps: float = 0.0
    seed: int | None = None
    turbulence_field: TurbulenceFieldMode = TurbulenceFieldMode.JSBSIM
    turbulence_spectrum: Spectrum = Spectrum.VON_KARMAN
    turbulence_resolution_m: float | None = None
    edr_m2_s3: float | None = None
    brunt_vaisala_per_s: float = 0.0
    ground_height_m: float = 0.0
    wind_profile: WindProfileConfig | None = None

    def mean_wind_profile(self) -> WindProfileConfig:
        """The mean wind against height above the ground (constant ``wind_ned_mps`` unless a profile is given)."""
        if self.wind_profile is not None:
            return self.wind_profile
        return WindProfileConfig(WindProfileKind.CONSTANT, self.wind_ned_mps)

    def wake_edr_m2_s3(self, altitude_m: float) -> float:
        """eps for the wake's decay at ``altitude_m`` (m, the height the turbulence's intensities use).

        The scenario's ``edr_m2_s3`` when given; else the shared field's, from its
        intensities there (:func:`~jsbsim_wake.physics.edr.edr_from_intensity`);
        else 0 (quiescent air).
        """
        if self.edr_m2_s3 is not None:
            return self.edr_m2_s3
        shared = self.shared_turbulence()
        if shared is None:
            return 0.0
        return edr_from_intensity(shared.intensity(altitude_m))

    @property
    def jsbsim_turbulence(self) -> Turbulence:
        """The model to switch on in every FDM: NONE when the field is shared."""
        return Turbulence.NONE if self.turbulence_field is TurbulenceFieldMode.SHARED else self.turbulence

    def shared_turbulence(self) -> SharedTurbulenceConfig | None:
        """The shared field's settings, None unless ``turbulence_field = "shared"``."""
        if self.turbulence_field is not TurbulenceFieldMode.SHARED:
            return None
        return SharedTurbulenceConfig(self.turbulence_spectrum, self.turbulence_severity,
                                      self.turbulence_wind_20ft_mps, self.seed,
                                      self.turbulence_resolution_m)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    duration_s: float
    dt_s: float
    origin_lat_rad: float
    origin_lon_rad: float
    origin_alt_m: float
    coupling: CouplingModel
    wake: WakeMode
    atmosphere: Atmosphere
    limits: Limits
    aircraft: tuple[AircraftConfig, ...]
    source_text: str = ""
    source_path: str = ""
    wake_path: PathWakeConfig = field(default_factory=PathWakeConfig)   #: options of wake = "path"
    aircraft_dir: str | None = None     #: the user's own JSBSim aircraft folder, searched first
    runway: Runway | None = None        #: ``[runway]``: the approach and departure procedures' runway
    encounter: EncounterConfig | None = None   #: ``[encounter]``: the follower whose severity is measured

    def index(self, name: str) -> int:
        return [a.name for a in self.aircraft].index(name)


# ---------------------------------------------------------------------------- parsing

_TOP = ("name", "description", "duration_s", "dt_s", "wake", "wake_path", "origin", "coupling",
        "atmosphere", "limits", "aircraft_dir", "runway", "encounter", "aircraft")
_WAKE_PATH = ("sample_interval_s", "history_s", "descent", "decay", "decay_a", "decay_radius_star",
              "decay_nu1_star", "decay_nu2_star", "decay_t2_star", "merge_ratio", "cull_distance_m",
              "near_field", "ground", "motion", "fine_age_s", "coarse_interval_s")
_AIRCRAFT = ("name", "model", "role", "leader", "sysid", "gains", "airspeed_mps", "heading_deg",
             "altitude_m", "unit", "start", "geometry", "script", "controller", "reference",
             *CONFIGURATION_KEYS, *PROCEDURE_KEYS)
_GEOMETRY = ("span_m", "mean_chord_m", "sweep_deg", "dihedral_deg", "x_ac_m", "z_ac_m",
             "body_aft_m", "body_fwd_m", "body_half_height_m", "span_factor")
_CONTROLLER_REF = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")
_TRAILER_PHASE = ("name", "at_s", "to", "ramp_s")
_LEADER_PHASE = ("name", "at_s", "heading_deg", "turn_rate_deg_s", "airspeed_mps", "altitude_m")


def _geometry_overrides(obj: Any, path: str) -> dict[str, float]:
    g = v.mapping(obj, path)
    v.check_keys(g, path, _GEOMETRY)
    out: dict[str, float] = {}
    for key, value in g.items():
        x = v.number(value, v.join(path, key))
        if key.endswith("_deg"):
            out[key.replace("_deg", "_rad")] = math.radians(x)
        else:
            if x <= 0 and key not in ("x_ac_m", "z_ac_m"):
                raise InputError(f"{v.join(path, key)}: must be > 0, got {value!r}")
            out[key] = x
    return out


def _trailer_script(items: Any, path: str) -> tuple[TrailerPhase, ...]:
    if not isinstance(items, list):
        raise InputError(f"{path}: must be a list of tables ([[aircraft.script]])")
    phases = []
    for i, item in enumerate(items):
        p = v.join(path, i)
        m = v.mapping(item, p)
        v.check_keys(m, p, _TRAILER_PHASE)
        phases.append(TrailerPhase(
            name=v.string(v.get(m, "name", p, f"phase {i + 1}"), v.join(p, "name")),
            at_s=v.number(v.get(m, "at_s", p), v.join(p, "at_s"), minimum=0.0),
            to=tuple(v.vector(v.get(m, "to", p), v.join(p, "to"), 3)),  # type: ignore[arg-type]
            ramp_s=v.number(v.get(m, "ramp_s", p, 0.0), v.join(p, "ramp_s"), minimum=0.0)))
    _check_sorted(phases, path)
    return tuple(phases)


def _leader_script(items: Any, path: str) -> tuple[LeaderPhase, ...]:
    if not isinstance(items, list):
        raise InputError(f"{path}: must be a list of tables ([[aircraft.script]])")
    phases = []
    for i, item in enumerate(items):
        p = v.join(path, i)
        m = v.mapping(item, p)
        v.check_keys(m, p, _LEADER_PHASE)

        def opt(key: str, conv=lambda x: x, **lim: float) -> float | None:
            return None if key not in m else conv(v.number(m[key], v.join(p, key), **lim))
        heading = opt("heading_deg", math.radians)
        turn = opt("turn_rate_deg_s", math.radians, minimum=-10.0, maximum=10.0)
        if heading is not None and turn is not None:
            raise InputError(f"{p}: give heading_deg or turn_rate_deg_s, not both")
        phases.append(LeaderPhase(
            name=v.string(v.get(m, "name", p, f"phase {i + 1}"), v.join(p, "name")),
            at_s=v.number(v.get(m, "at_s", p), v.join(p, "at_s"), minimum=0.0),
            heading_rad=heading, turn_rate_rad_s=turn,
            airspeed_mps=opt("airspeed_mps", exclusive_minimum=0.0),
            altitude_m=opt("altitude_m", minimum=-400.0, maximum=20000.0)))
    _check_sorted(phases, path)
    return tuple(phases)


def _wake_path(obj: Any) -> PathWakeConfig:
    """The ``[wake_path]`` table (options of ``wake = "path"``); defaults of PathWakeConfig."""
    w = v.mapping(obj, "wake_path")
    v.check_keys(w, "wake_path", _WAKE_PATH)
    d, dp = PathWakeConfig(), DecayParameters()

    def num(key: str, default: float) -> float:
        return v.number(w.get(key, default), f"wake_path.{key}", exclusive_minimum=0.0)

    params = DecayParameters(a=num("decay_a", dp.a), radius_star=num("decay_radius_star", dp.radius_star),
                             nu1_star=num("decay_nu1_star", dp.nu1_star),
                             nu2_star=num("decay_nu2_star", dp.nu2_star),
                             t2_star=num("decay_t2_star", dp.t2_star))
    ground = v.boolean(w.get("ground", d.ground), "wake_path.ground")
    # an approach or landing study (the ground on) keeps minutes of wake by default
    history_default = DEFAULT_GROUND_HISTORY_S if ground else DEFAULT_HISTORY_S
    return PathWakeConfig(
        sample_interval_s=num("sample_interval_s", d.sample_interval_s),
        history_s=v.number(w.get("history_s", history_default), "wake_path.history_s",
                           exclusive_minimum=0.0, maximum=600.0),
        descent=v.boolean(w.get("descent", d.descent), "wake_path.descent"),
        decay=v.enum(w.get("decay", d.decay.value), "wake_path.decay", DecayLaw),
        decay_parameters=params,
        merge_ratio=v.number(w.get("merge_ratio", d.merge_ratio), "wake_path.merge_ratio",
                             exclusive_minimum=0.0, maximum=2.0),
        cull_distance_m=num("cull_distance_m", d.cull_distance_m),
        near_field=v.enum(w.get("near_field", d.near_field.value), "wake_path.near_field", NearField),
        ground=ground,
        motion=v.enum(w.get("motion", d.motion.value), "wake_path.motion", VortexMotion),
        fine_age_s=num("fine_age_s", d.fine_age_s),
        coarse_interval_s=num("coarse_interval_s", d.coarse_interval_s))


def _check_sorted(phases, path: str) -> None:
    for a, b in zip(phases, phases[1:]):
        if b.at_s < a.at_s:
            raise InputError(f"{path}: phases must be in time order ({b.name!r} at {b.at_s} s "
                             f"comes after {a.name!r} at {a.at_s} s)")


def _aircraft(obj: Any, path: str, runway: Runway | None = None) -> AircraftConfig:
    a = v.mapping(obj, path)
    v.check_keys(a, path, _AIRCRAFT)
    name = v.string(v.get(a, "name", path), v.join(path, "name"))
    if not name or not all(c.isalnum() or c in "_-." for c in name):
        raise InputError(f"{v.join(path, 'name')}: use letters, digits, '_', '-', '.', got {name!r}")
    model = v.string(v.get(a, "model", path), v.join(path, "model"))
    role = v.enum(v.get(a, "role", path), v.join(path, "role"), Role)
    sysid = a.get("sysid")
    if sysid is not None:
        sysid = v.integer(sysid, v.join(path, "sysid"), minimum=1)
        if sysid > 255:
            raise InputError(f"{v.join(path, 'sysid')}: must be <= 255, got {sysid}")
    gains = a.get("gains")
    if gains is not None:
        gains = v.string(gains, v.join(path, "gains"))
    geometry = _geometry_overrides(a.get("geometry", {}), v.join(path, "geometry"))
    controller = a.get("controller")
    if controller is not None:
        controller = v.string(controller, v.join(path, "controller"))
        if not _CONTROLLER_REF.match(controller):
            raise InputError(f"{v.join(path, 'controller')}: must be \"package.module:factory\", "
                             f"got {controller!r}")
    script = a.get("script", [])
    configuration = parse_configuration(a, path)
    procedure = parse_procedure(a, path, leader=role is Role.LEADER, has_runway=runway is not None)
    if procedure.autopilot.guided:
        return _guided_aircraft(a, path, name, model, role, sysid, gains, geometry, controller, configuration,
                                procedure, runway)
    if role is Role.LEADER:
        for key in ("leader", "start", "unit", "reference"):
            if key in a:
                raise InputError(f"{v.join(path, key)}: only trailers have a {key}")
        return AircraftConfig(
            name=name, model=model, role=role, sysid=sysid, gains=gains, geometry=geometry,
            controller=controller, configuration=configuration,
            airspeed_mps=v.number(v.get(a, "airspeed_mps", path), v.join(path, "airspeed_mps"),
                                  exclusive_minimum=0.0, maximum=400.0),
            heading_rad=math.radians(v.number(v.get(a, "heading_deg", path, 0.0), v.join(path, "heading_deg"),
                                              minimum=-360.0, maximum=360.0)),
            altitude_m=None if "altitude_m" not in a else v.number(
                a["altitude_m"], v.join(path, "altitude_m"), minimum=-400.0, maximum=20000.0),
            leader_script=_leader_script(script, v.join(path, "script")))
    for key in ("airspeed_mps", "heading_deg", "altitude_m"):
        if key in a:
            raise InputError(f"{v.join(path, key)}: a trailer takes its leader's {key}")
    return AircraftConfig(
        name=name, model=model, role=role, sysid=sysid, gains=gains, geometry=geometry,
        controller=controller, configuration=configuration,
        leader=v.string(v.get(a, "leader", path), v.join(path, "leader")),
        unit=v.enum(v.get(a, "unit", path, "span"), v.join(path, "unit"), OffsetUnit),
        # absent: resolved once every aircraft is known (default_reference)
        reference=v.enum(v.get(a, "reference", path, "predecessor"), v.join(path, "reference"), Reference),
        start=tuple(v.vector(v.get(a, "start", path), v.join(path, "start"), 3)),  # type: ignore[arg-type]
        trailer_script=_trailer_script(script, v.join(path, "script")))


def _guided_aircraft(a, path: str, name: str, model: str, role: Role, sysid, gains, geometry, controller,
                     configuration: AircraftConfiguration, procedure: ProcedureConfig,
                     runway: Runway | None) -> AircraftConfig:
    """An aircraft flown by the path guidance: no script, no station, its heading and height from its path."""
    what = f"autopilot = {procedure.autopilot.value!r}"
    for key in ("script", "start", "unit", "reference", "heading_deg", "altitude_m"):
        if key in a:
            why = ("its path sets its heading and height" if key in ("heading_deg", "altitude_m")
                   else "it flies its procedure, not a script or a station")
            raise InputError(f"{v.join(path, key)}: not a key of an aircraft with {what} ({why})")
    leader = None
    if role is Role.TRAILER:
        leader = v.string(v.get(a, "leader", path), v.join(path, "leader"))
    elif "leader" in a:
        raise InputError(f"{v.join(path, 'leader')}: only trailers have a leader")
    airspeed = a.get("airspeed_mps")
    if role is Role.LEADER and airspeed is None:
        raise InputError(f"{v.join(path, 'airspeed_mps')}: missing required field")
    return AircraftConfig(
        name=name, model=model, role=role, leader=leader, sysid=sysid, gains=gains, geometry=geometry,
        controller=controller, configuration=configuration, procedure=procedure,
        airspeed_mps=None if airspeed is None else v.number(airspeed, v.join(path, "airspeed_mps"),
                                                            exclusive_minimum=0.0, maximum=400.0),
        heading_rad=runway.heading_rad if runway is not None and procedure.autopilot.uses_runway else 0.0,
        unit=OffsetUnit.METRE)


def _check_procedures(aircraft: tuple[AircraftConfig, ...]) -> None:
    """A procedure's trailer follows a leader that flies the same procedure (the same path)."""
    by_name = {a.name: a for a in aircraft}
    for i, a in enumerate(aircraft):
        if not (a.guided and a.role is Role.TRAILER):
            continue
        lead = by_name[a.leader]      # type: ignore[index]
        if a.procedure.autopilot.uses_runway and lead.procedure.autopilot is not a.procedure.autopilot \
                and a.procedure.distance_m is None:
            raise InputError(f"aircraft[{i}].leader: {a.name!r} is separated from {lead.name!r} on the "
                             f"{a.procedure.autopilot.value} path, but {lead.name!r} does not fly it "
                             f"(its autopilot is {lead.procedure.autopilot.value!r}); use distance_nm instead")


def _atmosphere(atm: Any) -> Atmosphere:
    seed = atm.get("seed")
    field_mode = v.enum(atm.get("turbulence_field", "jsbsim"), "atmosphere.turbulence_field",
                        TurbulenceFieldMode)
    shared = field_mode is TurbulenceFieldMode.SHARED
    if not shared:
        for key in ("turbulence_spectrum", "turbulence_resolution_m"):
            if key in atm:
                raise InputError(f"atmosphere.{key}: applies only with turbulence_field = \"shared\"")
    turbulence = v.enum(atm.get("turbulence", "none"), "atmosphere.turbulence", Turbulence)
    if shared and turbulence in (Turbulence.STANDARD, Turbulence.CULP):
        raise InputError(f"atmosphere.turbulence: {turbulence.value!r} is one of JSBSim's per-aircraft "
                         "models; with turbulence_field = \"shared\" leave it out (or use milspec/tustin, "
                         "whose severity and 20 ft wind set the shared field)")
    resolution = atm.get("turbulence_resolution_m")
    wind = tuple(v.vector(atm.get("wind_ned_mps", [0, 0, 0]), "atmosphere.wind_ned_mps", 3))
    edr = atm.get("edr_m2_s3")
    atmosphere = Atmosphere(
        wind_ned_mps=wind,  # type: ignore[arg-type]
        turbulence=turbulence,
        turbulence_severity=v.integer(atm.get("turbulence_severity", 0), "atmosphere.turbulence_severity",
                                      choices=range(8)),
        turbulence_wind_20ft_mps=v.number(atm.get("turbulence_wind_20ft_mps", 0.0),
                                          "atmosphere.turbulence_wind_20ft_mps", minimum=0.0, maximum=60.0),
        seed=None if seed is None else v.integer(seed, "atmosphere.seed", minimum=0),
        turbulence_field=field_mode,
        turbulence_spectrum=v.enum(atm.get("turbulence_spectrum", "von_karman"),
                                   "atmosphere.turbulence_spectrum", Spectrum),
        turbulence_resolution_m=None if resolution is None else v.number(
            resolution, "atmosphere.turbulence_resolution_m", exclusive_minimum=0.0, maximum=100.0),
        edr_m2_s3=None if edr is None else v.number(edr, "atmosphere.edr_m2_s3", minimum=0.0, maximum=1.0),
        brunt_vaisala_per_s=v.number(atm.get("brunt_vaisala_per_s", 0.0), "atmosphere.brunt_vaisala_per_s",
                                     minimum=0.0, maximum=0.1),
        ground_height_m=v.number(atm.get("ground_height_m", 0.0), "atmosphere.ground_height_m",
                                 minimum=-400.0, maximum=9000.0),
        wind_profile=None if "wind_profile" not in atm else parse_wind_profile(
            atm["wind_profile"], wind, "wind_ned_mps" in atm))
    atmosphere.shared_turbulence()    # validates the shared field's settings
    return atmosphere


def parse_scenario(doc: Any, *, name: str, source_text: str = "", source_path: str = "") -> Scenario:
    """Validate a scenario document (the parsed TOML)."""
    d = v.mapping(doc, "")
    v.check_keys(d, "", _TOP)
    o = v.mapping(v.get(d, "origin", ""), "origin")
    v.check_keys(o, "origin", ("lat_deg", "lon_deg", "alt_m"))
    atm = v.mapping(d.get("atmosphere", {}), "atmosphere")
    v.check_keys(atm, "atmosphere", ("wind_ned_mps", "turbulence", "turbulence_severity",
                                     "turbulence_wind_20ft_mps", "seed", "turbulence_field",
                                     "turbulence_spectrum", "turbulence_resolution_m", "edr_m2_s3",
                                     "brunt_vaisala_per_s", "ground_height_m", "wind_profile"))
    lim = v.mapping(d.get("limits", {}), "limits")
    v.check_keys(lim, "limits", ("max_separation_m", "max_alpha_deg", "min_airspeed_fraction",
                                 "max_airspeed_fraction", "min_agl_m", "live_ramp_mps"))
    defaults = Limits()
    limits = Limits(
        max_separation_m=v.number(lim.get("max_separation_m", defaults.max_separation_m),
                                  "limits.max_separation_m", exclusive_minimum=0.0),
        max_alpha_rad=math.radians(v.number(lim.get("max_alpha_deg", math.degrees(defaults.max_alpha_rad)),
                                            "limits.max_alpha_deg", exclusive_minimum=0.0, maximum=90.0)),
        min_airspeed_fraction=v.number(lim.get("min_airspeed_fraction", defaults.min_airspeed_fraction),
                                       "limits.min_airspeed_fraction", minimum=0.0, maximum=1.0),
        max_airspeed_fraction=v.number(lim.get("max_airspeed_fraction", defaults.max_airspeed_fraction),
                                       "limits.max_airspeed_fraction", minimum=1.0),
        min_agl_m=v.number(lim.get("min_agl_m", defaults.min_agl_m), "limits.min_agl_m"),
        live_ramp_mps=v.number(lim.get("live_ramp_mps", defaults.live_ramp_mps), "limits.live_ramp_mps",
                               exclusive_minimum=0.0, maximum=50.0))
    atmosphere = _atmosphere(atm)
    items = v.get(d, "aircraft", "")
    if not isinstance(items, list) or len(items) < 2:
        raise InputError("aircraft: at least two [[aircraft]] tables are required")
    runway = None if "runway" not in d else parse_runway(d["runway"], math.radians(
        v.number(v.get(o, "lat_deg", "origin"), "origin.lat_deg")), math.radians(
        v.number(v.get(o, "lon_deg", "origin"), "origin.lon_deg")))
    aircraft = tuple(_aircraft(item, f"aircraft[{i}]", runway) for i, item in enumerate(items))
    names = [a.name for a in aircraft]
    for i, a in enumerate(aircraft):
        if names.count(a.name) > 1:
            raise InputError(f"aircraft[{i}].name: duplicate name {a.name!r}")
        if a.role is Role.TRAILER:
            if a.leader not in names:
                raise InputError(f"aircraft[{i}].leader: no aircraft named {a.leader!r}")
            if a.leader == a.name:
                raise InputError(f"aircraft[{i}].leader: an aircraft cannot lead itself")
    if not any(a.role is Role.LEADER for a in aircraft):
        raise InputError("aircraft: at least one aircraft must have role = \"leader\"")
    _check_chains(aircraft)
    _check_procedures(aircraft)
    if runway is None and any(a.guided and a.procedure.autopilot.uses_runway for a in aircraft):
        raise InputError("runway: missing required table")      # (parse_procedure names the aircraft first)
    aircraft = tuple(a if a.role is Role.LEADER or a.guided or "reference" in item
                     else replace(a, reference=default_reference(a, aircraft))
                     for a, item in zip(aircraft, items))
    sysids = [a.sysid for a in aircraft if a.sysid is not None]
    if len(set(sysids)) != len(sysids):
        raise InputError("aircraft: sysid values must be unique")
    dt_s = v.number(d.get("dt_s", DEFAULT_DT_S), "dt_s", exclusive_minimum=0.0, maximum=0.1)
    return Scenario(
        name=v.string(d.get("name", name), "name"),
        description=v.string(d.get("description", ""), "description"),
        duration_s=v.number(v.get(d, "duration_s", ""), "duration_s", exclusive_minimum=0.0,
                            maximum=86400.0),
        dt_s=dt_s,
        origin_lat_rad=math.radians(v.number(v.get(o, "lat_deg", "origin"), "origin.lat_deg",
                                             minimum=-89.0, maximum=89.0)),
        origin_lon_rad=math.radians(v.number(v.get(o, "lon_deg", "origin"), "origin.lon_deg",
                                             minimum=-180.0, maximum=180.0)),
        origin_alt_m=v.number(v.get(o, "alt_m", "origin"), "origin.alt_m", minimum=-400.0, maximum=20000.0),
        coupling=parse_model(v.get(d, "coupling", ""), "coupling"),
        wake=v.enum(d.get("wake", "straight"), "wake", WakeMode),
        atmosphere=atmosphere, limits=limits, aircraft=aircraft,
        source_text=source_text, source_path=source_path,
        wake_path=_wake_path(d.get("wake_path", {})),
        aircraft_dir=_aircraft_dir(d.get("aircraft_dir"), source_path), runway=runway,
        encounter=None if "encounter" not in d else parse_encounter(d["encounter"], names))


def _aircraft_dir(value: Any, source_path: str) -> str | None:
    """The user's aircraft folder; a relative path is relative to the scenario file."""
    if value is None:
        return None
    folder = Path(v.string(value, "aircraft_dir")).expanduser()
    if not folder.is_absolute() and source_path and Path(source_path).is_file():
        folder = Path(source_path).resolve().parent / folder
    if not folder.is_dir():
        raise InputError(f"aircraft_dir: {str(folder)!r} is not a directory")
    return str(folder)


def default_reference(trailer: AircraftConfig, aircraft: tuple[AircraftConfig, ...]) -> Reference:
    """The reference of a trailer whose scenario leaves ``reference`` out.

    Behind another trailer, ``blend``: with ``predecessor`` each wing relays
    its predecessor's corrections and feed-forwards, and errors grow down a
    chain until a wing stalls (string instability; README, "String-stable
    chains").  Behind the formation leader, ``predecessor``, the original
    law: there the predecessor *is* the formation leader, so every reference
    names the same station, and the law is the one that flies bit for bit as
    before.
    """
    leader = next(a for a in aircraft if a.name == trailer.leader)
    return Reference.BLEND if leader.role is Role.TRAILER else Reference.PREDECESSOR


def _check_chains(aircraft: tuple[AircraftConfig, ...]) -> None:
    by_name = {a.name: a for a in aircraft}
    for a in aircraft:
        seen = {a.name}
        cur = a
        while cur.role is Role.TRAILER:
            cur = by_name[cur.leader]  # type: ignore[index]
            if cur.name in seen:
                raise InputError(f"aircraft {a.name!r}: its chain of leaders is a loop")
            seen.add(cur.name)


def bundled_scenarios() -> dict[str, Any]:
    """Name -> resource of every bundled scenario."""
    return bundled("scenarios")


def load_scenario(name_or_path: str) -> Scenario:
    """Load a bundled scenario by name, or a TOML file by path."""
    src = read_named_toml(name_or_path, "scenarios", "scenario")
    try:
        return parse_scenario(src.doc, name=src.stem, source_text=src.text, source_path=str(name_or_path))
    except InputError as exc:
        raise InputError(f"{src.label}: {exc}") from None
