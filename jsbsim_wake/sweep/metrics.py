"""Per-run metrics of a dynamic sweep, computed from the run's full-rate history.

The runner keeps every step's metric columns in its
:class:`~jsbsim_wake.metrics.history.History` (plus the columns the sweep's
statistics name, :func:`history_columns`), so no recording is needed.  Each
metric is evaluated over a window of the run: steps with
``after_s <= t < before_s`` and, when ``phase`` is given, inside that script
phase of the metric's (trailer) aircraft.  An empty window (e.g. a run that
stopped before it) gives NaN.  Position, change-against-solo and peak metrics
are those of :func:`jsbsim_wake.metrics.solo.window_stats`, the definition the
run summary, ``inspect`` and ``export`` use: a window that is one whole phase
gives exactly their per-phase numbers.

Kinds (units in the name):

``station_keeping_rms_m``   RMS of |actual - commanded| relative position, m (trailers)
``max_position_error_m``    max of |actual - commanded|, m (trailers)
``fraction_outside``        fraction of samples with |error| > ``threshold_m`` (trailers)
``exceeds``                 1.0 when max |error| > ``threshold_m``, else 0.0; its mean over
                            the runs is the probability of exceedance (trailers)
``thrust_change_pct``       mean thrust over the window against the solo reference, %
``fuel_flow_change_pct``    the same for fuel flow (NaN for models without fuel flow)
``peak_p_eff_rad_s``        max |p_eff| (the air's effective roll rate), rad/s
``max_abs_roll_rad``        max |phi|, rad
``mean_abs_aileron``        mean |aileron command| (normalised, -1..1)
``mean``, ``mean_abs``, ``max_abs``, ``min``, ``max``, ``rms``, ``std``
                            that statistic of any telemetry ``column`` (the lower-case
                            name of a :class:`~jsbsim_wake.telemetry.AC` member,
                            e.g. ``"phi_rad"``, ``"p_eff_rad_s"``)

The solo reference of the change metrics is the aircraft's thrust (fuel flow)
in a settled solo state, the first step after the trim flown with the wake off
(:mod:`jsbsim_wake.sim.solo`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from jsbsim_wake.metrics.history import History
from jsbsim_wake.metrics.solo import SoloReference, window_stats
from jsbsim_wake.telemetry import AC


class MetricKind(str, Enum):
    STATION_KEEPING_RMS_M = "station_keeping_rms_m"
    MAX_POSITION_ERROR_M = "max_position_error_m"
    FRACTION_OUTSIDE = "fraction_outside"
    EXCEEDS = "exceeds"
    THRUST_CHANGE_PCT = "thrust_change_pct"
    FUEL_FLOW_CHANGE_PCT = "fuel_flow_change_pct"
    PEAK_P_EFF_RAD_S = "peak_p_eff_rad_s"
    MAX_ABS_ROLL_RAD = "max_abs_roll_rad"
    MEAN_ABS_AILERON = "mean_abs_aileron"
    MEAN = "mean"
    MEAN_ABS = "mean_abs"
    MAX_ABS = "max_abs"
    MIN = "min"
    MAX = "max"
    RMS = "rms"
    STD = "std"

    @property
    def needs_trailer(self) -> bool:
        return self in _POSITION_KINDS

    @property
    def needs_threshold(self) -> bool:
        return self in (MetricKind.FRACTION_OUTSIDE, MetricKind.EXCEEDS)

    @property
    def needs_column(self) -> bool:
        return self in _STAT_KINDS


_POSITION_KINDS = (MetricKind.STATION_KEEPING_RMS_M, MetricKind.MAX_POSITION_ERROR_M,
                   MetricKind.FRACTION_OUTSIDE, MetricKind.EXCEEDS)
_STAT_KINDS = (MetricKind.MEAN, MetricKind.MEAN_ABS, MetricKind.MAX_ABS, MetricKind.MIN,
               MetricKind.MAX, MetricKind.RMS, MetricKind.STD)
_FIXED_COLUMN = {MetricKind.PEAK_P_EFF_RAD_S: (AC.P_EFF_RAD_S, MetricKind.MAX_ABS),
                 MetricKind.MAX_ABS_ROLL_RAD: (AC.PHI_RAD, MetricKind.MAX_ABS),
                 MetricKind.MEAN_ABS_AILERON: (AC.AILERON_CMD, MetricKind.MEAN_ABS)}


def telemetry_column(name: str) -> AC | None:
    """The :class:`AC` column of a lower-case name, or None."""
    return AC.__members__.get(name.upper())


@dataclass(frozen=True)
class MetricSpec:
    """One output column of a dynamic sweep (see the module docstring)."""

    name: str                       #: column name in the results table
    kind: MetricKind
    aircraft: str
    phase: str | None = None        #: script phase name of ``aircraft`` (trailers)
    after_s: float = 0.0
    before_s: float = math.inf
    threshold_m: float | None = None
    column: AC | None = None        #: for the statistic kinds


def history_columns(specs: "tuple[MetricSpec, ...] | list[MetricSpec]") -> tuple[AC, ...]:
    """The telemetry columns the statistics of ``specs`` need beyond the history's own."""
    cols = [_FIXED_COLUMN[m.kind][0] if m.kind in _FIXED_COLUMN else m.column for m in specs]
    return tuple(dict.fromkeys(c for c in cols if c is not None))


