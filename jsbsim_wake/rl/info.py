"""What an environment's ``info`` dict holds: :class:`InfoLevel` (the environments' ``info=`` keyword).

``"full"`` (the default): everything a single environment's user inspects at
every step (the environments' docstrings list the keys): the reason, the
termination, the observation in SI units, the station error and its RMS,
the reward's terms by name, the built-in autopilot's and the flown
controls.  About a dozen entries, three of them arrays and one a nested
dict.

``"slim"``: for vectorised training, where the info dict of every
environment crosses a pipe each step (pickled) and Gymnasium's vector
environments merge it key by key into per-key arrays (a nested dict is
merged recursively, with a mask array per key).  Only floats at every step:

* ``t_s`` (simulation time, s), ``station_error_m`` (|e|, m),
  ``rms_error_m`` (RMS of |e| over the episode's steps so far, m);

and, only at the step that ends an episode (terminated or truncated):

* ``termination`` (None when the episode ran its duration, else the
  :class:`~jsbsim_wake.rl.termination.Termination` value) and ``reason``
  (the run's stated reason);

at reset, also ``start`` (the start offset drawn, as in the full info).
These are what :mod:`~jsbsim_wake.rl.evaluate` and a training monitor
(Stable-Baselines3's ``Monitor(info_keywords=("rms_error_m",
"termination"))``) read.  The full dict stays the default: a single
environment pays ~10 microseconds for it, against ~1 ms for the step.
"""

from __future__ import annotations

from enum import Enum

from jsbsim_wake.errors import InputError


class InfoLevel(str, Enum):
    """How much an environment's ``info`` holds (see the module docstring)."""

    FULL = "full"       #: every key, at every step (the default)
    SLIM = "slim"       #: three floats per step; the termination and reason when the episode ends

    @classmethod
    def coerce(cls, value: "InfoLevel | str") -> "InfoLevel":
        """An InfoLevel from itself or its value; InputError naming the keyword otherwise."""
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            raise InputError(f"info: must be one of {', '.join(m.value for m in cls)}, got {value!r}") from None
