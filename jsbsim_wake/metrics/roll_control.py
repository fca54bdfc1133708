"""A follower's roll-control authority and the wake's rolling moment on it: the roll control ratio (RCR).

Signs (README, Conventions): body axes x forward, y right wing, z down; a
positive rolling moment L rolls the right wing down.  The wake's effective roll
rate p_eff is a rate of the *air* (README, Conventions; Eqs. 44-48): the follower's
aerodynamics sees p_aero - p_eff, as JSBSim's own turbulence rates enter
(Sec. VII, Eq. 70's moment build-up with p_rel = p - p_eff).  To first order
in the rates the aerodynamic rolling moment is therefore

    L = L_0 + L_p (p_aero - p_eff) + ...,       L_p = dL/dp_aero < 0 (roll damping),

and the part that the wake's rate adds at the same state is

    L_vortex = -L_p p_eff.                                                  (1)

With L_p < 0, L_vortex has the sign of p_eff: the rotating air drags the wing
along.  Example (``tests/test_roll_authority.py``): a follower flying just
inboard (to the right) of a generator's *left* tip vortex, which turns
clockwise seen from behind, sits in that vortex's downwash, strongest on its
left wing: W_z grows towards the left, the one-term rate p_eff = dW_z/dy
(Eq. 47) is negative, and (1) rolls it to the left (L < 0), the left wing,
which loses the most lift, going down.

The rolling moment the sidewash adds through the dihedral effect (C_l_beta
with the wake's sideslip) is not part of (1): the RCR is the ratio of the
vortex's *antisymmetric* loading to the ailerons', the quantity the wake
literature calls the vortex-induced rolling moment.

Roll control ratio.  The pilot counters L_vortex with the aileron command of
the opposite sign, so the authority is the full-command moment in the
direction *opposing* L_vortex::

    RCR = |L_vortex| / L_max,    L_max = |L_max_left| if L_vortex > 0 else L_max_right.   (2)

Both derivatives are identified once, at a trimmed flight condition
(:func:`jsbsim_wake.jsbsim_io.roll_authority.identify_roll_authority`).  With
the aerodynamic coefficients frozen there, L_p = q S b C_lp b/(2V) scales as
rho V and L_max = q S b C_l_max as rho V^2, so at airspeed V

    L_vortex(V) = -L_p0 (V/V0) p_eff,   L_max(V) = L_max0 (V/V0)^2,       (3)

(the density kept at the identification's), and the RCR itself,
|C_lp| b |p_eff| / (2 V C_l_max), does not depend on the density at all.

Everything is SI: N m, N m s/rad, rad/s, m/s.  The kernels are numpy
functions that broadcast their arguments against each other (any shapes
numpy can broadcast; scalars allowed) and return arrays of the broadcast
shape.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from jsbsim_wake.errors import InputError


@dataclass(frozen=True)
class RollAuthority:
    """Roll damping and aileron power of one model at one trimmed flight condition (SI).

    model: the JSBSim model name.
    altitude_m: height of the trim above JSBSim's sea level, m.
    airspeed_mps: true airspeed V0 of the trim, m/s.
    flaps_norm: ``fcs/flap-cmd-norm`` of the trim (0 up .. 1 down).
    gear_down: gear down at the trim.
    dynamic_pressure_pa: q at the trim, Pa.
    mach: Mach number at the trim.
    span_m, area_m2: the model's reference span (m) and wing area (m^2).
    trim_aileron_cmd: ``fcs/aileron-cmd-norm`` at the trim (the perturbations start from it).
    l_da_right_nm, l_da_left_nm: dL/d(aileron command) from the trim command towards +1
        (right roll) and towards -1, N m per unit normalised command (one-sided slopes:
        models whose aileron scale differs up and down, like the c172p and A320, differ).
    l_max_right_nm: L(command +1) - L(trim), N m, > 0: the most right-rolling moment the
        ailerons give through the model's FCS and surface limits.
    l_max_left_nm: L(command -1) - L(trim), N m, < 0.
    l_p_nm_s_rad: dL/dp_aero, the bare-airframe roll damping, N m s/rad, < 0.
    aileron_right_rad, aileron_left_rad: ``fcs/left-aileron-pos-rad`` at command +1 and
        -1, rad (the surface limits the FCS reaches; NaN where the model has no such output).
    """

    model: str
    altitude_m: float
    airspeed_mps: float
    flaps_norm: float
    gear_down: bool
    dynamic_pressure_pa: float
    mach: float
    span_m: float
    area_m2: float
    trim_aileron_cmd: float
    l_da_right_nm: float
    l_da_left_nm: float
    l_max_right_nm: float
    l_max_left_nm: float
    l_p_nm_s_rad: float
    aileron_right_rad: float = math.nan
    aileron_left_rad: float = math.nan

    def __post_init__(self) -> None:
        where = f"roll authority of {self.model!r}"
        for name in ("altitude_m", "airspeed_mps", "flaps_norm", "dynamic_pressure_pa", "mach", "span_m",
                     "area_m2", "trim_aileron_cmd", "l_da_right_nm", "l_da_left_nm", "l_max_right_nm",
                     "l_max_left_nm", "l_p_nm_s_rad"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f"{where}: {name} must be a finite number, got {value!r}")
        for name in ("airspeed_mps", "dynamic_pressure_pa", "span_m", "area_m2"):
            if not getattr(self, name) > 0.0:
                raise InputError(f"{where}: {name} must be > 0, got {getattr(self, name)!r}")
        if not self.l_p_nm_s_rad < 0.0:
            raise InputError(f"{where}: l_p_nm_s_rad must be < 0 (roll damping), got {self.l_p_nm_s_rad!r}")
        if not (self.l_max_right_nm > 0.0 > self.l_max_left_nm):
            raise InputError(f"{where}: the ailerons must roll both ways (l_max_right_nm > 0 > l_max_left_nm), "
                             f"got {self.l_max_right_nm!r}, {self.l_max_left_nm!r}")

    # ----------------------------------------------------------- coefficients
    @property
    def qsb_nm(self) -> float:
        """q S b at the trim, N m (the moment of a unit rolling-moment coefficient)."""
        return self.dynamic_pressure_pa * self.area_m2 * self.span_m

    @property
    def cl_p(self) -> float:
        """Dimensionless roll damping C_lp = L_p / (q S b b/(2 V0)) (per rad of p b/(2V))."""
        return self.l_p_nm_s_rad / (self.qsb_nm * self.span_m / (2.0 * self.airspeed_mps))

    @property
    def cl_max_right(self) -> float:
        """Rolling-moment coefficient of full right command, L_max_right / (q S b)."""
        return self.l_max_right_nm / self.qsb_nm

    @property
    def cl_max_left(self) -> float:
        """Rolling-moment coefficient of full left command (< 0)."""
        return self.l_max_left_nm / self.qsb_nm

    @property
    def l_max_nm(self) -> float:
        """The smaller of the two full-command moments, N m (> 0)."""
        return min(self.l_max_right_nm, -self.l_max_left_nm)

    @property
    def steady_roll_rate_rad_s(self) -> float:
        """p_ss = -L_max / L_p: the steady roll rate full aileron holds against the damping, rad/s."""
        return -self.l_max_nm / self.l_p_nm_s_rad

    # -------------------------------------------------------------- kernels
    def vortex_moment_nm(self, p_eff_rad_s: Any, airspeed_mps: Any = None) -> np.ndarray:
        """L_vortex of Eqs. (1) and (3), N m; ``airspeed_mps`` None: at V0."""
        v = self.airspeed_mps if airspeed_mps is None else airspeed_mps
        return vortex_rolling_moment_nm(p_eff_rad_s, v, self.l_p_nm_s_rad, self.airspeed_mps)

    def rcr(self, p_eff_rad_s: Any, airspeed_mps: Any = None) -> np.ndarray:
        """The roll control ratio of Eq. (2) at the wake's p_eff (rad/s) and airspeed (m/s)."""
        v = self.airspeed_mps if airspeed_mps is None else airspeed_mps
        return roll_control_ratio(p_eff_rad_s, v, self.l_p_nm_s_rad, self.l_max_right_nm, self.l_max_left_nm,
                                  self.airspeed_mps)

    # ------------------------------------------------------------ documents
    def as_dict(self) -> dict[str, Any]:
        """A JSON/TOML-ready mapping (the metadata and message form); NaN surface limits left out."""
        out = asdict(self)
        for key in ("aileron_right_rad", "aileron_left_rad"):
            if not math.isfinite(out[key]):
                del out[key]
        return out

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "roll_authority") -> RollAuthority:
        """The inverse of :meth:`as_dict`; unknown or missing keys are an InputError naming them."""
        if not isinstance(values, Mapping):
            raise InputError(f"{where}: must be a table, got {type(values).__name__}")
        names = [f.name for f in fields(cls)]
        for key in values:
            if key not in names:
                raise InputError(f"{where}.{key}: unknown field (expected one of: {', '.join(names)})")
        optional = {"aileron_right_rad", "aileron_left_rad"}
        missing = [n for n in names if n not in values and n not in optional]
        if missing:
            raise InputError(f"{where}.{missing[0]}: missing required field")
        if not isinstance(values["model"], str):
            raise InputError(f"{where}.model: must be a string, got {values['model']!r}")
        if not isinstance(values["gear_down"], bool):
            raise InputError(f"{where}.gear_down: must be true or false, got {values['gear_down']!r}")
        return cls(**{k: values[k] for k in names if k in values})


