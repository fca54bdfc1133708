"""Trim an aircraft at a true airspeed in a mean wind, and keep the wind in JSBSim afterwards.

The wind W is the velocity of the air over the ground, local NED (README,
Conventions): the air-relative velocity is v_air = v_ground - W, JSBSim's own
rule (``FGAuxiliary``: vAeroUVW = vUVW - Tl2b * TotalWindNED, TotalWindNED =
wind + gust + turbulence).  "Straight and level in a wind" is taken as level
over the ground, the heading the scenario's, no sideslip, and the scenario's
true airspeed V relative to the air::

    v_air    = (V_h cos psi, V_h sin psi, -W_d),   V_h = sqrt(V^2 - W_d^2)
    v_ground = v_air + W                           (its down component is 0)

What JSBSim 1.3.3 does (by experiment on the f16 at 25 kft, 150 m/s, and in
its sources ``FGFDMExec::Initialize``, ``FGTrim::DoTrim``,
``FGInitialCondition``):

* **The trim re-initialises the wind.**  The trim works on a copy of the
  initial condition and calls ``Initialize`` at every iteration, which sets
  the steady wind (``atmosphere/wind-*-fps``) to the initial condition's
  wind.  A wind written into ``atmosphere/wind-*-fps`` before the trim reads
  0 after it.
* **The initial condition's wind has its own sign.**  ``FGInitialCondition``
  stores the ground velocity and the airspeed vector and calls their
  difference, airspeed - ground, the wind; ``Initialize`` hands that to
  ``FGWinds``, where the air-relative velocity is ground - wind.  So once an
  IC wind is set, ``ic/vt-fps`` no longer describes the flight: with the
  airspeed set first (``ic/vt-fps`` = 150 m/s heading north) and then
  ``ic/vw-mag-fps`` / ``ic/vw-dir-deg`` for 20 m/s from the north, the
  FDM flew 150 m/s over the ground at 170 m/s true airspeed; the other order
  scaled the 20 m/s "airspeed" of the wind alone up to 150 m/s and pointed
  the aircraft south (the trim failed).  ``ic/vw-north-fps`` and its
  siblings are read-only (a getter only: writes are ignored), and no IC
  property sets a vertical wind.
* **The gust channel survives.**  ``Initialize`` touches only the steady
  wind; ``atmosphere/gust-*-fps`` keeps its value through ``run_ic`` and the
  whole trim and adds to the total wind, in all three axes.

The way used here:

1. the initial condition is the *ground* velocity, ``ic/vn-fps``,
   ``ic/ve-fps``, ``ic/vd-fps`` = v_ground, after the heading, with no IC
   wind (:func:`set_ic_level_in_wind`).  Set this way (JSBSim's "NED"
   speed), the trim's changes of pitch and roll keep the ground velocity in
   NED, so the velocity the trim ends with is exactly the one set;
2. the wind goes into the gust channel for the trim (:func:`wind_for_trim`),
   so the trim balances the forces of the true air-relative state, v_ground
   - W, at airspeed V, the Coriolis and centripetal terms of the true ground
   velocity included;
3. after the trim the wind moves to ``atmosphere/wind-*-fps`` and the gust
   channel is cleared (:func:`wind_after_trim`): the total wind, so the
   state, is unchanged, the gust channel is free for the wake again, and
   nothing re-initialises the steady wind during a run.  JSBSim's wind
   direction (``atmosphere/psiw-rad``, which orients its own turbulence) is
   set to W's: JSBSim derives it only while the north wind is not zero;
4. :func:`check_trimmed_in_wind` reads the result back: the wind properties
   hold W exactly, the airspeed is V and v_ground - W is the air velocity JSBSim
   reports (to 1e-6 m/s; measured 1e-13 to 6e-13 m/s).

Measured (f16, 25 kft, 150 m/s TAS, heading north): in 20 m/s from the north
the trimmed ground speed is 130.000 m/s and the true airspeed 150.000; in
15 m/s from 323 deg, flown 3 s with the trimmed controls held, | |v_ground -
W| - TAS | grows to 0.00097 m/s, as the still-air trim's 0.00089 (JSBSim's
trim tolerance).  Compared with trimming in still air and shifting the
velocity by W afterwards, this needs no second initialisation, and the trim
sees the true ground speed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.jsbsim_io.properties import GUST_NED, IC_VELOCITY_NED, MEAN_WIND_NED, P
from jsbsim_wake.physics.frames import R_b_from_ned, R_w_from_b
from jsbsim_wake.units import FT_PER_M, M_PER_FT

#: How far the trimmed state may be from the one set, m/s (it is set exactly; JSBSim's arithmetic adds 1e-12).
TRIM_CHECK_TOL_MPS = 1e-6


def level_velocities_ned(airspeed_mps: float, heading_rad: float,
                         wind_ned_mps: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Air-relative and ground velocity of straight flight level over the ground in a wind.

    airspeed_mps: true airspeed V; heading_rad: true heading psi; wind_ned_mps:
    W, the velocity of the air over the ground (NED, m/s).  Returns
    (v_air, v_ground), each NED, shape (3,), m/s: v_air has magnitude V, its
    horizontal part along the heading (no sideslip) and its down component
    -W_d; v_ground = v_air + W has none.  InputError if |W_d| >= V.
    """
    W = np.asarray(wind_ned_mps, dtype=float)
    if W.shape != (3,) or not np.all(np.isfinite(W)):
        raise InputError(f"wind_ned_mps: must be 3 finite numbers, got {wind_ned_mps!r}")
    if not abs(W[2]) < airspeed_mps:
        raise InputError(f"wind_ned_mps: a vertical wind of {W[2]:g} m/s cannot be flown level at "
                         f"{airspeed_mps:g} m/s true airspeed")
    v_h = math.sqrt(airspeed_mps * airspeed_mps - W[2] * W[2])
    v_air = np.array([v_h * math.cos(heading_rad), v_h * math.sin(heading_rad), -W[2]])
    v_ground = v_air + W
    v_ground[2] = 0.0          # exactly level, whatever the rounding of -W_d + W_d
    return v_air, v_ground


