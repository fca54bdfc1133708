"""Load a run file into per-topic numpy columns (the analysis API).

:func:`load_run` reads a finished file through its summary (the seeking path
of the mcap library) and falls back to reading the file front to back (the
streaming path) when there is no summary, i.e. the writer was killed: every
complete chunk is recovered and the run is reported ``complete=False``.

The data topics are decoded by their channel's message encoding: ``cdr``
(the layouts of :mod:`~jsbsim_wake.record.cdr`, read with ``np.frombuffer``:
exact, NaN kept) or ``json`` (files recorded before the CDR encoding, where a
NaN field was left out).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Footer, Message, Metadata
from mcap.stream_reader import StreamReader

from jsbsim_wake.errors import InputError
from jsbsim_wake.record import cdr
from jsbsim_wake.record.mcap_file import MAGIC as _MAGIC
from jsbsim_wake.record.topics import (
    AUTOPILOT_COLUMNS,
    EVENTS_TOPIC,
    GENERATOR_COLUMNS,
    RUN_METADATA_NAME,
    SOLO_COLUMNS,
    STATE_COLUMNS,
    STATUS_METADATA_NAME,
    WAKE_COLUMNS,
    AircraftTopic,
    aircraft_topic,
    field_name,
    generator_column,
)
Columns = dict[str, np.ndarray]


class ReadMode(Enum):
    """How :func:`load_run` reads the file."""

    AUTO = "auto"            #: seeking when the file has a summary, else streaming
    SEEKING = "seeking"      #: through the summary and chunk indexes only (finished files)
    STREAMING = "streaming"  #: front to back, stopping at the first broken record


@dataclass(frozen=True)
class Run:
    """A loaded run.  Angles rad, SI units, NED relative to the VL origin (as recorded).

    ``columns[topic][field]`` is a 1-D array, one entry per message of that
    topic; NaN where a field was not defined.  Loaded topics: every
    ``/aircraft/<name>/{state,wake,autopilot}``, ``/aircraft/<name>/solo``
    when the run flew a solo run (:mod:`jsbsim_wake.sim.solo`; files without
    one, and every file written before it, have no such topic) and
    ``/events``; the scene topics are counted only.
    """

    path: Path
    complete: bool
    status: str                      #: finish reason ("" when the file has none)
    metadata: dict[str, str]         #: the run metadata record
    names: tuple[str, ...]
    roles: tuple[str, ...]
    leader_index: tuple[int, ...]
    counts: dict[str, int]           #: message count of every topic
    columns: dict[str, Columns] = field(repr=False)
    status_record: dict[str, str] = field(default_factory=dict)   #: the final status record ({} if cut off)

    def topic(self, name: str, kind: AircraftTopic) -> Columns:
        """Columns of aircraft ``name``'s ``kind`` topic (empty dict when absent)."""
        return self.columns.get(aircraft_topic(name, kind), {})

    @property
    def events(self) -> Columns:
        """``t_s``, ``level`` and ``message`` (object array) of ``/events``, in time order."""
        return self.columns.get(EVENTS_TOPIC, {})

    @property
    def scenario_name(self) -> str:
        return self.metadata.get("scenario_name", "")

    @property
    def dt_s(self) -> float:
        return float(self.metadata.get("dt_s", "nan"))

    @property
    def duration_s(self) -> float:
        """Simulated time covered by the recorded state rows, s."""
        t = self.topic(self.names[0], AircraftTopic.STATE).get("t_s") if self.names else None
        if t is None or t.size == 0:
            return 0.0
        return float(t[-1] - t[0])

    @property
    def rows(self) -> int:
        """Recorded steps that every aircraft's state has (0: the run stopped before its first step)."""
        return min((self.topic(n, AircraftTopic.STATE).get("t_s", np.zeros(0)).size for n in self.names),
                   default=0)

    def phase_names(self, name: str) -> tuple[str, ...]:
        return tuple(json.loads(self.metadata.get("phase_names", "{}")).get(name, ()))

    def solo_reference(self, name: str) -> dict[str, float]:
        return dict(json.loads(self.metadata.get("solo_reference", "{}")).get(name, {}))

    @property
    def solo_run(self) -> str:
        """What the run's "against solo" is measured against (the run summary's ``solo`` line);
        "" in a file that was cut off or written before it was recorded."""
        return self.status_record.get("solo", "")

    @property
    def user_code(self) -> dict[str, dict[str, Any]]:
        """The aircraft flown by user code (as :attr:`jsbsim_wake.sim.summary.RunSummary.user_code`).

        From the final status when the file has one, else from the run
        metadata's scenario controllers (step counts None).  Files recorded
        before this was recorded give {}.
        """
        final = self.status_record.get("user_steps")
        if final is not None:
            return {str(k): dict(v) for k, v in json.loads(final).items()}
        controllers = json.loads(self.metadata.get("user_controllers", "{}"))
        return {str(k): {"controller": str(v), "controller_steps": None, "caller_steps": None}
                for k, v in controllers.items()}

    @property
    def steps(self) -> int | None:
        """Steps the run flew (from its final status; None when the file was cut off or is older)."""
        value = self.status_record.get("steps")
        return None if value is None else int(value)

    def span_m(self, name: str) -> float | None:
        value = json.loads(self.metadata.get("spans_m", "{}")).get(name)
        return None if value is None else float(value)