def vortex_rolling_moment_nm(p_eff_rad_s: Any, airspeed_mps: Any, l_p_nm_s_rad: Any,
                             airspeed_ref_mps: Any) -> np.ndarray:
    """L_vortex = -L_p (V/V0) p_eff (module docstring, Eqs. 1 and 3), N m.

    p_eff_rad_s: the wake's effective roll rate (body x, rad/s); airspeed_mps: true
    airspeed V (m/s); l_p_nm_s_rad: roll damping L_p at V0 (N m s/rad, < 0);
    airspeed_ref_mps: V0 (m/s).  All broadcast against each other.
    """
    v = np.asarray(airspeed_mps, dtype=float)
    return -np.asarray(l_p_nm_s_rad, dtype=float) * (v / airspeed_ref_mps) * np.asarray(p_eff_rad_s, dtype=float)


def roll_control_ratio(p_eff_rad_s: Any, airspeed_mps: Any, l_p_nm_s_rad: Any, l_max_right_nm: Any,
                       l_max_left_nm: Any, airspeed_ref_mps: Any) -> np.ndarray:
    """RCR = |L_vortex| / L_max against the vortex's sense (module docstring, Eqs. 1-3), dimensionless.

    Arguments as :func:`vortex_rolling_moment_nm`, plus the full-command moments at V0
    (l_max_right_nm > 0, l_max_left_nm < 0, N m).  All broadcast against each other;
    NaN where p_eff or the airspeed is NaN.
    """
    moment = vortex_rolling_moment_nm(p_eff_rad_s, airspeed_mps, l_p_nm_s_rad, airspeed_ref_mps)
    scale = (np.asarray(airspeed_mps, dtype=float) / airspeed_ref_mps) ** 2
    authority = np.where(moment > 0.0, -np.asarray(l_max_left_nm, dtype=float),
                         np.asarray(l_max_right_nm, dtype=float)) * scale
    return np.abs(moment) / authority


__all__ = ["RollAuthority", "roll_control_ratio", "vortex_rolling_moment_nm"]
