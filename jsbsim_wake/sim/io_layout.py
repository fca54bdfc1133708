"""Every property the lockstep reads and writes per step, as two flat buffers (the JSBSim boundary).

A step reads every aircraft's state with one list comprehension over cached
getters into one flat buffer (``reads``), and writes every aircraft's
controls and wake with one loop over cached setters from one flat buffer
(``writes``), so that no per-aircraft Python runs in the hot loop.  The
compiled read stage (:mod:`~jsbsim_wake.sim.read`) turns the reads into the
SI telemetry; :func:`pack_controls` and :func:`pack_wake` fill the writes.

Per aircraft, ``reads`` holds the :class:`READ` columns (JSBSim units, in
:data:`DIRECT_READS` order), then engine 0's throttle, every engine's thrust,
and every engine's fuel flow where the model has one; ``writes`` holds the
:class:`WRITE` columns: aileron, elevator, rudder, every engine's throttle,
then the gust channel N, E, D (ft/s) and the wake rates p, q, r (rad/s).
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import IntEnum
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from jsbsim_wake.control.layout import CTL
from jsbsim_wake.jsbsim_io.properties import P, Prop
from jsbsim_wake.sim.structures import Io, WakeOut

if TYPE_CHECKING:
    from jsbsim_wake.sim.vehicle import Vehicle


class READ(IntEnum):
    """An aircraft's reads, as offsets from its first one (JSBSim units, as read)."""

    T_S = 0
    LAT_RAD = 1
    LON_RAD = 2
    GEOD_ALT_FT = 3      #: WGS-84 geodetic height
    ECEF_X_FT = 4
    ECEF_Y_FT = 5
    ECEF_Z_FT = 6
    VN_FPS = 7
    VE_FPS = 8
    VD_FPS = 9
    PHI_RAD = 10
    THETA_RAD = 11
    PSI_RAD = 12
    P_RAD_S = 13
    Q_RAD_S = 14
    R_RAD_S = 15
    ALPHA_RAD = 16
    BETA_RAD = 17
    VT_FPS = 18
    VC_FPS = 19
    RHO_SLUG_FT3 = 20
    LIFT_LBF = 21
    AILERON = 22
    ELEVATOR = 23
    RUDDER = 24
    THROTTLE = 25        #: engine 0's; every engine's thrust, then every engine's fuel flow follow


#: The properties of the :class:`READ` columns before the throttle, in that order: the one read list.
DIRECT_READS: dict[READ, Prop] = {
    READ.T_S: P.SIM_TIME_S, READ.LAT_RAD: P.LAT_GEOD_RAD, READ.LON_RAD: P.LON_RAD,
    READ.GEOD_ALT_FT: P.GEOD_ALT_FT, READ.ECEF_X_FT: P.ECEF_X_FT, READ.ECEF_Y_FT: P.ECEF_Y_FT,
    READ.ECEF_Z_FT: P.ECEF_Z_FT, READ.VN_FPS: P.V_NORTH_FPS, READ.VE_FPS: P.V_EAST_FPS,
    READ.VD_FPS: P.V_DOWN_FPS, READ.PHI_RAD: P.PHI_RAD, READ.THETA_RAD: P.THETA_RAD,
    READ.PSI_RAD: P.PSI_RAD, READ.P_RAD_S: P.P_RAD_S, READ.Q_RAD_S: P.Q_RAD_S, READ.R_RAD_S: P.R_RAD_S,
    READ.ALPHA_RAD: P.ALPHA_RAD, READ.BETA_RAD: P.BETA_RAD, READ.VT_FPS: P.VTAS_FPS,
    READ.VC_FPS: P.VCAS_FPS, READ.RHO_SLUG_FT3: P.RHO_SLUG_FT3, READ.LIFT_LBF: P.F_WIND_Z_AERO_LBF,
    READ.AILERON: P.AILERON_CMD, READ.ELEVATOR: P.ELEVATOR_CMD, READ.RUDDER: P.RUDDER_CMD,
}
assert list(DIRECT_READS) == list(READ)[:READ.THROTTLE]


class WRITE(IntEnum):
    """An aircraft's writes, as offsets from its first one."""

    AILERON = 0
    ELEVATOR = 1
    RUDDER = 2
    THROTTLE = 3         #: one per engine; the wake (:class:`WAKE_WRITE`) follows the last


