"""Controller gains per aircraft: frozen dataclasses read from TOML.

One file per model, ``gains/<model>.toml`` beside this module, or any path a
user gives.  Layout (every number SI, angles in radians)::

    description = "..."              # optional
    [attitude]                        # inner loops, shared by leader and trailer
    bank_limit_rad, pitch_limit_rad, yaw_rate_k, sideslip_k,
    sideslip_ki, sideslip_i_limit     # optional: integral sideslip hold (rudder)
    roll_rate_ff, load_factor_elevator, turn_rudder   # optional turn feed-forwards
    [attitude.roll]   PID: bank error (rad) -> aileron;  rate term = -(p - p_turn)
    [attitude.pitch]  PID: pitch error (rad) -> nose-up elevator; rate = -(q - q_turn)
    [throttle]        min, max, load_factor (optional: throttle per g above 1)
    [leader.speed]    PID: airspeed error (m/s) -> throttle
    [leader.altitude] PID: altitude error (m) -> pitch (rad)
    [leader.heading]  PID: heading error (rad) -> bank (rad)
    [trailer.vertical]     PID: station error down (m) -> pitch up (rad)
    [trailer.lateral]      PID: station error right (m) -> bank left (rad)
    [trailer.longitudinal] PID: station error behind (m) -> throttle
    [trailer] predecessor_weight      # optional: share of the predecessor under reference = "blend"
    [guidance]                        # optional: the path guidance (autopilot = approach, departure, track)
    intercept_angle_rad, throttle_per_flight_path, capture_cross_m, capture_height_m
    [guidance.cross_track]  PID: cross-track error right (m) -> cross-track rate command left (m/s)
    [guidance.cross_rate]   PID: cross-track rate error (m/s) -> bank (rad)
    [guidance.height]       PID: height error below the path (m) -> climb-rate correction (m/s)
    [guidance.climb_rate]   PID: climb-rate error (m/s) -> pitch (rad), beyond the flight-path feed-forward
    [guidance.climb_speed]  PID: departure: airspeed excess (m/s) -> pitch up (rad)

A PID table has ``kp`` (required), ``ki``, ``kd``, ``i_limit`` (bound of the
integral's contribution, output units), ``out_min``, ``out_max``.  Unknown or
missing keys, and non-numbers, raise :class:`InputError` naming the key.
"""

from __future__ import annotations

import functools
import math
import tomllib
import types
import typing
from dataclasses import MISSING, dataclass, fields, is_dataclass
from pathlib import Path
from typing import Any

from jsbsim_wake.errors import InputError


@dataclass(frozen=True)
class PidGains:
    """One PID term; units are output per error unit (see the module docstring)."""

    kp: float
    ki: float = 0.0            #: per second
    kd: float = 0.0            #: seconds
    i_limit: float = math.inf  #: bound on |ki * integral(e)|, output units
    out_min: float = -math.inf
    out_max: float = math.inf

    def __post_init__(self) -> None:
        if not self.i_limit >= 0.0:
            raise InputError(f"i_limit: must be >= 0, got {self.i_limit}")
        if not self.out_min < self.out_max:
            raise InputError(f"out_min/out_max: need out_min < out_max, "
                             f"got {self.out_min}, {self.out_max}")


@dataclass(frozen=True)
class AttitudeGains:
    """Inner loops: bank and pitch hold with rate damping, yaw damper."""

    roll: PidGains             #: bank error, rad -> aileron (normalised)
    pitch: PidGains            #: pitch error, rad -> nose-up elevator (normalised)
    bank_limit_rad: float      #: largest bank command, rad
    pitch_limit_rad: float     #: largest pitch command away from trim, rad
    yaw_rate_k: float = 0.0    #: rudder per rad/s of yaw rate beyond the turn's
    sideslip_k: float = 0.0    #: rudder per rad of sideslip (nose right for beta > 0)
    sideslip_ki: float = 0.0   #: rudder per rad s of integrated sideslip, per s
    sideslip_i_limit: float = 0.5  #: bound of the sideslip integral's rudder share
    #: aileron per rad/s of commanded bank rate (feed-forward; for a roll-rate FCS
    #: this is the inverse of its rate gain, e.g. 0.318 s for the f16)
    roll_rate_ff: float = 0.0
    #: nose-up elevator per unit of load factor above 1 (n = 1/cos(phi) in a level
    #: turn); measured from the trimmed elevator in a steady turn
    load_factor_elevator: float = 0.0
    #: rudder per rad/s of the steady-turn yaw rate r_turn (feed-forward of the
    #: rudder a coordinated turn needs; the sideslip integral trims the rest)
    turn_rudder: float = 0.0

    def __post_init__(self) -> None:
        if not self.sideslip_i_limit >= 0.0:
            raise InputError(f"sideslip_i_limit: must be >= 0, got {self.sideslip_i_limit}")
        for name in ("bank_limit_rad", "pitch_limit_rad"):
            if not 0.0 < getattr(self, name) < math.pi / 2:
                raise InputError(f"{name}: must be in (0, pi/2), "
                                 f"got {getattr(self, name)}")


