"""Trim one aircraft: its configuration, its engines, JSBSim's full trim in the mean wind, checked.

The project's one trim path (:class:`~jsbsim_wake.sim.engine.CoSimulation`
trims every aircraft of a run through :func:`trim_aircraft`; the gain tuning
and the model tests use it too).  In order:

1. the mass (:func:`~.configuration.set_mass`, before ``run_ic``);
2. the initial velocity: level at a heading (:func:`~.wind.set_ic_level_in_wind`,
   the formation autopilots' trim), or along a ground path, a track and a
   flight-path angle over the ground, crabbed into the wind
   (:func:`~.wind.set_ic_on_path`: a glide slope, a climb-out, a crossing
   track);
3. ``run_ic``, the engines (:func:`~.configuration.start_engines`), the flap and
   gear levers (:func:`~.configuration.set_levers`), the wind into the gust
   channel (:func:`~.wind.wind_for_trim`), one step;
4. ``simulation/do_simple_trim = 1`` (JSBSim's full trim: throttle, pitch,
   roll and yaw trim, angle of attack, bank);
5. the wind into ``atmosphere/wind-*-fps`` and the trimmed state checked
   (:func:`~.wind.wind_after_trim`, :func:`~.wind.check_trimmed_in_wind`).

A trim that fails is a :class:`~jsbsim_wake.errors.RunFault` naming the
aircraft, model, airspeed, height, configuration and JSBSim's reason.
Measured trims of the bundled models (flaps, gear, speeds, weights): README,
"Approach and departure", and ``tests/test_trim_configurations.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.jsbsim_io.configuration import (AircraftConfiguration, set_levers, set_mass,
                                                 start_engines)
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.jsbsim_io.wind import (check_trimmed_in_wind, level_velocities_ned, path_velocities_ned,
                                        set_ic_level_in_wind, set_ic_on_path, wind_after_trim,
                                        wind_for_trim)
from jsbsim_wake.units import MPS_PER_KT


@dataclass(frozen=True)
class TrimTarget:
    """The steady flight to trim for.

    ``track_rad`` None: level at ``heading_rad`` (the ground track follows
    from the wind).  Otherwise straight along the ground track
    ``track_rad`` at the flight-path angle ``flight_path_rad`` over the
    ground (> 0 climbs), the heading crabbed into the wind.
    """

    airspeed_mps: float                 #: true airspeed, m/s
    heading_rad: float = 0.0            #: true heading of level flight, rad
    track_rad: float | None = None      #: true ground track of a path, rad
    flight_path_rad: float = 0.0        #: flight-path angle over the ground, rad (path only)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.airspeed_mps) and self.airspeed_mps > 0.0):
            raise InputError(f"airspeed_mps: must be > 0, got {self.airspeed_mps!r}")
        if self.track_rad is None and self.flight_path_rad != 0.0:
            raise InputError("flight_path_rad: a climb or descent needs a ground track (track_rad)")
        if not abs(self.flight_path_rad) < math.radians(30.0):
            raise InputError(f"flight_path_rad: must be within 30 deg, got {math.degrees(self.flight_path_rad):g} deg")

    def check_wind(self, wind_ned_mps: Sequence[float]) -> None:
        """InputError if the wind cannot be flown so (before anything runs)."""
        if self.track_rad is None:
            level_velocities_ned(self.airspeed_mps, self.heading_rad, wind_ned_mps)
        else:
            path_velocities_ned(self.airspeed_mps, self.track_rad, self.flight_path_rad, wind_ned_mps)


def describe(target: TrimTarget, config: AircraftConfiguration, height_m: float) -> str:
    """``"B747 at 82.3 m/s (160 kt), 610 m, -3.0 deg, flaps 0.50, gear down"``-style words (no model)."""
    words = f"{target.airspeed_mps:.1f} m/s ({target.airspeed_mps / MPS_PER_KT:.0f} kt), {height_m:.0f} m"
    if target.flight_path_rad:
        words += f", {math.degrees(target.flight_path_rad):+.1f} deg"
    if not config.is_default:
        words += f", flaps {config.flaps:.2f}, gear {config.gear.value}"
        if config.mass_kg is not None:
            words += f", {config.mass_kg / 1000.0:.1f} t"
    return words


def trim_aircraft(fdm, name: str, model: str, n_engines: int, target: TrimTarget,
                  wind_ned_mps: Sequence[float], config: AircraftConfiguration = AircraftConfiguration(),
                  *, height_m: float = math.nan, verbose: bool = False) -> None:
    """Configure, start and trim ``fdm`` (position already set) for ``target`` in the wind (module docstring).

    ``height_m`` only names the height in the failure message.  Raises
    :class:`RunFault` if JSBSim's trim fails or the trimmed state is not the
    one asked for.
    """
    wind = [float(w) for w in wind_ned_mps]
    if config.mass_kg is not None:
        set_mass(fdm, config.mass_kg)
    if target.track_rad is None:
        set_ic_level_in_wind(fdm, target.airspeed_mps, target.heading_rad, wind)
    else:
        set_ic_on_path(fdm, target.airspeed_mps, target.track_rad, target.flight_path_rad, wind)
    with captured_fds(verbose) as out:
        fdm.run_ic()
        start_engines(fdm, n_engines)
        set_levers(fdm, config)
        wind_for_trim(fdm, wind)
        fdm.run()
        try:
            fdm[P.DO_SIMPLE_TRIM.name] = 1
            ok = True
        except RuntimeError:
            ok = False
    if not ok or fdm[P.TRIM_COMPLETED.name] != 1:
        why = _jsbsim_reason(out.last_line())
        raise RunFault(f"trim failed for aircraft {name!r} ({model} at "
                       f"{describe(target, config, height_m)}{'; ' + why if why else ''})", 0.0)
    wind_after_trim(fdm, wind)
    check_trimmed_in_wind(fdm, name, target.airspeed_mps, wind)


def _jsbsim_reason(line: str) -> str:
    """JSBSim's last words on a failed trim ("wdot doesn't appear to be trimmable"), trimmed."""
    text = line.strip().removeprefix("Sorry, ").strip()
    return text if "trim" in text.lower() else ""


__all__ = ["TrimTarget", "describe", "trim_aircraft"]
