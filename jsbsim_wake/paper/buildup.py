"""The aerodynamic build-up of the tunnel model, Eqs. 58-63.

Angles enter in degrees (the Appendix's derivatives are per degree,
README, Conventions).  The rate terms need a reading of the units, because the Appendix
says that all angles are given in degrees but radians are used in the
simulation, and it prints C_Lq, C_mq, C_lp, ... without units:

* :attr:`RateUnits.PER_DEGREE` (default): the rate derivatives are per degree
  of the dimensionless rate, like every other derivative, so the term is
  ``C_lp * (p b / 2V) * 180/pi``.  Equivalently the derivatives per radian are
  the printed numbers times 57.3: C_lp = -0.163/rad, C_mq = -0.401/rad,
  C_Lq = 1.53/rad, which are the magnitudes of a small tailless delta (strip
  theory for this wing gives C_lp = -C_Lalpha/6 = -0.35/rad).
* :attr:`RateUnits.PER_RADIAN`: the printed numbers multiply the rates in
  radians.  Then C_lp = -0.0028/rad, two orders below any wing's roll damping,
  and the rate terms hardly move C_l or C_m (``rate_units_reading.png`` of
  ``jsbsim-wake paper``).
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields
from enum import Enum

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.paper.aircraft import APPENDIX, MEAN_CHORD_M, SPAN_M, AeroDerivatives

RAD_TO_DEG = 180.0 / math.pi


class RateUnits(str, Enum):
    """How the Appendix's rate derivatives meet the dimensionless rates."""

    PER_DEGREE = "per_degree"   #: term = derivative * (rate * length / 2V) in degrees
    PER_RADIAN = "per_radian"   #: term = derivative * (rate * length / 2V) in radians


@dataclass(frozen=True)
class FlowState:
    """The air-relative state the build-up sees.

    airspeed_mps: |V|, m/s (> 0);  alpha_deg, beta_deg: Eq. 65, deg;
    p_rad_s, q_rad_s, r_rad_s: body rates relative to the air, rad/s
    (in the static tunnel these are -p_eff, -q_eff, -r_eff, Eq. 66).
    """

    airspeed_mps: float
    alpha_deg: float
    beta_deg: float = 0.0
    p_rad_s: float = 0.0
    q_rad_s: float = 0.0
    r_rad_s: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if not math.isfinite(getattr(self, f.name)):
                raise InputError(f"{f.name}: must be finite, got {getattr(self, f.name)!r}")
        if self.airspeed_mps <= 0.0:
            raise InputError(f"airspeed_mps: must be > 0, got {self.airspeed_mps!r}")


#: names of the six coefficients, in the order of :meth:`Coefficients.as_array`
COEFFICIENT_NAMES: tuple[str, ...] = ("CL", "CD", "CS", "Cl", "Cm", "Cn")


@dataclass(frozen=True)
class Coefficients:
    """Lift, drag, side force, rolling, pitching and yawing moment coefficients."""

    CL: float
    CD: float
    CS: float
    Cl: float
    Cm: float
    Cn: float

    def as_array(self) -> np.ndarray:
        """Shape (6,), order :data:`COEFFICIENT_NAMES`."""
        return np.array(astuple(self))

    def __sub__(self, other: Coefficients) -> Coefficients:
        return Coefficients(*(self.as_array() - other.as_array()))


def build_up(state: FlowState, rate_units: RateUnits = RateUnits.PER_DEGREE,
             derivatives: AeroDerivatives = APPENDIX, span_m: float = SPAN_M,
             mean_chord_m: float = MEAN_CHORD_M) -> Coefficients:
    """Eqs. 58-63 at ``state``; dimensionless coefficients."""
    d = derivatives
    a, b = state.alpha_deg, state.beta_deg
    scale = RAD_TO_DEG if rate_units is RateUnits.PER_DEGREE else 1.0
    two_v = 2.0 * state.airspeed_mps
    p_hat = scale * state.p_rad_s * span_m / two_v
    q_hat = scale * state.q_rad_s * mean_chord_m / two_v
    r_hat = scale * state.r_rad_s * span_m / two_v
    return Coefficients(
        CL=d.CL0 + d.CL_alpha_per_deg * a + d.CL_q * q_hat,
        CD=d.CD0 + d.CD_alpha2_per_deg2 * a * a,
        CS=d.CS0 + d.CS_beta_per_deg * b + d.CS_p * p_hat + d.CS_r * r_hat,
        Cl=(d.Cl0 + (d.Cl_beta0_per_deg + d.Cl_beta_alpha_per_deg2 * a) * b + d.Cl_p * p_hat
            + (d.Cl_r0 + d.Cl_r_alpha_per_deg * a) * r_hat),
        Cm=d.Cm0 + d.Cm_alpha_per_deg * a + d.Cm_q * q_hat,
        Cn=d.Cn0 + d.Cn_beta_per_deg * b + d.Cn_p * p_hat + d.Cn_r * r_hat,
    )
