"""The columns of the coupling kernel's arrays: receiver and generator state rows, diagnostics, result.

Defined once, here, for the kernel (:mod:`jsbsim_wake.physics.coupling`) and
for the telemetry that carries them (:data:`jsbsim_wake.telemetry.PAIR` is
:class:`DIAG`).  Compiled kernels index by these members (numba takes IntEnum
members as constants).
"""

from __future__ import annotations

from enum import IntEnum


class RX(IntEnum):
    """Columns of the receiver state row passed to :func:`~jsbsim_wake.physics.coupling.evaluate` (m, rad)."""

    N_M = 0
    E_M = 1
    D_M = 2
    PHI_RAD = 3
    THETA_RAD = 4
    PSI_RAD = 5


class GEN(IntEnum):
    """Columns of the generator state rows passed to :func:`~jsbsim_wake.physics.coupling.evaluate` (m, rad, m/s, m^2/s)."""

    N_M = 0
    E_M = 1
    D_M = 2
    PHI_RAD = 3
    THETA_RAD = 4
    PSI_RAD = 5
    ALPHA_RAD = 6
    BETA_RAD = 7
    AIRSPEED_MPS = 8
    GAMMA_M2_S = 9


class DIAG(IntEnum):
    """Columns of the per-generator diagnostics written by :func:`~jsbsim_wake.physics.coupling.evaluate`."""

    TAU_S = 0
    GAMMA_M2_S = 1
    CORE_RADIUS_M = 2
    FILAMENT_DIST_M = 3


class OUT(IntEnum):
    """Layout of the result vector written by :func:`~jsbsim_wake.physics.coupling.evaluate`: wind_b, gradients, rates."""

    WIND_BX_MPS = 0
    WIND_BY_MPS = 1
    WIND_BZ_MPS = 2
    DWX_DY_PER_S = 3
    DWX_DZ_PER_S = 4
    DWY_DX_PER_S = 5
    DWY_DZ_PER_S = 6
    DWZ_DX_PER_S = 7
    DWZ_DY_PER_S = 8
    P_RAD_S = 9
    Q_RAD_S = 10
    R_RAD_S = 11


GEN_STATE_SIZE = len(GEN)
DIAG_SIZE = len(DIAG)
OUT_WIND = slice(OUT.WIND_BX_MPS, OUT.WIND_BZ_MPS + 1)
OUT_GRADIENTS = slice(OUT.DWX_DY_PER_S, OUT.DWZ_DY_PER_S + 1)
OUT_RATES = slice(OUT.P_RAD_S, OUT.R_RAD_S + 1)
OUT_SIZE = len(OUT)
