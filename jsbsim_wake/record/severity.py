"""The severity topic (``jsbsim_wake.EncounterSeverity``) and the figures recomputed from a recorded run.

Topic design.  ``/aircraft/<follower>/severity``, schema
``jsbsim_wake.EncounterSeverity`` (JSON Schema in ``jsbsim_wake/schemas``,
message encoding ``json``: a few messages per run, with strings and nulls),
one message per follower-generator pair: at the end of the run (and, if the
run loop chooses, periodically, each message then covering the run so far;
``t_s`` says up to when).  Its fields are those of
:meth:`jsbsim_wake.metrics.severity.EncounterSeverity.as_dict`, NaN written
as null, stamped like every data topic (run start + t_s).

The follower's roll authority, which the RCR needs, goes into the run
metadata under :data:`ROLL_AUTHORITY_METADATA_KEY` (JSON: follower name ->
:meth:`~jsbsim_wake.metrics.roll_control.RollAuthority.as_dict`), so that a
recording can be re-evaluated with other thresholds.

Recomputation.  :func:`recompute_severity` reads the follower's recorded
state, wake and autopilot topics with the project's reader
(:func:`~jsbsim_wake.record.reader.load_run`) and evaluates the vectorised
definitions of :mod:`jsbsim_wake.metrics.severity` on them: the independent
check of the figures the run computes step by step.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader

from jsbsim_wake.errors import InputError
from jsbsim_wake.metrics.roll_control import RollAuthority
from jsbsim_wake.metrics.severity import (EncounterSeverity, EncounterStates, PairFigures, ReferenceMode, SeverityFigures,
                                          SeverityThresholds, load_factor_z, pair_figures, severity_figures)
from jsbsim_wake.record.reader import Run
from jsbsim_wake.record.topics import AircraftTopic, generator_column
from jsbsim_wake.telemetry import PAIR

SCHEMA_NAME = "jsbsim_wake.EncounterSeverity"
#: The last part of the topic, ``/aircraft/<follower>/severity``.
TOPIC_KIND = "severity"
MESSAGE_ENCODING = "json"
#: Run-metadata key of the followers' roll authorities (JSON object: name -> RollAuthority.as_dict()).
ROLL_AUTHORITY_METADATA_KEY = "roll_authority"
#: Run-metadata key of the thresholds the run used (JSON object: SeverityThresholds.as_dict()).
SEVERITY_THRESHOLDS_METADATA_KEY = "severity_thresholds"


def severity_topic(follower: str) -> str:
    """``/aircraft/<follower>/severity``."""
    return f"/aircraft/{follower}/{TOPIC_KIND}"


def schema_text() -> bytes:
    """The JSON Schema (what goes into the MCAP Schema record, encoding ``jsonschema``)."""
    return resources.files("jsbsim_wake").joinpath("schemas", f"{SCHEMA_NAME}.json").read_bytes()


def _null_nan(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _null_nan(x) for k, x in value.items()}
    return value


def message_dict(encounter: EncounterSeverity, start_time_ns: int) -> dict[str, Any]:
    """The message of one pair: stamped run start + t_s, NaN as None."""
    sec, nsec = divmod(int(start_time_ns) + int(round(encounter.t_s * 1e9)), 1_000_000_000)
    return {"timestamp": {"sec": sec, "nsec": nsec}, **_null_nan(encounter.as_dict())}


def encode_message(encounter: EncounterSeverity, start_time_ns: int) -> bytes:
    """The JSON body of :func:`message_dict`."""
    return json.dumps(message_dict(encounter, start_time_ns), allow_nan=False).encode()


def read_severity_messages(path: str | Path) -> list[dict[str, Any]]:
    """Every ``/aircraft/*/severity`` message of an MCAP file, decoded, in log-time order."""
    out = []
    with Path(path).open("rb") as stream:
        for schema, channel, message in make_reader(stream).iter_messages(log_time_order=True):
            if channel.topic.startswith("/aircraft/") and channel.topic.endswith(f"/{TOPIC_KIND}"):
                if schema is None or schema.name != SCHEMA_NAME or channel.message_encoding != MESSAGE_ENCODING:
                    raise InputError(f"{path}: {channel.topic} is not a {SCHEMA_NAME} JSON channel")
                out.append(json.loads(message.data))
    return out


# ====================================================================== recomputation
def recorded_authorities(run: Run) -> dict[str, RollAuthority]:
    """The roll authorities in the run metadata ({} when the run recorded none)."""
    text = run.metadata.get(ROLL_AUTHORITY_METADATA_KEY)
    if text is None:
        return {}
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{run.path}: metadata {ROLL_AUTHORITY_METADATA_KEY}: not JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{run.path}: metadata {ROLL_AUTHORITY_METADATA_KEY}: must be an object")
    return {name: RollAuthority.from_dict(values, f"{ROLL_AUTHORITY_METADATA_KEY}.{name}")
            for name, values in doc.items()}


def recorded_thresholds(run: Run) -> SeverityThresholds:
    """The thresholds in the run metadata (the defaults when the run recorded none)."""
    text = run.metadata.get(SEVERITY_THRESHOLDS_METADATA_KEY)
    if text is None:
        return SeverityThresholds()
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{run.path}: metadata {SEVERITY_THRESHOLDS_METADATA_KEY}: not JSON ({exc})") from None
    return SeverityThresholds.from_dict(doc, f"{run.path}: metadata {SEVERITY_THRESHOLDS_METADATA_KEY}")


def severity_metadata(authorities: Mapping[str, RollAuthority], thresholds: SeverityThresholds) -> dict[str, str]:
    """The run-metadata entries (for :class:`~jsbsim_wake.record.metadata.RunMetadata` ``extra``) that let a
    recording be re-evaluated: the roll authorities and the thresholds."""
    return {ROLL_AUTHORITY_METADATA_KEY: json.dumps({k: a.as_dict() for k, a in authorities.items()}),
            SEVERITY_THRESHOLDS_METADATA_KEY: json.dumps(thresholds.as_dict())}


def sample_interval_s(run: Run) -> float:
    """The interval between recorded rows, s (1 / record_rate_hz, else the step)."""
    rate = float(run.metadata.get("record_rate_hz", "nan"))
    return 1.0 / rate if math.isfinite(rate) and rate > 0 else run.dt_s


class FollowerSeries:
    """The recorded columns one follower's figures need, cut to the rows every topic has (SI)."""

    def __init__(self, run: Run, name: str) -> None:
        state = run.topic(name, AircraftTopic.STATE)
        wake = run.topic(name, AircraftTopic.WAKE)
        if not state or not wake:
            raise InputError(f"{run.path}: no state or wake topic for aircraft {name!r}")
        autopilot = run.topic(name, AircraftTopic.AUTOPILOT)
        n = min([state["t_s"].size, wake["t_s"].size] + ([autopilot["t_s"].size] if autopilot else []))
        if n and (wake["t_s"][:n] != state["t_s"][:n]).any():
            raise InputError(f"{run.path}: the state and wake rows of {name!r} are not the same steps")
        self.name = name
        self.t_s = state["t_s"][:n]
        self.phi_rad, self.theta_rad, self.psi_rad = (state[k][:n] for k in ("phi_rad", "theta_rad", "psi_rad"))
        self.p_rad_s = state["p_rad_s"][:n]
        self.v_ned_mps = np.stack([state[f"v{a}_mps"][:n] for a in "ned"], axis=-1)
        self.height_m = state["alt_m"][:n]
        self.airspeed_mps = state["vtas_mps"][:n]
        self.p_eff_rad_s = wake["p_eff_rad_s"][:n]
        self.rel_z_m = autopilot["rel_z_m"][:n] if autopilot else np.full(n, np.nan)
        self.cmd_z_m = autopilot["cmd_z_m"][:n] if autopilot else np.full(n, np.nan)
        self._wake = wake
        self._n = n

    def filament_distance_m(self, generator: str) -> np.ndarray:
        return self._wake[generator_column(generator, PAIR.FILAMENT_DIST_M)][: self._n]

    def command_height_m(self) -> np.ndarray:
        """The commanded path's height: h + (rel_z - cmd_z) (leader heading frame, z down), m."""
        return self.height_m + (self.rel_z_m - self.cmd_z_m)


def recompute_severity(run: Run, *, authorities: Mapping[str, RollAuthority] | None = None,
                       thresholds: SeverityThresholds = SeverityThresholds(),
                       followers: Sequence[str] | None = None,
                       reference: ReferenceMode | Run = ReferenceMode.COMMAND) -> list[EncounterSeverity]:
    """The encounters of a recorded run, from its recorded states (module docstring).

    authorities: follower -> roll authority (None: the run metadata's).  followers: default
    every trailer.  reference: ``COMMAND`` (the autopilot's commanded path), ``NONE``, or
    another recording of the same scenario flown undisturbed (``run --no-wake``): its
    heights, bank, roll rate and load factor, at the same recorded times, are the reference.
    Returns one :class:`EncounterSeverity` per (follower, generator ever ahead of it).
    """
    authorities = recorded_authorities(run) if authorities is None else dict(authorities)
    names = [n for n, k in zip(run.names, run.leader_index) if k >= 0] if followers is None else list(followers)
    dt = sample_interval_s(run)
    out = []
    for name in names:
        if name not in run.names:
            raise InputError(f"{run.path}: no aircraft named {name!r} (aircraft: {', '.join(run.names)})")
        authority = authorities.get(name)
        if authority is None:
            raise InputError(f"{run.path}: no roll authority for {name!r} (not in the run metadata; pass authorities)")
        span = run.span_m(name)
        if span is None:
            raise InputError(f"{run.path}: no span recorded for {name!r}")
        s = FollowerSeries(run, name)
        mode, kwargs = _reference(run, s, reference)
        states = EncounterStates(s.t_s, s.phi_rad, s.theta_rad, s.psi_rad, s.p_rad_s, s.v_ned_mps, s.height_m,
                                 s.p_eff_rad_s, s.airspeed_mps)
        figures = severity_figures(states, authority, thresholds, dt, **kwargs)
        figures = SeverityFigures(**figures.as_dict())
        for generator in run.names:
            if generator == name:
                continue
            pair = pair_figures(s.t_s, s.filament_distance_m(generator), span, thresholds, dt)
            if not math.isfinite(float(pair.min_distance_m)):
                continue
            out.append(EncounterSeverity(name, generator, figures.end_s, figures, PairFigures(**pair.as_dict()),
                                         thresholds, authority, mode))
    return out


def _reference(run: Run, s: FollowerSeries, reference: ReferenceMode | Run) -> tuple[ReferenceMode, dict]:
    if isinstance(reference, Run):
        solo = FollowerSeries(reference, s.name)
        if solo.t_s.size < s.t_s.size or (solo.t_s[: s.t_s.size] != s.t_s).any():
            raise InputError(f"{reference.path}: the reference run does not cover {run.path}'s recorded times "
                             f"for {s.name!r}")
        k = s.t_s.size
        n_z = load_factor_z(solo.t_s[:k], solo.v_ned_mps[:k], solo.phi_rad[:k], solo.theta_rad[:k], solo.psi_rad[:k])
        return ReferenceMode.PATH, {"reference_height_m": solo.height_m[:k], "n_z_ref": n_z,
                                    "phi_ref_rad": solo.phi_rad[:k], "p_ref_rad_s": solo.p_rad_s[:k]}
    mode = ReferenceMode(reference)
    if mode is ReferenceMode.COMMAND:
        return mode, {"reference_height_m": s.command_height_m()}
    if mode is ReferenceMode.NONE:
        return mode, {}
    raise InputError("reference: PATH needs the reference run itself (pass the loaded Run)")


def summary_rows(encounters: Iterable[EncounterSeverity]) -> list[dict[str, Any]]:
    """JSON-ready rows (NaN as None) of :meth:`EncounterSeverity.as_dict` (for ``inspect --json``)."""
    return [_null_nan(e.as_dict()) for e in encounters]


def text_lines(encounters: Iterable[EncounterSeverity]) -> list[str]:
    """One line per pair for a text summary (degrees and g for reading; '-' where undefined)."""

    def num(x: float, fmt: str, unit: str, scale: float = 1.0) -> str:
        return f"{x * scale:{fmt}} {unit}" if math.isfinite(x) else "-"

    lines = []
    for e in encounters:
        f, p, flags = e.figures, e.pair, e.exceeds
        over = [k for k, flag in flags.items() if flag]
        lines.append(
            f"{e.follower} behind {e.generator}: peak RCR {num(f.peak_rcr, '.3f', '')}at "
            f"{num(f.t_peak_rcr_s, '.2f', 's')}, in the encounter {num(f.time_in_encounter_s, '.2f', 's')}, "
            f"bank {num(f.peak_bank_rad, '.1f', 'deg', 180.0 / math.pi)}, roll rate "
            f"{num(f.peak_roll_rate_rad_s, '.1f', 'deg/s', 180.0 / math.pi)}, load factor "
            f"{num(f.peak_delta_n_z, '+.3f', 'g')}, altitude loss {num(f.altitude_loss_m, '.2f', 'm')}, "
            f"closest {num(p.min_distance_m, '.1f', 'm')}; above threshold: {', '.join(over) if over else 'none'}")
    return lines


__all__ = ["FollowerSeries", "MESSAGE_ENCODING", "ROLL_AUTHORITY_METADATA_KEY", "SCHEMA_NAME",
           "SEVERITY_THRESHOLDS_METADATA_KEY", "TOPIC_KIND", "encode_message", "message_dict",
           "read_severity_messages", "recompute_severity", "recorded_authorities", "recorded_thresholds",
           "sample_interval_s", "schema_text", "severity_metadata", "severity_topic", "summary_rows", "text_lines"]
