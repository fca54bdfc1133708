"""Effective wind and rates on one receiver from any number of generators.

This is the paper's method end to end (Dogan et al. 2005, Secs. III-V):

1. each generator k trails two straight filaments from its effective tips
   (Eq. 5), parallel to its wind-frame x axis (its air-relative velocity);
2. each of the receiver's six half-lines (Fig. 7) is placed in the VL frame
   (Eqs. 7-13) and projected on the plane normal to the filaments
   (Eqs. 14-18);
3. the induced velocity (Eqs. 19-23, in vector form, README, Conventions: the right-tip
   vortex turns counterclockwise seen from behind) is integrated exactly along
   each half-line (:mod:`~jsbsim_wake.physics.line_integrals`) and rotated into
   the receiver's body axes (Eq. 24);
4. contributions of all generators add (superposition, Sec. III.A), and the
   averages give the effective wind, gradients and rates
   (:mod:`~jsbsim_wake.physics.averaging`).

The vortex age is ``tau = (xi_k - xi_i) . x_w,k / V_k`` (c.m. separation along
the generator's velocity over its airspeed).  A generator with tau <= 0 (the
receiver abreast or ahead) induces nothing.

Wind sign: W is the velocity of the air over the ground (README, Conventions), so the
downwash behind a generator has W_z > 0 in body axes.

The compiled :func:`evaluate` is the single implementation; the dataclass API
:func:`effective_wake` and the co-simulation bridge both call it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.averaging import GRADIENT_NAMES, Weighting, combine, weight_coefficients
from jsbsim_wake.physics.frames import R_b_from_ned, R_w_from_b, matmul3, matmul3_T_into
from jsbsim_wake.physics.geometry import (Geometry, effective_tips_b, gradient_lengths_m,
                                          receiver_lines, sample_segments_b)
from jsbsim_wake.physics.line_integrals import line_moments
from jsbsim_wake.physics.vortex import VortexSpec, core_parameters

class RX(IntEnum):
    """Columns of the receiver state row passed to :func:`evaluate` (m, rad)."""

    N_M = 0
    E_M = 1
    D_M = 2
    PHI_RAD = 3
    THETA_RAD = 4
    PSI_RAD = 5


class GEN(IntEnum):
    """Columns of the generator state rows passed to :func:`evaluate` (m, rad, m/s, m^2/s)."""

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
    """Columns of the per-generator diagnostics written by :func:`evaluate`."""

    TAU_S = 0
    GAMMA_M2_S = 1
    CORE_RADIUS_M = 2
    FILAMENT_DIST_M = 3


class OUT(IntEnum):
    """Layout of the result vector written by :func:`evaluate`: wind_b, gradients, rates."""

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


GEN_N, GEN_E, GEN_D, GEN_PHI, GEN_THETA, GEN_PSI, GEN_ALPHA, GEN_BETA, GEN_V, GEN_GAMMA = (int(c) for c in GEN)
GEN_STATE_SIZE = len(GEN)
DIAG_TAU, DIAG_GAMMA, DIAG_RC, DIAG_DIST = (int(c) for c in DIAG)
DIAG_SIZE = len(DIAG)
OUT_WIND = slice(OUT.WIND_BX_MPS, OUT.WIND_BZ_MPS + 1)
OUT_GRADIENTS = slice(OUT.DWX_DY_PER_S, OUT.DWZ_DY_PER_S + 1)
OUT_RATES = slice(OUT.P_RAD_S, OUT.R_RAD_S + 1)
OUT_SIZE = len(OUT)


class Lines(NamedTuple):
    """A receiver's six half-lines and their weights (Fig. 7, Sec. V): what averages its field.

    segments_b: (6, 2, 3) half-lines in its body axes, m
    (:func:`~jsbsim_wake.physics.geometry.sample_segments_b`); w_alpha, w_beta:
    (6, 3) weights (:func:`~jsbsim_wake.physics.averaging.weight_coefficients`);
    lengths_m: (3,) gradient denominators
    (:func:`~jsbsim_wake.physics.geometry.gradient_lengths_m`).
    """

    segments_b: np.ndarray
    w_alpha: np.ndarray
    w_beta: np.ndarray
    lengths_m: np.ndarray


class Model(NamedTuple):
    """The coupling model as the kernels take it: rate terms (1 or 2) and the vortex model
    (:func:`~jsbsim_wake.physics.vortex.core_parameters`: code, core coefficient k, viscosity)."""

    rate_terms: int
    model_code: int
    core_coefficient: float
    viscosity_m2_s: float


class Generators(NamedTuple):
    """``n`` generators in a receiver's frame (the VL frame of the evaluation).

    position_m: (n, 3) c.m., m; R_b: (n, 3, 3) VL -> body; R_w: (n, 3, 3) VL -> wind
    (Eqs. 17-18); airspeed_mps, gamma_m2_s: (n,); tips_b: (n, 2, 3) effective right
    and left tips in each generator's body axes, m (Eq. 5).
    """

    position_m: np.ndarray
    R_b: np.ndarray
    R_w: np.ndarray
    airspeed_mps: np.ndarray
    gamma_m2_s: np.ndarray
    tips_b: np.ndarray


@dataclass(frozen=True)
class CouplingModel:
    """The modelling choices of Secs. IV-V.

    vortex:     the vortex model and its core parameters.
    weighting:  weighting of the gradient averages (the wind itself is never
                weighted, Sec. V).
    rate_terms: 2 for Eqs. 44-46, 1 for Eqs. 47-48 (p and q from W_z only).
    """

    vortex: VortexSpec
    weighting: Weighting = Weighting.NONE
    rate_terms: int = 2

    def __post_init__(self) -> None:
        if self.rate_terms not in (1, 2):
            raise InputError(f"rate_terms: must be 1 or 2, got {self.rate_terms!r}")

    @classmethod
    def paper_best(cls) -> CouplingModel:
        """Case 4 of Table 1: modified HVM, weighting V.B.4, one-term p and q."""
        from jsbsim_wake.physics.vortex import VortexModel
        return cls(VortexSpec(VortexModel.MODIFIED_HVM), Weighting.SCALED_1, 1)


def _vector3(name: str, value: Sequence[float]) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: must be 3 finite numbers, got {value!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ReceiverState:
    """Receiver (UAV_i) pose: c.m. in the VL frame (NED axes), m; 3-2-1 Euler, rad."""

    geometry: Geometry
    position_ned_m: np.ndarray
    euler_rad: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "position_ned_m", _vector3("position_m", self.position_ned_m))
        object.__setattr__(self, "euler_rad", _vector3("euler_deg", self.euler_rad))


@dataclass(frozen=True)
class GeneratorState:
    """Generator (UAV_k) state.

    position_ned_m: c.m. in the VL frame (NED axes), m.
    euler_rad:      3-2-1 Euler angles (phi, theta, psi), rad.
    alpha_rad, beta_rad: angle of attack and sideslip; they orient the filaments.
    airspeed_mps:   true airspeed V_k, m/s (> 0); sets the vortex age.
    circulation_m2_s: Gamma of each filament, m^2/s.
    """

    geometry: Geometry
    position_ned_m: np.ndarray
    euler_rad: np.ndarray
    alpha_rad: float
    beta_rad: float
    airspeed_mps: float
    circulation_m2_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "position_ned_m", _vector3("position_m", self.position_ned_m))
        object.__setattr__(self, "euler_rad", _vector3("euler_deg", self.euler_rad))
        for name in ("alpha_rad", "beta_rad", "circulation_m2_s"):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"{name}: must be finite, got {getattr(self, name)!r}")
        if not math.isfinite(self.airspeed_mps) or self.airspeed_mps <= 0.0:
            raise InputError(f"airspeed_mps: must be a finite number > 0, got {self.airspeed_mps!r}")

    def state_row(self) -> np.ndarray:
        """The row of :func:`evaluate`'s ``gen_state``, shape (10,)."""
        return np.array([*self.position_ned_m, *self.euler_rad, self.alpha_rad,
                         self.beta_rad, self.airspeed_mps, self.circulation_m2_s])