@dataclass(frozen=True)
class ThrottleLimits:
    """Range the autopilots may command (e.g. below an afterburner detent)."""

    min: float = 0.0
    max: float = 1.0
    #: throttle per unit of load factor above 1 (the induced drag of a turn),
    #: feed-forward for both roles
    load_factor: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.min < self.max <= 1.0:
            raise InputError(f"throttle: need 0 <= min < max <= 1, got {self.min}, {self.max}")


@dataclass(frozen=True)
class LeaderSection:
    """Outer loops of a leader (TOML ``[leader]``)."""

    speed: PidGains      #: airspeed error, m/s -> throttle
    altitude: PidGains   #: altitude error, m -> pitch, rad
    heading: PidGains    #: heading error, rad -> bank, rad


@dataclass(frozen=True)
class TrailerSection:
    """Outer loops of a station keeper (TOML ``[trailer]``)."""

    vertical: PidGains       #: station error down, m -> pitch up, rad
    lateral: PidGains        #: station error right, m -> bank left, rad
    longitudinal: PidGains   #: station error behind, m -> throttle
    #: share w of the predecessor-referenced station error under ``reference = "blend"``
    #: (the rest is referenced to the formation leader), 0 <= w < 1; see kernel.formation_trailer_step
    predecessor_weight: float = 0.3

    def __post_init__(self) -> None:
        if not 0.0 <= self.predecessor_weight < 1.0:
            raise InputError(f"predecessor_weight: must be in [0, 1), got {self.predecessor_weight}")


