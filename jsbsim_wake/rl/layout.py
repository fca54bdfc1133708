"""The observation and action of one station-keeping agent: named columns, scales, bounds and spaces.

Observation (:class:`OBS`, shape ``(N_OBS,)``, float32): every column is its
SI quantity divided by the column's scale (:data:`OBS_SCALE`, the table
below) and clipped to [-OBS_BOUND, OBS_BOUND] (10): the
:class:`~gymnasium.spaces.Box` is bounded.  The unscaled SI values, same
columns, are in ``info["observation_si"]``.  "Leader frame" is the leader's
heading frame of the telemetry (``AC.REL_*``): rotated from NED by the
leader's heading only, x behind, y right, z down.

========================  =========  =====  ==========================================================
column                    SI unit    scale  meaning
========================  =========  =====  ==========================================================
ERR_X_M .. ERR_Z_M        m          1      actual minus commanded position relative to the leader,
                                            leader frame (the station of this step)
ERR_VX_MPS .. _VZ         m/s        1      rate of that error: relative velocity (leader frame,
                                            rotating with the leader's heading) minus the
                                            command's rate over the last agent period
PHI_RAD                   rad        0.25   roll (3-2-1 Euler angles against NED)
THETA_ERR_RAD             rad        0.25   pitch minus the episode's trim pitch
DPSI_RAD                  rad        0.25   heading minus the leader's heading, in [-pi, pi)
P_RAD_S .. R_RAD_S        rad/s      0.5    body rates (inertial)
AIRSPEED_ERR_MPS          m/s        2      true airspeed minus the trim airspeed
ALPHA_ERR_RAD             rad        0.05   angle of attack minus the trim's (air data: gusts show here)
BETA_RAD                  rad        0.05   sideslip
WAKE_WIND_BX .. _BZ_MPS   m/s        2      effective wake wind (velocity of the air), body axes
WAKE_P .. WAKE_R_RAD_S    rad/s      0.2    effective air rates p_eff, q_eff, r_eff of the wake (Eqs. 44-48)
ERR_INT_X .. _Z_M_S       m s        5      leaky integral of the error, time constant
                                            :data:`ERR_INT_TAU_S` (10 s): an integral action's state
LAST_AILERON .. _THROTTLE 1          1      the previous action as flown (clipped, in [-1, 1]; 0 at reset)
CTL_AILERON .. _THROTTLE  1          0.25   the controls flown at the last simulation step minus trim
========================  =========  =====  ==========================================================

The heading enters relative to the leader's, not as the absolute heading, so
that the observation does not depend on the direction of flight and has no
jump at north.

Action (``(N_CTRL,)`` float32 in [-1, 1], columns
:class:`~jsbsim_wake.control.layout.CTL`: aileron, elevator, rudder,
throttle), mapped to JSBSim's normalised commands with an ``authority`` A
per column (:class:`ActionMode`)::

    absolute:  u = clip(u_trim    + A * a)      (no autopilot: the agent flies the controls)
    residual:  u = clip(u_builtin + A * a)      (around the built-in autopilot, recomputed every step)

clipped to the control ranges ([-1, 1] for the surfaces, [0, 1] for the
throttle; JSBSim's signs: aileron > 0 rolls right, elevator > 0 pitches nose
down).  ``u_trim`` is the episode's trim point, so a zero action holds the
trimmed controls (absolute) or flies exactly the built-in run (residual).
A = 1 and an absolute action reaches every control from trim; the tasks'
defaults are smaller (:mod:`~jsbsim_wake.rl.tasks`).
"""

from __future__ import annotations

from enum import Enum, IntEnum

import numpy as np
from gymnasium import spaces

from jsbsim_wake.control.layout import CTL
from jsbsim_wake.errors import InputError
from jsbsim_wake.sim.observation import N_CTRL


