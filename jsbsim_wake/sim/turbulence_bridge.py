"""The shared turbulence field in the step: sampled on every aircraft, added to the wake (compiled).

With ``[atmosphere] turbulence_field = "shared"`` the step loop holds one
:class:`TurbulenceBridge`.  Each step, after the wake bridge has written the
wake's effective wind into ``gust_ned_fps`` and its rates into
``rates_eff`` (and before the flat writes), :func:`turbulence_bridge`
samples the field on every aircraft, at its c.m. and wing tips, into its gust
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
NED from VL NED, through ECEF) turns the body rotation into
``R_b_from_ned0 = R_b_from_ned R_ned_from_ned0`` for the sampling, and the
sampled wind back into local NED for the gust channel and the recording.
Over a 600 s run tens of kilometres from the origin this is a fraction of a
degree, but it costs two 3x3 products per aircraft.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numba import njit

from jsbsim_wake.physics.frames import R_b_from_ned_into, matmul3_into, matmul3_T_into
from jsbsim_wake.physics.geodesy import R_ned_from_ecef_into
from jsbsim_wake.physics.turbulence.design import LEVEL
from jsbsim_wake.physics.turbulence.sample import (TurbulenceOut, new_step_work, new_tile_cache,
                                                   turbulence_step)
from jsbsim_wake.physics.turbulence.shared import SharedTurbulence
from jsbsim_wake.sim.telemetry import AC
from jsbsim_wake.units import FT_PER_M


class TurbulenceBridge:
    """The generated field and the scratch arrays of :func:`turbulence_bridge` (set-up time only)."""

    def __init__(self, shared: SharedTurbulence, R_ned0_from_ecef: np.ndarray) -> None:
        n = shared.n_aircraft
        self.shared = shared
        self.R_ned0_from_ecef = np.array(R_ned0_from_ecef, dtype=float)
        self.positions_ned_m = np.zeros((n, 3))
        self.R_b_from_ned0 = np.zeros((n, 3, 3))
        self.R_ned_from_ned0 = np.zeros((n, 3, 3))
        self.airspeed_mps = np.zeros(n)
        self.out = shared.new_output()
        head, tail = shared.kernel_args()
        #: every argument of :func:`turbulence_bridge` after ``rates_eff``
        self.args = (*head, shared.dt_s, *tail, np.ascontiguousarray(R_ned0_from_ecef, dtype=float),
                     self.positions_ned_m, self.R_b_from_ned0, self.R_ned_from_ned0, self.airspeed_mps,
                     np.zeros((2, 3, 3)), self.out)

    def restarted(self) -> "TurbulenceBridge":
        """A bridge over the same generated field, its filters and caches as a new build leaves them.

        The solo run (:mod:`jsbsim_wake.sim.solo`) flies through the run's own field
        without generating it again: the field's values are shared, read only.
        """
        s = self.shared
        levels = s.field.design.n_levels
        fresh = replace(s, p_state=np.zeros_like(s.p_state), state=np.zeros_like(s.state),
                        tile_cache=new_tile_cache(levels), work=new_step_work(levels))
        return TurbulenceBridge(fresh, self.R_ned0_from_ecef)

    def metadata(self) -> dict[str, str]:
        """What produced the field, for the run file's metadata (``turbulence_*`` keys, text)."""
        f = self.shared.field
        d = f.design
        filters = self.shared.p_filters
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

    def step(self, t_s: float, tel: np.ndarray, gust_ned_fps: np.ndarray, rates_eff: np.ndarray) -> None:
        """:func:`turbulence_bridge` with this bridge's arrays (path mode; straight mode fuses it)."""
        turbulence_bridge(t_s, tel, gust_ned_fps, rates_eff, *self.args)


@njit(cache=True)
def turbulence_bridge(t_s, tel, gust_ned_fps, rates_eff, values, levels, tile_keys, tile_cache, wind_ned_mps,
                      dt_s,
                      span_m, tip_levels, p_gain, p_sections, p_state, state, step_work, R_ned0_from_ecef,
                      positions_ned_m,
                      R_b_from_ned0, R_ned_from_ned0, airspeed_mps, work, out):
    """Add the shared field's effective wind and rates to the wake's, for every aircraft.

    t_s:          run time, s (the field was frozen at t = 0 and is advected with its mean wind);
    tel:          telemetry rows (n, len(AC)); reads ``LAT_RAD``, ``LON_RAD``, ``N_M .. D_M`` (VL
                  NED, m), ``PHI_RAD .. PSI_RAD`` (local NED) and ``VTAS_MPS``; writes
                  ``TURBULENCE_*`` (wind in local NED, m/s; air rates, body, rad/s);
    gust_ned_fps: (n, 3) local NED, ft/s, in: the wake; out: wake + turbulence;
    rates_eff:    (n, 3) rad/s, in: the wake's p, q, r_eff; out: wake + turbulence;
    values .. state: :meth:`SharedTurbulence.kernel_args
                  <jsbsim_wake.physics.turbulence.shared.SharedTurbulence.kernel_args>` (head, the
                  step dt_s, tail: the filters and their state, updated);
    R_ned0_from_ecef: (3, 3) the VL origin's NED;
    positions_ned_m (n, 3), R_b_from_ned0, R_ned_from_ned0 (n, 3, 3), airspeed_mps (n,),
                  work (2, 3, 3), out (n, 6): scratch (``out`` holds the field's result in VL NED,
                  columns TurbulenceOut).
    """
    n = tel.shape[0]
    R_ned = work[0]
    R_b = work[1]
    for i in range(n):
        r = tel[i]
        for j in range(3):
            positions_ned_m[i, j] = r[AC.N_M + j]
        # local NED from VL NED through ECEF, and body from VL NED (no allocation: every step)
        R_ned_from_ecef_into(r[AC.LAT_RAD], r[AC.LON_RAD], R_ned)
        matmul3_T_into(R_ned, R_ned0_from_ecef, R_ned_from_ned0[i])
        R_b_from_ned_into(r[AC.PHI_RAD], r[AC.THETA_RAD], r[AC.PSI_RAD], R_b)
        matmul3_into(R_b, R_ned_from_ned0[i], R_b_from_ned0[i])
        airspeed_mps[i] = r[AC.VTAS_MPS]
    turbulence_step(values, levels, tile_keys, tile_cache, wind_ned_mps, t_s, dt_s, positions_ned_m,
                    R_b_from_ned0,
                    airspeed_mps, span_m, tip_levels, p_gain, p_sections, p_state, state, step_work, out)
    for i in range(n):
        R_loc = R_ned_from_ned0[i]
        r = tel[i]
        for j in range(3):
            w = (R_loc[j, 0] * out[i, TurbulenceOut.N_MPS] + R_loc[j, 1] * out[i, TurbulenceOut.E_MPS]
                 + R_loc[j, 2] * out[i, TurbulenceOut.D_MPS])
            r[AC.TURBULENCE_N_MPS + j] = w
            gust_ned_fps[i, j] += w * FT_PER_M
            rate = out[i, TurbulenceOut.P_RAD_S + j]
            r[AC.TURBULENCE_P_RAD_S + j] = rate
            rates_eff[i, j] += rate