def set_ic_level_in_wind(fdm, airspeed_mps: float, heading_rad: float,
                         wind_ned_mps: Sequence[float]) -> None:
    """Write the initial heading and ground velocity of :func:`level_velocities_ned` (step 1).

    Call after the position; the initial condition carries no wind of its own.
    """
    _, v_ground = level_velocities_ned(airspeed_mps, heading_rad, wind_ned_mps)
    fdm[P.IC_PSI_RAD.name] = heading_rad
    for prop, v in zip(IC_VELOCITY_NED, v_ground.tolist()):
        fdm[prop.name] = v * FT_PER_M


def wind_for_trim(fdm, wind_ned_mps: Sequence[float]) -> None:
    """Put the wind where the trim keeps it: the gust channel (step 2)."""
    for wind, gust, w in zip(MEAN_WIND_NED, GUST_NED, wind_ned_mps):
        fdm[wind.name] = 0.0
        fdm[gust.name] = float(w) * FT_PER_M


def wind_after_trim(fdm, wind_ned_mps: Sequence[float]) -> None:
    """Move the wind from the gust channel to ``atmosphere/wind-*-fps`` (step 3); the total is unchanged.

    Also sets JSBSim's wind direction ``atmosphere/psiw-rad`` to W's (0 with
    no horizontal wind), by which its own turbulence models orient their
    components: JSBSim derives it only while the north wind is not zero, so
    a wind due east or west, or still air, would keep whatever rounding the
    initial condition's wind (1e-14 ft/s) left there.
    """
    w_fps = [float(w) * FT_PER_M for w in wind_ned_mps]
    psi = math.atan2(w_fps[1], w_fps[0]) if (w_fps[0] or w_fps[1]) else 0.0
    for wind, gust, w in zip(MEAN_WIND_NED, GUST_NED, w_fps):
        fdm[wind.name] = w
        fdm[gust.name] = 0.0
    fdm[P.WIND_PSI_RAD.name] = psi + 2.0 * math.pi if psi < 0.0 else psi     # JSBSim's range, [0, 2 pi)
    for wind, w in zip(MEAN_WIND_NED, w_fps):     # writing the direction rewrote them from the magnitude
        fdm[wind.name] = w


def air_velocity_ned(fdm) -> np.ndarray:
    """The air-relative velocity JSBSim reports (true airspeed, alpha, beta, attitude), NED, m/s."""
    v_w = np.array([P.VTAS_FPS.to_si(fdm[P.VTAS_FPS.name]), 0.0, 0.0])
    R_b_from_w = R_w_from_b(fdm[P.ALPHA_RAD.name], fdm[P.BETA_RAD.name]).T
    R_ned_from_b = R_b_from_ned(fdm[P.PHI_RAD.name], fdm[P.THETA_RAD.name], fdm[P.PSI_RAD.name]).T
    return R_ned_from_b @ (R_b_from_w @ v_w)