class OBS(IntEnum):
    """Columns of the observation vector (see the module docstring for units, scales and frames)."""

    ERR_X_M = 0
    ERR_Y_M = 1
    ERR_Z_M = 2
    ERR_VX_MPS = 3
    ERR_VY_MPS = 4
    ERR_VZ_MPS = 5
    PHI_RAD = 6
    THETA_ERR_RAD = 7
    DPSI_RAD = 8
    P_RAD_S = 9
    Q_RAD_S = 10
    R_RAD_S = 11
    AIRSPEED_ERR_MPS = 12
    ALPHA_ERR_RAD = 13
    BETA_RAD = 14
    WAKE_WIND_BX_MPS = 15
    WAKE_WIND_BY_MPS = 16
    WAKE_WIND_BZ_MPS = 17
    WAKE_P_RAD_S = 18
    WAKE_Q_RAD_S = 19
    WAKE_R_RAD_S = 20
    ERR_INT_X_M_S = 21
    ERR_INT_Y_M_S = 22
    ERR_INT_Z_M_S = 23
    LAST_AILERON = 24
    LAST_ELEVATOR = 25
    LAST_RUDDER = 26
    LAST_THROTTLE = 27
    CTL_AILERON = 28
    CTL_ELEVATOR = 29
    CTL_RUDDER = 30
    CTL_THROTTLE = 31


N_OBS = len(OBS)
OBS_DTYPE = np.float32
#: the scaled observation is clipped to [-OBS_BOUND, OBS_BOUND]
OBS_BOUND = 10.0
#: time constant of the leaky error integral (OBS.ERR_INT_*), s
ERR_INT_TAU_S = 10.0


def _scales() -> np.ndarray:
    s = np.ones(N_OBS)
    for first, last, value in ((OBS.ERR_X_M, OBS.ERR_Z_M, 1.0), (OBS.ERR_VX_MPS, OBS.ERR_VZ_MPS, 1.0),
                               (OBS.PHI_RAD, OBS.DPSI_RAD, 0.25), (OBS.P_RAD_S, OBS.R_RAD_S, 0.5),
                               (OBS.AIRSPEED_ERR_MPS, OBS.AIRSPEED_ERR_MPS, 2.0),
                               (OBS.ALPHA_ERR_RAD, OBS.BETA_RAD, 0.05),
                               (OBS.WAKE_WIND_BX_MPS, OBS.WAKE_WIND_BZ_MPS, 2.0),
                               (OBS.WAKE_P_RAD_S, OBS.WAKE_R_RAD_S, 0.2),
                               (OBS.ERR_INT_X_M_S, OBS.ERR_INT_Z_M_S, 5.0),
                               (OBS.LAST_AILERON, OBS.LAST_THROTTLE, 1.0),
                               (OBS.CTL_AILERON, OBS.CTL_THROTTLE, 0.25)):
        s[first:last + 1] = value
    s.flags.writeable = False
    return s


#: SI units per unit of the scaled observation, by OBS column (the module docstring's table)
OBS_SCALE = _scales()

#: the control ranges (CTL columns): surfaces [-1, 1], throttle [0, 1]
CONTROL_LOW = np.full(N_CTRL, -1.0)
CONTROL_LOW[CTL.THROTTLE] = 0.0
CONTROL_HIGH = np.ones(N_CTRL)
for _a in (CONTROL_LOW, CONTROL_HIGH):
    _a.flags.writeable = False


class ActionMode(str, Enum):
    """What an action is added to (see the module docstring)."""

    ABSOLUTE = "absolute"   #: the trim point: the agent flies the controls
    RESIDUAL = "residual"   #: the built-in autopilot's controls of every simulation step


def authority_array(authority: float | tuple[float, ...] | list[float] | np.ndarray) -> np.ndarray:
    """The per-column authority (N_CTRL,) from one number or N_CTRL numbers in (0, 1]; InputError otherwise."""
    a = np.asarray(authority, dtype=float) if not isinstance(authority, bool) else np.array(np.nan)
    if a.ndim == 0:
        a = np.full(N_CTRL, float(a))
    if a.shape != (N_CTRL,) or not np.all(np.isfinite(a)) or np.any(a <= 0.0) or np.any(a > 1.0):
        raise InputError(f"authority: must be a number or {N_CTRL} numbers (aileron, elevator, rudder, "
                         f"throttle) in (0, 1], got {authority!r}")
    return a


def observation_space() -> spaces.Box:
    """The observation Box: shape (N_OBS,), float32, bounded by +-OBS_BOUND."""
    return spaces.Box(low=-OBS_BOUND, high=OBS_BOUND, shape=(N_OBS,), dtype=OBS_DTYPE)


def action_space() -> spaces.Box:
    """The action Box: [-1, 1]^N_CTRL, float32 (both modes)."""
    return spaces.Box(low=-1.0, high=1.0, shape=(N_CTRL,), dtype=np.float32)
