"""Autopilots for scripted formation and refuelling runs.

One compiled kernel flies every aircraft (:func:`~.kernel.autopilot_step`),
on SI values (radians, metres, seconds) read from one telemetry row per
aircraft (:class:`jsbsim_wake.telemetry.AC`), in two roles
(:class:`~.layout.RoleCode`):

* leader -- holds airspeed and altitude and either a heading, a turn rate or
  a bank angle (:class:`~.signals.LeaderCommand`, packed into
  :class:`~.layout.CMD` by :func:`~.pack.pack_leader_command`);
* trailer -- holds a position commanded relative to its leader, in the
  leader's heading frame (x behind, y right, z down), with the commanded
  rate as feed-forward.

Both give normalised surface and throttle commands for ``fcs/*-cmd-norm``
(:class:`~.layout.CTL`; :class:`~.signals.Controls` as a value) around a
:class:`~.signals.TrimPoint` captured after JSBSim's trim
(:func:`~.trim.capture_trim`).  Gains are data: one TOML file per aircraft in
``gains/``, read by :func:`~.gains.load_gains` and packed by
:func:`~.pack.pack_gains`.  Array layouts: :mod:`~.layout`.
"""

from __future__ import annotations

from jsbsim_wake.control.gains import AircraftGains, load_gains
from jsbsim_wake.control.signals import Controls, LeaderCommand, TrimPoint

__all__ = ["AircraftGains", "Controls", "LeaderCommand", "TrimPoint", "load_gains"]
