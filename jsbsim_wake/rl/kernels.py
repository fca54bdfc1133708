"""Compiled per-step work of the environments: observations and held controls, by column name.

Both run once per call for every agent (no per-agent Python), so an
environment step costs little more than the simulation steps it holds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from jsbsim_wake.rl.layout import OBS
from jsbsim_wake.sim.observation import N_CTRL
from jsbsim_wake.telemetry import AC

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def fill_observations(rows: np.ndarray, agents: np.ndarray, leaders: np.ndarray,
                      trim_airspeed_mps: np.ndarray, out: np.ndarray) -> None:
    """Every OBS column of ``out`` (k, N_OBS) but REL_V*, from the telemetry ``rows`` (n, len(AC)).

    agents, leaders: row indices (k,); trim_airspeed_mps: (k,), m/s.  The
    relative velocity comes from the autopilots (the caller writes it).
    """
    for j in range(agents.shape[0]):
        r = rows[agents[j]]
        o = out[j]
        o[OBS.ERR_X_M] = r[AC.REL_X_M] - r[AC.CMD_X_M]
        o[OBS.ERR_Y_M] = r[AC.REL_Y_M] - r[AC.CMD_Y_M]
        o[OBS.ERR_Z_M] = r[AC.REL_Z_M] - r[AC.CMD_Z_M]
        o[OBS.PHI_RAD] = r[AC.PHI_RAD]
        o[OBS.THETA_RAD] = r[AC.THETA_RAD]
        # Python's float modulo (numba keeps its sign rule): the result is in [-pi, pi)
        o[OBS.DPSI_RAD] = (r[AC.PSI_RAD] - rows[leaders[j], AC.PSI_RAD] + math.pi) % _TWO_PI - math.pi
        o[OBS.P_RAD_S] = r[AC.P_RAD_S]
        o[OBS.Q_RAD_S] = r[AC.Q_RAD_S]
        o[OBS.R_RAD_S] = r[AC.R_RAD_S]
        o[OBS.AIRSPEED_ERR_MPS] = r[AC.VTAS_MPS] - trim_airspeed_mps[j]
        o[OBS.WAKE_WIND_BX_MPS] = r[AC.WIND_BX_MPS]
        o[OBS.WAKE_WIND_BY_MPS] = r[AC.WIND_BY_MPS]
        o[OBS.WAKE_WIND_BZ_MPS] = r[AC.WIND_BZ_MPS]
        o[OBS.WAKE_P_RAD_S] = r[AC.P_EFF_RAD_S]
        o[OBS.WAKE_Q_RAD_S] = r[AC.Q_EFF_RAD_S]
        o[OBS.WAKE_R_RAD_S] = r[AC.R_EFF_RAD_S]


@njit(cache=True)
def held_controls(builtin: np.ndarray, agents: np.ndarray, actions: np.ndarray, residual: bool,
                  given: np.ndarray, low: np.ndarray, high: np.ndarray, trim: np.ndarray,
                  u_out: np.ndarray, effort: np.ndarray) -> None:
    """The controls the agents fly at this simulation step into ``u_out`` (k, N_CTRL); effort += |u - trim|^2.

    builtin: the built-in autopilots' controls of every aircraft (n, N_CTRL).
    Residual: u = clip(builtin + action, low, high); else the action where
    ``given``, the built-in controls elsewhere.
    """
    for j in range(agents.shape[0]):
        for c in range(N_CTRL):
            b = builtin[agents[j], c]
            if residual:
                u = min(max(b + actions[j, c], low[c]), high[c])
            elif given[j]:
                u = actions[j, c]
            else:
                u = b
            u_out[j, c] = u
            d = u - trim[j, c]
            effort[j] += d * d


@njit(cache=True)
def clip_actions(actions: np.ndarray, low: np.ndarray, high: np.ndarray, out: np.ndarray) -> bool:
    """``actions`` (k, N_CTRL) clipped to [low, high] into ``out``; False (out unchanged) if one is not finite."""
    for j in range(actions.shape[0]):
        for c in range(N_CTRL):
            if not math.isfinite(actions[j, c]):
                return False
    for j in range(actions.shape[0]):
        for c in range(N_CTRL):
            out[j, c] = min(max(actions[j, c], low[c]), high[c])
    return True


@njit(cache=True)
def finish_step(obs: np.ndarray, last: np.ndarray, effort: np.ndarray, n_steps: int,
                position_weight_per_m: float, control_weight: float, rewards: np.ndarray) -> bool:
    """Rewards (k,) of an environment step of ``n_steps`` simulation steps (see :mod:`~.reward`).

    ``effort`` holds the sum over the steps of |u - u_trim|^2 and becomes its
    mean.  A non-finite observation value is replaced by the last finite one
    (``last``, then updated); returns True if any was.
    """
    stale = False
    for j in range(obs.shape[0]):
        for c in range(obs.shape[1]):
            if math.isfinite(obs[j, c]):
                last[j, c] = obs[j, c]
            else:
                obs[j, c] = last[j, c]
                stale = True
        e = math.sqrt(obs[j, OBS.ERR_X_M] ** 2 + obs[j, OBS.ERR_Y_M] ** 2 + obs[j, OBS.ERR_Z_M] ** 2)
        effort[j] /= n_steps
        rewards[j] = -(position_weight_per_m * e + control_weight * effort[j])
    return stale
