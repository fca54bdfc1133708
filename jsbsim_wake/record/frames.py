"""Frame conversions for the 3-D scene (see :mod:`jsbsim_wake.record.topics`)."""

from __future__ import annotations

import numpy as np

from jsbsim_wake.physics import frames

_HALF_SQRT2 = float(np.sqrt(0.5))


def enu_from_ned(ned_m: np.ndarray) -> np.ndarray:
    """NED vectors (..., 3) -> ENU vectors (..., 3); same unit."""
    return np.stack((ned_m[..., 1], ned_m[..., 0], -ned_m[..., 2]), axis=-1)


def quat_ned_from_body(phi_rad: np.ndarray, theta_rad: np.ndarray, psi_rad: np.ndarray) -> np.ndarray:
    """Unit quaternion (..., 4) as (x, y, z, w) rotating body FRD into NED, from 3-2-1 Euler angles (rad).

    Foxglove's component order of :func:`jsbsim_wake.physics.frames.quat_ned_from_body`.
    """
    w, x, y, z = frames.quat_ned_from_body(phi_rad, theta_rad, psi_rad)
    return np.stack((x, y, z, w), axis=-1)


def quat_enu_from_body(phi_rad: np.ndarray, theta_rad: np.ndarray, psi_rad: np.ndarray) -> np.ndarray:
    """Unit quaternion (..., 4) as (x, y, z, w) rotating body FRD into ENU (the ``world`` frame).

    ENU <- NED is a half turn about (1, 1, 0)/sqrt(2), i.e. q = (a, a, 0, 0)
    with a = sqrt(1/2); the product with q_ned_b is written out.
    """
    q = quat_ned_from_body(phi_rad, theta_rad, psi_rad)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    a = _HALF_SQRT2
    return np.stack((a * (w + z), a * (w - z), a * (y - x), -a * (x + y)), axis=-1)
