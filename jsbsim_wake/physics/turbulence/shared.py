"""The shared field as the step loop holds it: configuration, build, step.

:class:`SharedTurbulenceConfig` is what the scenario's ``[atmosphere]`` table
selects with ``turbulence_field = "shared"``; :meth:`SharedTurbulence.build`
generates the field once per run and stacks the per-aircraft tables;
:meth:`SharedTurbulence.step` (or the compiled
:func:`~jsbsim_wake.physics.turbulence.sample.turbulence_step` with
:attr:`SharedTurbulence.kernel_args`) fills, per aircraft, the effective
turbulent wind NED and the effective air rates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.averaging import weight_coefficients
from jsbsim_wake.physics.coupling import CouplingModel
from jsbsim_wake.physics.geometry import Geometry, gradient_lengths_m, sample_segments_b
from jsbsim_wake.physics.turbulence.design import FieldDesign
from jsbsim_wake.physics.turbulence.field import TurbulenceField, generate
from jsbsim_wake.physics.turbulence.milspec import Spectrum, TurbulenceIntensity, milspec_intensity
from jsbsim_wake.physics.turbulence.sample import (TURBULENCE_OUT_SIZE, gauss_legendre_tables,
                                                   turbulence_step)

#: Default finest grid spacing: the smallest span over this.
CELLS_PER_SPAN = 6.0


class TurbulenceFieldMode(str, Enum):
    """Where the turbulence comes from (``[atmosphere] turbulence_field``)."""

    JSBSIM = "jsbsim"   #: each FDM runs JSBSim's own model (``turbulence``), seed + i
    SHARED = "shared"   #: one frozen field for the whole formation (this package)


@dataclass(frozen=True)
class SharedTurbulenceConfig:
    """Settings of the shared field.

    spectrum:       von Karman (default) or Dryden.
    severity:       MIL-F-8785C Fig. 7 curve, 1..7 (JSBSim's turbulence_severity).
    wind_20ft_mps:  wind at 20 ft, m/s, for the low-altitude intensities.
    seed:           numpy default_rng seed; None draws one (recorded in the field).
    resolution_m:   finest grid spacing, m; None: the smallest span / CELLS_PER_SPAN.
    """

    spectrum: Spectrum = Spectrum.VON_KARMAN
    severity: int = 1
    wind_20ft_mps: float = 0.0
    seed: int | None = None
    resolution_m: float | None = None

    def __post_init__(self) -> None:
        if self.severity not in range(1, 8):
            raise InputError("atmosphere.turbulence_severity: turbulence_field = \"shared\" needs a "
                             f"severity of 1..7, got {self.severity!r}")
        if not math.isfinite(self.wind_20ft_mps) or self.wind_20ft_mps < 0.0:
            raise InputError(f"atmosphere.turbulence_wind_20ft_mps: must be >= 0, got {self.wind_20ft_mps!r}")
        if self.resolution_m is not None and not (math.isfinite(self.resolution_m) and self.resolution_m > 0):
            raise InputError(f"atmosphere.turbulence_resolution_m: must be > 0, got {self.resolution_m!r}")

    def intensity(self, altitude_m: float) -> TurbulenceIntensity:
        return milspec_intensity(altitude_m, self.severity, self.wind_20ft_mps, self.spectrum)


@dataclass(frozen=True, eq=False)
class SharedTurbulence:
    """A generated field plus the stacked tables of the aircraft that fly through it.

    Arrays (n = number of aircraft, in the order given to :meth:`build`):
    segments_b (n, 6, 2, 3), w_alpha and w_beta (n, 6, 3), lengths_m (n, 3),
    rate_terms (n,) int64; gl_nodes, gl_weights the quadrature tables.
    """

    field: TurbulenceField
    segments_b: np.ndarray
    w_alpha: np.ndarray
    w_beta: np.ndarray
    lengths_m: np.ndarray
    rate_terms: np.ndarray
    gl_nodes: np.ndarray
    gl_weights: np.ndarray

    @classmethod
    def build(cls, config: SharedTurbulenceConfig, altitude_m: float,
              wind_ned_mps: Sequence[float], geometries: Sequence[Geometry],
              model: CouplingModel) -> SharedTurbulence:
        """Generate the field for a formation flying near ``altitude_m``.

        altitude_m: height of the MIL-spec lookup (the formation's reference
        altitude; the field is homogeneous, its intensities do not vary with
        height across the formation).  wind_ned_mps: the mean wind (m/s) that
        advects the field.  geometries and model: the aircraft in step-loop
        order and the coupling model, whose weighting and rate terms the
        turbulence shares with the wake.
        """
        if len(geometries) == 0:
            raise InputError("shared turbulence: at least one aircraft is required")
        intensity = config.intensity(altitude_m)
        finest = config.resolution_m
        if finest is None:
            finest = min(g.span_m for g in geometries) / CELLS_PER_SPAN
        design = FieldDesign.for_scales(max(intensity.length_m), finest)
        field = generate(intensity, config.spectrum, design, wind_ned_mps, config.seed)
        weights = [weight_coefficients(g, model.weighting) for g in geometries]
        nodes, wts = gauss_legendre_tables()
        return cls(field,
                   np.stack([sample_segments_b(g) for g in geometries]),
                   np.stack([w[0] for w in weights]), np.stack([w[1] for w in weights]),
                   np.stack([gradient_lengths_m(g) for g in geometries]),
                   np.full(len(geometries), model.rate_terms, dtype=np.int64), nodes, wts)

    @property
    def n_aircraft(self) -> int:
        return self.segments_b.shape[0]

    def kernel_args(self) -> tuple:
        """Arguments of :func:`turbulence_step` before ``t_s`` and after it, for a fused kernel:
        ``turbulence_step(*head, t_s, positions, R_b_from_ned, *tail, out)``."""
        f = self.field
        return ((f.values, f.spacing_m, f.R_box_from_ned, f.wind_ned_mps),
                (self.segments_b, self.w_alpha, self.w_beta, self.lengths_m, self.rate_terms,
                 self.gl_nodes, self.gl_weights))

    def new_output(self) -> np.ndarray:
        """An (n, 6) output array, columns :class:`~jsbsim_wake.physics.turbulence.sample.TurbulenceOut`."""
        return np.zeros((self.n_aircraft, TURBULENCE_OUT_SIZE))

    def step(self, t_s: float, positions_ned_m: np.ndarray, R_b_from_ned: np.ndarray,
             out: np.ndarray) -> None:
        """Fill ``out`` (n, 6): turbulence wind NED (m/s) and p, q, r (rad/s) per aircraft.

        t_s: run time (the field was frozen at t = 0); positions_ned_m (n, 3),
        NED from the VL origin, m; R_b_from_ned (n, 3, 3).
        """
        head, tail = self.kernel_args()
        turbulence_step(*head, t_s, positions_ned_m, R_b_from_ned, *tail, out)
