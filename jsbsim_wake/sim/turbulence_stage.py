"""Stage 3 of a step: the shared turbulence field, sampled on every aircraft, added to the wake (compiled).

With ``[atmosphere] turbulence_field = "shared"`` the step holds a
:class:`TurbulenceStage` (otherwise an empty one, and the stage is off).
Each step, after the coupling stage has written the wake's effective wind
into ``WakeOut.gust_ned_fps`` and its rates into ``WakeOut.rates_eff`` (and
before the flat writes), :func:`add_turbulence` samples the field on every aircraft, at its c.m. and wing tips, into its gust
and the handbook's rotary gusts
(:func:`~jsbsim_wake.physics.turbulence.sample.turbulence_step`) and *adds*
them to the wake's: JSBSim receives wake + turbulence in
``atmosphere/gust-*-fps`` and ``wake/{p,q,r}-eff-rad_sec``.  The telemetry
keeps the two apart: ``AC.WIND_*``, ``AC.P_EFF_RAD_S`` .. are the wake
alone, ``AC.TURBULENCE_*`` the field alone.

Frames.  The field is a flat-earth field in the run's VL frame (NED axes at
the VL origin), where ``AC.N_M .. AC.D_M`` place each aircraft.  The
attitude JSBSim reports is against the aircraft's *local* NED, and the gust
channel is in local NED too, so each aircraft's ``R_ned_from_ned0`` (local
NED from VL NED, through ECEF, from the read stage's frames) turns the body
rotation into ``R_b_from_ned0 = R_b_from_ned R_ned_from_ned0`` for the
sampling, and the sampled wind back into local NED for the gust channel and
the recording.  Over a 600 s run tens of kilometres from the origin this is a
fraction of a degree, but it costs two 3x3 products per aircraft.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from numba import njit

from jsbsim_wake.physics.frames import matmul3_into, matmul3_T_into
from jsbsim_wake.physics.turbulence.design import LEVEL, N_LEVEL_COLUMNS
from jsbsim_wake.physics.turbulence.rotary import P_FILTER_SECTIONS
from jsbsim_wake.physics.turbulence.sample import (N_STATE, PSTATE, TURBULENCE_OUT_SIZE, Field, Rotary,
                                                   TurbulenceOut, new_step_work, new_tile_cache, turbulence_step)
from jsbsim_wake.physics.turbulence.shared import SharedTurbulence
from jsbsim_wake.sim.structures import Frames, Run, WakeOut
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import FT_PER_M


class TurbulenceStage(NamedTuple):
    """The shared field in the step (n aircraft).

    field, rotary: :class:`~jsbsim_wake.physics.turbulence.sample.Field` and
    :class:`~jsbsim_wake.physics.turbulence.sample.Rotary`; dt_s: the step its filters are
    discretised for, s; positions_ned_m (n, 3), R_b_from_ned0, R_ned_from_ned0 (n, 3, 3),
    airspeed_mps (n,), out (n, 6) (columns TurbulenceOut, VL NED): scratch.
    """

    field: Field
    rotary: Rotary
    dt_s: float
    positions_ned_m: npt.NDArray[np.float64]
    R_b_from_ned0: npt.NDArray[np.float64]
    R_ned_from_ned0: npt.NDArray[np.float64]
    airspeed_mps: npt.NDArray[np.float64]
    out: npt.NDArray[np.float64]


def _stage(field: Field, rotary: Rotary, dt_s: float, n: int) -> TurbulenceStage:
    return TurbulenceStage(field, rotary, float(dt_s), np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)),
                           np.zeros(n), np.zeros((n, TURBULENCE_OUT_SIZE)))


def turbulence_stage(shared: SharedTurbulence) -> TurbulenceStage:
    """The stage of a generated field."""
    return _stage(shared.arrays, shared.rotary, shared.dt_s, shared.n_aircraft)


def no_turbulence(n: int) -> TurbulenceStage:
    """An empty stage of ``n`` aircraft (the shared field off): the same types, no data."""
    field = Field(np.zeros((0, 1, 1, 2, 2, 2, 3), dtype=np.float32), np.zeros((0, N_LEVEL_COLUMNS)),
                  np.zeros(0, dtype=np.uint64), new_tile_cache(0), np.zeros(3))
    rotary = Rotary(np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros((n, P_FILTER_SECTIONS, 3)),
                    np.zeros((n, P_FILTER_SECTIONS, len(PSTATE))), np.zeros((n, N_STATE)), new_step_work(0))
    return _stage(field, rotary, 1.0, n)


def turbulence_metadata(shared: SharedTurbulence) -> dict[str, str]:
    """What produced the field, for the run file's metadata (``turbulence_*`` keys, text)."""
    f = shared.field
    d = f.design
    filters = shared.p_filters
    return {"turbulence_field": "shared", "turbulence_seed": str(f.seed),
            "turbulence_spectrum": f.spectrum.value,
            "turbulence_sigma_ned_mps": repr(tuple(round(float(s), 6) for s in f.intensity.sigma_mps)),
            "turbulence_length_m": repr(tuple(round(float(x), 3) for x in f.intensity.length_m)),
            "turbulence_period_m": repr(float(d.period_m)),
            "turbulence_spacing_m": repr(tuple(round(float(x), 4) for x in d.spacing_m)),
            "turbulence_cells": str(d.n_cells),
            "turbulence_memory_mb": f"{f.values.nbytes / 1e6:.1f}",
            "turbulence_advection_ned_mps": repr(tuple(float(w) for w in f.wind_ned_mps)),
            "turbulence_tile_m": repr(tuple(round(float(x), 3) for x in f.levels[:, LEVEL.TILE_M])),
            "turbulence_rotary": "MIL-F-8785C p_g, q_g, r_g from the field's c.m. and wing-tip gusts",
            "turbulence_p_filter_gain": repr(tuple(round(p.gain, 4) for p in filters)),
            "turbulence_p_filter_max_error": repr(tuple(round(p.max_error_below_v_over_b, 4)
                                                        for p in filters))}