@dataclass(frozen=True)
class Samples:
    """What one run leaves for its metrics.

    history: the runner's full-rate :class:`~jsbsim_wake.metrics.history.History`;
    names: aircraft names in row order; phase_names: per trailer, the names that
    index its ``PHASE`` column; solo: per aircraft, its solo reference;
    dt_s: the step, s.
    """

    history: History
    names: tuple[str, ...]
    phase_names: dict[str, tuple[str, ...]]
    solo: dict[str, SoloReference]
    dt_s: float


def _window(spec: MetricSpec, s: Samples, i: int) -> np.ndarray:
    t = s.history.column(i, AC.T_S)
    mask = (t >= spec.after_s) & (t < spec.before_s)
    if spec.phase is not None:
        names = s.phase_names.get(spec.aircraft, ())
        index = names.index(spec.phase) if spec.phase in names else -2
        mask &= s.history.column(i, AC.PHASE) == index
    return mask


def _stat(kind: MetricKind, x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan
    if kind is MetricKind.MEAN:
        return float(x.mean())
    if kind is MetricKind.MEAN_ABS:
        return float(np.abs(x).mean())
    if kind is MetricKind.MAX_ABS:
        return float(np.abs(x).max())
    if kind is MetricKind.MIN:
        return float(x.min())
    if kind is MetricKind.MAX:
        return float(x.max())
    if kind is MetricKind.RMS:
        return float(np.sqrt(np.mean(x ** 2)))
    return float(x.std())


def evaluate(spec: MetricSpec, s: Samples) -> float:
    """The value of one metric over its window (NaN when the window is empty)."""
    if s.history.n == 0 or spec.aircraft not in s.names:
        return math.nan
    i = s.names.index(spec.aircraft)
    mask = _window(spec, s, i)
    if not mask.any():
        return math.nan
    kind = spec.kind
    series = s.history.series(i)
    if kind is MetricKind.STATION_KEEPING_RMS_M:
        return window_stats(series, mask, None, s.dt_s).position_rms_m
    if kind.needs_trailer:
        err = series.position_error_m[mask]
        err = err[np.isfinite(err)]
        if err.size == 0:
            return math.nan
        if kind is MetricKind.MAX_POSITION_ERROR_M:
            return float(err.max())
        if kind is MetricKind.FRACTION_OUTSIDE:
            return float(np.mean(err > spec.threshold_m))
        return float(err.max() > spec.threshold_m)
    if kind in (MetricKind.THRUST_CHANGE_PCT, MetricKind.FUEL_FLOW_CHANGE_PCT):
        stats = window_stats(series, mask, s.solo.get(spec.aircraft), s.dt_s)
        return stats.thrust_change_pct if kind is MetricKind.THRUST_CHANGE_PCT else stats.fuel_flow_change_pct
    if kind is MetricKind.PEAK_P_EFF_RAD_S:
        return window_stats(series, mask, None, s.dt_s).peak_p_eff_rad_s
    if kind in _FIXED_COLUMN:
        col, stat = _FIXED_COLUMN[kind]
        return _stat(stat, s.history.column(i, col)[mask])
    return _stat(kind, s.history.column(i, spec.column)[mask])