def circulation_from_lift_coefficient(lift_coefficient: float, airspeed_mps: float,
                                      mean_chord_m: float) -> float:
    """Gamma = C_L V c-bar / 2 (Eq. 29), m^2/s; used to reproduce the paper."""
    return 0.5 * lift_coefficient * airspeed_mps * mean_chord_m


@njit(cache=True)
def circulation_from_lift(lift_n: float, density_kg_m3: float, airspeed_mps: float,
                          effective_span_m: float) -> float:
    """Gamma = L / (rho V b') (Kutta-Joukowski over the effective span, Eq. 29 with L for the
    paper's C_L), m^2/s; 0 for an aircraft at rest (V <= 0 or rho <= 0).

    The circulation to use in flight, from the generator's actual lift.
    """
    if airspeed_mps > 0.0 and density_kg_m3 > 0.0:
        return lift_n / (density_kg_m3 * airspeed_mps * effective_span_m)
    return 0.0


@dataclass(frozen=True)
class WakeResult:
    """Effective wake on a receiver.

    wind_b_mps:        effective wind in the receiver's body axes, m/s, (3,).
    gradients_per_s:   the six effective gradients, 1/s, (6,), order
                       :data:`~jsbsim_wake.physics.averaging.GRADIENT_NAMES`.
    rates_rad_s:       effective air rates p, q, r, rad/s, (3,).
    vortex_age_s, circulation_m2_s, core_radius_m, filament_distance_m:
                       per generator, (n_generators,).
    """

    wind_b_mps: np.ndarray
    gradients_per_s: np.ndarray
    rates_rad_s: np.ndarray
    vortex_age_s: np.ndarray
    circulation_m2_s: np.ndarray
    core_radius_m: np.ndarray
    filament_distance_m: np.ndarray

    def gradient(self, name: str) -> float:
        return float(self.gradients_per_s[GRADIENT_NAMES.index(name)])


