"""Compiled per-step work of the environments: observations, held controls, rewards, by column name.

Each runs once per call for every agent (no per-agent Python), so an
environment step costs little more than the simulation steps it holds.
Arrays have one row per agent (k rows) unless said otherwise; the telemetry
``rows`` have one per aircraft.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from jsbsim_wake.rl.layout import OBS
from jsbsim_wake.rl.reward import TERM
from jsbsim_wake.sim.observation import N_CTRL
from jsbsim_wake.telemetry import AC

_TWO_PI = 2.0 * math.pi


class TRIM(IntEnum):
    """Columns of the flight's per-agent trim array (k, 3): what the observation is taken against."""

    THETA_RAD = 0
    ALPHA_RAD = 1
    AIRSPEED_MPS = 2


N_TRIM = 3


@njit(cache=True)
def fill_observations(rows: np.ndarray, agents: np.ndarray, leaders: np.ndarray, trim: np.ndarray,
                      cmd_prev: np.ndarray, period_s: float, int_decay: float, err_int: np.ndarray,
                      last_action: np.ndarray, flown: np.ndarray, trim_u: np.ndarray, out: np.ndarray) -> None:
    """Every OBS column of ``out`` (k, N_OBS), SI (see :mod:`~jsbsim_wake.rl.layout`), from telemetry ``rows``.

    agents, leaders: row indices (k,).  trim: (k, N_TRIM).  cmd_prev: the
    commanded position (k, 3) one agent period (``period_s``) ago, updated
    here; period_s = 0 (the reset) takes the command's rate as 0.  err_int:
    the leaky integral (k, 3), m s, advanced here by ``period_s`` with decay
    factor ``int_decay`` (exp(-period / tau)).  last_action: (k, N_CTRL) the
    previous action; flown: the controls of the last simulation step and
    trim_u the trim controls, (k, N_CTRL).
    """
    for j in range(agents.shape[0]):
        i = agents[j]
        r = rows[i]
        o = out[j]
        ex = r[AC.REL_X_M] - r[AC.CMD_X_M]
        ey = r[AC.REL_Y_M] - r[AC.CMD_Y_M]
        ez = r[AC.REL_Z_M] - r[AC.CMD_Z_M]
        o[OBS.ERR_X_M] = ex
        o[OBS.ERR_Y_M] = ey
        o[OBS.ERR_Z_M] = ez
        # the read stage's relative rates (the agent's leader is its telemetry leader)
        vx, vy, vz = r[AC.REL_X_RATE_MPS], r[AC.REL_Y_RATE_MPS], r[AC.REL_Z_RATE_MPS]
        cx = cy = cz = 0.0
        if period_s > 0.0:
            cx = (r[AC.CMD_X_M] - cmd_prev[j, 0]) / period_s
            cy = (r[AC.CMD_Y_M] - cmd_prev[j, 1]) / period_s
            cz = (r[AC.CMD_Z_M] - cmd_prev[j, 2]) / period_s
        cmd_prev[j, 0] = r[AC.CMD_X_M]
        cmd_prev[j, 1] = r[AC.CMD_Y_M]
        cmd_prev[j, 2] = r[AC.CMD_Z_M]
        o[OBS.ERR_VX_MPS] = vx - cx
        o[OBS.ERR_VY_MPS] = vy - cy
        o[OBS.ERR_VZ_MPS] = vz - cz
        o[OBS.PHI_RAD] = r[AC.PHI_RAD]
        o[OBS.THETA_ERR_RAD] = r[AC.THETA_RAD] - trim[j, TRIM.THETA_RAD]
        # Python's float modulo (numba keeps its sign rule): the result is in [-pi, pi)
        o[OBS.DPSI_RAD] = (r[AC.PSI_RAD] - rows[leaders[j], AC.PSI_RAD] + math.pi) % _TWO_PI - math.pi
        o[OBS.P_RAD_S] = r[AC.P_RAD_S]
        o[OBS.Q_RAD_S] = r[AC.Q_RAD_S]
        o[OBS.R_RAD_S] = r[AC.R_RAD_S]
        o[OBS.AIRSPEED_ERR_MPS] = r[AC.VTAS_MPS] - trim[j, TRIM.AIRSPEED_MPS]
        o[OBS.ALPHA_ERR_RAD] = r[AC.ALPHA_RAD] - trim[j, TRIM.ALPHA_RAD]
        o[OBS.BETA_RAD] = r[AC.BETA_RAD]
        o[OBS.WAKE_WIND_BX_MPS] = r[AC.WIND_BX_MPS]
        o[OBS.WAKE_WIND_BY_MPS] = r[AC.WIND_BY_MPS]
        o[OBS.WAKE_WIND_BZ_MPS] = r[AC.WIND_BZ_MPS]
        o[OBS.WAKE_P_RAD_S] = r[AC.P_EFF_RAD_S]
        o[OBS.WAKE_Q_RAD_S] = r[AC.Q_EFF_RAD_S]
        o[OBS.WAKE_R_RAD_S] = r[AC.R_EFF_RAD_S]
        # a non-finite error must not poison the integral for the rest of the episode
        if math.isfinite(ex) and math.isfinite(ey) and math.isfinite(ez):
            err_int[j, 0] = err_int[j, 0] * int_decay + ex * period_s
            err_int[j, 1] = err_int[j, 1] * int_decay + ey * period_s
            err_int[j, 2] = err_int[j, 2] * int_decay + ez * period_s
        o[OBS.ERR_INT_X_M_S] = err_int[j, 0]
        o[OBS.ERR_INT_Y_M_S] = err_int[j, 1]
        o[OBS.ERR_INT_Z_M_S] = err_int[j, 2]
        for c in range(N_CTRL):
            o[OBS.LAST_AILERON + c] = last_action[j, c]
            o[OBS.CTL_AILERON + c] = flown[j, c] - trim_u[j, c]