@dataclass
class _Raw:
    channels: dict[int, str] = field(default_factory=dict)
    encodings: dict[str, str] = field(default_factory=dict)  #: message encoding per topic
    bodies: dict[str, list[bytes]] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    has_summary: bool = False


#: The per-aircraft topics the reader decodes (the others, like the fixes, are counted only).
_DATA_KINDS = (AircraftTopic.STATE, AircraftTopic.WAKE, AircraftTopic.AUTOPILOT, AircraftTopic.SOLO)


def _wanted(topic: str) -> bool:
    """A topic whose messages are kept for decoding: ``/events`` and ``/aircraft/<name>/<data kind>``.

    Which names are the run's is known only from its metadata; other
    aircraft-like topics (a foreign file, a merged recording) are dropped later.
    """
    if topic == EVENTS_TOPIC:
        return True
    parts = topic.split("/")
    return (len(parts) == 4 and parts[0] == "" and parts[1] == "aircraft" and parts[2] != ""
            and parts[3] in {k.value for k in _DATA_KINDS})


def _read_seeking(stream: Any) -> _Raw:
    reader = SeekingReader(stream, validate_crcs=True)
    summary = reader.get_summary()
    if summary is None or summary.statistics is None:
        raise McapError("no summary")
    raw = _Raw(has_summary=True)
    for channel_id, channel in summary.channels.items():
        raw.channels[channel_id] = channel.topic
        raw.encodings[channel.topic] = channel.message_encoding
        raw.counts[channel.topic] = summary.statistics.channel_message_counts.get(channel_id, 0)
    for record in reader.iter_metadata():
        raw.metadata[record.name] = dict(record.metadata)
    wanted = [t for t in raw.counts if _wanted(t)]
    for _, channel, message in reader.iter_messages(topics=wanted, log_time_order=False):
        raw.bodies.setdefault(channel.topic, []).append(message.data)
    return raw


def _read_streaming(stream: Any) -> _Raw:
    raw = _Raw()
    try:
        for record in StreamReader(stream, validate_crcs=True).records:
            if isinstance(record, Message):
                topic = raw.channels.get(record.channel_id)
                if topic is None:
                    continue
                raw.counts[topic] = raw.counts.get(topic, 0) + 1
                if _wanted(topic):
                    raw.bodies.setdefault(topic, []).append(record.data)
            elif isinstance(record, Channel):
                raw.channels[record.id] = record.topic
                raw.encodings[record.topic] = record.message_encoding
                raw.counts.setdefault(record.topic, 0)
            elif isinstance(record, Metadata):
                raw.metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Footer):
                raw.has_summary = True
    except Exception:  # noqa: BLE001 - truncated or corrupt tail: any decoding error ends the read
        # A killed writer leaves a partial record at the end; what came before it is intact.
        pass
    return raw


def _numbers(messages: list[dict[str, Any]], key: str) -> np.ndarray:
    return np.array([m.get(key, math.nan) for m in messages], dtype=float)


def _records(topic: str, bodies: list[bytes], dtype: np.dtype) -> np.ndarray:
    """The messages of ``topic`` as records of ``dtype`` (every body exactly one record long)."""
    if any(len(b) != dtype.itemsize for b in bodies):
        raise InputError(f"{topic}: a CDR message does not have the layout of this run")
    records = np.frombuffer(b"".join(bodies), dtype=dtype)
    if records.size and (records["encapsulation"] != np.frombuffer(cdr.ENCAPSULATION, dtype=np.uint8)).any():
        raise InputError(f"{topic}: a CDR message does not start with the CDR_LE header")
    return records


def _value_columns(records: np.ndarray, values: tuple[Any, ...], field_of: Any = "values") -> Columns:
    table = records[field_of]
    return {field_name(c): table[:, j].copy() for j, c in enumerate(values)}