@njit(cache=True)
def add_turbulence(t_s: float, run: Run, frames: Frames, rows: np.ndarray, stage: TurbulenceStage,
                   wake: WakeOut) -> None:
    """Add the shared field's effective wind and rates to the wake's, for every aircraft.

    t_s: run time, s (the field was frozen at t = 0 and is advected with its mean wind);
    run, frames: the VL origin's NED and each aircraft's local NED and body rotations;
    rows: telemetry (n, len(AC)); reads ``N_M .. D_M`` (VL NED, m) and ``VTAS_MPS``;
    writes ``TURBULENCE_*`` (wind in local NED, m/s; air rates, body, rad/s);
    stage: :class:`TurbulenceStage` (its filters' state updated);
    wake: in, the wake's gusts (local NED, ft/s) and rates (rad/s); out, wake + turbulence.
    """
    positions_ned_m, R_b_from_ned0, R_ned_from_ned0 = stage.positions_ned_m, stage.R_b_from_ned0, stage.R_ned_from_ned0
    airspeed_mps, out = stage.airspeed_mps, stage.out
    n = rows.shape[0]
    for i in range(n):
        r = rows[i]
        for j in range(3):
            positions_ned_m[i, j] = r[AC.N_M + j]
        # local NED from VL NED through ECEF, and body from VL NED (no allocation: every step)
        matmul3_T_into(frames.R_ned_from_ecef[i], run.R_ned0_from_ecef, R_ned_from_ned0[i])
        matmul3_into(frames.R_b_from_ned[i], R_ned_from_ned0[i], R_b_from_ned0[i])
        airspeed_mps[i] = r[AC.VTAS_MPS]
    turbulence_step(stage.field, stage.rotary, t_s, stage.dt_s, positions_ned_m, R_b_from_ned0, airspeed_mps, out)
    gust_ned_fps, rates_eff = wake
    for i in range(n):
        R_loc = R_ned_from_ned0[i]
        r = rows[i]
        for j in range(3):
            w = (R_loc[j, 0] * out[i, TurbulenceOut.N_MPS] + R_loc[j, 1] * out[i, TurbulenceOut.E_MPS]
                 + R_loc[j, 2] * out[i, TurbulenceOut.D_MPS])
            r[AC.TURBULENCE_N_MPS + j] = w
            gust_ned_fps[i, j] += w * FT_PER_M
            rate = out[i, TurbulenceOut.P_RAD_S + j]
            r[AC.TURBULENCE_P_RAD_S + j] = rate
            rates_eff[i, j] += rate
