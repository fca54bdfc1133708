"""The mean wind against height: constant, power law, log law or a table.

The profile gives the mean wind W (NED, m/s: the velocity of the air over the
ground, the README's sign convention) at a height h above the ground (m, up),
and its shear dW/dh (NED components per metre of height, 1/s)::

    constant:  W(h) = W_ref
    power:     W(h) = W_ref (h / h_ref)^alpha                         h > 0, else 0
    log:       W(h) = W_ref ln(h / z0) / ln(h_ref / z0)               h > z0, else 0
    table:     W(h) linear between rows (h_i, N_i, E_i, D_i), held constant beyond the ends

The power and log laws scale the whole reference vector W_ref (given at the
reference height h_ref) by one shape factor, so the direction of the wind does
not turn with height and the wind vanishes at the ground.  The log law is the
neutral surface layer of Prandtl and von Karman (e.g. Stull, *An Introduction
to Boundary Layer Meteorology*, 1988, Eq. 9.7.5b) written relative to the wind
at h_ref, so that the friction velocity and von Karman's constant drop out; the
power law is the empirical form of Hellmann (see Peterson & Hennessey, J. Appl.
Meteorol. 17, 1978, 390-394).  Neither law has a default exponent or roughness
length: they depend on the terrain and the stability, and a scenario must give
them.  The reference height defaults to 10 m, the standard exposure of surface
wind measurements (WMO-No. 8, Guide to Meteorological Instruments and Methods
of Observation, Part I, Ch. 5).

Configuration: :class:`WindProfileConfig` (frozen, validated; parsed from the
scenario's ``[atmosphere.wind_profile]`` table by :func:`parse_wind_profile`).
Kernels: :func:`wind_ned_at_height`, :func:`wind_shear_ned_per_s` and
:func:`wind_ned_at_heights` take the packed :class:`WindProfile` (a
``typing.NamedTuple`` that numba accepts), built by :meth:`WindProfileConfig.kernel`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum, IntEnum
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from jsbsim_wake import validation as v
from jsbsim_wake.errors import InputError

#: Reference height of the power and log laws when the scenario leaves it out, m
#: (the standard exposure of surface wind, WMO-No. 8).
DEFAULT_REFERENCE_HEIGHT_M = 10.0


class WindProfileKind(str, Enum):
    """Form of the mean-wind profile (``[atmosphere.wind_profile] kind``)."""

    CONSTANT = "constant"   #: W_ref at every height (the behaviour before profiles existed)
    POWER = "power"         #: W_ref (h / h_ref)^exponent
    LOG = "log"             #: W_ref ln(h / z0) / ln(h_ref / z0)
    TABLE = "table"         #: linear between rows of (height, north, east, down)


class ProfileCode(IntEnum):
    """Integer code of each kind inside the kernels."""

    CONSTANT = 0
    POWER = 1
    LOG = 2
    TABLE = 3


PROFILE_CODE: dict[WindProfileKind, ProfileCode] = {
    WindProfileKind.CONSTANT: ProfileCode.CONSTANT, WindProfileKind.POWER: ProfileCode.POWER,
    WindProfileKind.LOG: ProfileCode.LOG, WindProfileKind.TABLE: ProfileCode.TABLE}


class TableColumn(IntEnum):
    """Columns of a table row (and of :attr:`WindProfile.table`)."""

    HEIGHT_M = 0
    NORTH_MPS = 1
    EAST_MPS = 2
    DOWN_MPS = 3


class WindProfile(NamedTuple):
    """The profile packed for the kernels.

    code: :class:`ProfileCode`; wind_ned_mps (3,): W_ref, NED, m/s;
    reference_height_m: h_ref; exponent: alpha (power law); roughness_length_m:
    z0 (log law); table (n, 4): rows by :class:`TableColumn`, heights increasing
    (a (1, 4) placeholder for the other kinds).
    """

    code: int
    wind_ned_mps: np.ndarray
    reference_height_m: float
    exponent: float
    roughness_length_m: float
    table: np.ndarray


@dataclass(frozen=True)
class WindProfileConfig:
    """A mean-wind profile (module docstring).

    kind:                 :class:`WindProfileKind`.
    wind_ned_mps:         W_ref, NED, m/s: the wind everywhere (constant) or at
                          ``reference_height_m`` (power, log); unused by a table.
    reference_height_m:   h_ref above the ground, m (power, log).
    exponent:             alpha of the power law, 0 < alpha < 1.
    roughness_length_m:   z0 of the log law, 0 < z0 < h_ref.
    table:                rows (height_m, north_mps, east_mps, down_mps), heights
                          >= 0 and strictly increasing, at least two rows.
    """

    kind: WindProfileKind = WindProfileKind.CONSTANT
    wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    reference_height_m: float = DEFAULT_REFERENCE_HEIGHT_M
    exponent: float | None = None
    roughness_length_m: float | None = None
    table: tuple[tuple[float, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        p = "atmosphere.wind_profile"
        if len(self.wind_ned_mps) != 3 or not all(math.isfinite(x) for x in self.wind_ned_mps):
            raise InputError(f"atmosphere.wind_ned_mps: must be three finite numbers, got {self.wind_ned_mps!r}")
        h_ref = self.reference_height_m
        if not (math.isfinite(h_ref) and h_ref > 0.0):
            raise InputError(f"{p}.reference_height_m: must be a finite number > 0, got {h_ref!r}")
        if self.kind is WindProfileKind.POWER:
            a = self.exponent
            if a is None:
                raise InputError(f"{p}.exponent: missing required field (kind = \"power\")")
            if not (math.isfinite(a) and 0.0 < a < 1.0):
                raise InputError(f"{p}.exponent: must be > 0 and < 1, got {a!r}")
        if self.kind is WindProfileKind.LOG:
            z0 = self.roughness_length_m
            if z0 is None:
                raise InputError(f"{p}.roughness_length_m: missing required field (kind = \"log\")")
            if not (math.isfinite(z0) and 0.0 < z0 < h_ref):
                raise InputError(f"{p}.roughness_length_m: must be > 0 and below reference_height_m "
                                 f"({h_ref:g} m), got {z0!r}")
        if self.kind is WindProfileKind.TABLE:
            _check_table(self.table, f"{p}.rows")

    def kernel(self) -> WindProfile:
        """The packed :class:`WindProfile` for the kernels."""
        table = (np.array(self.table, dtype=float) if self.kind is WindProfileKind.TABLE
                 else np.zeros((1, 4)))
        return WindProfile(int(PROFILE_CODE[self.kind]), np.array(self.wind_ned_mps, dtype=float),
                           float(self.reference_height_m),
                           float(self.exponent) if self.exponent is not None else math.nan,
                           float(self.roughness_length_m) if self.roughness_length_m is not None else math.nan,
                           table)

    def wind_ned_mps_at(self, height_m: float) -> np.ndarray:
        """W(h), NED, m/s, shape (3,) (Python entry point of :func:`wind_ned_at_height`)."""
        return np.array(wind_ned_at_height(self.kernel(), float(height_m)))


def _check_table(rows: Sequence[Sequence[float]], path: str) -> None:
    if len(rows) < 2:
        raise InputError(f"{path}: a table needs at least two rows, got {len(rows)}")
    previous = -math.inf
    for i, row in enumerate(rows):
        if len(row) != 4 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in row):
            raise InputError(f"{path}[{i}]: must be [height_m, north_mps, east_mps, down_mps], got {row!r}")
        h = row[TableColumn.HEIGHT_M]
        if h < 0.0:
            raise InputError(f"{path}[{i}]: height must be >= 0, got {h!r}")
        if not h > previous:
            raise InputError(f"{path}[{i}]: heights must increase strictly, got {h!r} after {previous!r}")
        previous = h


# ----------------------------------------------------------------------------- parsing

#: keys of ``[atmosphere.wind_profile]`` that each kind accepts
_KEYS: dict[WindProfileKind, tuple[str, ...]] = {
    WindProfileKind.CONSTANT: ("kind",),
    WindProfileKind.POWER: ("kind", "reference_height_m", "exponent"),
    WindProfileKind.LOG: ("kind", "reference_height_m", "roughness_length_m"),
    WindProfileKind.TABLE: ("kind", "rows"),
}


def parse_wind_profile(obj: Any, wind_ned_mps: Sequence[float], wind_given: bool,
                       path: str = "atmosphere.wind_profile") -> WindProfileConfig:
    """The ``[atmosphere.wind_profile]`` table.

    ``wind_ned_mps`` is the scenario's ``atmosphere.wind_ned_mps`` (the reference
    wind), ``wind_given`` whether the scenario wrote it: a table carries its own
    winds, so it refuses a reference wind.  Errors are one-line
    :class:`~jsbsim_wake.errors.InputError` naming the key.
    """
    m: Mapping[str, Any] = v.mapping(obj, path)
    kind = v.enum(v.get(m, "kind", path), v.join(path, "kind"), WindProfileKind)
    allowed = _KEYS[kind]
    for key in m:
        if key not in allowed:
            if any(key in keys for keys in _KEYS.values()):
                raise InputError(f"{v.join(path, key)}: does not apply to kind = \"{kind.value}\" "
                                 f"(it takes: {', '.join(allowed)})")
            raise InputError(f"{v.join(path, key)}: unknown field (expected one of: "
                             f"{', '.join(sorted({k for keys in _KEYS.values() for k in keys}))})")
    wind = tuple(float(x) for x in wind_ned_mps)
    if kind is WindProfileKind.TABLE:
        if wind_given:
            raise InputError("atmosphere.wind_ned_mps: a wind_profile of kind = \"table\" carries its own "
                             "winds; leave wind_ned_mps out")
        rows_obj = v.get(m, "rows", path)
        if isinstance(rows_obj, (str, bytes)) or not isinstance(rows_obj, Sequence):
            raise InputError(f"{v.join(path, 'rows')}: must be a list of [height_m, north_mps, east_mps, "
                             f"down_mps], got {rows_obj!r}")
        rows = tuple(tuple(v.vector(r, v.join(v.join(path, "rows"), i), 4)) for i, r in enumerate(rows_obj))
        return WindProfileConfig(kind=kind, table=rows)  # type: ignore[arg-type]

    def num(key: str, default: float | None) -> float | None:
        if key not in m:
            return default
        return v.number(m[key], v.join(path, key))

    return WindProfileConfig(kind=kind, wind_ned_mps=wind,  # type: ignore[arg-type]
                             reference_height_m=num("reference_height_m", DEFAULT_REFERENCE_HEIGHT_M),  # type: ignore[arg-type]
                             exponent=num("exponent", None), roughness_length_m=num("roughness_length_m", None))


# ----------------------------------------------------------------------------- kernels

@njit(cache=True, inline="always")
def _shape(profile, height_m):
    """(s, ds/dh) of the power and log laws: W = s W_ref, dW/dh = ds/dh W_ref (1/m)."""
    code = profile.code
    if code == 1:   # ProfileCode.POWER
        if height_m <= 0.0:
            return 0.0, 0.0
        a = profile.exponent
        s = (height_m / profile.reference_height_m) ** a
        return s, a * s / height_m
    z0 = profile.roughness_length_m   # ProfileCode.LOG
    if height_m <= z0:
        return 0.0, 0.0
    den = math.log(profile.reference_height_m / z0)
    return math.log(height_m / z0) / den, 1.0 / (height_m * den)


@njit(cache=True, inline="always")
def _table_segment(table, height_m):
    """Index i of the row below h (clamped to [0, n - 2]) and the fraction in [0, 1] towards row i + 1."""
    n = table.shape[0]
    if height_m <= table[0, 0]:
        return 0, 0.0
    if height_m >= table[n - 1, 0]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:   # bisection: tables of any length
        mid = (lo + hi) // 2
        if table[mid, 0] <= height_m:
            lo = mid
        else:
            hi = mid
    return lo, (height_m - table[lo, 0]) / (table[lo + 1, 0] - table[lo, 0])


@njit(cache=True, inline="always")
def wind_ned_at_height(profile, height_m):
    """Mean wind W(h) (north, east, down), m/s, at ``height_m`` above the ground (m).

    ``profile``: a :class:`WindProfile`.  Scalar in, a 3-tuple out (module
    docstring for the laws; below the ground the power and log laws give 0).
    """
    code = profile.code
    w = profile.wind_ned_mps
    if code == 0:   # ProfileCode.CONSTANT
        return w[0], w[1], w[2]
    if code == 3:   # ProfileCode.TABLE
        t = profile.table
        i, f = _table_segment(t, height_m)
        g = 1.0 - f
        return (g * t[i, 1] + f * t[i + 1, 1], g * t[i, 2] + f * t[i + 1, 2],
                g * t[i, 3] + f * t[i + 1, 3])
    s, _ = _shape(profile, height_m)
    return s * w[0], s * w[1], s * w[2]


@njit(cache=True, inline="always")
def wind_shear_ned_per_s(profile, height_m):
    """dW/dh (north, east, down) per metre of height, 1/s, at ``height_m`` (m, up).

    The derivative with respect to height (up), not to the down axis: a wind
    that grows with height has positive shear.  Constant: 0; table: the slope
    of the row pair around h (0 beyond the ends; at a row, the slope above it).
    """
    code = profile.code
    if code == 0:
        return 0.0, 0.0, 0.0
    if code == 3:
        t = profile.table
        n = t.shape[0]
        if height_m < t[0, 0] or height_m >= t[n - 1, 0]:
            return 0.0, 0.0, 0.0
        i, _ = _table_segment(t, height_m)
        dh = t[i + 1, 0] - t[i, 0]
        return ((t[i + 1, 1] - t[i, 1]) / dh, (t[i + 1, 2] - t[i, 2]) / dh,
                (t[i + 1, 3] - t[i, 3]) / dh)
    _, ds = _shape(profile, height_m)
    w = profile.wind_ned_mps
    return ds * w[0], ds * w[1], ds * w[2]


@njit(cache=True)
def wind_ned_at_heights(profile, heights_m, out):
    """W at each of ``heights_m`` (n,) into ``out`` (n, 3), NED, m/s."""
    for k in range(heights_m.shape[0]):
        n, e, d = wind_ned_at_height(profile, heights_m[k])
        out[k, 0] = n
        out[k, 1] = e
        out[k, 2] = d