def _decode_cdr(topic: str, bodies: list[bytes], names: tuple[str, ...]) -> Columns:
    kind = AircraftTopic(topic.rsplit("/", 1)[1])
    if kind is AircraftTopic.STATE:
        return _value_columns(_records(topic, bodies, cdr.state_dtype()), cdr.STATE_VALUES)
    if kind is AircraftTopic.SOLO:
        return _value_columns(_records(topic, bodies, cdr.solo_dtype()), cdr.SOLO_VALUES)
    if kind is AircraftTopic.WAKE:
        me = topic.split("/")[2]
        generators = [gen for gen in names if gen != me]
        values = cdr.WAKE_VALUES
        legacy = cdr.wake_dtype(generators, cdr.LEGACY_WAKE_VALUES)
        if bodies and all(len(b) == legacy.itemsize for b in bodies):
            values = cdr.LEGACY_WAKE_VALUES       # a file from before the shared turbulence field
        records = _records(topic, bodies, cdr.wake_dtype(generators, values))
        columns = _value_columns(records, values)
        for c in cdr.WAKE_VALUES[len(values):]:
            columns[field_name(c)] = np.full(records.size, np.nan)
        for j, gen in enumerate(generators):
            if records.size and (records[f"{cdr.generator_field(j)}_name"] != gen.encode()).any():
                raise InputError(f"{topic}: generator {j} is not {gen!r}")
            table = records[cdr.generator_field(j)]
            for m, c in enumerate(GENERATOR_COLUMNS):
                columns[generator_column(gen, c)] = table[:, m].copy()
        return columns
    prefix = cdr.autopilot_dtype()
    records = _records(topic, [b[:prefix.itemsize] for b in bodies], prefix)
    columns = _value_columns(records, cdr.AUTOPILOT_VALUES)
    columns["phase"] = records["phase"].astype(np.int64)
    tails: dict[bytes, str] = {}  # few distinct phase names: decode each once
    for b in bodies:
        tail = b[prefix.itemsize:]
        if tail not in tails:
            tails[tail] = _cdr_string(topic, tail)
    columns["phase_name"] = np.array([tails[b[prefix.itemsize:]] for b in bodies], dtype=object)
    return columns


def _cdr_string(topic: str, data: bytes) -> str:
    """A CDR string that is all of ``data`` (uint32 length with the NUL, bytes, NUL)."""
    (length,) = struct.unpack_from("<I", data) if len(data) >= 4 else (0,)
    if length < 1 or len(data) != 4 + length or data[-1:] != b"\0":
        raise InputError(f"{topic}: a CDR message ends in a malformed string")
    return data[4:-1].decode()


def _decode(topic: str, bodies: list[bytes], names: tuple[str, ...], encoding: str) -> Columns:
    if encoding == cdr.MESSAGE_ENCODING:
        return _decode_cdr(topic, bodies, names)
    messages = [json.loads(b) for b in bodies]
    if topic == EVENTS_TOPIC:
        t_s = np.array([m["timestamp"]["sec"] + 1e-9 * m["timestamp"]["nsec"] for m in messages], dtype=float)
        order = np.argsort(t_s, kind="stable")
        return {
            "t_ns": np.array([m["timestamp"]["sec"] * 1_000_000_000 + m["timestamp"]["nsec"] for m in messages],
                             dtype=np.int64)[order],
            "level": np.array([m["level"] for m in messages], dtype=np.int64)[order],
            "message": np.array([m["message"] for m in messages], dtype=object)[order],
        }
    kind = AircraftTopic(topic.rsplit("/", 1)[1])
    if kind is AircraftTopic.STATE:
        return {field_name(c): _numbers(messages, field_name(c)) for c in STATE_COLUMNS}
    if kind is AircraftTopic.SOLO:
        return {field_name(c): _numbers(messages, field_name(c)) for c in SOLO_COLUMNS}
    if kind is AircraftTopic.WAKE:
        columns = {"t_s": _numbers(messages, "t_s")}
        columns.update({field_name(c): _numbers(messages, field_name(c)) for c in WAKE_COLUMNS})
        me = topic.split("/")[2]
        for gen in names:
            if gen == me:
                continue
            entries = [next((g for g in m["generators"] if g["name"] == gen), {}) for m in messages]
            for c in GENERATOR_COLUMNS:
                columns[generator_column(gen, c)] = _numbers(entries, field_name(c))
        return columns
    columns = {"t_s": _numbers(messages, "t_s")}
    columns.update({field_name(c): _numbers(messages, field_name(c)) for c in AUTOPILOT_COLUMNS})
    columns["phase"] = np.array([m["phase"] for m in messages], dtype=np.int64)
    columns["phase_name"] = np.array([m["phase_name"] for m in messages], dtype=object)
    return columns


