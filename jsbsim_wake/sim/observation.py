"""What a controller sees of one aircraft at one step: :class:`Observation`.

An observation is a snapshot: it holds its own copy of the aircraft's
telemetry row (:class:`~jsbsim_wake.telemetry.AC`), so it stays valid
after later steps.  Fields are computed on access, so an observation that is
only partly read costs only what is read.  Everything is SI, with the unit in
the field's name; vectors are numpy arrays of shape (3,).

Frames:

* ``*_ned_*``: NED axes at the run's virtual-leader (VL) origin
  (:mod:`jsbsim_wake.physics.frames`); positions are metres from the origin.
* ``*_b_*``: body axes (x forward, y right, z down).
* ``rel_*``, ``command_rel_*``: the leader's heading frame, x behind, y right,
  z down (trailers only; NaN for a leader).
"""

from __future__ import annotations

import math

import numpy as np

from jsbsim_wake.control.layout import CTL
from jsbsim_wake.control.signals import Controls
from jsbsim_wake.telemetry import AC

_NAN3 = np.full(3, np.nan)
_NAN3.flags.writeable = False


N_CTRL = len(CTL)


class Observation:
    """One aircraft at one step (see the module docstring)."""

    __slots__ = ("name", "row", "_builtin", "_rel_rate")

    def __init__(self, name: str, row: np.ndarray, builtin_controls: np.ndarray,
                 rel_rate_mps: np.ndarray | None) -> None:
        self.name = name
        #: the aircraft's telemetry row, columns :class:`~jsbsim_wake.telemetry.AC` (a copy)
        self.row = row
        self._builtin = builtin_controls
        self._rel_rate = rel_rate_mps

    def __repr__(self) -> str:
        return (f"Observation({self.name!r}, t_s={self.t_s:.3f}, airspeed_mps={self.airspeed_mps:.2f}, "
                f"altitude_m={self.altitude_m:.1f})")

    def _vec(self, first: AC) -> np.ndarray:
        return self.row[first:first + 3].copy()

    # --------------------------------------------------------------- state
    @property
    def t_s(self) -> float:
        """Simulation time, s."""
        return float(self.row[AC.T_S])

    @property
    def position_ned_m(self) -> np.ndarray:
        """c.m. position from the VL origin, NED, m."""
        return self._vec(AC.N_M)

    @property
    def velocity_ned_mps(self) -> np.ndarray:
        """Ground velocity, NED, m/s."""
        return self._vec(AC.VN_MPS)

    @property
    def euler_rad(self) -> np.ndarray:
        """(phi, theta, psi), 3-2-1 Euler angles of the body against NED, rad."""
        return self._vec(AC.PHI_RAD)

    @property
    def rates_b_rad_s(self) -> np.ndarray:
        """(p, q, r) body rates (inertial), rad/s."""
        return self._vec(AC.P_RAD_S)

    @property
    def alpha_rad(self) -> float:
        return float(self.row[AC.ALPHA_RAD])

    @property
    def beta_rad(self) -> float:
        return float(self.row[AC.BETA_RAD])

    @property
    def airspeed_mps(self) -> float:
        """True airspeed, m/s."""
        return float(self.row[AC.VTAS_MPS])

    @property
    def altitude_m(self) -> float:
        """Altitude of the c.m. (the recorded ``alt_m``), m."""
        return float(self.row[AC.ALT_M])

    @property
    def thrust_n(self) -> float:
        return float(self.row[AC.THRUST_N])

    @property
    def fuel_flow_kg_s(self) -> float:
        """Total fuel flow, kg/s (NaN where the model has none)."""
        return float(self.row[AC.FUEL_FLOW_KG_S])

    @property
    def controls(self) -> Controls:
        """The normalised commands in force (those written at the previous step)."""
        r = self.row
        return Controls(float(r[AC.AILERON_CMD]), float(r[AC.ELEVATOR_CMD]),
                        float(r[AC.RUDDER_CMD]), float(r[AC.THROTTLE_CMD]))

    # ------------------------------------------------------------ station
    @property
    def is_trailer(self) -> bool:
        return self._rel_rate is not None

    @property
    def command_rel_m(self) -> np.ndarray:
        """Commanded position relative to the leader (x behind, y right, z down), m."""
        return self._vec(AC.CMD_X_M) if self.is_trailer else _NAN3.copy()

    @property
    def rel_m(self) -> np.ndarray:
        """Actual position relative to the leader (x behind, y right, z down), m."""
        return self._vec(AC.REL_X_M) if self.is_trailer else _NAN3.copy()

    @property
    def rel_error_m(self) -> np.ndarray:
        """Actual minus commanded relative position, m."""
        return self.rel_m - self.command_rel_m

    @property
    def rel_velocity_mps(self) -> np.ndarray:
        """Rate of :attr:`rel_m` in the leader's rotating heading frame, m/s."""
        return self._rel_rate.copy() if self._rel_rate is not None else _NAN3.copy()

    @property
    def phase(self) -> int:
        """Index of the script phase in force (leaders: -1)."""
        p = self.row[AC.PHASE]
        return int(p) if math.isfinite(p) else -1

    # --------------------------------------------------------------- wake
    @property
    def wake_wind_b_mps(self) -> np.ndarray:
        """Effective wake wind (velocity of the air), body axes, m/s."""
        return self._vec(AC.WIND_BX_MPS)

    @property
    def wake_wind_ned_mps(self) -> np.ndarray:
        """The same wind in NED, m/s."""
        return self._vec(AC.WIND_N_MPS)

    @property
    def wake_gradients_per_s(self) -> np.ndarray:
        """(dWx/dy, dWx/dz, dWy/dx, dWy/dz, dWz/dx, dWz/dy), 1/s, shape (6,)."""
        return self.row[AC.DWX_DY_PER_S:AC.DWZ_DY_PER_S + 1].copy()

    @property
    def wake_rates_rad_s(self) -> np.ndarray:
        """(p_eff, q_eff, r_eff), the air's effective rates, rad/s (Eqs. 44-48)."""
        return self._vec(AC.P_EFF_RAD_S)

    # ----------------------------------------------------------- built-in
    @property
    def builtin_controls(self) -> Controls:
        """What the built-in autopilot commands at this step (for residual controllers)."""
        b = self._builtin
        return Controls(float(b[CTL.AILERON]), float(b[CTL.ELEVATOR]), float(b[CTL.RUDDER]),
                        float(b[CTL.THROTTLE]))

    @property
    def builtin_controls_array(self) -> np.ndarray:
        """:attr:`builtin_controls` as an array (aileron, elevator, rudder, throttle)."""
        return self._builtin.copy()
