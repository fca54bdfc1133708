"""Per-step telemetry: the one contract between the engine and its consumers.

The engine owns one :class:`Telemetry` and overwrites its arrays in place at
every step; the recorder (MCAP) and the MAVLink streamer read them.  Nothing
is allocated per step.  Everything is SI; angles in radians; NED axes are
those of the virtual-leader (VL) frame, whose origin is the run's origin
(``origin_lat_rad``, ``origin_lon_rad``, ``origin_alt_m``).

Layout
------
``aircraft``      shape (n_aircraft, len(AC)), float64, indexed by :class:`AC`.
``pairs``         shape (n_aircraft, n_aircraft, len(PAIR)): row = receiver,
                  column = generator, indexed by :class:`PAIR`.  Entries of
                  pairs that are not coupled (a generator that is not ahead,
                  the wake switched off, i == k) hold ``NaN`` in every field.
``filaments_ned_m`` shape (n_aircraft, 2, 2, 3): for each generator, the
                  right (index 0) and left (index 1) tip filament, each as a
                  [start, end] pair of points in NED metres from the origin.
                  ``start`` is the effective wing tip; ``end`` lies
                  ``filament_length_m`` behind it along the filament.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
import numpy.typing as npt


class AC(IntEnum):
    """Columns of :attr:`Telemetry.aircraft` (one row per aircraft)."""

    T_S = 0                 #: simulation time, s
    LAT_RAD = 1             #: geodetic latitude, rad
    LON_RAD = 2             #: longitude, rad
    ALT_M = 3               #: WGS-84 geodetic height, m
    N_M = 4                 #: c.m. north of the VL origin, m
    E_M = 5                 #: c.m. east of the VL origin, m
    D_M = 6                 #: c.m. below the VL origin, m
    VN_MPS = 7              #: ground velocity north, m/s
    VE_MPS = 8              #: ground velocity east, m/s
    VD_MPS = 9              #: ground velocity down, m/s
    PHI_RAD = 10            #: roll (3-2-1 Euler), rad
    THETA_RAD = 11          #: pitch, rad
    PSI_RAD = 12            #: heading, rad, in [0, 2 pi)
    P_RAD_S = 13            #: body roll rate (inertial), rad/s
    Q_RAD_S = 14            #: body pitch rate, rad/s
    R_RAD_S = 15            #: body yaw rate, rad/s
    ALPHA_RAD = 16          #: angle of attack, rad
    BETA_RAD = 17           #: sideslip, rad
    VTAS_MPS = 18           #: true airspeed, m/s
    VCAS_MPS = 19           #: calibrated airspeed, m/s
    AILERON_CMD = 20        #: normalised aileron command, -1..1
    ELEVATOR_CMD = 21       #: normalised elevator command, -1..1
    RUDDER_CMD = 22         #: normalised rudder command, -1..1
    THROTTLE_CMD = 23       #: normalised throttle command, 0..1
    THRUST_N = 24           #: total engine thrust, N
    FUEL_FLOW_KG_S = 25     #: total fuel flow, kg/s (NaN where the model has none)
    WIND_BX_MPS = 26        #: wake effective wind, body x, m/s (air velocity over ground)
    WIND_BY_MPS = 27
    WIND_BZ_MPS = 28
    WIND_N_MPS = 29         #: the same wind in NED, m/s
    WIND_E_MPS = 30
    WIND_D_MPS = 31
    DWX_DY_PER_S = 32       #: effective gradients, 1/s (Eqs. 26-27 and kin)
    DWX_DZ_PER_S = 33
    DWY_DX_PER_S = 34
    DWY_DZ_PER_S = 35
    DWZ_DX_PER_S = 36
    DWZ_DY_PER_S = 37
    P_EFF_RAD_S = 38        #: effective air rates written to JSBSim, rad/s (Eqs. 44-48)
    Q_EFF_RAD_S = 39
    R_EFF_RAD_S = 40
    CMD_X_M = 41            #: commanded position relative to the leader, leader heading frame: x behind, m
    CMD_Y_M = 42            #: ... y right, m
    CMD_Z_M = 43            #: ... z down, m
    REL_X_M = 44            #: actual position relative to the leader, same frame and signs, m
    REL_Y_M = 45
    REL_Z_M = 46
    PHASE = 47              #: index of the script phase in force (leaders: -1)
    # the shared turbulence field (physics.turbulence), kept apart from the wake above; the gust
    # channel and the rates written to JSBSim are the sums.  NaN unless turbulence_field = "shared".
    TURBULENCE_N_MPS = 48   #: shared-field effective turbulent wind, north, m/s (air velocity over ground)
    TURBULENCE_E_MPS = 49   #: shared-field effective turbulent wind, east, m/s
    TURBULENCE_D_MPS = 50   #: shared-field effective turbulent wind, down, m/s
    TURBULENCE_P_RAD_S = 51  #: shared-field effective air roll rate, body, rad/s
    TURBULENCE_Q_RAD_S = 52  #: shared-field effective air pitch rate, body, rad/s
    TURBULENCE_R_RAD_S = 53  #: shared-field effective air yaw rate, body, rad/s
    # read once per step for the stages after the read (coupling, turbulence, control)
    REL_X_RATE_MPS = 54     #: rate of REL_X_M in the leader's turning heading frame, m/s (NaN: no leader)
    REL_Y_RATE_MPS = 55     #: rate of REL_Y_M, m/s
    REL_Z_RATE_MPS = 56     #: rate of REL_Z_M, m/s
    ECEF_X_M = 57           #: c.m., ECEF (WGS-84), m
    ECEF_Y_M = 58
    ECEF_Z_M = 59
    RHO_KG_M3 = 60          #: air density, kg/m^3
    LIFT_N = 61             #: aerodynamic lift (JSBSim's LIFT axis, positive up), N
    GAMMA_M2_S = 62         #: circulation of the aircraft's own wake, L / (rho V b'), m^2/s (0 at rest)


class PAIR(IntEnum):
    """Columns of :attr:`Telemetry.pairs` (receiver row, generator column)."""

    TAU_S = 0               #: vortex age at the receiver's c.m., s
    GAMMA_M2_S = 1          #: generator circulation, m^2/s
    CORE_RADIUS_M = 2       #: core radius, m
    FILAMENT_DIST_M = 3     #: distance from the receiver c.m. to the nearest filament, m


N_AC = len(AC)
N_PAIR = len(PAIR)


@dataclass
class Telemetry:
    """Arrays the engine overwrites at every step (see the module docstring)."""

    names: tuple[str, ...]
    roles: tuple[str, ...]                  #: "leader" or "trailer" per aircraft
    #: each aircraft's leader (-1 for none), (n,) int64 (any sequence of ints is taken; the run holds
    #: this one array)
    leader_index: npt.NDArray[np.int64]
    origin_lat_rad: float
    origin_lon_rad: float
    origin_alt_m: float
    filament_length_m: float
    aircraft: np.ndarray = field(init=False)
    pairs: np.ndarray = field(init=False)
    filaments_ned_m: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.names)
        self.leader_index = np.array(self.leader_index, dtype=np.int64).reshape(n)
        self.aircraft = np.full((n, len(AC)), np.nan)
        self.pairs = np.full((n, n, len(PAIR)), np.nan)
        self.filaments_ned_m = np.full((n, 2, 2, 3), np.nan)

    @property
    def n_aircraft(self) -> int:
        return len(self.names)

    @property
    def t_s(self) -> float:
        return float(self.aircraft[0, AC.T_S])
