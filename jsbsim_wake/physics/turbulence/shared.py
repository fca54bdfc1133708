"""The shared field as the step loop holds it: configuration, build, step.

:class:`SharedTurbulenceConfig` is what the scenario's ``[atmosphere]`` table
selects with ``turbulence_field = "shared"``; :meth:`SharedTurbulence.build`
generates the field once per run and designs each aircraft's rotary-gust
filters; :meth:`SharedTurbulence.step` (or the compiled
:func:`~jsbsim_wake.physics.turbulence.sample.turbulence_step` with
:attr:`SharedTurbulence.arrays` and :attr:`SharedTurbulence.rotary`) fills, per aircraft, the gust at the
c.m. (NED) and the rotary gusts (the air's rates).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.turbulence.design import FieldDesign
from jsbsim_wake.physics.turbulence.field import TurbulenceField, generate
from jsbsim_wake.physics.turbulence.milspec import Spectrum, TurbulenceIntensity, milspec_intensity
from jsbsim_wake.physics.turbulence.rotary import P_FILTER_SECTIONS, PFilter, design_p_filter
from jsbsim_wake.physics.turbulence.sample import (N_STATE, PSTATE, TURBULENCE_OUT_SIZE, Field, Rotary,
                                                   new_step_work,
                                                   new_tile_cache, tip_level_count,
                                                   turbulence_step)

#: Default finest grid spacing: the smallest span over this.  At b / 50 the 1-D
#: point spectrum along a path is complete to within 3.5 % (von Karman, u) at
#: f = V / b; at b / 6 it held 0.4 % there (the 3-D band must reach about six
#: times the path's wavenumber, :func:`~jsbsim_wake.physics.turbulence.spectra.band_limited_psd`).
CELLS_PER_SPAN = 50.0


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
    """A generated field, the p filters of the aircraft that fly through it, and their filters' state.

    Arrays (n = number of aircraft, in the order given to :meth:`build`):
    span_m (n,); tip_levels (n,) int64, the coarsest levels its wing tips sample
    (:func:`~jsbsim_wake.physics.turbulence.sample.tip_level_count`); p_gain (n,), p_sections (n, P_FILTER_SECTIONS, 3) (columns
    :class:`~jsbsim_wake.physics.turbulence.sample.PSECTION`); the state
    p_state (n, P_FILTER_SECTIONS, 2) and state (n, N_STATE), which every
    :meth:`step` updates (a new instance starts in steady state); tile_cache
    (:func:`~jsbsim_wake.physics.turbulence.sample.new_tile_cache`), which keeps
    the draws of the tiles in use; work
    (:func:`~jsbsim_wake.physics.turbulence.sample.new_step_work`), the step's scratch.
    p_filters: the :class:`~jsbsim_wake.physics.turbulence.rotary.PFilter` of each aircraft.
    dt_s: the step the filters are discretised for.
    """

    field: TurbulenceField
    span_m: np.ndarray
    tip_levels: np.ndarray
    p_gain: np.ndarray
    p_sections: np.ndarray
    p_state: np.ndarray
    state: np.ndarray
    p_filters: tuple[PFilter, ...]
    dt_s: float
    tile_cache: np.ndarray
    work: np.ndarray

    @classmethod
    def build(cls, config: SharedTurbulenceConfig, altitude_m: float, wind_ned_mps: Sequence[float],
              span_m: Sequence[float], airspeed_mps: Sequence[float], dt_s: float) -> SharedTurbulence:
        """Generate the field for a formation flying near ``altitude_m``, and design each aircraft's p filter.

        altitude_m: height of the MIL-spec lookup (the formation's reference
        altitude; the field is homogeneous, its intensities do not vary with
        height across the formation).  wind_ned_mps: the mean wind (m/s) that
        advects the field.  span_m, airspeed_mps: each aircraft's span b and
        trimmed true airspeed (the handbook's rotary gusts), in step-loop order;
        dt_s: the step.
        """
        spans = np.asarray(span_m, dtype=float)
        speeds = np.asarray(airspeed_mps, dtype=float)
        if spans.ndim != 1 or spans.size == 0 or spans.shape != speeds.shape:
            raise InputError("shared turbulence: one span and one airspeed per aircraft are required")
        if not (np.all(np.isfinite(spans)) and np.all(spans > 0) and np.all(np.isfinite(speeds))
                and np.all(speeds > 0)):
            raise InputError(f"shared turbulence: spans and airspeeds must be > 0, got {spans}, {speeds}")
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise InputError(f"dt_s: must be > 0, got {dt_s!r}")
        intensity = config.intensity(altitude_m)
        finest = config.resolution_m
        if finest is None:
            finest = float(spans.min()) / CELLS_PER_SPAN
        design = FieldDesign.for_scales(max(intensity.length_m), finest)
        field = generate(intensity, config.spectrum, design, wind_ned_mps, config.seed)
        # each p filter is designed for the levels its wing tips sample
        tips = np.array([tip_level_count(design.spacing_m, float(b)) for b in spans], dtype=np.int64)
        filters = tuple(design_p_filter(config.spectrum, float(intensity.sigma_mps[2]),
                                        float(intensity.length_m[2]), float(b), float(v), float(dt_s),
                                        (design.period_m, design.spacing_m, int(k)))
                        for b, v, k in zip(spans, speeds, tips))
        n = spans.size
        return cls(field, spans.copy(), tips, np.array([f.gain for f in filters]),
                   np.stack([f.sections for f in filters]), np.zeros((n, P_FILTER_SECTIONS, len(PSTATE))),
                   np.zeros((n, N_STATE)), filters, float(dt_s), new_tile_cache(design.n_levels),
                   new_step_work(design.n_levels))

    @property
    def n_aircraft(self) -> int:
        return self.span_m.shape[0]

    @property
    def arrays(self) -> Field:
        """The field as :func:`turbulence_step` takes it."""
        f = self.field
        return Field(f.values, f.levels, f.tile_keys, self.tile_cache, f.wind_ned_mps)

    @property
    def rotary(self) -> Rotary:
        """The aircraft, their filters and state as :func:`turbulence_step` takes them."""
        return Rotary(self.span_m, self.tip_levels, self.p_gain, self.p_sections, self.p_state, self.state,
                      self.work)

    def new_output(self) -> np.ndarray:
        """An (n, 6) output array, columns :class:`~jsbsim_wake.physics.turbulence.sample.TurbulenceOut`."""
        return np.zeros((self.n_aircraft, TURBULENCE_OUT_SIZE))

    def step(self, t_s: float, positions_ned_m: np.ndarray, R_b_from_ned: np.ndarray,
             airspeed_mps: np.ndarray, out: np.ndarray) -> None:
        """Fill ``out`` (n, 6): gust at the c.m. NED (m/s) and p, q, r (rad/s) per aircraft.

        t_s: run time (the field was frozen at t = 0), one call per step of
        ``dt_s``; positions_ned_m (n, 3), NED from the VL origin, m;
        R_b_from_ned (n, 3, 3); airspeed_mps (n,) true airspeed.
        """
        turbulence_step(self.arrays, self.rotary, t_s, self.dt_s, positions_ned_m, R_b_from_ned,
                        np.asarray(airspeed_mps, dtype=float), out)
