"""The CDR data topics decode, independently of our encoder and reader, to exactly what was recorded.

Two independent decoders: one written here from the CDR (XCDR1) rules and
the ros2msg text found in the file (``struct.unpack``, alignment counted
after the 4-byte encapsulation header), and the ``mcap-ros2-support``
package's decoder when it is installed.  Both must give every value of
:func:`load_run` bit for bit.
"""

from __future__ import annotations

import math
import re
import struct
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import make_reader

import synthetic_run as syn
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic, generator_column
from jsbsim_wake.telemetry import PAIR

SECONDS = 1.5
_PRIMITIVES = {"float64": "d", "int32": "i", "uint32": "I"}


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cdr") / "run.mcap"
    syn.record(str(path), SECONDS, n_trailers=2)
    return path


def parse_ros2msg(text: str) -> dict[str, list[tuple[str, str]]]:
    """{type: [(field type, field name)]} of a ros2msg schema; the root type is keyed ''."""
    types: dict[str, list[tuple[str, str]]] = {"": []}
    current = ""
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or set(line) == {"="}:
            continue
        if line.startswith("MSG: "):
            current = line[5:].strip()
            types[current] = []
            continue
        field_type, name = line.split()
        assert re.fullmatch(r"[a-z][a-z0-9_]*", name), name
        types[current].append((field_type, name))
    return types


class CdrReader:
    """Reads one CDR_LE message: offsets for alignment are counted from the end of the encapsulation header."""

    def __init__(self, data: bytes, types: dict[str, list[tuple[str, str]]]) -> None:
        assert data[:4] == b"\x00\x01\x00\x00", "CDR_LE encapsulation, no options"
        self.data = data
        self.position = 4
        self.types = types

    def _primitive(self, code: str) -> Any:
        size = struct.calcsize(code)
        self.position += -(self.position - 4) % size
        (value,) = struct.unpack_from("<" + code, self.data, self.position)
        self.position += size
        return value

    def _string(self) -> str:
        length = self._primitive("I")
        raw = self.data[self.position:self.position + length]
        assert raw[-1:] == b"\0"
        self.position += length
        return raw[:-1].decode()

    def read(self, type_name: str) -> Any:
        if type_name.endswith("[]"):
            return [self.read(type_name[:-2]) for _ in range(self._primitive("I"))]
        if type_name == "string":
            return self._string()
        if type_name in _PRIMITIVES:
            return self._primitive(_PRIMITIVES[type_name])
        return {name: self.read(field_type) for field_type, name in self.types[type_name]}

    def end(self) -> None:
        assert self.position == len(self.data), "no bytes left over"


def decode_all(path: Path) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}
    with path.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            if channel.message_encoding != "cdr":
                continue
            assert schema.encoding == "ros2msg"
            types = parse_ros2msg(schema.data.decode())
            reader = CdrReader(message.data, types)
            value = {name: reader.read(field_type) for field_type, name in types[""]}
            reader.end()
            out.setdefault(channel.topic, []).append(value)
    return out


def same_float(a: float, b: float) -> bool:
    return struct.pack("<d", a) == struct.pack("<d", b)


def check_against_reader(path: Path, decoded: dict[str, list[Any]], get: Any) -> None:
    """Every value decoded independently equals the reader's column, bit for bit (``get(message, field)``)."""
    run = load_run(path)
    start_ns = int(run.metadata["start_time_ns"])
    for i, name in enumerate(run.names):
        for kind in (AircraftTopic.STATE, AircraftTopic.WAKE, AircraftTopic.AUTOPILOT):
            topic = f"/aircraft/{name}/{kind.value}"
            columns = run.topic(name, kind)
            if run.leader_index[i] < 0 and kind is AircraftTopic.AUTOPILOT:
                assert topic not in decoded
                continue
            messages = decoded[topic]
            assert len(messages) == len(columns["t_s"]) == int(round(SECONDS / syn.DT_S)) + 1
            for r, m in enumerate(messages):
                stamp = get(m, "timestamp")
                sec, nanosec = get(stamp, "sec"), get(stamp, "nanosec")
                assert sec * 1_000_000_000 + nanosec == start_ns + round(columns["t_s"][r] * 1e9)
                for key, column in columns.items():
                    if key in ("phase", "phase_name"):
                        assert get(m, key) == column[r]
                    elif "." in key:
                        continue
                    else:
                        assert same_float(get(m, key), column[r]), (topic, key, r)
                if kind is AircraftTopic.WAKE:
                    generators = get(m, "generators")
                    assert [get(g, "name") for g in generators] == [n for n in run.names if n != name]
                    for g in generators:
                        for field in ("tau_s", "gamma_m2_s", "core_radius_m", "filament_dist_m"):  # the schema's order
                            wanted = columns[f"{get(g, 'name')}.{field}"][r]
                            assert same_float(get(g, field), wanted), (topic, field, r)
    # NaN travels as NaN: the leader has no fuel-flow model
    assert all(math.isnan(get(m, "fuel_flow_kg_s")) for m in decoded["/aircraft/lead/state"])


