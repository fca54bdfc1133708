"""Scenario table ``[encounter]``: which aircraft is the follower whose upset is measured, and the thresholds.

A scenario with this table gets the severity figures of its follower
(:mod:`jsbsim_wake.metrics.severity`) computed in the run, step by step, put
in the run's summary, recorded on ``/aircraft/<follower>/severity``
(schema ``jsbsim_wake.EncounterSeverity``, one message per generator at the
end of the run) and recomputed by ``inspect`` from the recorded states.

Keys (TOML)::

    [encounter]
    follower = "follower"          # required: an aircraft of the scenario
    generator = "heavy"            # optional: report only this generator's pair (default: every one ahead)
      [encounter.thresholds]       # optional: SeverityThresholds (bank_deg, rcr, delta_n_z_g, ...)
      rcr = 0.2

The follower's roll authority (the RCR's denominator and its roll damping)
is identified from its JSBSim model at the run's trim point, in its flap,
gear and mass configuration (:mod:`jsbsim_wake.jsbsim_io.roll_authority`).
The altitude loss is measured against the undisturbed path: the path the
guidance flies (approach, departure, crossing track), or the commanded
station of a station keeper (:class:`~jsbsim_wake.metrics.severity.ReferenceMode`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from jsbsim_wake import validation as v
from jsbsim_wake.errors import InputError
from jsbsim_wake.metrics.severity import SeverityThresholds

_KEYS = ("follower", "generator", "thresholds")


@dataclass(frozen=True)
class EncounterConfig:
    """The ``[encounter]`` table (module docstring)."""

    follower: str
    generator: str | None = None
    thresholds: SeverityThresholds = field(default_factory=SeverityThresholds)


def parse_encounter(obj: Any, names: Sequence[str]) -> EncounterConfig:
    """The ``[encounter]`` table, its aircraft checked against the scenario's ``names``."""
    d = v.mapping(obj, "encounter")
    v.check_keys(d, "encounter", _KEYS)
    follower = v.string(v.get(d, "follower", "encounter"), "encounter.follower")
    if follower not in names:
        raise InputError(f"encounter.follower: {follower!r} is not an aircraft of the scenario ({', '.join(names)})")
    generator = None
    if "generator" in d:
        generator = v.string(d["generator"], "encounter.generator")
        if generator not in names or generator == follower:
            raise InputError(f"encounter.generator: {generator!r} is not another aircraft of the scenario "
                             f"({', '.join(n for n in names if n != follower)})")
    thresholds = SeverityThresholds.from_dict(d.get("thresholds", {}), "encounter.thresholds")
    return EncounterConfig(follower, generator, thresholds)


__all__ = ["EncounterConfig", "parse_encounter"]
