"""The severity of a scenario's encounter, as a run computes it (``[encounter]``, :mod:`jsbsim_wake.encounter`).

:func:`build_run_severity` identifies the follower's roll authority from its
JSBSim model at the run's trim point (flaps, gear and mass as flown) and
makes the compiled accumulator (:class:`~jsbsim_wake.metrics.severity.SeverityAccumulator`);
the loop updates it once per step from the telemetry, after the step's
states are read.  At the end, :meth:`RunSeverity.encounters` are the
figures (the summary's), and :meth:`RunSeverity.messages` the closing
messages of ``/aircraft/<follower>/severity``.  The roll authority and the
thresholds go into the run's metadata, so that ``inspect`` recomputes the
same figures from the recorded states.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from jsbsim_wake.control.signals import TrimPoint
from jsbsim_wake.encounter import EncounterConfig
from jsbsim_wake.jsbsim_io.configuration import Gear
from jsbsim_wake.jsbsim_io.roll_authority import condition_from_trim, identify_roll_authority
from jsbsim_wake.metrics.roll_control import RollAuthority
from jsbsim_wake.metrics.severity import EncounterSeverity, ReferenceMode, SeverityAccumulator
from jsbsim_wake.record import severity as rec
from jsbsim_wake.scenario import Scenario


class RunSeverity:
    """The accumulator of one run's follower and what it reports."""

    def __init__(self, config: EncounterConfig, names: tuple[str, ...], authority: RollAuthority,
                 spans_m: Mapping[str, float], dt_s: float) -> None:
        self.config = config
        self.authorities = {config.follower: authority}
        # the undisturbed path: the commanded station (a guided follower's is its path, control.guidance)
        self.accumulator = SeverityAccumulator(names, [config.follower], self.authorities, spans_m,
                                               config.thresholds, dt_s, ReferenceMode.COMMAND)

    def update(self, rows: np.ndarray, pairs: np.ndarray) -> None:
        self.accumulator.update(rows, pairs)

    def bind(self, rows: np.ndarray, pairs: np.ndarray) -> Callable[[], None]:
        """The loop's per-step call over its telemetry arrays (compiled now, before the loop)."""
        return self.accumulator.bind(rows, pairs)

    def encounters(self) -> list[EncounterSeverity]:
        """The follower's pairs (only the configured generator's, if one is given)."""
        return [e for e in self.accumulator.encounters()
                if self.config.generator is None or e.generator == self.config.generator]

    def metadata(self) -> dict[str, str]:
        return rec.severity_metadata(self.authorities, self.config.thresholds)

    def messages(self, start_time_ns: int) -> list[dict]:
        """The closing messages for the recorder (:meth:`~jsbsim_wake.record.recorder.Recorder.finish`)."""
        schema = rec.schema_text().decode()
        return [{"topic": rec.severity_topic(e.follower), "schema_name": rec.SCHEMA_NAME,
                 "schema_encoding": "jsonschema", "schema_text": schema, "message_encoding": rec.MESSAGE_ENCODING,
                 "t_s": e.t_s, "data": rec.encode_message(e, start_time_ns).decode()}
                for e in self.encounters()]


def build_run_severity(scenario: Scenario, trims: Mapping[str, TrimPoint], spans_m: Mapping[str, float],
                       user_dir=None, verbose: bool = False) -> RunSeverity | None:
    """The run's severity (None without ``[encounter]``); RunFault if the follower's probe trim fails."""
    config = scenario.encounter
    if config is None:
        return None
    a = next(a for a in scenario.aircraft if a.name == config.follower)
    cfg = a.configuration
    condition = condition_from_trim(trims[a.name], flaps_norm=cfg.flaps, gear_down=cfg.gear is Gear.DOWN,
                                    mass_kg=cfg.mass_kg)
    authority = identify_roll_authority(a.model, condition, user_dir=user_dir, verbose=verbose).authority
    return RunSeverity(config, tuple(x.name for x in scenario.aircraft), authority, spans_m, scenario.dt_s)


__all__ = ["RunSeverity", "build_run_severity"]