def test_a_decoder_written_from_the_cdr_rules_reads_every_data_message(run_file: Path) -> None:
    decoded = decode_all(run_file)
    assert set(decoded) == {"/aircraft/lead/state", "/aircraft/lead/wake", "/aircraft/wing1/state",
                            "/aircraft/wing1/wake", "/aircraft/wing1/autopilot", "/aircraft/wing2/state",
                            "/aircraft/wing2/wake", "/aircraft/wing2/autopilot"}
    check_against_reader(run_file, decoded, lambda m, key: m[key])
    phases = {m["phase_name"] for m in decoded["/aircraft/wing1/autopilot"]}
    assert phases == {"join"}  # 1.5 s: the first phase only
    # layout by hand: header 4 + stamp 8 + 26 float64 = 220 bytes; float64s start 8-aligned after the header
    with run_file.open("rb") as f:
        sizes = {len(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/aircraft/lead/state"])}
    assert sizes == {220}


def test_mcap_ros2_support_decodes_every_data_message(run_file: Path) -> None:
    decoder_module = pytest.importorskip("mcap_ros2.decoder")
    decoded: dict[str, list[Any]] = {}
    with run_file.open("rb") as f:
        reader = make_reader(f, decoder_factories=[decoder_module.DecoderFactory()])
        topics = [t for t in load_run(run_file).counts if t.startswith("/aircraft/") and not t.endswith("/fix")]
        for _, channel, _, message in reader.iter_decoded_messages(topics=topics, log_time_order=True):
            decoded.setdefault(channel.topic, []).append(message)
    assert len(decoded) == 8
    check_against_reader(run_file, decoded, getattr)


def test_schema_text_is_a_valid_ros2msg_definition(run_file: Path) -> None:
    with run_file.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    schemas = {s.name: s for s in summary.schemas.values() if s.encoding == "ros2msg"}
    assert set(schemas) == {"jsbsim_wake/msg/AircraftState", "jsbsim_wake/msg/AircraftWake",
                            "jsbsim_wake/msg/AircraftAutopilot"}
    for schema in schemas.values():
        types = parse_ros2msg(schema.data.decode())
        assert types["builtin_interfaces/Time"] == [("int32", "sec"), ("uint32", "nanosec")]
        assert types[""][0] == ("builtin_interfaces/Time", "timestamp")
        assert types[""][1] == ("float64", "t_s")
        # every type used is a primitive or defined in the text
        for fields in types.values():
            for field_type, _ in fields:
                base = field_type.removesuffix("[]")
                assert base in _PRIMITIVES or base == "string" or base in types, base
    wake = parse_ros2msg(schemas["jsbsim_wake/msg/AircraftWake"].data.decode())
    assert wake["jsbsim_wake/AircraftWakeGenerator"][0] == ("string", "name")
    assert ("jsbsim_wake/AircraftWakeGenerator[]", "generators") in wake[""]
    autopilot = parse_ros2msg(schemas["jsbsim_wake/msg/AircraftAutopilot"].data.decode())
    assert autopilot[""][-2:] == [("int32", "phase"), ("string", "phase_name")]
    # the reader's generator columns are the message's generator fields
    generator_fields = [name for _, name in wake["jsbsim_wake/AircraftWakeGenerator"][1:]]
    assert [generator_column("lead", c) for c in PAIR] == [f"lead.{name}" for name in generator_fields]
