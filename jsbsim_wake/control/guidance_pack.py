"""Set-up of the path guidance's arrays (Python, once per run): gains, paths, state.

Layouts: :mod:`~.guidance_layout`; control laws: :mod:`~.guidance`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.control.gains import GuidanceGains
from jsbsim_wake.control.guidance import deviations, guidance_step, reset_guidance
from jsbsim_wake.control.guidance_layout import DEV, GG, GS, GUIDANCE_LOOPS, PATH, GuidanceMode
from jsbsim_wake.control.layout import PidTerm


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


@dataclass
class Guidance:
    """Every array :func:`~.guidance.guidance_step` takes besides the autopilots' (one row per aircraft)."""

    role: np.ndarray        #: (n,) int64, RoleCode as the autopilots see it (GUIDED for the guided)
    path: np.ndarray        #: (n, len(PATH))
    gains: np.ndarray       #: (n, len(GG))
    state: np.ndarray       #: (n, len(GS))

    @classmethod
    def build(cls, role: Sequence[int], paths: Sequence[GuidedPath | None],
              gains: Sequence[GuidanceGains | None]) -> Guidance:
        n = len(role)
        if len(paths) != n or len(gains) != n:
            raise ValueError(f"Guidance: {n} roles, {len(paths)} paths, {len(gains)} gain sets")
        return cls(np.asarray(role, dtype=np.int64), pack_paths(paths), pack_guidance_gains(gains),
                   new_guidance_state(n))

    @property
    def args(self) -> tuple:
        """The tuple the step kernel takes (``guidance``: role, path, gains, state)."""
        return (self.role, self.path, self.gains, self.state)

    def step(self, rows: np.ndarray, ap_gains: np.ndarray, trim: np.ndarray, ap_state: np.ndarray,
             dt_s: float, controls_out: np.ndarray) -> None:
        """:func:`~.guidance.guidance_step` on these arrays and the autopilots' (Python callers)."""
        guidance_step(rows, self.role, self.path, self.gains, self.state, ap_gains, trim, ap_state, dt_s,
                      controls_out)

    def deviation(self, rows: np.ndarray, i: int) -> dict[str, float]:
        """Aircraft ``i``'s deviations from its path, by :class:`DEV` name (lower case), SI."""
        d = deviations(rows, i, self.path)
        return {m.name.lower(): float(d[int(m)]) for m in DEV}

    def reset(self) -> None:
        reset_guidance(self.state)


__all__ = ["Guidance", "GuidedPath", "new_guidance_state", "pack_guidance_gains", "pack_paths"]