class WAKE_WRITE(IntEnum):
    """The wake's writes, as offsets from the one after an aircraft's last throttle."""

    GUST_N_FPS = 0       #: atmosphere/gust-north-fps
    GUST_E_FPS = 1
    GUST_D_FPS = 2
    P_EFF_RAD_S = 3      #: wake/p-eff-rad_sec
    Q_EFF_RAD_S = 4
    R_EFF_RAD_S = 5


#: Writes of the wake per aircraft.
N_WAKE_WRITES = len(WAKE_WRITE)


class READ_MAP(IntEnum):
    """Columns of :attr:`IoLayout.read_map`: where each aircraft's reads start and what they hold."""

    START = 0          #: offset of the aircraft's first read
    N_ENGINES = 1
    HAS_FUEL = 2       #: 1 where every engine has a fuel-flow property


class WRITE_MAP(IntEnum):
    """Columns of :attr:`IoLayout.write_map`: where each aircraft's writes start."""

    START = 0          #: offset of the aircraft's aileron
    N_ENGINES = 1      #: throttles written (one per engine)


class IoLayout:
    """Flat getter and setter lists of a set of vehicles, and their maps (set-up time only)."""

    def __init__(self, vehicles: Sequence[Vehicle]) -> None:
        getters: list = []
        setters: list = []
        read_map = np.zeros((len(vehicles), len(READ_MAP)), dtype=np.int64)
        write_map = np.zeros((len(vehicles), len(WRITE_MAP)), dtype=np.int64)
        wake_setters: list = []
        for i, v in enumerate(vehicles):
            read_map[i] = (len(getters), v.n_engines, int(v.has_fuel))
            getters += v.getters
            write_map[i] = (len(setters), v.n_engines)
            wake_setters += v.setters[WRITE.THROTTLE + v.n_engines:]
            setters += v.setters
        self.getters = getters
        self.setters = setters
        #: the wake's setters alone (gust N, E, D, then p, q, r_eff per aircraft): the solo probe's writes
        self.wake_setters = wake_setters
        self.arrays = Io(np.zeros(len(getters)), read_map, np.zeros(len(setters)), write_map)


@njit(cache=True)
def pack_controls(controls: np.ndarray, io: Io) -> None:
    """Controls rows (n, 4; columns CTL) into the flat writes; every engine gets the throttle."""
    writes, write_map = io.writes, io.write_map
    for i in range(controls.shape[0]):
        s = write_map[i, WRITE_MAP.START]
        writes[s + WRITE.AILERON] = controls[i, CTL.AILERON]
        writes[s + WRITE.ELEVATOR] = controls[i, CTL.ELEVATOR]
        writes[s + WRITE.RUDDER] = controls[i, CTL.RUDDER]
        for e in range(write_map[i, WRITE_MAP.N_ENGINES]):
            writes[s + WRITE.THROTTLE + e] = controls[i, CTL.THROTTLE]


@njit(cache=True)
def pack_wake(wake: WakeOut, io: Io) -> None:
    """The wake's gusts (n, 3; ft/s NED) and rates (n, 3; rad/s) into the flat writes."""
    writes, write_map = io.writes, io.write_map
    for i in range(wake.gust_ned_fps.shape[0]):
        s = write_map[i, WRITE_MAP.START] + WRITE.THROTTLE + write_map[i, WRITE_MAP.N_ENGINES]
        for j in range(3):
            writes[s + WAKE_WRITE.GUST_N_FPS + j] = wake.gust_ned_fps[i, j]
            writes[s + WAKE_WRITE.P_EFF_RAD_S + j] = wake.rates_eff[i, j]


@njit(cache=True)
def unpack_wake(io: Io, out: np.ndarray) -> None:
    """The wake's part of the flat writes, in :attr:`IoLayout.wake_setters` order, into ``out`` (6 n,)."""
    writes, write_map = io.writes, io.write_map
    k = 0
    for i in range(write_map.shape[0]):
        s = write_map[i, WRITE_MAP.START] + WRITE.THROTTLE + write_map[i, WRITE_MAP.N_ENGINES]
        for j in range(N_WAKE_WRITES):
            out[k] = writes[s + j]
            k += 1
