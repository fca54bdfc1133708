"""The observation and action of one station-keeping agent: named columns and their spaces.

Observation (:class:`OBS`, shape ``(N_OBS,)``, float32, all SI).  "Leader
frame" is the leader's heading frame of the telemetry (``AC.REL_*``): rotated
from NED by the leader's heading only, x behind, y right, z down.

=====================  =====  ==========================================================
column                 unit   meaning
=====================  =====  ==========================================================
ERR_X_M .. ERR_Z_M     m      actual minus commanded position relative to the leader,
                              leader frame (the script's command of this step)
REL_VX_MPS .. _VZ      m/s    rate of the relative position, leader frame (rotating
                              with the leader's heading rate)
PHI_RAD, THETA_RAD     rad    roll and pitch (3-2-1 Euler angles against NED)
DPSI_RAD               rad    heading minus the leader's heading, wrapped to [-pi, pi)
P_RAD_S .. R_RAD_S     rad/s  body rates (inertial)
AIRSPEED_ERR_MPS       m/s    true airspeed minus the episode's trim airspeed
WAKE_WIND_BX .. _BZ    m/s    effective wake wind (velocity of the air), body axes
WAKE_P .. WAKE_R       rad/s  effective air rates p_eff, q_eff, r_eff (Eqs. 44-48)
=====================  =====  ==========================================================

The heading enters relative to the leader's, not as the absolute heading, so
that the observation does not depend on the direction of flight and has no
jump at north.

Action (:class:`~jsbsim_wake.sim.observation.CTL` columns, float32):
aileron, elevator, rudder in [-1, 1], throttle in [0, 1] (JSBSim's normalised
commands, :class:`~jsbsim_wake.control.signals.Controls`).  In residual mode
every column is in [-1, 1] and is added to the built-in autopilot's controls.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from gymnasium import spaces

from jsbsim_wake.control.layout import CTL
from jsbsim_wake.sim.observation import N_CTRL


class OBS(IntEnum):
    """Columns of the observation vector (see the module docstring for units and frames)."""

    ERR_X_M = 0
    ERR_Y_M = 1
    ERR_Z_M = 2
    REL_VX_MPS = 3
    REL_VY_MPS = 4
    REL_VZ_MPS = 5
    PHI_RAD = 6
    THETA_RAD = 7
    DPSI_RAD = 8
    P_RAD_S = 9
    Q_RAD_S = 10
    R_RAD_S = 11
    AIRSPEED_ERR_MPS = 12
    WAKE_WIND_BX_MPS = 13
    WAKE_WIND_BY_MPS = 14
    WAKE_WIND_BZ_MPS = 15
    WAKE_P_RAD_S = 16
    WAKE_Q_RAD_S = 17
    WAKE_R_RAD_S = 18


N_OBS = len(OBS)
OBS_DTYPE = np.float32

#: bounds of the direct action (CTL columns)
ACTION_LOW = np.full(N_CTRL, -1.0)
ACTION_LOW[CTL.THROTTLE] = 0.0
ACTION_HIGH = np.ones(N_CTRL)


def observation_space() -> spaces.Box:
    """The observation :class:`~gymnasium.spaces.Box`: shape (N_OBS,), float32, unbounded."""
    return spaces.Box(low=-np.inf, high=np.inf, shape=(N_OBS,), dtype=OBS_DTYPE)


def action_space(residual: bool) -> spaces.Box:
    """The action Box: [-1, 1]^3 x [0, 1] (direct) or [-1, 1]^4 (residual), float32."""
    low = -ACTION_HIGH if residual else ACTION_LOW
    return spaces.Box(low=low.astype(np.float32), high=ACTION_HIGH.astype(np.float32), dtype=np.float32)