@dataclass(frozen=True)
class ReceiverTables:
    """Per-receiver constants of :func:`evaluate`, computed once.

    segments_b (6, 2, 3), w_alpha and w_beta (6, 3), lengths_m (3,), rate_terms,
    and the vortex model's code and parameters.
    """

    segments_b: np.ndarray
    w_alpha: np.ndarray
    w_beta: np.ndarray
    lengths_m: np.ndarray
    rate_terms: int
    model_code: int
    core_coefficient: float
    viscosity_m2_s: float

    @classmethod
    def build(cls, geometry: Geometry, model: CouplingModel) -> ReceiverTables:
        w_alpha, w_beta = weight_coefficients(geometry, model.weighting)
        return cls(sample_segments_b(geometry), w_alpha, w_beta, gradient_lengths_m(geometry),
                   model.rate_terms, model.vortex.code, model.vortex.k_or_nan,
                   model.vortex.nu_or_nan)

    @property
    def lines(self) -> Lines:
        return Lines(self.segments_b, self.w_alpha, self.w_beta, self.lengths_m)

    @property
    def model(self) -> Model:
        return Model(self.rate_terms, self.model_code, self.core_coefficient, self.viscosity_m2_s)

    def evaluate(self, rx_state: np.ndarray, gen_state: np.ndarray, gen_tips_b: np.ndarray,
                 out: np.ndarray, out_diag: np.ndarray) -> None:
        """Run :func:`evaluate` with these tables."""
        evaluate(rx_state, self.lines, self.model, gen_state, gen_tips_b, out, out_diag)


@njit(cache=True)
def evaluate(rx_state, lines, model, gen_state, gen_tips_b, out, out_diag):
    """Effective wake on one receiver from ``n`` generators (compiled).

    rx_state:   (6,) receiver c.m. N, E, D in the VL frame (m) and phi, theta, psi (rad).
    lines:      the receiver's :class:`Lines`; model: the :class:`Model`.
    gen_state:  (n, 10) generator rows, columns ``GEN_*`` (m, rad, m/s, m^2/s).
    gen_tips_b: (n, 2, 3) effective right and left tips in each generator's body axes, m.
    out:        (12,) receives wind_b, gradients, rates (see ``OUT_*``).
    out_diag:   (n, 4) receives tau (s), Gamma (m^2/s), r_c (m) and the
                distance from the receiver c.m. to the nearest filament (m).

    The generators' Euler angles and alpha, beta become their rotation
    matrices here; :func:`evaluate_frames` does the rest.
    """
    n = gen_state.shape[0]
    R_b_from_vl = np.empty((n, 3, 3))
    R_w_from_vl = np.empty((n, 3, 3))
    for g in range(n):
        row = gen_state[g]
        R_b_from_vl[g] = R_b_from_ned(row[GEN.PHI_RAD], row[GEN.THETA_RAD], row[GEN.PSI_RAD])
        R_w_from_vl[g] = matmul3(R_w_from_b(row[GEN.ALPHA_RAD], row[GEN.BETA_RAD]), R_b_from_vl[g])
    gens = Generators(gen_state[:, GEN.N_M:GEN.D_M + 1], R_b_from_vl, R_w_from_vl, gen_state[:, GEN.AIRSPEED_MPS],
                      gen_state[:, GEN.GAMMA_M2_S], gen_tips_b)
    evaluate_frames(rx_state[RX.N_M:RX.D_M + 1],
                    R_b_from_ned(rx_state[RX.PHI_RAD], rx_state[RX.THETA_RAD], rx_state[RX.PSI_RAD]),
                    lines, model, gens, out, out_diag)


