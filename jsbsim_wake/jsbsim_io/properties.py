"""One typed catalogue of every JSBSim property the project reads or writes.

Each :class:`Prop` names a JSBSim property, its JSBSim unit, how the project
uses it (:class:`Access`) and what it means.  :func:`bind` checks a list of
them against a loaded model and returns cached ``FGPropertyNode`` objects.

Why the check matters: JSBSim silently *creates* a misspelt property on
write, returns 0 for an unknown one on ``fdm[name]`` reads, and silently
ignores writes to read-only (getter-only) properties.  :func:`bind` asks the
property manager whether the node exists (``hasNode``) before touching it and
compares the node's READ/WRITE attributes with the catalogue.

Indexed properties (one per engine) carry ``{i}`` in their name; make the
concrete entry with :meth:`Prop.at`.

Cost (jsbsim 1.3.3, 2-core machine, see :mod:`.bench`): a cached node reads in
tens of nanoseconds, ``fdm[name]`` costs about half a microsecond; bind once,
then use the nodes in the hot loop.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from jsbsim_wake import units
from jsbsim_wake.errors import InputError, ModelError

if TYPE_CHECKING:  # jsbsim is only needed for type names here
    import jsbsim




class Unit(enum.Enum):
    """JSBSim unit of a property, with the factor that turns it into SI."""

    RAD = ("rad", 1.0)
    RAD_S = ("rad/s", 1.0)
    IN = ("in", units.M_PER_FT / 12.0)
    FT = ("ft", units.M_PER_FT)
    FT_S = ("ft/s", units.M_PER_FT)
    FT2 = ("ft^2", units.M_PER_FT**2)
    SLUG_FT3 = ("slug/ft^3", units.KG_M3_PER_SLUG_FT3)
    PSF = ("lbf/ft^2", units.PA_PER_PSF)
    LBF = ("lbf", units.N_PER_LBF)
    LBF_FT = ("lbf ft", units.NM_PER_LBFFT)
    LB_S = ("lb/s", units.KG_PER_LB)
    LB = ("lb", units.KG_PER_LB)
    PERCENT = ("%", 0.01)
    S = ("s", 1.0)
    NORM = ("normalised", 1.0)
    NONE = ("1", 1.0)
    FLAG = ("flag/enum", 1.0)

    @property
    def symbol(self) -> str:
        """Printable unit symbol, e.g. ``"ft/s"``."""
        return self.value[0]

    @property
    def si_per_unit(self) -> float:
        """Multiply a JSBSim value by this to get SI (m, s, kg, N, rad, Pa)."""
        return self.value[1]


class Access(enum.Enum):
    """How the project uses a property; :func:`bind` checks the model agrees."""

    READ = "read"            #: the project only reads it; must be readable
    WRITE = "write"          #: the project only writes it (trigger); must be writable
    READ_WRITE = "read-write"  #: the project writes and reads it back

    @property
    def needs_read(self) -> bool:
        """True when the node must carry JSBSim's READ attribute."""
        return self is not Access.WRITE

    @property
    def needs_write(self) -> bool:
        """True when the node must carry JSBSim's WRITE attribute."""
        return self is not Access.READ


@dataclass(frozen=True)
class Prop:
    """One JSBSim property as the project sees it.

    ``required=False`` marks a property that some models lack (fuel flow of an
    electric motor, the wake inputs of a stock model); :func:`bind` maps it to
    ``None`` there instead of raising.
    """

    name: str
    unit: Unit
    access: Access
    description: str
    required: bool = True

    def at(self, i: int) -> Prop:
        """The concrete entry for index ``i`` of an indexed (``{i}``) property."""
        if "{i}" not in self.name:
            raise InputError(f"property {self.name!r}: is not indexed")
        if i < 0:
            raise InputError(f"property {self.name!r}: index must be >= 0, got {i}")
        return replace(self, name=self.name.replace("{i}", str(i)))

    def as_access(self, access: Access) -> Prop:
        """The same property used with another access (e.g. to test a write)."""
        return replace(self, access=access)

    def to_si(self, value: float) -> float:
        """Convert a JSBSim value of this property to SI."""
        return value * self.unit.si_per_unit

    def from_si(self, value_si: float) -> float:
        """Convert an SI value to this property's JSBSim unit (set-up writes: the roll-authority trim)."""
        return value_si / self.unit.si_per_unit