@dataclass(frozen=True)
class GuidanceGains:
    """The path guidance (TOML ``[guidance]``; control laws in :mod:`~.guidance`)."""

    cross_track: PidGains     #: cross-track error right, m -> cross-track rate command left, m/s
    cross_rate: PidGains      #: cross-track rate error, m/s -> bank, rad
    height: PidGains          #: height error below the path, m -> climb-rate correction, m/s
    climb_rate: PidGains      #: climb-rate error, m/s -> pitch, rad (beyond the flight-path feed-forward)
    climb_speed: PidGains     #: departure: airspeed excess, m/s -> pitch up, rad
    #: largest angle between the ground track and the line while capturing it, rad
    intercept_angle_rad: float = math.radians(30.0)
    #: throttle per rad of commanded flight path beyond the trim's (from two trims)
    throttle_per_flight_path: float = 0.0
    #: the lateral (vertical) integrals run only this close to the path, m: a capture's large errors
    #: would wind them up (measured on the B747: a 3 deg bank bias and a 15 m overshoot)
    capture_cross_m: float = 30.0
    capture_height_m: float = 10.0

    def __post_init__(self) -> None:
        if not 0.0 < self.intercept_angle_rad <= math.pi / 2:
            raise InputError(f"intercept_angle_rad: must be in (0, pi/2], got {self.intercept_angle_rad}")
        for name in ("capture_cross_m", "capture_height_m"):
            if not getattr(self, name) > 0.0:
                raise InputError(f"{name}: must be > 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class GainFile:
    """The whole TOML file, as written."""

    attitude: AttitudeGains
    leader: LeaderSection
    trailer: TrailerSection
    throttle: ThrottleLimits = ThrottleLimits()
    description: str = ""
    guidance: GuidanceGains | None = None


@dataclass(frozen=True)
class LeaderGains:
    """Everything a leader's autopilot needs (:func:`~.kernel.leader_step`)."""

    attitude: AttitudeGains
    throttle: ThrottleLimits
    speed: PidGains
    altitude: PidGains
    heading: PidGains


@dataclass(frozen=True)
class TrailerGains:
    """Everything a station keeper needs (:func:`~.kernel.trailer_step`)."""

    attitude: AttitudeGains
    throttle: ThrottleLimits
    vertical: PidGains
    lateral: PidGains
    longitudinal: PidGains
    predecessor_weight: float = TrailerSection.predecessor_weight   #: see TrailerSection


@dataclass(frozen=True)
class AircraftGains:
    """Gains of one aircraft model, as leader and as trailer."""

    name: str            #: model name or file stem
    source: Path         #: the TOML file read
    description: str
    leader: LeaderGains
    trailer: TrailerGains
    guidance: GuidanceGains | None = None   #: the path guidance's, if the file has them


def gains_dir() -> Path:
    """Folder of the shipped gain files."""
    return Path(__file__).resolve().parent / "gains"


def available() -> tuple[str, ...]:
    """Model names that have a shipped gain file."""
    return tuple(sorted(p.stem for p in gains_dir().glob("*.toml")))


@functools.cache
def _type_hints(cls: type) -> dict[str, Any]:
    # resolving the string annotations compiles them: once per class, not once per file read
    return typing.get_type_hints(cls)


def _build(cls: type, table: Any, where: str) -> Any:
    """Make dataclass ``cls`` from a TOML table; errors name ``where.key``."""
    if not isinstance(table, dict):
        raise InputError(f"{where}: must be a table")
    hints = _type_hints(cls)
    known = {f.name: f for f in fields(cls)}
    for key in table:
        if key not in known:
            raise InputError(f"{_join(where, key)}: unknown key (known: {', '.join(known)})")
    values: dict[str, Any] = {}
    for name, f in known.items():
        key = _join(where, name)
        if name not in table:
            if f.default is MISSING and f.default_factory is MISSING:
                raise InputError(f"{key}: missing")
            continue
        value, kind = table[name], _optional(hints[name])
        if is_dataclass(kind):
            values[name] = _build(kind, value, key)
        elif kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{key}: must be a number, got {value!r}")
            if math.isnan(value):
                raise InputError(f"{key}: must not be nan")
            values[name] = float(value)
        elif kind is str:
            if not isinstance(value, str):
                raise InputError(f"{key}: must be a string, got {value!r}")
            values[name] = value
        else:  # a field type this reader does not know is a programming error
            raise TypeError(f"{cls.__name__}.{name}: unsupported field type {kind}")
    try:
        return cls(**values)
    except InputError as exc:
        raise InputError(f"{where or 'file'}: {exc}") from None


def _optional(kind: Any) -> Any:
    """``X`` for ``X | None`` (a section a file may leave out), else ``kind``."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(kind) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return kind


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _resolve(name_or_path: str | Path) -> tuple[str, Path]:
    text = str(name_or_path)
    looks_like_path = (isinstance(name_or_path, Path) or text.endswith(".toml")
                       or "/" in text or "\\" in text)
    if looks_like_path:
        path = Path(name_or_path)
        if not path.is_file():
            raise InputError(f"gains {text!r}: no such file")
        return path.stem, path
    path = gains_dir() / f"{text}.toml"
    if not text or text.startswith(".") or not path.is_file():
        raise InputError(f"gains {text!r}: no gain file for this model "
                         f"(shipped: {', '.join(available())}; or give a path to a .toml)")
    return text, path


def load_gains(name_or_path: str | Path) -> AircraftGains:
    """Gains of a shipped model (``"paper_uav"``) or from a user's TOML file.

    Raises :class:`InputError` naming the file and key for any bad content.
    """
    name, path = _resolve(name_or_path)
    try:
        st = path.stat()
    except OSError as exc:
        raise InputError(f"gains {str(path)!r}: cannot read TOML ({exc})") from None
    # a sweep's worker loads the same files run after run (about 7 ms each): read once per version
    return _load_gains_file(name, path, st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=64)
def _load_gains_file(name: str, path: Path, mtime_ns: int, size: int) -> AircraftGains:
    """The gains in ``path`` (frozen, so shared); the file's mtime and size key the cache."""
    try:
        with path.open("rb") as fh:
            raw = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"gains {str(path)!r}: cannot read TOML ({exc})") from None
    try:
        f: GainFile = _build(GainFile, raw, "")
    except InputError as exc:
        raise InputError(f"gains {str(path)!r}: {exc}") from None
    return AircraftGains(
        name=name, source=path, description=f.description,
        leader=LeaderGains(f.attitude, f.throttle, f.leader.speed, f.leader.altitude,
                           f.leader.heading),
        trailer=TrailerGains(f.attitude, f.throttle, f.trailer.vertical, f.trailer.lateral,
                             f.trailer.longitudinal, f.trailer.predecessor_weight),
        guidance=f.guidance)


__all__ = ["AircraftGains", "AttitudeGains", "GuidanceGains", "LeaderGains", "PidGains", "ThrottleLimits",
           "TrailerGains", "available", "gains_dir", "load_gains"]
