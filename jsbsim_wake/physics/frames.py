"""Reference frames and the rotations between them.

Frames (each defined here once):

* **VL / NED** - the virtual-leader frame of the paper (Sec. II).  Its axes are
  parallel to local north, east, down; its origin moves with the formation.
* **body (b)** - x forward, y right wing, z down; attitude relative to NED by
  3-2-1 Euler angles (psi, theta, phi).
* **wind (w)** - x along the air-relative velocity; obtained from the body
  frame by the angle of attack alpha and the sideslip beta, so that the
  air-relative velocity in body axes is
  ``V [cos(alpha) cos(beta), sin(beta), sin(alpha) cos(beta)]``.

Matrices are named ``R_<to>_from_<from>``: ``v_b = R_b_from_ned @ v_ned``.
The paper's R_{B,VL} is ``R_b_from_ned`` and its R_{B,w} is ``R_b_from_w``.

The functions are numba-compiled so that the coupling kernels use the very
same definitions; called from Python they take scalars (radians) and return a
new (3, 3) float64 array.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def R_b_from_ned(phi_rad: float, theta_rad: float, psi_rad: float) -> np.ndarray:
    """Rotation NED -> body for 3-2-1 Euler angles, shape (3, 3)."""
    R = np.empty((3, 3))
    R_b_from_ned_into(phi_rad, theta_rad, psi_rad, R)
    return R


@njit(cache=True)
def R_b_from_ned_into(phi_rad: float, theta_rad: float, psi_rad: float, R: np.ndarray) -> None:
    """:func:`R_b_from_ned` into ``R`` (3, 3), without allocating."""
    cph, sph = math.cos(phi_rad), math.sin(phi_rad)
    cth, sth = math.cos(theta_rad), math.sin(theta_rad)
    cps, sps = math.cos(psi_rad), math.sin(psi_rad)
    R[0, 0] = cth * cps
    R[0, 1] = cth * sps
    R[0, 2] = -sth
    R[1, 0] = sph * sth * cps - cph * sps
    R[1, 1] = sph * sth * sps + cph * cps
    R[1, 2] = sph * cth
    R[2, 0] = cph * sth * cps + sph * sps
    R[2, 1] = cph * sth * sps - sph * cps
    R[2, 2] = cph * cth


@njit(cache=True)
def R_w_from_b(alpha_rad: float, beta_rad: float) -> np.ndarray:
    """Rotation body -> wind, shape (3, 3).

    Row 0 is the wind x axis in body axes,
    ``[cos(alpha) cos(beta), sin(beta), sin(alpha) cos(beta)]``.
    """
    R = np.empty((3, 3))
    R_w_from_b_into(alpha_rad, beta_rad, R)
    return R


@njit(cache=True)
def R_w_from_b_into(alpha_rad: float, beta_rad: float, R: np.ndarray) -> None:
    """:func:`R_w_from_b` into ``R`` (3, 3), without allocating."""
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    cb, sb = math.cos(beta_rad), math.sin(beta_rad)
    R[0, 0] = ca * cb
    R[0, 1] = sb
    R[0, 2] = sa * cb
    R[1, 0] = -ca * sb
    R[1, 1] = cb
    R[1, 2] = -sa * sb
    R[2, 0] = -sa
    R[2, 1] = 0.0
    R[2, 2] = ca


@njit(cache=True, inline="always")
def matmul3_into(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> None:
    """C = A @ B for (3, 3) matrices, into a given C (no allocation: the per-pair hot path)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True, inline="always")
def matmul3(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B for (3, 3) matrices, without a BLAS call (small-matrix hot path)."""
    C = np.empty((3, 3))
    matmul3_into(A, B, C)
    return C


@njit(cache=True, inline="always")
def matmul3_T_into(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> None:
    """C = A @ B.T for (3, 3) matrices, into a given C (no allocation)."""
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]


@njit(cache=True, inline="always")
def matmul3_T(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B.T for (3, 3) matrices."""
    C = np.empty((3, 3))
    matmul3_T_into(A, B, C)
    return C


@njit(cache=True, inline="always")
def matvec3_into(A: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    """y = A @ x for a (3, 3) matrix and (3,) vectors, into a given y (no allocation)."""
    for i in range(3):
        y[i] = A[i, 0] * x[0] + A[i, 1] * x[1] + A[i, 2] * x[2]


@njit(cache=True, inline="always")
def matvec3(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A @ x for a (3, 3) matrix and a (3,) vector."""
    y = np.empty(3)
    matvec3_into(A, x, y)
    return y


@njit(cache=True, inline="always")
def matTvec3(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A.T @ x for a (3, 3) matrix and a (3,) vector."""
    y = np.empty(3)
    matTvec3_into(A, x, y)
    return y


@njit(cache=True, inline="always")
def matTvec3_into(A: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    """y = A.T @ x for a (3, 3) matrix and (3,) vectors, into a given y (no allocation)."""
    for i in range(3):
        y[i] = A[0, i] * x[0] + A[1, i] * x[1] + A[2, i] * x[2]


@njit(cache=True)
def R_w_from_ned(phi_rad: float, theta_rad: float, psi_rad: float,
                 alpha_rad: float, beta_rad: float) -> np.ndarray:
    """Rotation NED -> wind frame of an aircraft, shape (3, 3)."""
    return matmul3(R_w_from_b(alpha_rad, beta_rad), R_b_from_ned(phi_rad, theta_rad, psi_rad))


@njit(cache=True)
def euler_from_R_b_from_ned(R: np.ndarray) -> tuple[float, float, float]:
    """3-2-1 Euler angles (phi, theta, psi) in rad of a NED -> body rotation, (3, 3)."""
    s = -R[0, 2]
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return math.atan2(R[1, 2], R[2, 2]), math.asin(s), math.atan2(R[0, 1], R[0, 0])


def quat_ned_from_body(phi_rad, theta_rad, psi_rad):  # type: ignore[no-untyped-def]
    """Unit quaternion (w, x, y, z) of the body attitude for 3-2-1 Euler angles (rad): the
    rotation that takes body FRD vectors into NED (Hamilton convention), i.e. the
    quaternion of ``R_b_from_ned.T``.

    Elementwise: scalars give a tuple of four floats, arrays (any shape) a
    tuple of four arrays.  Non-finite angles give NaN.
    """
    with np.errstate(invalid="ignore"):
        cr, sr = np.cos(0.5 * phi_rad), np.sin(0.5 * phi_rad)
        cp, sp = np.cos(0.5 * theta_rad), np.sin(0.5 * theta_rad)
        cy, sy = np.cos(0.5 * psi_rad), np.sin(0.5 * psi_rad)
    return (cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)