_R, _W, _RW = Access.READ, Access.WRITE, Access.READ_WRITE


class P:
    """Namespace of every catalogued property (attribute name = meaning)."""

    # --- simulation --------------------------------------------------------
    SIM_TIME_S = Prop("simulation/sim-time-sec", Unit.S, _R, "simulation time")
    DT_S = Prop("simulation/dt", Unit.S, _R, "integration step")
    RANDOM_SEED = Prop("simulation/randomseed", Unit.FLAG, _RW,
                       "seed of the FDM's random numbers (its turbulence); a write reseeds")
    DO_SIMPLE_TRIM = Prop("simulation/do_simple_trim", Unit.FLAG, _W,
                          "write a trim mode (0 longitudinal, 1 full, ...) to trim now")
    TRIM_COMPLETED = Prop("simulation/trim-completed", Unit.FLAG, _R,
                          "1 after a successful trim")

    # --- position ----------------------------------------------------------
    LAT_GEOD_RAD = Prop("position/lat-geod-rad", Unit.RAD, _R, "geodetic latitude")
    LON_RAD = Prop("position/long-gc-rad", Unit.RAD, _R,
                   "longitude (geocentric and geodetic longitudes are equal)")
    ALT_SL_FT = Prop("position/h-sl-ft", Unit.FT, _R,
                     "height above JSBSim's sea-level radius (not the WGS-84 geodetic height)")
    GEOD_ALT_FT = Prop("position/geod-alt-ft", Unit.FT, _R, "WGS-84 geodetic height")
    ALT_AGL_FT = Prop("position/h-agl-ft", Unit.FT, _R, "height above the terrain")
    ECEF_X_FT = Prop("position/ecef-x-ft", Unit.FT, _R, "c.m. position, ECEF x")
    ECEF_Y_FT = Prop("position/ecef-y-ft", Unit.FT, _R, "c.m. position, ECEF y")
    ECEF_Z_FT = Prop("position/ecef-z-ft", Unit.FT, _R, "c.m. position, ECEF z")

    # --- velocities ----------------------------------------------------------
    V_NORTH_FPS = Prop("velocities/v-north-fps", Unit.FT_S, _R, "ground velocity, north (NED)")
    V_EAST_FPS = Prop("velocities/v-east-fps", Unit.FT_S, _R, "ground velocity, east (NED)")
    V_DOWN_FPS = Prop("velocities/v-down-fps", Unit.FT_S, _R, "ground velocity, down (NED)")
    VTAS_FPS = Prop("velocities/vt-fps", Unit.FT_S, _R, "true airspeed")
    VCAS_FPS = Prop("velocities/vc-fps", Unit.FT_S, _R, "calibrated airspeed")
    MACH = Prop("velocities/mach", Unit.NONE, _R, "Mach number")
    P_RAD_S = Prop("velocities/p-rad_sec", Unit.RAD_S, _R, "body roll rate (w.r.t. ECEF), body x")
    Q_RAD_S = Prop("velocities/q-rad_sec", Unit.RAD_S, _R, "body pitch rate, body y")
    R_RAD_S = Prop("velocities/r-rad_sec", Unit.RAD_S, _R, "body yaw rate, body z")

    # --- attitude and air data -----------------------------------------------
    PHI_RAD = Prop("attitude/phi-rad", Unit.RAD, _R, "roll angle (3-2-1 Euler)")
    THETA_RAD = Prop("attitude/theta-rad", Unit.RAD, _R, "pitch angle (3-2-1 Euler)")
    PSI_RAD = Prop("attitude/psi-rad", Unit.RAD, _R, "true heading (3-2-1 Euler), [0, 2 pi)")
    ALPHA_RAD = Prop("aero/alpha-rad", Unit.RAD, _R, "angle of attack")
    BETA_RAD = Prop("aero/beta-rad", Unit.RAD, _R, "sideslip angle")
    QBAR_PSF = Prop("aero/qbar-psf", Unit.PSF, _R, "dynamic pressure")
    B_OVER_2V_S = Prop("aero/bi2vel", Unit.S, _R, "span / (2 true airspeed)")
    RHO_SLUG_FT3 = Prop("atmosphere/rho-slugs_ft3", Unit.SLUG_FT3, _R, "air density")

    # --- aerodynamic forces and moments --------------------------------------
    F_WIND_Z_AERO_LBF = Prop("forces/fwz-aero-lbs", Unit.LBF, _R,
                             "lift (LIFT axis total, positive up: fwz = +lift)")
    L_AERO_LBFFT = Prop("moments/l-aero-lbsft", Unit.LBF_FT, _R,
                        "aero rolling moment about the c.g., body x")

    NZ = Prop("accelerations/Nz", Unit.NONE, _R,
              "load factor at the c.g., body z, positive up (1 in unaccelerated level flight at zero pitch)")

    # --- geometry ------------------------------------------------------------
    SPAN_FT = Prop("metrics/bw-ft", Unit.FT, _R, "wing span")
    AREA_FT2 = Prop("metrics/Sw-sqft", Unit.FT2, _R, "wing reference area")
    CHORD_FT = Prop("metrics/cbarw-ft", Unit.FT, _R, "mean aerodynamic chord")
    AERO_RP_X_IN = Prop("metrics/aero-rp-x-in", Unit.IN, _R,
                        "aerodynamic reference point, structural x (aft positive)")
    AERO_RP_Z_IN = Prop("metrics/aero-rp-z-in", Unit.IN, _R,
                        "aerodynamic reference point, structural z (up positive)")
    WEIGHT_LBF = Prop("inertia/weight-lbs", Unit.LB, _R, "total weight (mass in lb)")
    EMPTY_WEIGHT_LB = Prop("inertia/empty-weight-lbs", Unit.LB, _R, "empty weight (mass in lb)")
    POINTMASS_WEIGHT_LB = Prop("inertia/pointmass-weight-lbs[{i}]", Unit.LB, _R,
                               "point mass i (crew, payload)", required=False)
    CG_X_IN = Prop("inertia/cg-x-in", Unit.IN, _R, "c.g., structural x (valid after run_ic)")
    CG_Z_IN = Prop("inertia/cg-z-in", Unit.IN, _R, "c.g., structural z (valid after run_ic)")

    # --- flight controls -----------------------------------------------------
    AILERON_CMD = Prop("fcs/aileron-cmd-norm", Unit.NORM, _RW, "aileron command, -1..1")
    ELEVATOR_CMD = Prop("fcs/elevator-cmd-norm", Unit.NORM, _RW, "elevator command, -1..1")
    RUDDER_CMD = Prop("fcs/rudder-cmd-norm", Unit.NORM, _RW, "rudder command, -1..1")
    THROTTLE_CMD = Prop("fcs/throttle-cmd-norm[{i}]", Unit.NORM, _RW,
                        "throttle command of engine i, 0..1")
    PITCH_TRIM_CMD = Prop("fcs/pitch-trim-cmd-norm", Unit.NORM, _RW, "pitch trim (JSBSim's trim sets it)",
                          required=False)
    LEFT_AILERON_POS_RAD = Prop("fcs/left-aileron-pos-rad", Unit.RAD, _R,
                                "left aileron deflection (the airliners' and c172p's roll terms read it; the f16's read "
                                "fcs/aileron-pos-rad, before its speed compensation)",
                                required=False)
    GEAR_CMD = Prop("gear/gear-cmd-norm", Unit.NORM, _RW, "landing gear command, 0 up .. 1 down",
                    required=False)
    FLAP_CMD = Prop("fcs/flap-cmd-norm", Unit.NORM, _RW, "flap lever, 0 up .. 1 full (detents per model; "
                    "airliners trim on approach only with flaps: NOTES)", required=False)
    MASS_LB = Prop("inertia/weight-lbs", Unit.LB, _R, "the aircraft's weight (mass in lb)")
    MIXTURE_CMD = Prop("fcs/mixture-cmd-norm[{i}]", Unit.NORM, _RW,
                       "mixture command of engine i (piston engines)", required=False)

    # --- propulsion ----------------------------------------------------------
    THRUST_LBF = Prop("propulsion/engine[{i}]/thrust-lbs", Unit.LBF, _R, "thrust of engine i")
    FUEL_FLOW_LB_S = Prop("propulsion/engine[{i}]/fuel-flow-rate-pps", Unit.LB_S, _R,
                          "fuel flow of engine i", required=False)
    MAGNETO_CMD = Prop("propulsion/magneto_cmd", Unit.FLAG, _W,
                       "magneto switch of the piston engines (3: both; write-only)", required=False)
    ALL_ENGINES_SET_RUNNING = Prop("propulsion/set-running", Unit.FLAG, _W,
                                   "write -1 to start every engine at once (also the piston engines, which "
                                   "engine[i]/set-running leaves stopped on the c172p)")
    ENGINE_SET_RUNNING = Prop("propulsion/engine[{i}]/set-running", Unit.FLAG, _RW,
                              "1 starts engine i at once")
    PROPULSION_SET_RUNNING = Prop("propulsion/set-running", Unit.FLAG, _W,
                                  "-1 starts every engine JSBSim's way (FGPropulsion::InitRunning: piston "
                                  "engines' magnetos and propeller too)")
    TANK_CONTENTS_LB = Prop("propulsion/tank[{i}]/contents-lbs", Unit.LB, _RW,
                            "fuel in tank i (written to set an aircraft's mass: jsbsim_io.configuration)")
    TANK_PCT_FULL = Prop("propulsion/tank[{i}]/pct-full", Unit.PERCENT, _R,
                         "fuel in tank i, percent of its capacity (contents / capacity)")

    # --- wind, gusts and turbulence (NED, velocity of the air over ground) ----
    WIND_NORTH_FPS = Prop("atmosphere/wind-north-fps", Unit.FT_S, _RW,
                          "steady wind, north (reset by run_ic to the IC wind)")
    WIND_EAST_FPS = Prop("atmosphere/wind-east-fps", Unit.FT_S, _RW, "steady wind, east")
    WIND_DOWN_FPS = Prop("atmosphere/wind-down-fps", Unit.FT_S, _RW, "steady wind, down")
    WIND_PSI_RAD = Prop("atmosphere/psiw-rad", Unit.RAD, _RW,
                        "direction the steady wind blows towards; orients JSBSim's own turbulence.  JSBSim "
                        "updates it only while the north wind is not 0; writing it rewrites the wind's "
                        "north and east from the magnitude and zeroes its down component")
    GUST_NORTH_FPS = Prop("atmosphere/gust-north-fps", Unit.FT_S, _RW,
                          "gust, north: the wake's effective-wind channel (survives run_ic)")
    GUST_EAST_FPS = Prop("atmosphere/gust-east-fps", Unit.FT_S, _RW, "gust, east")
    GUST_DOWN_FPS = Prop("atmosphere/gust-down-fps", Unit.FT_S, _RW, "gust, down")
    TURB_TYPE = Prop("atmosphere/turb-type", Unit.FLAG, _RW,
                     "turbulence model: 0 none, 1 standard, 2 culp, 3 milspec, 4 tustin")
    TURB_SEVERITY = Prop("atmosphere/turbulence/milspec/severity", Unit.FLAG, _RW,
                         "MIL-spec turbulence severity index (0..7)")
    TURB_WIND_20FT_FPS = Prop("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
                              Unit.FT_S, _RW, "MIL-spec wind speed at 20 ft AGL")
    P_TURB_RAD_S = Prop("atmosphere/p-turb-rad_sec", Unit.RAD_S, _R,
                        "turbulence roll rate (getter only in JSBSim 1.3.3)")

    # --- the wake's rate inputs (wake-aware models only) ---------------------
    WAKE_P_EFF_RAD_S = Prop("wake/p-eff-rad_sec", Unit.RAD_S, _RW,
                            "effective air roll rate of the wake, body x (Eqs. 44-48)",
                            required=False)
    WAKE_Q_EFF_RAD_S = Prop("wake/q-eff-rad_sec", Unit.RAD_S, _RW,
                            "effective air pitch rate of the wake, body y", required=False)
    WAKE_R_EFF_RAD_S = Prop("wake/r-eff-rad_sec", Unit.RAD_S, _RW,
                            "effective air yaw rate of the wake, body z", required=False)

    # --- initial conditions ----------------------------------------------------
    IC_LAT_GEOD_RAD = Prop("ic/lat-geod-rad", Unit.RAD, _RW, "initial geodetic latitude")
    IC_LON_RAD = Prop("ic/long-gc-rad", Unit.RAD, _RW, "initial longitude")
    IC_ALT_SL_FT = Prop("ic/h-sl-ft", Unit.FT, _RW,
                        "initial height above JSBSim's sea-level radius (not geodetic)")
    IC_GEOD_ALT_FT = Prop("ic/geod-alt-ft", Unit.FT, _R,
                          "initial WGS-84 geodetic height (jsbsim 1.3.3 ignores writes: read only)")
    IC_TERRAIN_FT = Prop("ic/terrain-elevation-ft", Unit.FT, _RW, "terrain elevation under the aircraft")
    IC_VTAS_FPS = Prop("ic/vt-fps", Unit.FT_S, _RW, "initial true airspeed")
    IC_V_NORTH_FPS = Prop("ic/vn-fps", Unit.FT_S, _RW,
                          "initial ground velocity, north (kept in NED through the trim: jsbsim_io.wind)")
    IC_V_EAST_FPS = Prop("ic/ve-fps", Unit.FT_S, _RW, "initial ground velocity, east")
    IC_V_DOWN_FPS = Prop("ic/vd-fps", Unit.FT_S, _RW, "initial ground velocity, down")
    IC_VGROUND_FPS = Prop("ic/vg-fps", Unit.FT_S, _RW,
                          "initial ground speed (0 zeroes the ground velocity and keeps the IC's wind)")
    IC_VWIND_MAG_FPS = Prop("ic/vw-mag-fps", Unit.FT_S, _RW,
                            "horizontal wind of the initial condition (its airspeed vector minus its ground "
                            "velocity: the opposite of FGWinds' sign, see jsbsim_io.wind)")
    IC_P_RAD_S = Prop("ic/p-rad_sec", Unit.RAD_S, _RW, "initial body roll rate")
    IC_PSI_RAD = Prop("ic/psi-true-rad", Unit.RAD, _RW, "initial true heading")
    IC_GAMMA_RAD = Prop("ic/gamma-rad", Unit.RAD, _RW, "initial flight-path angle")
    IC_ALPHA_RAD = Prop("ic/alpha-rad", Unit.RAD, _RW, "initial angle of attack")
    IC_BETA_RAD = Prop("ic/beta-rad", Unit.RAD, _RW, "initial sideslip")
    IC_THETA_RAD = Prop("ic/theta-rad", Unit.RAD, _RW, "initial pitch angle")
    IC_PHI_RAD = Prop("ic/phi-rad", Unit.RAD, _RW, "initial roll angle")


