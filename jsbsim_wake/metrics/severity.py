"""Severity figures of one wake encounter, from the follower's states: the one definition.

The figures (:class:`SeverityFigures`, per follower) and the pair figures
(:class:`PairFigures`, per follower-generator pair) are computed two ways
from the same definitions:

* :func:`severity_figures` and :func:`pair_figures`: vectorised numpy over a
  whole time series (the recomputation from a recorded run,
  :mod:`jsbsim_wake.record.severity`, and any batch of encounters);
* :class:`SeverityAccumulator`: one compiled update per step from the
  engine's telemetry arrays, finalised to the same figures (the live run).

Definitions, over the samples k = 0 .. n-1 of a series at times t_k
(NaN samples never count; a peak's time is that of its first sample):

* **peak bank**, rad: max |wrap(phi_k - phi_ref,k)|, wrap to [-pi, pi).
* **peak roll rate**, rad/s: max |p_k - p_ref,k| (body roll rate; p_ref 0 unless a reference is given).
* **altitude loss**, m: max(0, max(h_ref,k - h_k)) against the undisturbed
  path h_ref (:class:`ReferenceMode`); its time is NaN when it is 0.
* **peak incremental load factor**: max |n_z,k - n_z,ref,k|.  n_z is the
  body-z load factor from the kinematics (:func:`load_factor_z`), the ground
  velocity differenced backwards, so it is NaN at k = 0.  The default
  reference is unaccelerated flight at the same attitude, n_z,ref =
  cos(theta) cos(phi): then Delta n_z = -(R_b_from_ned a)_z / g0 is the load
  the encounter adds (0 in steady straight flight, whatever the pitch).
  Local NED is taken as inertial and g0 as gravity: against JSBSim's own
  ``accelerations/Nz`` this gives a constant offset (0.005 g for the F-16 at
  25 kft: its gravity model and the Earth's rotation), which the increment
  cancels, and agrees about it to 2e-3 g (``tests/test_severity_run.py``).
* **peak RCR**: max of the roll control ratio of
  :mod:`jsbsim_wake.metrics.roll_control` (Eqs. 1-3), with the signed vortex
  moment L_vortex at that sample.
* **time in the encounter**, s: (samples with RCR >= ``encounter_rcr``) x the
  sample interval, and the first and last such time.
* pair: **min distance** to the generator's nearest filament (the recorded
  ``filament_dist_m``), and the **time within** ``encounter_distance_spans``
  follower spans of it.

Thresholds (:class:`SeverityThresholds`) turn the figures into exceedance
flags (:func:`exceedances`).  Everything is SI; angles rad, load factors in g.
"""

from __future__ import annotations

import functools
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from enum import Enum, IntEnum
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake import validation as val
from jsbsim_wake.compiled import entry_for
from jsbsim_wake.errors import InputError
from jsbsim_wake.metrics.roll_control import RollAuthority, roll_control_ratio, vortex_rolling_moment_nm
from jsbsim_wake.telemetry import AC, PAIR
from jsbsim_wake.units import RAD_PER_DEG

#: Standard gravity, m/s^2: the unit of the load factors.
G0_MPS2 = 9.80665
#: Times within this of the end of the settling allowance count as after it, s (JSBSim's clock is a running sum).
TIME_TOL_S = 1e-6
_TWO_PI = 2.0 * math.pi


