"""Every property the lockstep reads and writes per step, as two flat lists.

A step reads every aircraft's state with one list comprehension over cached
getters into one flat buffer (``reads``), and writes every aircraft's
controls and wake with one loop over cached setters from one flat buffer
(``writes``).  The compiled kernels below map between those buffers and the
named rows (:class:`~jsbsim_wake.sim.bridge.RAW`; controls
:class:`~jsbsim_wake.sim.observation.CTL`), so that no per-aircraft Python
runs in the hot loop.

Per aircraft, ``reads`` holds the RAW columns up to the throttle, then
engine 0's throttle, every engine's thrust, and every engine's fuel flow
where the model has one; ``writes`` holds aileron, elevator, rudder, every
engine's throttle, then the gust channel N, E, D (ft/s) and the wake rates
p, q, r (rad/s).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numba import njit

from jsbsim_wake.sim.bridge import RAW
from jsbsim_wake.control.layout import CTL


class READ(IntEnum):
    """Columns of :attr:`IoLayout.read_map`: where each aircraft's reads start and what they hold."""

    START = 0          #: offset of the aircraft's first read
    N_ENGINES = 1
    HAS_FUEL = 2       #: 1 where every engine has a fuel-flow property


class WRITE(IntEnum):
    """Columns of :attr:`IoLayout.write_map`: where each aircraft's writes start."""

    START = 0          #: offset of the aircraft's aileron
    N_ENGINES = 1      #: throttles written (one per engine)


#: RAW columns read directly, in order, before the engine-summed ones.
N_DIRECT = int(RAW.THROTTLE)
#: Writes after the throttles: gust N, E, D (ft/s), then p, q, r_eff (rad/s).
N_WAKE_WRITES = 6


class IoLayout:
    """Flat getter and setter lists of a set of vehicles, and their maps (set-up time only)."""

    def __init__(self, vehicles) -> None:
        getters, setters = [], []
        self.read_map = np.zeros((len(vehicles), len(READ)), dtype=np.int64)
        self.write_map = np.zeros((len(vehicles), len(WRITE)), dtype=np.int64)
        for i, v in enumerate(vehicles):
            self.read_map[i] = (len(getters), v.n_engines, int(v.has_fuel))
            getters += v.getters
            self.write_map[i] = (len(setters), v.n_engines)
            setters += v.setters
        self.getters = getters
        self.setters = setters
        self.reads = np.zeros(len(getters))
        self.writes = np.zeros(len(setters))


@njit(cache=True)
def raw_from_reads(reads, read_map, raw):
    """Fill the raw rows (n, N_RAW) from the flat reads (see the module docstring)."""
    for i in range(raw.shape[0]):
        s = read_map[i, READ.START]
        ne = read_map[i, READ.N_ENGINES]
        for c in range(N_DIRECT):
            raw[i, c] = reads[s + c]
        if ne == 0:
            raw[i, RAW.THROTTLE] = np.nan
            raw[i, RAW.THRUST_LBF] = np.nan
            raw[i, RAW.FUEL_FLOW_LB_S] = np.nan
            continue
        raw[i, RAW.THROTTLE] = reads[s + N_DIRECT]
        thrust = 0.0
        for e in range(ne):
            thrust += reads[s + N_DIRECT + 1 + e]
        raw[i, RAW.THRUST_LBF] = thrust
        if read_map[i, READ.HAS_FUEL]:
            fuel = 0.0
            for e in range(ne):
                fuel += reads[s + N_DIRECT + 1 + ne + e]
            raw[i, RAW.FUEL_FLOW_LB_S] = fuel
        else:
            raw[i, RAW.FUEL_FLOW_LB_S] = np.nan


@njit(cache=True)
def pack_controls(controls, write_map, writes):
    """Controls rows (n, 4; columns CTL) into the flat writes; every engine gets the throttle."""
    for i in range(controls.shape[0]):
        s = write_map[i, WRITE.START]
        writes[s] = controls[i, CTL.AILERON]
        writes[s + 1] = controls[i, CTL.ELEVATOR]
        writes[s + 2] = controls[i, CTL.RUDDER]
        for e in range(write_map[i, WRITE.N_ENGINES]):
            writes[s + 3 + e] = controls[i, CTL.THROTTLE]


@njit(cache=True)
def pack_wake(gust_ned_fps, rates_eff, write_map, writes):
    """Gusts (n, 3; ft/s NED) and wake rates (n, 3; rad/s) into the flat writes."""
    for i in range(gust_ned_fps.shape[0]):
        s = write_map[i, WRITE.START] + 3 + write_map[i, WRITE.N_ENGINES]
        for j in range(3):
            writes[s + j] = gust_ned_fps[i, j]
            writes[s + 3 + j] = rates_eff[i, j]