def catalogue() -> tuple[Prop, ...]:
    """Every catalogued property, in declaration order."""
    return tuple(v for v in vars(P).values() if isinstance(v, Prop))


#: The initial condition of a fresh FDM is every one of these 0, written in this order (:mod:`.pool`):
#: the velocity and the angles first, then the position, its height last.
IC_FRESH_ORDER: tuple[Prop, ...] = (
    P.IC_VTAS_FPS, P.IC_ALPHA_RAD, P.IC_BETA_RAD, P.IC_PHI_RAD, P.IC_THETA_RAD, P.IC_PSI_RAD, P.IC_GAMMA_RAD,
    P.IC_TERRAIN_FT, P.IC_LAT_GEOD_RAD, P.IC_LON_RAD, P.IC_ALT_SL_FT)
#: Written 0 in this order, they clear the initial condition's own wind, which JSBSim's velocity setters
#: leave at a few 1e-14 ft/s (the ground velocity first, so the horizontal wind is all that is left).
IC_CLEAR_WIND_ORDER: tuple[Prop, ...] = (P.IC_VGROUND_FPS, P.IC_VWIND_MAG_FPS)
#: Geometry read once, for coupling defaults.
GEOMETRY: tuple[Prop, ...] = (P.SPAN_FT, P.AREA_FT2, P.CHORD_FT)
#: The steady (mean) wind, NED: the scenario's ambient wind during a run (jsbsim_io.wind).
MEAN_WIND_NED: tuple[Prop, ...] = (P.WIND_NORTH_FPS, P.WIND_EAST_FPS, P.WIND_DOWN_FPS)
#: The gust channel, NED: the wake's (and shared turbulence's) effective wind; the mean wind's during the trim.
GUST_NED: tuple[Prop, ...] = (P.GUST_NORTH_FPS, P.GUST_EAST_FPS, P.GUST_DOWN_FPS)
#: The initial ground velocity, NED.
IC_VELOCITY_NED: tuple[Prop, ...] = (P.IC_V_NORTH_FPS, P.IC_V_EAST_FPS, P.IC_V_DOWN_FPS)
#: The wake's channels into a wake-aware model: effective wind (gusts) and rates.
WAKE_GUST_WRITE: tuple[Prop, ...] = GUST_NED
#: Engine-indexed properties; expand with :func:`per_engine`.
PER_ENGINE: tuple[Prop, ...] = (P.THROTTLE_CMD, P.THRUST_LBF, P.FUEL_FLOW_LB_S)