def check_trimmed_in_wind(fdm, name: str, airspeed_mps: float, wind_ned_mps: Sequence[float],
                          tol_mps: float = TRIM_CHECK_TOL_MPS) -> None:
    """RunFault unless the trimmed ``fdm`` flies at ``airspeed_mps`` in the wind (step 4)."""
    W = np.asarray(wind_ned_mps, dtype=float)
    held_fps = [fdm[p.name] for p in MEAN_WIND_NED]
    gust_fps = [fdm[p.name] for p in GUST_NED]
    v_ground = np.array([fdm[p.name] * M_PER_FT for p in (P.V_NORTH_FPS, P.V_EAST_FPS, P.V_DOWN_FPS)])
    v_air = air_velocity_ned(fdm)
    tas = P.VTAS_FPS.to_si(fdm[P.VTAS_FPS.name])
    if held_fps != [float(w) * FT_PER_M for w in W] or any(gust_fps):      # written exactly
        raise RunFault(f"trim in the wind failed for aircraft {name!r}: JSBSim holds the wind "
                       f"{[round(w * M_PER_FT, 3) for w in held_fps]} m/s (gust "
                       f"{[round(g * M_PER_FT, 3) for g in gust_fps]}), not {W.tolist()}", 0.0)
    if abs(tas - airspeed_mps) > tol_mps or np.abs(v_ground - W - v_air).max() > tol_mps:
        raise RunFault(f"trim in the wind failed for aircraft {name!r}: true airspeed {tas:.3f} m/s "
                       f"(wanted {airspeed_mps:.3f}), ground velocity - wind - air velocity "
                       f"{np.round(v_ground - W - v_air, 4).tolist()} m/s", 0.0)


def path_velocities_ned(airspeed_mps: float, track_rad: float, flight_path_rad: float,
                        wind_ned_mps: Sequence[float]) -> tuple[np.ndarray, np.ndarray, float]:
    """Air-relative and ground velocity of straight flight along a ground path in a wind.

    The ground velocity points along the path: track ``track_rad`` (true,
    from north), flight-path angle ``flight_path_rad`` over the ground (> 0
    climbs; a 3 deg glide slope is -3 deg), so ``v_ground = s u`` with
    ``u = (cos g cos chi, cos g sin chi, -sin g)``; its length s is the
    root of ``|s u - W| = V`` (V = ``airspeed_mps``, W the wind, NED m/s):

        s = u.W + sqrt((u.W)^2 - |W|^2 + V^2)

    The aircraft heads along the horizontal part of ``v_air = v_ground - W``
    (it crabs into a crosswind, no sideslip).  Returns (v_air, v_ground),
    each NED (3,), m/s, and that heading, rad in [0, 2 pi).  InputError when
    the wind is too strong to fly the path at V.  With no wind and a level
    path this is :func:`level_velocities_ned` (heading = track).
    """
    W = np.asarray(wind_ned_mps, dtype=float)
    if W.shape != (3,) or not np.all(np.isfinite(W)):
        raise InputError(f"wind_ned_mps: must be 3 finite numbers, got {wind_ned_mps!r}")
    cg = math.cos(flight_path_rad)
    u = np.array([cg * math.cos(track_rad), cg * math.sin(track_rad), -math.sin(flight_path_rad)])
    uw = float(u @ W)
    disc = uw * uw - float(W @ W) + airspeed_mps * airspeed_mps
    s = uw + math.sqrt(disc) if disc >= 0.0 else -1.0
    v_ground = s * u
    v_air = v_ground - W
    if not s > 0.0 or math.hypot(v_air[0], v_air[1]) < 0.5 * airspeed_mps:
        raise InputError(f"wind_ned_mps: a wind of {np.round(W, 2).tolist()} m/s cannot be flown along "
                         f"track {math.degrees(track_rad):.1f} deg at {math.degrees(flight_path_rad):.1f} deg "
                         f"and {airspeed_mps:g} m/s true airspeed")
    heading = math.atan2(v_air[1], v_air[0]) % (2.0 * math.pi)
    return v_air, v_ground, heading


def set_ic_on_path(fdm, airspeed_mps: float, track_rad: float, flight_path_rad: float,
                   wind_ned_mps: Sequence[float]) -> float:
    """Write the initial heading and ground velocity of :func:`path_velocities_ned`; returns the heading.

    Call after the position; the initial condition carries no wind of its own
    (the wind goes into the gust channel for the trim, as in level flight).
    """
    _, v_ground, heading = path_velocities_ned(airspeed_mps, track_rad, flight_path_rad, wind_ned_mps)
    fdm[P.IC_PSI_RAD.name] = heading
    for prop, v in zip(IC_VELOCITY_NED, v_ground.tolist()):
        fdm[prop.name] = v * FT_PER_M
    return heading