# ====================================================================== thresholds
@dataclass(frozen=True)
class SeverityThresholds:
    """Exceedance thresholds and the encounter criteria (SI; TOML in degrees, see :meth:`from_dict`).

    Defaults and where they come from (README, "Severity figures"):

    bank_rad: 45 deg, the bank angle beyond which a transport aeroplane is in an
        *upset* (ICAO Doc 10011, Manual on Aeroplane Upset Prevention and
        Recovery Training, 2014; the same 45 deg in the industry's Airplane
        Upset Recovery Training Aid, Rev. 2, 2008).
    rcr: 0.2, the roll control ratio commonly quoted as the limit of an
        acceptable encounter; DLR's simplified hazard areas (Hahn, ICAS
        2002-7.3.2; Schwarz and Hahn, Aerosp. Sci. Technol. 10, 2006) are bounded
        by such a nominal required roll control power.  The texts this project
        could consult confirm the method, not the number 0.2 itself.
    delta_n_z_g: 0.5 g, the onset of *moderate* turbulence in ICAO's intensity
        criteria (accelerometer changes 0.5 to 1.0 g moderate, above 1.0 g severe).
    roll_rate_rad_s, altitude_loss_m: no default (None: not flagged); the
        literature this project could consult gives no general value.
    encounter_rcr: 0.05, the project's criterion of being in the encounter (a
        quarter of the RCR limit), not a literature value.
    encounter_distance_spans: 1.0, a pair is close while the follower's c.m. is
        within this many follower spans of the generator's nearest filament
        (the project's criterion).
    settle_s: 1.0 s, samples less than this after the first one are not counted: the
        start after the trim, where the autopilot takes over (measured on the
        refuelling receiver: a 0.03 g load-factor transient in the first 0.1 s);
        0 counts every sample.
    """

    bank_rad: float = 45.0 * RAD_PER_DEG
    rcr: float = 0.2
    delta_n_z_g: float = 0.5
    roll_rate_rad_s: float | None = None
    altitude_loss_m: float | None = None
    encounter_rcr: float = 0.05
    encounter_distance_spans: float = 1.0
    settle_s: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            x = getattr(self, f.name)
            if x is None and f.name in ("roll_rate_rad_s", "altitude_loss_m"):
                continue
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise InputError(f"severity.{f.name}: must be a finite number, got {x!r}")
            if not (x >= 0.0 if f.name == "settle_s" else x > 0.0):
                raise InputError(f"severity.{f.name}: must be {'>= 0' if f.name == 'settle_s' else '> 0'}, got {x!r}")
        if self.bank_rad > math.pi:
            raise InputError(f"severity.bank_rad: must be <= pi, got {self.bank_rad!r}")

    #: TOML keys (degrees where the dataclass holds radians) -> (field, factor to SI)
    _KEYS = {"bank_deg": ("bank_rad", RAD_PER_DEG), "rcr": ("rcr", 1.0), "delta_n_z_g": ("delta_n_z_g", 1.0),
             "roll_rate_deg_s": ("roll_rate_rad_s", RAD_PER_DEG), "altitude_loss_m": ("altitude_loss_m", 1.0),
             "encounter_rcr": ("encounter_rcr", 1.0), "encounter_distance_spans": ("encounter_distance_spans", 1.0),
             "settle_s": ("settle_s", 1.0)}

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], path: str = "severity") -> SeverityThresholds:
        """From a TOML/JSON table: keys ``bank_deg``, ``rcr``, ``delta_n_z_g``, ``roll_rate_deg_s``,
        ``altitude_loss_m``, ``encounter_rcr``, ``encounter_distance_spans`` (all optional, > 0) and
        ``settle_s`` (>= 0); unknown keys are an InputError naming them."""
        doc = val.mapping(doc, path)
        val.check_keys(doc, path, tuple(cls._KEYS))
        values = {}
        for key, (name, factor) in cls._KEYS.items():
            if key in doc:
                bound = {"minimum": 0.0} if key == "settle_s" else {"exclusive_minimum": 0.0}
                values[name] = val.number(doc[key], val.join(path, key), **bound) * factor
        return cls(**values)

    @classmethod
    def load(cls, path: str | Path) -> SeverityThresholds:
        """From a TOML file: its ``[severity]`` table, or the whole document when it has none."""
        p = Path(path)
        try:
            doc = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise InputError(f"{p}: no such file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"{p}: cannot read ({exc.__class__.__name__})") from None
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{p}: invalid TOML: {exc}") from None
        if "severity" in doc:
            val.check_keys(doc, str(p), ("severity",))
            return cls.from_dict(doc["severity"], f"{p}: severity")
        return cls.from_dict(doc, str(p))

    def as_dict(self) -> dict[str, float]:
        """The TOML form (degrees), thresholds that are not set left out."""
        out = {}
        for key, (name, factor) in self._KEYS.items():
            x = getattr(self, name)
            if x is not None:
                out[key] = x / factor
        return out


# ====================================================================== figures
class ReferenceMode(str, Enum):
    """The undisturbed path the altitude loss is measured against."""

    COMMAND = "command"   #: the autopilot's commanded position: h_ref = h + (rel_z - cmd_z) (trailers)
    PATH = "path"         #: a height series the caller gives (a glide path, a solo run)
    NONE = "none"         #: none: the altitude loss is not defined (NaN)


REFERENCE_CODE: dict[ReferenceMode, int] = {ReferenceMode.COMMAND: 0, ReferenceMode.PATH: 1, ReferenceMode.NONE: 2}


@dataclass(frozen=True)
class SeverityFigures:
    """The severity figures of one follower (module docstring), SI; NaN where undefined.

    In the batch form (:func:`severity_figures` over leading axes) every field is an
    array of the broadcast leading shape; otherwise a float (``samples`` an int).
    """

    samples: Any
    start_s: Any
    end_s: Any
    peak_bank_rad: Any
    t_peak_bank_s: Any
    peak_roll_rate_rad_s: Any
    t_peak_roll_rate_s: Any
    altitude_loss_m: Any
    t_altitude_loss_s: Any
    peak_delta_n_z: Any
    t_peak_delta_n_z_s: Any
    peak_rcr: Any
    t_peak_rcr_s: Any
    vortex_moment_at_peak_rcr_nm: Any
    time_in_encounter_s: Any
    encounter_start_s: Any
    encounter_end_s: Any

    def as_dict(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class PairFigures:
    """Distance figures of one follower-generator pair (module docstring), SI; NaN where undefined."""

    min_distance_m: Any
    t_min_distance_s: Any
    time_within_s: Any

    def as_dict(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}


def _plain(x: Any) -> Any:
    a = np.asarray(x)
    if a.ndim:
        return a
    return int(a) if a.dtype.kind in "iu" else float(a)


def wrap_pi(x: Any) -> np.ndarray:
    """x wrapped to [-pi, pi): x - 2 pi floor((x + pi) / (2 pi)) (the accumulator's formula)."""
    x = np.asarray(x, dtype=float)
    return x - _TWO_PI * np.floor((x + math.pi) / _TWO_PI)


def load_factor_z(t_s: Any, v_ned_mps: Any, phi_rad: Any, theta_rad: Any, psi_rad: Any) -> np.ndarray:
    """Body-z load factor n_z = -(R_b_from_ned (a - g0 e_down))_z / g0 at every sample, (..., n).

    t_s (..., n) s; v_ned_mps (..., n, 3) ground velocity NED, m/s; phi/theta/psi (..., n)
    3-2-1 Euler angles, rad; all broadcast over the leading axes.  a at sample k is the
    backward difference (v_k - v_{k-1}) / (t_k - t_{k-1}) and the attitude that of
    sample k; sample 0 is NaN.  1 in unaccelerated level flight with wings and nose level.
    """
    return _load_factor_parts(t_s, v_ned_mps, phi_rad, theta_rad, psi_rad)[0]


def _load_factor_parts(t_s, v_ned_mps, phi_rad, theta_rad, psi_rad):
    """(n_z, Delta n_z against unaccelerated flight at the same attitude), each (..., n)."""
    t = np.asarray(t_s, dtype=float)
    vel = np.asarray(v_ned_mps, dtype=float)
    phi, theta, psi = (np.asarray(x, dtype=float) for x in (phi_rad, theta_rad, psi_rad))
    a = np.diff(vel, axis=-2) / np.diff(t, axis=-1)[..., None]
    sf, cf = np.sin(phi[..., 1:]), np.cos(phi[..., 1:])
    st, ct = np.sin(theta[..., 1:]), np.cos(theta[..., 1:])
    sp, cp = np.sin(psi[..., 1:]), np.cos(psi[..., 1:])
    # third row of R_b_from_ned (3-2-1): the body z axis in NED
    z_n, z_e, z_d = cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct
    a_bz = z_n * a[..., 0] + z_e * a[..., 1] + z_d * a[..., 2]
    delta = -a_bz / G0_MPS2
    n_z = delta + z_d
    pad = np.full((*delta.shape[:-1], 1), np.nan)
    return np.concatenate((pad, n_z), axis=-1), np.concatenate((pad, delta), axis=-1)


def _first_peak(x: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(max over the last axis ignoring NaN, t at its first sample); NaN, NaN where none is finite."""
    finite = np.isfinite(x)
    masked = np.where(finite, x, -np.inf)
    k = np.argmax(masked, axis=-1)
    peak = np.take_along_axis(masked, k[..., None], axis=-1)[..., 0]
    when = np.take_along_axis(np.broadcast_to(t, x.shape), k[..., None], axis=-1)[..., 0]
    none = ~finite.any(axis=-1)
    return np.where(none, np.nan, peak), np.where(none, np.nan, when)


class EncounterStates(NamedTuple):
    """A follower's states over an encounter (last axis = time, n samples), the input of
    :func:`severity_figures`: every field (..., n) but ``v_ned_mps`` (..., n, 3)."""

    t_s: Any
    phi_rad: Any
    theta_rad: Any
    psi_rad: Any
    p_rad_s: Any
    v_ned_mps: Any
    height_m: Any
    p_eff_rad_s: Any
    airspeed_mps: Any


def severity_figures(states: EncounterStates, authority: RollAuthority,
                     thresholds: SeverityThresholds, sample_dt_s: float, *, reference_height_m: Any = None,
                     phi_ref_rad: Any = 0.0, p_ref_rad_s: Any = 0.0, n_z_ref: Any = None) -> SeverityFigures:
    """The figures of the module docstring over a time series (last axis = time, n samples).

    Shapes: every series of ``states`` (..., n) and ``v_ned_mps`` (..., n, 3), broadcast over the
    leading axes (a batch of encounters); ``reference_height_m``, ``phi_ref_rad``,
    ``p_ref_rad_s`` and ``n_z_ref`` broadcast against the series (scalars allowed).  t_s s; angles rad;
    p and p_eff (the wake's effective roll rate) rad/s; v ground velocity NED, m/s;
    heights m (WGS-84); airspeed the true airspeed, m/s.  ``reference_height_m`` None:
    the altitude loss is NaN.  ``n_z_ref`` None: unaccelerated flight at the same
    attitude.  ``sample_dt_s``: the interval between samples, s.  Samples before
    ``thresholds.settle_s`` after the first are not counted (they still feed the
    load factor's difference).
    """
    t_s, phi_rad, theta_rad, psi_rad, p_rad_s, v_ned_mps, height_m, p_eff_rad_s, airspeed_mps = states
    lead = np.broadcast_shapes(np.shape(t_s), np.shape(phi_rad), np.shape(p_rad_s), np.shape(height_m),
                               np.shape(p_eff_rad_s), np.shape(airspeed_mps), np.shape(theta_rad),
                               np.shape(psi_rad), np.shape(v_ned_mps)[:-1])
    t = np.broadcast_to(np.asarray(t_s, dtype=float), lead)
    n = lead[-1] if lead else 0
    counted = np.isfinite(t) & (t - t[..., :1] >= thresholds.settle_s - TIME_TOL_S)

    def only(x: Any) -> np.ndarray:
        return np.where(counted, np.broadcast_to(np.asarray(x, dtype=float), lead), np.nan)

    phi = np.asarray(phi_rad, dtype=float)
    bank, t_bank = _first_peak(only(np.abs(wrap_pi(phi - np.asarray(phi_ref_rad, dtype=float)))), t)
    roll_error = np.asarray(p_rad_s, dtype=float) - np.asarray(p_ref_rad_s, dtype=float)
    roll, t_roll = _first_peak(only(np.abs(roll_error)), t)
    if reference_height_m is None:
        loss = t_loss = np.full(lead[:-1], np.nan)
    else:
        deficit = np.asarray(reference_height_m, dtype=float) - np.asarray(height_m, dtype=float)
        peak, t_peak = _first_peak(only(deficit), t)
        loss = np.where(peak > 0.0, peak, np.where(np.isnan(peak), np.nan, 0.0))
        t_loss = np.where(peak > 0.0, t_peak, np.nan)
    n_z, delta = _load_factor_parts(t, np.broadcast_to(v_ned_mps, (*lead, 3)), np.broadcast_to(phi_rad, lead),
                                    np.broadcast_to(theta_rad, lead), np.broadcast_to(psi_rad, lead))
    if n_z_ref is not None:
        delta = n_z - np.asarray(n_z_ref, dtype=float)
    dnz, t_dnz = _first_peak(only(np.abs(delta)), t)
    a = authority
    rcr = only(roll_control_ratio(p_eff_rad_s, airspeed_mps, a.l_p_nm_s_rad, a.l_max_right_nm, a.l_max_left_nm,
                                  a.airspeed_mps))
    moment = np.broadcast_to(vortex_rolling_moment_nm(p_eff_rad_s, airspeed_mps, a.l_p_nm_s_rad, a.airspeed_mps),
                             lead)
    peak_rcr, t_rcr = _first_peak(rcr, t)
    k = np.argmax(np.where(np.isfinite(rcr), rcr, -np.inf), axis=-1)
    moment_at = np.where(np.isnan(peak_rcr), np.nan, np.take_along_axis(moment, k[..., None], axis=-1)[..., 0])
    inside = rcr >= thresholds.encounter_rcr
    start, end = _first_last(inside, t, n)
    first_counted, last_counted = _first_last(counted, t, n)
    return SeverityFigures(
        samples=counted.sum(axis=-1), start_s=first_counted, end_s=last_counted,
        peak_bank_rad=bank, t_peak_bank_s=t_bank, peak_roll_rate_rad_s=roll, t_peak_roll_rate_s=t_roll,
        altitude_loss_m=loss, t_altitude_loss_s=t_loss, peak_delta_n_z=dnz, t_peak_delta_n_z_s=t_dnz,
        peak_rcr=peak_rcr, t_peak_rcr_s=t_rcr, vortex_moment_at_peak_rcr_nm=moment_at,
        time_in_encounter_s=inside.sum(axis=-1) * sample_dt_s, encounter_start_s=start, encounter_end_s=end)


def _first_last(mask: np.ndarray, t: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """t at the first and the last True of ``mask`` along the last axis (NaN where none is)."""
    if n == 0:
        return np.full(mask.shape[:-1], np.nan), np.full(mask.shape[:-1], np.nan)
    first = np.argmax(mask, axis=-1)
    last = n - 1 - np.argmax(mask[..., ::-1], axis=-1)
    some = mask.any(axis=-1)
    pick = lambda k: np.take_along_axis(t, k[..., None], axis=-1)[..., 0]  # noqa: E731
    return np.where(some, pick(first), np.nan), np.where(some, pick(last), np.nan)


def pair_figures(t_s: Any, distance_m: Any, follower_span_m: float, thresholds: SeverityThresholds,
                 sample_dt_s: float) -> PairFigures:
    """Distance figures of a pair: t_s and distance_m (the follower's c.m. to the generator's nearest
    filament, NaN when the generator is not ahead) (..., n), broadcast; spans and thresholds scalar.
    Samples before ``thresholds.settle_s`` after the first are not counted."""
    d = np.asarray(distance_m, dtype=float)
    shape = np.broadcast_shapes(d.shape, np.shape(t_s))
    t = np.broadcast_to(np.asarray(t_s, dtype=float), shape)
    d = np.where(t - t[..., :1] >= thresholds.settle_s - TIME_TOL_S, np.broadcast_to(d, shape), np.nan)
    closest, when = _first_peak(-d, t)
    within = (d <= thresholds.encounter_distance_spans * follower_span_m).sum(axis=-1)
    return PairFigures(min_distance_m=-closest, t_min_distance_s=when, time_within_s=within * sample_dt_s)


def exceedances(figures: SeverityFigures, thresholds: SeverityThresholds) -> dict[str, Any]:
    """Name -> True/False (None: the threshold is not set or the figure is undefined), per figure."""
    pairs = {"bank": (figures.peak_bank_rad, thresholds.bank_rad),
             "rcr": (figures.peak_rcr, thresholds.rcr),
             "delta_n_z": (figures.peak_delta_n_z, thresholds.delta_n_z_g),
             "roll_rate": (figures.peak_roll_rate_rad_s, thresholds.roll_rate_rad_s),
             "altitude_loss": (figures.altitude_loss_m, thresholds.altitude_loss_m)}
    out: dict[str, Any] = {}
    for name, (value, limit) in pairs.items():
        x = np.asarray(value, dtype=float)
        if limit is None or (x.ndim == 0 and not math.isfinite(float(x))):
            out[name] = None
        else:
            flag = x > limit
            out[name] = bool(flag) if flag.ndim == 0 else flag
    return out


@dataclass(frozen=True)
class EncounterSeverity:
    """Everything about one follower-generator pair's encounter: what a ``jsbsim_wake.EncounterSeverity``
    message carries (:mod:`jsbsim_wake.record.severity`).

    The response figures are the follower's (with several generators ahead they are those of the
    superposed wake, the same for each of its pairs); the pair figures are the pair's own.
    t_s: simulation time of the last sample, s.
    """

    follower: str
    generator: str
    t_s: float
    figures: SeverityFigures
    pair: PairFigures
    thresholds: SeverityThresholds
    authority: RollAuthority
    reference: ReferenceMode

    @property
    def exceeds(self) -> dict[str, Any]:
        return exceedances(self.figures, self.thresholds)

    def as_dict(self) -> dict[str, Any]:
        """The message's fields (NaN kept as float NaN; the encoder writes JSON null)."""
        a = self.authority
        return {
            "t_s": float(self.t_s), "follower": self.follower, "generator": self.generator,
            "reference": self.reference.value,
            **self.figures.as_dict(), **self.pair.as_dict(),
            "exceeds": self.exceeds,
            "thresholds": self.thresholds.as_dict(),
            "roll_authority": {"model": a.model, "airspeed_mps": a.airspeed_mps, "altitude_m": a.altitude_m,
                               "l_p_nm_s_rad": a.l_p_nm_s_rad, "l_max_right_nm": a.l_max_right_nm,
                               "l_max_left_nm": a.l_max_left_nm},
        }


# ====================================================================== the accumulator
class SV(IntEnum):
    """Columns of the accumulator's per-follower state (:class:`SeverityAccumulator`)."""

    SAMPLES = 0
    FIRST_T_S = 1
    START_S = 2
    END_S = 3
    LAST_T_S = 4
    LAST_VN_MPS = 5
    LAST_VE_MPS = 6
    LAST_VD_MPS = 7
    PEAK_BANK_RAD = 8
    T_PEAK_BANK_S = 9
    PEAK_ROLL_RATE_RAD_S = 10
    T_PEAK_ROLL_RATE_S = 11
    PEAK_DEFICIT_M = 12
    T_PEAK_DEFICIT_S = 13
    PEAK_DELTA_N_Z = 14
    T_PEAK_DELTA_N_Z_S = 15
    PEAK_RCR = 16
    T_PEAK_RCR_S = 17
    MOMENT_AT_PEAK_RCR_NM = 18
    ENCOUNTER_SAMPLES = 19
    ENCOUNTER_START_S = 20
    ENCOUNTER_END_S = 21


class SP(IntEnum):
    """Columns of the accumulator's per-follower parameters."""

    L_P_NM_S_RAD = 0
    AIRSPEED_REF_MPS = 1
    L_MAX_RIGHT_NM = 2
    L_MAX_LEFT_NM = 3
    ENCOUNTER_RCR = 4
    WITHIN_DISTANCE_M = 5
    SETTLE_S = 6


class PV(IntEnum):
    """Columns of the accumulator's per-pair state."""

    MIN_DISTANCE_M = 0
    T_MIN_DISTANCE_S = 1
    WITHIN_SAMPLES = 2


N_SV, N_SP, N_PV = len(SV), len(SP), len(PV)


def _initial_state(n: int) -> np.ndarray:
    state = np.full((n, N_SV), np.nan)
    state[:, SV.SAMPLES] = 0.0
    state[:, SV.ENCOUNTER_SAMPLES] = 0.0
    for col in (SV.PEAK_BANK_RAD, SV.PEAK_ROLL_RATE_RAD_S, SV.PEAK_DEFICIT_M, SV.PEAK_DELTA_N_Z, SV.PEAK_RCR):
        state[:, col] = -np.inf
    return state


def _initial_pairs(n: int, m: int) -> np.ndarray:
    pairs = np.full((n, m, N_PV), np.nan)
    pairs[:, :, PV.MIN_DISTANCE_M] = np.inf
    pairs[:, :, PV.WITHIN_SAMPLES] = 0.0
    return pairs


@njit(cache=True)
def severity_step(state, pair_state, rows, pairs, followers, generators, params, reference_mode,
                  reference_height_m, phi_ref_rad, p_ref_rad_s, n_z_ref):
    """One step of every follower's figures (see :class:`SeverityAccumulator`), in place.

    state (n_f, N_SV), pair_state (n_f, n_g, N_PV), params (n_f, N_SP); rows (n_aircraft, len(AC))
    and pairs (n_aircraft, n_aircraft, len(PAIR)) the engine's telemetry; followers (n_f,) and
    generators (n_g,) aircraft indices; reference_mode a :data:`REFERENCE_CODE`;
    reference_height_m, phi_ref_rad, p_ref_rad_s, n_z_ref (n_f,) (n_z_ref NaN: unaccelerated flight).
    """
    two_pi = 2.0 * math.pi
    for f in range(followers.shape[0]):
        i = followers[f]
        s = state[f]
        prm = params[f]
        t = rows[i, AC.T_S]
        if not math.isfinite(t):
            continue
        if not math.isfinite(s[SV.FIRST_T_S]):
            s[SV.FIRST_T_S] = t
        counted = t - s[SV.FIRST_T_S] >= prm[SP.SETTLE_S] - TIME_TOL_S
        # load factor: backward difference of the ground velocity, attitude of this sample
        vn, ve, vd = rows[i, AC.VN_MPS], rows[i, AC.VE_MPS], rows[i, AC.VD_MPS]
        delta = math.nan
        if math.isfinite(s[SV.LAST_T_S]):
            dt = t - s[SV.LAST_T_S]
            an, ae, ad = (vn - s[SV.LAST_VN_MPS]) / dt, (ve - s[SV.LAST_VE_MPS]) / dt, (vd - s[SV.LAST_VD_MPS]) / dt
            phi, theta, psi = rows[i, AC.PHI_RAD], rows[i, AC.THETA_RAD], rows[i, AC.PSI_RAD]
            sf, cf = math.sin(phi), math.cos(phi)
            st, ct = math.sin(theta), math.cos(theta)
            sp, cp = math.sin(psi), math.cos(psi)
            z_n, z_e, z_d = cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct
            a_bz = z_n * an + z_e * ae + z_d * ad
            delta = -a_bz / G0_MPS2
            if math.isfinite(n_z_ref[f]):
                delta = (delta + z_d) - n_z_ref[f]
            delta = abs(delta)
        s[SV.LAST_T_S] = t
        s[SV.LAST_VN_MPS] = vn
        s[SV.LAST_VE_MPS] = ve
        s[SV.LAST_VD_MPS] = vd
        if not counted:
            continue
        s[SV.SAMPLES] += 1.0
        if not math.isfinite(s[SV.START_S]):
            s[SV.START_S] = t
        s[SV.END_S] = t
        if delta > s[SV.PEAK_DELTA_N_Z]:
            s[SV.PEAK_DELTA_N_Z] = delta
            s[SV.T_PEAK_DELTA_N_Z_S] = t
        # bank and roll rate
        dphi = rows[i, AC.PHI_RAD] - phi_ref_rad[f]
        bank = abs(dphi - two_pi * math.floor((dphi + math.pi) / two_pi))
        if bank > s[SV.PEAK_BANK_RAD]:
            s[SV.PEAK_BANK_RAD] = bank
            s[SV.T_PEAK_BANK_S] = t
        roll = abs(rows[i, AC.P_RAD_S] - p_ref_rad_s[f])
        if roll > s[SV.PEAK_ROLL_RATE_RAD_S]:
            s[SV.PEAK_ROLL_RATE_RAD_S] = roll
            s[SV.T_PEAK_ROLL_RATE_S] = t
        # altitude against the undisturbed path
        h = rows[i, AC.ALT_M]
        if reference_mode == 0:
            deficit = (h + (rows[i, AC.REL_Z_M] - rows[i, AC.CMD_Z_M])) - h
        elif reference_mode == 1:
            deficit = reference_height_m[f] - h
        else:
            deficit = math.nan
        if deficit > s[SV.PEAK_DEFICIT_M]:
            s[SV.PEAK_DEFICIT_M] = deficit
            s[SV.T_PEAK_DEFICIT_S] = t
        # roll control ratio
        ratio = rows[i, AC.VTAS_MPS] / prm[SP.AIRSPEED_REF_MPS]
        moment = -prm[SP.L_P_NM_S_RAD] * ratio * rows[i, AC.P_EFF_RAD_S]
        if moment > 0.0:
            authority = -prm[SP.L_MAX_LEFT_NM] * ratio ** 2
        else:
            authority = prm[SP.L_MAX_RIGHT_NM] * ratio ** 2
        rcr = abs(moment) / authority
        if rcr > s[SV.PEAK_RCR]:
            s[SV.PEAK_RCR] = rcr
            s[SV.T_PEAK_RCR_S] = t
            s[SV.MOMENT_AT_PEAK_RCR_NM] = moment
        if rcr >= prm[SP.ENCOUNTER_RCR]:
            s[SV.ENCOUNTER_SAMPLES] += 1.0
            if not math.isfinite(s[SV.ENCOUNTER_START_S]):
                s[SV.ENCOUNTER_START_S] = t
            s[SV.ENCOUNTER_END_S] = t
        # pairs
        for g in range(generators.shape[0]):
            d = pairs[i, generators[g], PAIR.FILAMENT_DIST_M]
            ps = pair_state[f, g]
            if d < ps[PV.MIN_DISTANCE_M]:
                ps[PV.MIN_DISTANCE_M] = d
                ps[PV.T_MIN_DISTANCE_S] = t
            if d <= prm[SP.WITHIN_DISTANCE_M]:
                ps[PV.WITHIN_SAMPLES] += 1.0


class SeverityAccumulator:
    """The figures of every follower, updated once per step from the engine's telemetry.

    names: every aircraft's name, in the telemetry's order.
    followers: the followers' names (each gets figures and one pair per other aircraft).
    authorities: follower name -> its :class:`RollAuthority`.
    spans_m: follower name -> its span, m (for the pair's distance criterion).
    thresholds: the encounter criteria (and, for :meth:`exceedances`, the flags).
    sample_dt_s: the interval between updates, s (the step, or the recording's interval).
    reference: the undisturbed path of the altitude loss (:class:`ReferenceMode`); with
        ``PATH`` every :meth:`update` passes the followers' reference heights.

    Per step: ``update(tel.aircraft, tel.pairs)`` with the telemetry arrays the engine
    overwrites (:mod:`jsbsim_wake.telemetry`): it reads T_S, PHI/THETA/PSI_RAD,
    P_RAD_S, ALT_M, VN/VE/VD_MPS, VTAS_MPS, P_EFF_RAD_S (and REL_Z_M, CMD_Z_M with
    ``COMMAND``) of each follower, and PAIR.FILAMENT_DIST_M of its row.  It allocates
    nothing per step.
    """

    def __init__(self, names: Sequence[str], followers: Sequence[str], authorities: Mapping[str, RollAuthority],
                 spans_m: Mapping[str, float], thresholds: SeverityThresholds, sample_dt_s: float,
                 reference: ReferenceMode = ReferenceMode.COMMAND) -> None:
        self.names = tuple(names)
        index = {n: k for k, n in enumerate(self.names)}
        for f in followers:
            if f not in index:
                raise InputError(f"severity: follower {f!r} is not an aircraft of the run ({', '.join(self.names)})")
            if f not in authorities:
                raise InputError(f"severity: no roll authority for follower {f!r}")
            if f not in spans_m or not spans_m[f] > 0.0:
                raise InputError(f"severity: no span for follower {f!r}")
        if not (math.isfinite(sample_dt_s) and sample_dt_s > 0.0):
            raise InputError(f"severity: sample_dt_s must be > 0, got {sample_dt_s!r}")
        self.followers = tuple(followers)
        self.generators = self.names
        self.thresholds = thresholds
        self.sample_dt_s = float(sample_dt_s)
        self.reference = ReferenceMode(reference)
        self.authorities = {f: authorities[f] for f in self.followers}
        self._follower_index = np.array([index[f] for f in self.followers], dtype=np.int64)
        self._generator_index = np.arange(len(self.names), dtype=np.int64)
        self._params = np.empty((len(self.followers), N_SP))
        for k, f in enumerate(self.followers):
            a = authorities[f]
            p = self._params[k]
            p[SP.L_P_NM_S_RAD], p[SP.AIRSPEED_REF_MPS] = a.l_p_nm_s_rad, a.airspeed_mps
            p[SP.L_MAX_RIGHT_NM], p[SP.L_MAX_LEFT_NM] = a.l_max_right_nm, a.l_max_left_nm
            p[SP.ENCOUNTER_RCR] = thresholds.encounter_rcr
            p[SP.WITHIN_DISTANCE_M] = thresholds.encounter_distance_spans * spans_m[f]
            p[SP.SETTLE_S] = thresholds.settle_s
        self._state = _initial_state(len(self.followers))
        self._pairs = _initial_pairs(len(self.followers), len(self.names))
        self._no_height = np.full(len(self.followers), np.nan)
        self._zeros = np.zeros(len(self.followers))
        self._n_z_ref = np.full(len(self.followers), np.nan)
        self._code = REFERENCE_CODE[self.reference]

    def update(self, rows: np.ndarray, pairs: np.ndarray, reference_height_m: np.ndarray | None = None,
               phi_ref_rad: np.ndarray | None = None, p_ref_rad_s: np.ndarray | None = None,
               n_z_ref: np.ndarray | None = None) -> None:
        """Add one step: rows (n_aircraft, len(AC)), pairs (n_aircraft, n_aircraft, len(PAIR));
        optional per-follower (n_followers,) reference height (m, ``PATH`` mode), reference bank
        (rad) and roll rate (rad/s), both 0 by default, and reference load factor (NaN or None:
        unaccelerated flight)."""
        if self._code == 1 and reference_height_m is None:
            raise InputError("severity: the PATH reference needs reference_height_m at every update")
        severity_step(self._state, self._pairs, rows, pairs, self._follower_index, self._generator_index,
                      self._params, self._code, self._no_height if reference_height_m is None else reference_height_m,
                      self._zeros if phi_ref_rad is None else phi_ref_rad,
                      self._zeros if p_ref_rad_s is None else p_ref_rad_s,
                      self._n_z_ref if n_z_ref is None else n_z_ref)

    def bind(self, rows: np.ndarray, pairs: np.ndarray) -> Callable[[], None]:
        """A call that adds one step of these very arrays (as :meth:`update` with no references).

        For a stepping loop whose telemetry is updated in place: the kernel is
        compiled (or loaded) now, before the loop, and each call goes straight to
        its entry point (:func:`~jsbsim_wake.compiled.entry_for`).
        """
        args = (self._state, self._pairs, rows, pairs, self._follower_index, self._generator_index,
                self._params, self._code, self._no_height, self._zeros, self._zeros, self._n_z_ref)
        if self._code == 1:
            raise InputError("severity: the PATH reference needs reference_height_m at every update")
        return functools.partial(entry_for(severity_step, *args), *args)

    def figures(self) -> dict[str, SeverityFigures]:
        """Follower name -> its figures so far (the accumulator can go on after this)."""
        out = {}
        for k, f in enumerate(self.followers):
            s = self._state[k]

            def peak(col: SV, when: SV) -> tuple[float, float]:
                x = float(s[col])
                return (x, float(s[when])) if math.isfinite(x) else (math.nan, math.nan)

            bank, t_bank = peak(SV.PEAK_BANK_RAD, SV.T_PEAK_BANK_S)
            roll, t_roll = peak(SV.PEAK_ROLL_RATE_RAD_S, SV.T_PEAK_ROLL_RATE_S)
            deficit, t_deficit = peak(SV.PEAK_DEFICIT_M, SV.T_PEAK_DEFICIT_S)
            dnz, t_dnz = peak(SV.PEAK_DELTA_N_Z, SV.T_PEAK_DELTA_N_Z_S)
            rcr, t_rcr = peak(SV.PEAK_RCR, SV.T_PEAK_RCR_S)
            samples = int(s[SV.SAMPLES])
            out[f] = SeverityFigures(
                samples=samples, start_s=float(s[SV.START_S]), end_s=float(s[SV.END_S]),
                peak_bank_rad=bank, t_peak_bank_s=t_bank, peak_roll_rate_rad_s=roll, t_peak_roll_rate_s=t_roll,
                altitude_loss_m=(deficit if deficit > 0.0 else (0.0 if math.isfinite(deficit) else math.nan)),
                t_altitude_loss_s=(t_deficit if deficit > 0.0 else math.nan),
                peak_delta_n_z=dnz, t_peak_delta_n_z_s=t_dnz, peak_rcr=rcr, t_peak_rcr_s=t_rcr,
                vortex_moment_at_peak_rcr_nm=float(s[SV.MOMENT_AT_PEAK_RCR_NM]) if math.isfinite(rcr) else math.nan,
                time_in_encounter_s=float(s[SV.ENCOUNTER_SAMPLES]) * self.sample_dt_s,
                encounter_start_s=float(s[SV.ENCOUNTER_START_S]), encounter_end_s=float(s[SV.ENCOUNTER_END_S]))
        return out

    def pair_figures(self) -> dict[tuple[str, str], PairFigures]:
        """(follower, generator) -> its distance figures, for every generator ever ahead of the follower."""
        out = {}
        for k, f in enumerate(self.followers):
            for g, name in enumerate(self.generators):
                ps = self._pairs[k, g]
                if name == f or not math.isfinite(ps[PV.MIN_DISTANCE_M]):
                    continue
                out[(f, name)] = PairFigures(min_distance_m=float(ps[PV.MIN_DISTANCE_M]),
                                             t_min_distance_s=float(ps[PV.T_MIN_DISTANCE_S]),
                                             time_within_s=float(ps[PV.WITHIN_SAMPLES]) * self.sample_dt_s)
        return out

    def encounters(self) -> list[EncounterSeverity]:
        """One :class:`EncounterSeverity` per (follower, generator ever ahead of it), followers in order."""
        figures, pairs = self.figures(), self.pair_figures()
        return [EncounterSeverity(f, g, figures[f].end_s, figures[f], pair, self.thresholds, self.authorities[f],
                                  self.reference)
                for (f, g), pair in pairs.items()]


__all__ = ["EncounterSeverity", "EncounterStates", "G0_MPS2", "PairFigures", "ReferenceMode", "SeverityAccumulator", "SeverityFigures",
           "SeverityThresholds", "exceedances", "load_factor_z", "pair_figures", "severity_figures",
           "severity_step", "wrap_pi"]