def _events_t_s(columns: Columns, start_time_ns: int) -> None:
    if "t_ns" in columns:
        columns["t_s"] = (columns["t_ns"] - start_time_ns) * 1e-9


def load_run(path: str | Path, mode: ReadMode = ReadMode.AUTO) -> Run:
    """Load a run file; raises InputError for a missing, non-MCAP or non-run file."""
    path = Path(path)
    try:
        stream = path.open("rb")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror}") from None
    with stream:
        if stream.read(len(_MAGIC)) != _MAGIC:
            raise InputError(f"{path}: not an MCAP file")
        stream.seek(0)
        raw: _Raw | None = None
        if mode is not ReadMode.STREAMING:
            try:
                raw = _read_seeking(stream)
            except Exception as exc:  # noqa: BLE001 - any failure means: no usable summary
                if mode is ReadMode.SEEKING:
                    raise InputError(f"{path}: cannot read through the summary: {exc}") from None
                stream.seek(0)
        if raw is None:
            raw = _read_streaming(stream)
    run_meta = raw.metadata.get(RUN_METADATA_NAME)
    if run_meta is None:
        raise InputError(f"{path}: not a jsbsim-wake run (no {RUN_METADATA_NAME} metadata; corrupt or foreign file)")
    try:
        return _build_run(path, raw, run_meta)
    except InputError as exc:
        message = str(exc)
        raise InputError(message if message.startswith(str(path)) else f"{path}: {message}") from None
    except (ValueError, KeyError, TypeError, IndexError, AttributeError, struct.error) as exc:
        # a file that claims to be a run but whose metadata or messages are not a run's (foreign, or
        # written by something else under our names): one line naming it, never a traceback
        raise InputError(f"{path}: not a readable jsbsim-wake run ({type(exc).__name__}: {exc})") from None


def _aircraft_list(run_meta: dict[str, str]) -> list[dict[str, Any]]:
    aircraft = json.loads(run_meta.get("aircraft", "[]"))
    if not isinstance(aircraft, list) or not aircraft:
        raise InputError("the run metadata names no aircraft")
    for a in aircraft:
        if not (isinstance(a, dict) and isinstance(a.get("name"), str) and a["name"]
                and isinstance(a.get("role"), str)):
            raise InputError(f"the run metadata's aircraft entry {a!r} is not a name and a role")
    return aircraft


def _build_run(path: Path, raw: _Raw, run_meta: dict[str, str]) -> Run:
    status = raw.metadata.get(STATUS_METADATA_NAME, {})
    aircraft = _aircraft_list(run_meta)
    names = tuple(a["name"] for a in aircraft)
    leader_index = tuple(int(a["leader_index"]) for a in aircraft)
    # the run's own topics: every aircraft's state and wake, a trailer's autopilot, the events
    expected = [EVENTS_TOPIC]
    for name, k in zip(names, leader_index):
        expected += [aircraft_topic(name, AircraftTopic.STATE), aircraft_topic(name, AircraftTopic.WAKE)]
        if k >= 0:
            expected.append(aircraft_topic(name, AircraftTopic.AUTOPILOT))
    # and a solo run's topics, when the run flew one
    solo_topics = [aircraft_topic(name, AircraftTopic.SOLO) for name in names]
    columns = {topic: _decode(topic, raw.bodies[topic], names, raw.encodings.get(topic, "json"))
               for topic in expected + solo_topics if topic in raw.bodies}
    # a topic without messages (a run that stopped before its first step, a cut-off file) still has
    # every column, with no rows: readers see an empty run, not a missing key
    for topic in expected:
        if topic not in columns and topic != EVENTS_TOPIC:
            columns[topic] = _decode(topic, [], names, cdr.MESSAGE_ENCODING)
    if EVENTS_TOPIC in columns:
        _events_t_s(columns[EVENTS_TOPIC], int(run_meta.get("start_time_ns", "0")))
    return Run(
        path=path,
        complete=raw.has_summary and status.get("complete") == "true",
        status=status.get("reason", ""),
        metadata=run_meta,
        names=names,
        roles=tuple(a["role"] for a in aircraft),
        leader_index=leader_index,
        counts=dict(sorted(raw.counts.items())),
        columns=columns,
        status_record=dict(status),
    )