@njit(cache=True)
def scale_observations(si: np.ndarray, last: np.ndarray, scale: np.ndarray, bound: float,
                       out: np.ndarray) -> bool:
    """``out`` = clip(si / scale, +-bound), float32 (k, N_OBS); a non-finite SI value repeats ``last``.

    ``last`` (k, N_OBS) holds the last finite SI values and is updated;
    returns True if any value was not finite (the observation is stale).
    """
    stale = False
    for j in range(si.shape[0]):
        for c in range(si.shape[1]):
            v = si[j, c]
            if math.isfinite(v):
                last[j, c] = v
            else:
                si[j, c] = last[j, c]
                v = last[j, c]
                stale = True
            x = v / scale[c]
            out[j, c] = min(max(x, -bound), bound)
    return stale


@njit(cache=True)
def held_controls(builtin: np.ndarray, agents: np.ndarray, actions: np.ndarray, residual: bool,
                  given: np.ndarray, authority: np.ndarray, low: np.ndarray, high: np.ndarray,
                  trim_u: np.ndarray, u_out: np.ndarray) -> None:
    """The controls the agents fly at this simulation step into ``u_out`` (k, N_CTRL).

    builtin: the built-in autopilots' controls of every aircraft (n, N_CTRL);
    actions (k, N_CTRL) in [-1, 1]; authority, low, high (N_CTRL,).
    u = clip(base + authority * action, low, high), base the built-in
    controls (residual) or the trim (absolute); an agent not ``given`` flies
    the built-in controls.
    """
    for j in range(agents.shape[0]):
        for c in range(N_CTRL):
            b = builtin[agents[j], c]
            if not given[j]:
                u = b
            else:
                base = b if residual else trim_u[j, c]
                u = min(max(base + authority[c] * actions[j, c], low[c]), high[c])
            u_out[j, c] = u


@njit(cache=True)
def clip_actions(actions: np.ndarray, out: np.ndarray) -> bool:
    """``actions`` (k, N_CTRL) clipped to [-1, 1] into ``out``; False (out unchanged) if one is not finite."""
    for j in range(actions.shape[0]):
        for c in range(N_CTRL):
            if not math.isfinite(actions[j, c]):
                return False
    for j in range(actions.shape[0]):
        for c in range(N_CTRL):
            out[j, c] = min(max(actions[j, c], -1.0), 1.0)
    return True


@njit(cache=True)
def reward_terms(si: np.ndarray, actions: np.ndarray, previous: np.ndarray, given: np.ndarray,
                 w_position: float, w_velocity: float, w_action: float, w_smooth: float,
                 position_scale_m: float, velocity_scale_mps: float, terms: np.ndarray,
                 rewards: np.ndarray) -> None:
    """The weighted terms (k, len(TERM)), each <= 0, and their sum ``rewards`` (k,) (see :mod:`~.reward`).

    si: the step's SI observations (k, N_OBS); actions, previous: this and
    the previous step's actions (k, N_CTRL), clipped; an agent not ``given``
    acted with 0.  TERM.FAULT is set to 0 (the caller adds a penalty).
    """
    for j in range(si.shape[0]):
        o = si[j]
        e = math.sqrt(o[OBS.ERR_X_M] ** 2 + o[OBS.ERR_Y_M] ** 2 + o[OBS.ERR_Z_M] ** 2)
        v = math.sqrt(o[OBS.ERR_VX_MPS] ** 2 + o[OBS.ERR_VY_MPS] ** 2 + o[OBS.ERR_VZ_MPS] ** 2)
        a2 = 0.0
        d2 = 0.0
        for c in range(N_CTRL):
            a = actions[j, c] if given[j] else 0.0
            a2 += a * a
            d = 0.5 * (a - previous[j, c])
            d2 += d * d
        terms[j, TERM.POSITION] = -w_position * math.tanh(e / position_scale_m)
        terms[j, TERM.VELOCITY] = -w_velocity * math.tanh(v / velocity_scale_mps)
        terms[j, TERM.ACTION] = -w_action * a2 / N_CTRL
        terms[j, TERM.SMOOTH] = -w_smooth * d2 / N_CTRL
        terms[j, TERM.FAULT] = 0.0
        rewards[j] = (terms[j, TERM.POSITION] + terms[j, TERM.VELOCITY] + terms[j, TERM.ACTION]
                      + terms[j, TERM.SMOOTH])
