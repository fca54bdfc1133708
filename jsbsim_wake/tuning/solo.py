"""One JSBSim aircraft flying alone: trimmed through the project's trim path, read into a telemetry row.

For gain identification and closed-loop checks of a single model, where a
co-simulation (two or more aircraft, the wake bridge) is not wanted.  The
row has the telemetry's columns (:class:`~jsbsim_wake.telemetry.AC`,
SI): time, geodetic position and height, north/east/down of the start point
in the start's local NED (the VL frame of a run whose origin is the start),
ground velocity, attitude, body rates, incidence, airspeeds, the controls;
the wake columns are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.control.signals import TrimPoint
from jsbsim_wake.control.trim import capture_trim
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, check_configuration
from jsbsim_wake.jsbsim_io.loader import load_model
from jsbsim_wake.jsbsim_io.placement import set_ic_geodetic_height
from jsbsim_wake.jsbsim_io.properties import P, bind, per_engine
from jsbsim_wake.jsbsim_io.trim import TrimTarget, trim_aircraft
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.telemetry import AC

DT_S = 1.0 / 120.0

_READ = ((P.SIM_TIME_S, AC.T_S), (P.LAT_GEOD_RAD, AC.LAT_RAD), (P.LON_RAD, AC.LON_RAD),
         (P.GEOD_ALT_FT, AC.ALT_M), (P.V_NORTH_FPS, AC.VN_MPS), (P.V_EAST_FPS, AC.VE_MPS),
         (P.V_DOWN_FPS, AC.VD_MPS), (P.PHI_RAD, AC.PHI_RAD), (P.THETA_RAD, AC.THETA_RAD),
         (P.PSI_RAD, AC.PSI_RAD), (P.P_RAD_S, AC.P_RAD_S), (P.Q_RAD_S, AC.Q_RAD_S), (P.R_RAD_S, AC.R_RAD_S),
         (P.ALPHA_RAD, AC.ALPHA_RAD), (P.BETA_RAD, AC.BETA_RAD), (P.VTAS_FPS, AC.VTAS_MPS),
         (P.VCAS_FPS, AC.VCAS_MPS), (P.AILERON_CMD, AC.AILERON_CMD), (P.ELEVATOR_CMD, AC.ELEVATOR_CMD),
         (P.RUDDER_CMD, AC.RUDDER_CMD))
_ECEF = (P.ECEF_X_FT, P.ECEF_Y_FT, P.ECEF_Z_FT)


@dataclass(frozen=True)
class FlightCondition:
    """Where and how one model is flown: the trim target and configuration, SI."""

    model: str
    airspeed_mps: float
    height_m: float                 #: WGS-84 geodetic height
    flight_path_rad: float = 0.0    #: over the ground (> 0 climbs)
    configuration: AircraftConfiguration = AircraftConfiguration()
    heading_rad: float = 0.0
    lat_rad: float = math.radians(36.0)
    lon_rad: float = math.radians(-115.0)

    @property
    def target(self) -> TrimTarget:
        return TrimTarget(self.airspeed_mps, self.heading_rad, self.heading_rad, self.flight_path_rad)


class SoloAircraft:
    """A trimmed aircraft, its telemetry row (:attr:`row`, shape (len(AC),)) and its controls."""

    def __init__(self, condition: FlightCondition, dt_s: float = DT_S) -> None:
        self.condition = condition
        self.dt_s = dt_s
        self.model = load_model(condition.model, dt_s=dt_s)
        fdm = self.fdm = self.model.fdm
        pm = fdm.get_property_manager()
        self.n_engines = 0
        while pm.hasNode(P.THRUST_LBF.at(self.n_engines).name):
            self.n_engines += 1
        check_configuration(fdm, condition.model, condition.configuration)
        fdm[P.IC_LAT_GEOD_RAD.name] = condition.lat_rad
        fdm[P.IC_LON_RAD.name] = condition.lon_rad
        set_ic_geodetic_height(fdm, condition.height_m)
        trim_aircraft(fdm, condition.model, condition.model, self.n_engines, condition.target, (0.0, 0.0, 0.0),
                      condition.configuration, height_m=condition.height_m)
        self.trim: TrimPoint = capture_trim(fdm)
        nodes = bind(fdm, [p for p, _ in _READ] + list(_ECEF))
        self._read = [(nodes[p].get_double_value, p.unit.si_per_unit, int(col)) for p, col in _READ]
        self._ecef = [(nodes[p].get_double_value, p.unit.si_per_unit) for p in _ECEF]
        w = bind(fdm, (P.AILERON_CMD, P.ELEVATOR_CMD, P.RUDDER_CMD) + per_engine((P.THROTTLE_CMD,), self.n_engines))
        self._surfaces = [w[P.AILERON_CMD].set_double_value, w[P.ELEVATOR_CMD].set_double_value,
                          w[P.RUDDER_CMD].set_double_value]
        self._throttles = [w[P.THROTTLE_CMD.at(i)].set_double_value for i in range(self.n_engines)]
        self._throttle_get = w[P.THROTTLE_CMD.at(0)].get_double_value
        self.row = np.full(len(AC), np.nan)
        self._ecef0 = self._ecef_now()
        self._R = R_ned_from_ecef(condition.lat_rad, condition.lon_rad)
        self.read()

    def _ecef_now(self) -> np.ndarray:
        return np.array([g() * si for g, si in self._ecef])

    def read(self) -> np.ndarray:
        """Fill :attr:`row` from the FDM; N/E/D from the start in its local NED."""
        row = self.row
        for get, si, col in self._read:
            row[col] = get() * si
        row[AC.THROTTLE_CMD] = self._throttle_get()
        row[AC.N_M:AC.D_M + 1] = self._R @ (self._ecef_now() - self._ecef0)
        return row

    def apply(self, aileron: float, elevator: float, rudder: float, throttle: float) -> None:
        """Normalised commands (every engine the same throttle)."""
        self._surfaces[0](aileron)
        self._surfaces[1](elevator)
        self._surfaces[2](rudder)
        for put in self._throttles:
            put(throttle)

    def step(self) -> np.ndarray:
        """Run the FDM one step and read the row."""
        if not self.fdm.run():
            raise RuntimeError(f"JSBSim stopped {self.condition.model}")
        return self.read()

    def value(self, prop) -> float:
        """Any catalogued property in SI (set-up and checks, not the hot loop)."""
        return prop.to_si(self.fdm[prop.name])


__all__ = ["DT_S", "FlightCondition", "SoloAircraft"]