@njit(cache=True)
def evaluate_frames(rx_position_m, R_bi_from_vl, lines, model, gens, out, out_diag):
    """:func:`evaluate` with every pose given as a rotation matrix (compiled; the bridge's entry).

    rx_position_m: (3,) receiver c.m. in the VL frame, m; R_bi_from_vl (3, 3) its NED -> body.
    lines, model: as in :func:`evaluate`; gens: the :class:`Generators`.
    out, out_diag: as in :func:`evaluate`.
    """
    segments_b, w_alpha, w_beta, lengths_m = lines
    rate_terms, model_code, core_coefficient, viscosity_m2_s = model
    gen_position_m, R_bk_from_vl, R_wk_from_vl, airspeed_mps, gamma_m2_s, gen_tips_b = gens
    p0_vl = np.empty((6, 3))
    dir_vl = np.empty((6, 3))
    receiver_lines(rx_position_m, R_bi_from_vl, segments_b, p0_vl, dir_vl)
    I0 = np.zeros((6, 3))
    I1 = np.zeros((6, 3))
    m = np.empty(4)
    tip = np.empty(3)
    M = np.empty((3, 3))
    for g in range(gen_position_m.shape[0]):
        R_bk = R_bk_from_vl[g]
        R_wk = R_wk_from_vl[g]
        V = airspeed_mps[g]
        gamma = gamma_m2_s[g]
        sep0 = gen_position_m[g, 0] - rx_position_m[0]
        sep1 = gen_position_m[g, 1] - rx_position_m[1]
        sep2 = gen_position_m[g, 2] - rx_position_m[2]
        tau = (sep0 * R_wk[0, 0] + sep1 * R_wk[0, 1] + sep2 * R_wk[0, 2]) / V
        family, rc, c = core_parameters(model_code, core_coefficient, viscosity_m2_s, tau, gamma)
        out_diag[g, DIAG.TAU_S] = tau
        out_diag[g, DIAG.GAMMA_M2_S] = gamma
        out_diag[g, DIAG.CORE_RADIUS_M] = rc
        # M maps the generator's wind frame to the receiver's body frame (Eq. 24)
        matmul3_T_into(R_bi_from_vl, R_wk, M)
        dist = np.inf
        for f in range(2):
            for j in range(3):
                tip[j] = gen_position_m[g, j] + (R_bk[0, j] * gen_tips_b[g, f, 0]
                                                 + R_bk[1, j] * gen_tips_b[g, f, 1]
                                                 + R_bk[2, j] * gen_tips_b[g, f, 2])
            cy = 0.0
            cz = 0.0
            for j in range(3):
                cy += R_wk[1, j] * (rx_position_m[j] - tip[j])
                cz += R_wk[2, j] * (rx_position_m[j] - tip[j])
            dist = min(dist, math.sqrt(cy * cy + cz * cz))
            if tau <= 0.0:
                continue
            # right tip (f = 0) turns counterclockwise seen from behind
            factor = (1.0 if f == 0 else -1.0) * gamma / (2.0 * math.pi)
            for k in range(6):
                d0y = 0.0
                d0z = 0.0
                ey = 0.0
                ez = 0.0
                for j in range(3):
                    rel = p0_vl[k, j] - tip[j]
                    d0y += R_wk[1, j] * rel
                    d0z += R_wk[2, j] * rel
                    ey += R_wk[1, j] * dir_vl[k, j]
                    ez += R_wk[2, j] * dir_vl[k, j]
                m[:] = 0.0
                line_moments(d0y, d0z, ey, ez, family, c, m)
                # wind-frame velocity (0, u_y, u_z) = factor * (0, int G d_z, -int G d_y)
                u0y = factor * m[1]
                u0z = -factor * m[0]
                u1y = factor * m[3]
                u1z = -factor * m[2]
                for j in range(3):
                    I0[k, j] += M[j, 1] * u0y + M[j, 2] * u0z
                    I1[k, j] += M[j, 1] * u1y + M[j, 2] * u1z
        out_diag[g, DIAG.FILAMENT_DIST_M] = dist
    combine(I0, I1, w_alpha, w_beta, lengths_m, rate_terms, out)


def effective_wake(receiver: ReceiverState, generators: Sequence[GeneratorState],
                   model: CouplingModel) -> WakeResult:
    """Effective wind, gradients and rates on ``receiver`` from ``generators``.

    Contributions of several generators superpose.  See the module docstring.
    """
    if len(generators) == 0:
        raise InputError("generators: at least one generator is required")
    tables = ReceiverTables.build(receiver.geometry, model)
    rx_state = np.concatenate([receiver.position_ned_m, receiver.euler_rad])
    gen_state = np.stack([g.state_row() for g in generators])
    gen_tips = np.stack([effective_tips_b(g.geometry) for g in generators])
    out = np.empty(OUT_SIZE)
    diag = np.empty((len(generators), DIAG_SIZE))
    tables.evaluate(rx_state, gen_state, gen_tips, out, diag)
    return WakeResult(out[OUT_WIND].copy(), out[OUT_GRADIENTS].copy(), out[OUT_RATES].copy(),
                      diag[:, DIAG_TAU].copy(), diag[:, DIAG_GAMMA].copy(),
                      diag[:, DIAG_RC].copy(), diag[:, DIAG_DIST].copy())
