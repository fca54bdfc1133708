"""Set-up of the path guidance's arrays (Python, once per run): gains, paths, state.

Layouts: :mod:`~.guidance_layout`; control laws: :mod:`~.guidance`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from jsbsim_wake.control.gains import GuidanceGains
from jsbsim_wake.control.guidance import deviations, reset_guidance
from jsbsim_wake.control.guidance_layout import DEV, GG, GS, GUIDANCE_LOOPS, PATH, GuidanceMode
from jsbsim_wake.control.layout import PidTerm
from jsbsim_wake.errors import InputError


@dataclass(frozen=True)
class GuidedPath:
    """One aircraft's path (the fields of :class:`PATH`), SI; see :mod:`~.guidance_layout`."""

    mode: GuidanceMode
    ref_n_m: float
    ref_e_m: float
    ref_h_m: float
    course_rad: float
    flight_path_rad: float
    airspeed_mps: float
    floor_h_m: float = -math.inf
    throttle: float = math.nan      #: CLIMB: the fixed throttle (filled from the trim)


def pack_guidance_gains(gains: Sequence[GuidanceGains | None]) -> np.ndarray:
    """(n, len(GG)); rows of aircraft without guidance gains are NaN."""
    out = np.full((len(gains), len(GG)), np.nan)
    for i, g in enumerate(gains):
        if g is None:
            continue
        for loop, kp in GUIDANCE_LOOPS.items():
            pid = getattr(g, loop)
            for term, value in ((PidTerm.KP, pid.kp), (PidTerm.KI, pid.ki), (PidTerm.KD, pid.kd),
                                (PidTerm.I_LIMIT, pid.i_limit), (PidTerm.OUT_MIN, pid.out_min),
                                (PidTerm.OUT_MAX, pid.out_max)):
                out[i, kp + term] = value
        out[i, GG.INTERCEPT_RAD] = g.intercept_angle_rad
        out[i, GG.THROTTLE_PER_FLIGHT_PATH] = g.throttle_per_flight_path
        out[i, GG.CAPTURE_CROSS_M] = g.capture_cross_m
        out[i, GG.CAPTURE_HEIGHT_M] = g.capture_height_m
    return out


def pack_paths(paths: Sequence[GuidedPath | None]) -> np.ndarray:
    """(n, len(PATH)); rows of aircraft that are not guided are NaN with MODE NONE."""
    out = np.full((len(paths), len(PATH)), np.nan)
    for i, p in enumerate(paths):
        if p is None:
            out[i, PATH.MODE] = GuidanceMode.NONE
            continue
        for col in PATH:
            out[i, col] = float(getattr(p, col.name.lower()))
    return out


def new_guidance_state(n_aircraft: int) -> np.ndarray:
    """(n, len(GS)), as after a reset."""
    state = np.empty((n_aircraft, len(GS)))
    reset_guidance(state)
    return state


class Guidance(NamedTuple):
    """The path guidance's arrays (``Pilot.guidance``), one row per aircraft; layouts :mod:`~.guidance_layout`.

    path (n, len(PATH)): the path each guided aircraft flies (MODE NONE rows: not guided);
    gains (n, len(GG)): the guidance gains (NaN rows: none); state (n, len(GS)), updated by each step.
    """

    path: npt.NDArray[np.float64]
    gains: npt.NDArray[np.float64]
    state: npt.NDArray[np.float64]

    @property
    def guided(self) -> np.ndarray:
        """(n,) bool: the aircraft that fly a path."""
        return self.path[:, PATH.MODE] != GuidanceMode.NONE

    def deviation(self, rows: np.ndarray, i: int) -> dict[str, float]:
        """Aircraft ``i``'s deviations from its path, by :class:`DEV` name (lower case), SI."""
        d = deviations(rows, i, self.path)
        return {m.name.lower(): float(d[int(m)]) for m in DEV}

    def reset(self) -> None:
        reset_guidance(self.state)


def build_guidance(paths: Sequence[GuidedPath | None], gains: Sequence[GuidanceGains | None]) -> Guidance:
    """The :class:`Guidance` of ``n`` aircraft: ``paths[i]`` None for one that is not guided;
    a guided one needs its ``gains[i]``."""
    if len(paths) != len(gains):
        raise InputError(f"Guidance: {len(paths)} paths for {len(gains)} gain sets")
    for i, (p, g) in enumerate(zip(paths, gains)):
        if p is not None and g is None:
            raise InputError(f"Guidance: aircraft {i} flies a path but has no guidance gains")
        if p is not None and p.mode is GuidanceMode.CLIMB and not math.isfinite(p.throttle):
            raise InputError(f"Guidance: aircraft {i} climbs at a fixed throttle but has none")
    return Guidance(pack_paths(paths), pack_guidance_gains(gains), new_guidance_state(len(paths)))


def no_guidance(n: int) -> Guidance:
    """The :class:`Guidance` of ``n`` aircraft none of which is guided."""
    return build_guidance([None] * n, [None] * n)


__all__ = ["Guidance", "GuidedPath", "build_guidance", "new_guidance_state", "no_guidance", "pack_guidance_gains",
           "pack_paths"]
