"""Change against solo, per script phase: the one definition.

Every report of a run (the run summary, ``inspect``, ``export`` and the sweep
metrics) computes its per-phase numbers with :func:`window_stats` /
:func:`phase_table` from the same full-rate columns (:class:`Series`) and the
same solo reference, so one run gives one set of numbers wherever it is
looked at.

The solo reference is what the same aircraft does flying alone, in one of two
forms (:class:`SoloKind`):

* ``flown``: the run's *solo run*, the same scenario flown again with the
  same seed (the same shared turbulence field, or the same JSBSim turbulence
  seeds), the same autopilots and scripts, and the wake off
  (:mod:`jsbsim_wake.sim.solo`).  Its thrust and fuel flow at every step are
  :attr:`Series.solo_thrust_n` and :attr:`Series.solo_fuel_flow_kg_s`, sample
  for sample beside the run's.  In turbulence this is the only fair
  reference: a gust changes the mean thrust of an aircraft that feels no
  wake at all by percent.
* ``constant``: the thrust and fuel flow of a settled solo state, one step
  after the trim with the wake off (:class:`SoloReference`; the trim's own
  fuel flow is stale, README Conventions).  A run in calm air is
  deterministic, so this costs nothing and differs from a flown solo run
  only by the slow drift of the solo state itself (the fuel burnt).

Definitions (over the samples of a window, NaN samples left out):

* position RMS, m: ``sqrt(mean(|r_actual - r_commanded|^2))`` (trailers);
* thrust (fuel-flow) change, %: ``100 (mean(run) / mean(solo) - 1)`` over
  the samples where both are defined (a constant reference: its value);
* its uncertainty ``±``, %: one standard error of that change, the delta
  method on the ratio of means: ``100 se(mean(z)) / mean(solo)`` with the
  paired difference ``z = run - R solo`` per sample, ``R = mean(run) /
  mean(solo)``, and ``se`` the autocorrelation-corrected standard error of
  :func:`~jsbsim_wake.metrics.uncertainty.mean_error`.  Against a constant
  reference ``z`` is the run's own deviation from its mean, so the ``±`` is
  the standard error of the run's phase mean.  A run identical to its solo
  run has ``z = 0``: ``0 ± 0`` exactly;
* peak |W|, m/s: max of the norm of the effective wake wind (NED);
* peak |p_eff|, rad/s: max of |p_eff|, the air's effective roll rate.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from enum import Enum

import numpy as np

from jsbsim_wake.metrics.uncertainty import mean_error

#: Label of the samples outside any script phase (leaders: phase index -1).
WHOLE_RUN = "(whole run)"


class SoloKind(str, Enum):
    """Which solo reference a change was measured against (see the module docstring)."""

    FLOWN = "flown"         #: the run's solo run, sample for sample
    CONSTANT = "constant"   #: one settled solo state after the trim


@dataclass(frozen=True)
class SoloReference:
    """Thrust (N) and fuel flow (kg/s, NaN for a model without one) of one aircraft flying alone."""

    thrust_n: float
    fuel_flow_kg_s: float = math.nan

    def as_dict(self) -> dict[str, float]:
        """The metadata form: keys ``thrust_n`` and, when defined, ``fuel_flow_kg_s``."""
        out = {"thrust_n": float(self.thrust_n)}
        if math.isfinite(self.fuel_flow_kg_s):
            out["fuel_flow_kg_s"] = float(self.fuel_flow_kg_s)
        return out

    @classmethod
    def from_dict(cls, values: Mapping[str, float]) -> "SoloReference | None":
        if "thrust_n" not in values:
            return None
        return cls(float(values["thrust_n"]), float(values.get("fuel_flow_kg_s", math.nan)))


@dataclass(frozen=True, eq=False)
class Series:
    """Full-rate columns of one aircraft, each shape (n,), in time order.

    t_s: time, s; phase: script-phase index (-1 outside a script);
    thrust_n: total thrust, N; fuel_flow_kg_s: total fuel flow, kg/s;
    position_error_m: |actual - commanded relative position|, m (NaN for a leader);
    wake_wind_mps: |W_eff| (NED norm), m/s; p_eff_rad_s: effective roll rate, rad/s;
    solo_thrust_n, solo_fuel_flow_kg_s: the solo run's thrust (N) and fuel flow
    (kg/s) at the same samples (NaN where it did not fly them), or None when no
    solo run was flown (the constant :class:`SoloReference` is then the reference).
    """

    t_s: np.ndarray
    phase: np.ndarray
    thrust_n: np.ndarray
    fuel_flow_kg_s: np.ndarray
    position_error_m: np.ndarray
    wake_wind_mps: np.ndarray
    p_eff_rad_s: np.ndarray
    solo_thrust_n: np.ndarray | None = None
    solo_fuel_flow_kg_s: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.t_s.size)

    @property
    def solo_kind(self) -> SoloKind:
        return SoloKind.CONSTANT if self.solo_thrust_n is None else SoloKind.FLOWN

    def with_solo(self, thrust_n: np.ndarray, fuel_flow_kg_s: np.ndarray) -> "Series":
        """This series with a solo run's columns, aligned sample for sample from the first
        (cut to this length, padded with NaN where the solo run flew fewer samples)."""
        return replace(self, solo_thrust_n=_aligned(thrust_n, len(self)),
                       solo_fuel_flow_kg_s=_aligned(fuel_flow_kg_s, len(self)))


def _aligned(x: np.ndarray, n: int) -> np.ndarray:
    out = np.full(n, np.nan)
    x = np.asarray(x, dtype=float)[:n]
    out[:x.size] = x
    return out


@dataclass(frozen=True)
class Change:
    """A change against solo: ``change_pct`` ± ``pm_pct`` (one standard error), %; NaN where undefined.

    solo_mean: the solo reference's mean over the samples used (its unit);
    tau_s: integrated autocorrelation time of the paired difference, s (NaN:
    none, e.g. a difference that is 0 at every sample); samples: the samples used.
    """

    change_pct: float
    pm_pct: float
    solo_mean: float
    tau_s: float
    samples: int


NO_CHANGE = Change(math.nan, math.nan, math.nan, math.nan, 0)


def change_pct(mean: float, reference: float) -> float:
    """``100 (mean / reference - 1)``; NaN when either is undefined or the reference is 0."""
    if not (math.isfinite(mean) and math.isfinite(reference)) or reference == 0.0:
        return math.nan
    return 100.0 * (mean / reference - 1.0)


def change_against(run: np.ndarray, solo: np.ndarray | float, sample_dt_s: float) -> Change:
    """The change of ``run``'s mean against ``solo`` (the same samples, (n,), or one constant), with its ±.

    Samples where either is not finite are left out (see the module docstring).
    """
    run = np.asarray(run, dtype=float)
    constant = np.ndim(solo) == 0
    ref = np.broadcast_to(np.asarray(solo, dtype=float), run.shape)
    keep = np.isfinite(run) & np.isfinite(ref)
    n = int(np.count_nonzero(keep))
    if n == 0:
        return NO_CHANGE
    r, s = run[keep], ref[keep]
    run_mean = float(r.mean())
    solo_mean = float(solo) if constant else float(s.mean())     # a constant is its own mean, exactly
    pct = change_pct(run_mean, solo_mean)
    if not math.isfinite(pct):
        return Change(math.nan, math.nan, solo_mean, math.nan, n)
    ratio = run_mean / solo_mean
    err = mean_error(r - ratio * s)
    return Change(pct, 100.0 * err.se / abs(solo_mean), solo_mean, err.tau * sample_dt_s, n)


@dataclass(frozen=True)
class WindowStats:
    """The numbers of one window (a phase) of one aircraft; NaN where undefined.

    thrust_solo_mean_n, fuel_flow_solo_mean_kg_s: the solo reference over the
    window's samples; *_change_pm_pct: one standard error of the change, %;
    *_change_tau_s: the integrated autocorrelation time behind it, s;
    solo: the kind of reference (:class:`SoloKind` value; "" without one).
    """

    label: str
    phase: int
    start_s: float
    duration_s: float
    samples: int
    position_rms_m: float
    thrust_mean_n: float
    thrust_solo_mean_n: float
    thrust_change_pct: float
    thrust_change_pm_pct: float
    fuel_flow_mean_kg_s: float
    fuel_flow_solo_mean_kg_s: float
    fuel_flow_change_pct: float
    fuel_flow_change_pm_pct: float
    peak_wind_mps: float
    peak_p_eff_rad_s: float
    thrust_change_tau_s: float = math.nan
    fuel_flow_change_tau_s: float = math.nan
    solo: str = ""

    def as_dict(self) -> dict[str, float | int | str]:
        return dict(vars(self))


def _mean(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else math.nan


def _rms(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x * x))) if x.size else math.nan


def _peak(x: np.ndarray) -> float:
    x = np.abs(x[np.isfinite(x)])
    return float(x.max()) if x.size else math.nan


def window_changes(series: Series, mask: np.ndarray, solo: SoloReference | None,
                   sample_dt_s: float) -> tuple[Change, Change, str]:
    """(thrust, fuel flow) changes against solo over the samples of ``mask``, and the kind of reference.

    The solo run's columns of ``series`` when it has them, else the constant
    ``solo`` (None and no solo run: no change, kind "").
    """
    if series.solo_thrust_n is not None and series.solo_fuel_flow_kg_s is not None:
        return (change_against(series.thrust_n[mask], series.solo_thrust_n[mask], sample_dt_s),
                change_against(series.fuel_flow_kg_s[mask], series.solo_fuel_flow_kg_s[mask], sample_dt_s),
                SoloKind.FLOWN.value)
    if solo is None:
        return NO_CHANGE, NO_CHANGE, ""
    return (change_against(series.thrust_n[mask], solo.thrust_n, sample_dt_s),
            change_against(series.fuel_flow_kg_s[mask], solo.fuel_flow_kg_s, sample_dt_s),
            SoloKind.CONSTANT.value)


def window_stats(series: Series, mask: np.ndarray, solo: SoloReference | None, sample_dt_s: float,
                 label: str = "", phase: int = -1) -> WindowStats:
    """Statistics of the samples of ``series`` selected by ``mask`` (bool, (n,)).

    solo: the constant reference, used when ``series`` has no solo run's columns.
    sample_dt_s: the interval between samples, s (the duration is ``count * sample_dt_s``).
    """
    n = int(np.count_nonzero(mask))
    thrust, fuel, kind = window_changes(series, mask, solo, sample_dt_s)
    return WindowStats(
        label=label, phase=int(phase),
        start_s=float(series.t_s[mask][0]) if n else math.nan,
        duration_s=n * sample_dt_s, samples=n,
        position_rms_m=_rms(series.position_error_m[mask]),
        thrust_mean_n=_mean(series.thrust_n[mask]),
        thrust_solo_mean_n=thrust.solo_mean,
        thrust_change_pct=thrust.change_pct,
        thrust_change_pm_pct=thrust.pm_pct,
        fuel_flow_mean_kg_s=_mean(series.fuel_flow_kg_s[mask]),
        fuel_flow_solo_mean_kg_s=fuel.solo_mean,
        fuel_flow_change_pct=fuel.change_pct,
        fuel_flow_change_pm_pct=fuel.pm_pct,
        peak_wind_mps=_peak(series.wake_wind_mps[mask]),
        peak_p_eff_rad_s=_peak(series.p_eff_rad_s[mask]),
        thrust_change_tau_s=thrust.tau_s, fuel_flow_change_tau_s=fuel.tau_s,
        solo=kind if n else "")


def phase_table(series: Series, solo: SoloReference | None, phase_names: Sequence[str],
                sample_dt_s: float) -> tuple[WindowStats, ...]:
    """One :class:`WindowStats` per script phase present in ``series``, in phase order.

    Samples with phase -1 (an aircraft without a script, i.e. a leader) form one
    window labelled :data:`WHOLE_RUN`.
    """
    out = []
    for phase in np.unique(series.phase[np.isfinite(series.phase)]).astype(int):
        label = (phase_names[phase] if 0 <= phase < len(phase_names)
                 else WHOLE_RUN if phase < 0 else str(phase))
        out.append(window_stats(series, series.phase == phase, solo, sample_dt_s, label, phase))
    return tuple(out)


def format_change(change: float, pm: float) -> str:
    """``-3.73 ±0.05`` (%, two decimals); ``-`` when undefined, the change alone when its ± is."""
    if not math.isfinite(change):
        return "-"
    return f"{change:+.2f} ±{pm:.2f}" if math.isfinite(pm) else f"{change:+.2f}"


def format_table(tables: Mapping[str, Sequence[WindowStats]]) -> list[str]:
    """Text lines of per-aircraft phase tables (the run summary's and ``inspect``'s)."""
    head = (f"{'aircraft':<10} {'phase':<18} {'from s':>7} {'for s':>7} {'RMS pos m':>10} "
            f"{'thrust %':>15} {'fuel %':>15} {'peak|W| m/s':>12} {'peak|p_eff| rad/s':>18}")
    lines = [head]

    def num(x: float, fmt: str) -> str:
        width = int("".join(c for c in fmt.split(".")[0] if c.isdigit()))
        return format(x, fmt) if math.isfinite(x) else "-".rjust(width)

    for name, rows in tables.items():
        for r in rows:
            lines.append(f"{name:<10} {r.label:<18} {num(r.start_s, '7.1f')} {num(r.duration_s, '7.1f')} "
                         f"{num(r.position_rms_m, '10.3f')} "
                         f"{format_change(r.thrust_change_pct, r.thrust_change_pm_pct):>15} "
                         f"{format_change(r.fuel_flow_change_pct, r.fuel_flow_change_pm_pct):>15} "
                         f"{num(r.peak_wind_mps, '12.3f')} {num(r.peak_p_eff_rad_s, '18.3f')}")
    return lines