def per_engine(props: Iterable[Prop], n_engines: int) -> tuple[Prop, ...]:
    """Expand indexed properties for engines ``0 .. n_engines-1``."""
    return tuple(p.at(i) for p in props for i in range(n_engines))


def wake_inputs_required() -> tuple[Prop, ...]:
    """The wake-rate inputs as *required* entries (for a wake-aware model)."""
    return tuple(replace(p, required=True) for p in
                 (P.WAKE_P_EFF_RAD_S, P.WAKE_Q_EFF_RAD_S, P.WAKE_R_EFF_RAD_S))


def _model_name(fdm: jsbsim.FGFDMExec) -> str:
    try:
        return fdm.get_model_name() or "<no model>"
    except Exception:  # an FDM without a model has no name; keep the message useful
        return "<no model>"


def check(fdm: jsbsim.FGFDMExec, prop: Prop) -> jsbsim.FGPropertyNode | None:
    """Check one property against the loaded model; return its node.

    Returns ``None`` for a missing optional property.  Raises
    :class:`ModelError` naming the property and the model when a required
    property is missing, or its READ/WRITE attributes do not allow the
    catalogued access.  Never creates a node.
    """
    import jsbsim  # local: keep this module importable without loading JSBSim

    if "{i}" in prop.name:
        raise InputError(f"property {prop.name!r}: indexed, expand it with Prop.at(i)")
    pm = fdm.get_property_manager()
    model = _model_name(fdm)
    if not pm.hasNode(prop.name):
        if not prop.required:
            return None
        raise ModelError(f"property {prop.name!r}: not found in model {model!r}")
    node = pm.get_node(prop.name, False)
    if node is None:  # hasNode said yes; be defensive about the binding
        raise ModelError(f"property {prop.name!r}: no node in model {model!r}")
    if prop.access.needs_read and not node.get_attribute(jsbsim.Attribute.READ):
        raise ModelError(f"property {prop.name!r}: not readable in model {model!r}")
    if prop.access.needs_write and not node.get_attribute(jsbsim.Attribute.WRITE):
        raise ModelError(f"property {prop.name!r}: read-only in model {model!r}, "
                         f"cannot be used as {prop.access.value}")
    return node


def bind(fdm: jsbsim.FGFDMExec,
         props: Iterable[Prop]) -> dict[Prop, jsbsim.FGPropertyNode | None]:
    """Check every property against the loaded model; return cached nodes.

    The nodes are for the hot loop: ``node.get_double_value()`` and
    ``node.set_double_value(v)`` in the property's JSBSim unit (see
    :meth:`Prop.to_si`).  Missing optional properties map to ``None``.
    Raises :class:`ModelError` at the first mismatch.
    """
    return {p: check(fdm, p) for p in props}


def read_si(nodes: Mapping[Prop, jsbsim.FGPropertyNode | None], prop: Prop) -> float:
    """Read a bound property in SI; NaN for a missing optional one."""
    node = nodes[prop]
    if node is None:
        return math.nan
    return node.get_double_value() * prop.unit.si_per_unit
