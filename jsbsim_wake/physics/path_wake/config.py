"""Path wake: the options (:class:`PathWakeConfig`) and the circulation decay law.

Decay: ``Gamma = Gamma0 f(t*)``, ``t* = age / t0``, ``t0 = 2 pi b'^2 / Gamma0``, with the
two-phase P2P form of Holzaepfel 2003 (see :mod:`jsbsim_wake.physics.path_wake`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake.errors import InputError


class DecayLaw(str, Enum):
    """Circulation decay against vortex age."""

    NONE = "none"   #: Gamma = Gamma0 for ever
    P2P = "p2p"     #: the two-phase form of Holzaepfel 2003 (module docstring)


DECAY_CODE: dict[DecayLaw, int] = {DecayLaw.NONE: 0, DecayLaw.P2P: 1}


class NearField(str, Enum):
    """How the filaments end at the generator."""

    LIFTING_LINE = "lifting_line"   #: closed through the bound vortex (physical; the default)
    PAPER = "paper"                 #: continued straight ahead to infinity along the current
                                    #: flight direction, as the paper's 2-D filaments are


NEAR_FIELD_CODE: dict[NearField, int] = {NearField.LIFTING_LINE: 0, NearField.PAPER: 1}


@dataclass(frozen=True)
class DecayParameters:
    """Dimensionless parameters of the two-phase law (module docstring).

    a: A (1: f(0) = 1); radius_star: R*, a radius over b'; nu1_star, nu2_star:
    effective viscosities of the two phases over Gamma0; t2_star: onset of the
    rapid decay in units of t0 = b'/w0.
    """

    a: float = 1.0
    radius_star: float = 0.25
    nu1_star: float = 0.001
    nu2_star: float = 0.02
    t2_star: float = 3.0

    def __post_init__(self) -> None:
        for name in ("a", "radius_star", "nu1_star", "nu2_star", "t2_star"):
            x = getattr(self, name)
            if not (isinstance(x, (int, float)) and math.isfinite(x) and x > 0.0):
                raise InputError(f"wake_path.decay.{name}: must be a finite number > 0, got {x!r}")

    def as_array(self) -> np.ndarray:
        """(A, R*^2, nu1*, nu2*, T2*) for the kernels, shape (5,)."""
        return np.array([self.a, self.radius_star ** 2, self.nu1_star, self.nu2_star, self.t2_star])


@dataclass(frozen=True)
class PathWakeConfig:
    """Options of the path-following wake.

    sample_interval_s: time between stored nodes (one per step when <= dt).
    history_s:         age beyond which nodes are dropped.
    descent:           mutual-induction descent on (off: a frozen, drifting wake).
    decay:             decay law and its parameters.
    merge_ratio:       far chords are at most this times their distance to the receiver.
    cull_distance_m:   chords farther than this from the receiver are dropped.
    near_field:        how the filaments end at the generator (:class:`NearField`).
    """

    sample_interval_s: float = 0.1
    history_s: float = 3.0
    descent: bool = True
    decay: DecayLaw = DecayLaw.P2P
    decay_parameters: DecayParameters = field(default_factory=DecayParameters)
    merge_ratio: float = 1.0
    cull_distance_m: float = 2000.0
    near_field: NearField = NearField.LIFTING_LINE

    def __post_init__(self) -> None:
        for name in ("sample_interval_s", "history_s", "merge_ratio", "cull_distance_m"):
            x = getattr(self, name)
            if not (isinstance(x, (int, float)) and math.isfinite(x) and x > 0.0):
                raise InputError(f"wake_path.{name}: must be a finite number > 0, got {x!r}")
        if self.history_s < 2.0 * self.sample_interval_s:
            raise InputError(f"wake_path.history_s: must be at least two sample intervals "
                             f"({2.0 * self.sample_interval_s} s), got {self.history_s}")
        if self.merge_ratio > 2.0:
            raise InputError(f"wake_path.merge_ratio: must be <= 2, got {self.merge_ratio}")

    def capacity(self, dt_s: float) -> int:
        """Ring-buffer length for a step of dt_s (nodes)."""
        return int(math.ceil(self.history_s / max(self.sample_interval_s, dt_s))) + 2

    def transport(self, sample_interval_s: float | None = None) -> Transport:
        """The kernels' :class:`Transport` of these options (``sample_interval_s``: the one in force)."""
        return Transport(bool(self.descent), DECAY_CODE[self.decay], self.decay_parameters.as_array(),
                         float(self.history_s),
                         float(self.sample_interval_s if sample_interval_s is None else sample_interval_s))

    def options(self) -> WakeOptions:
        """The kernels' :class:`WakeOptions` of these options."""
        return WakeOptions(NEAR_FIELD_CODE[self.near_field], float(self.merge_ratio),
                           float(self.cull_distance_m))


class Transport(NamedTuple):
    """How the nodes move and decay, as the kernels take it (:class:`PathWakeConfig`).

    descent: mutual-induction descent on; decay_code: :data:`DECAY_CODE`;
    decay_params: (5,) :meth:`DecayParameters.as_array`; history_s: age beyond which
    nodes are dropped, s; sample_interval_s: time between stored nodes, s.
    """

    descent: bool
    decay_code: int
    decay_params: np.ndarray
    history_s: float
    sample_interval_s: float


class WakeOptions(NamedTuple):
    """How one wake is integrated on a receiver: near_field (:data:`NEAR_FIELD_CODE`),
    merge_ratio and cull_distance_m (:class:`PathWakeConfig`)."""

    near_field: int
    merge_ratio: float
    cull_distance_m: float


# ----------------------------------------------------------------------------- decay

@njit(cache=True)
def decay_factor(law_code: int, params: np.ndarray, t_star: float) -> float:
    """Gamma/Gamma0 at normalised age t* = age / t0 (module docstring)."""
    if law_code == 0 or t_star <= 0.0:
        return 1.0
    a, r2, nu1, nu2, t2 = params[0], params[1], params[2], params[3], params[4]
    # exp(-x) below 1e-20 (x > 46) is skipped: it changes nothing in double precision
    # against a ~ 1, and the hot path evaluates this per node per step
    x1 = r2 / (4.0 * nu1 * t_star)
    f = a - math.exp(-x1) if x1 < 46.0 else a
    if t_star > t2:
        x2 = r2 / (4.0 * nu2 * (t_star - t2))
        if x2 < 46.0:
            f -= math.exp(-x2)
    if f < 0.0:
        return 0.0
    if f > 1.0:
        return 1.0
    return f


@njit(cache=True)
def reference_time_s(gamma0_m2_s: float, effective_span_m: float) -> float:
    """t0 = b'/w0 = 2 pi b'^2 / Gamma0, s (inf for Gamma0 <= 0)."""
    if gamma0_m2_s <= 0.0:
        return np.inf
    return 2.0 * math.pi * effective_span_m * effective_span_m / gamma0_m2_s


def initial_descent_speed_mps(gamma0_m2_s: float, effective_span_m: float) -> float:
    """w0 = Gamma0 / (2 pi b'), m/s."""
    return gamma0_m2_s / (2.0 * math.pi * effective_span_m)
