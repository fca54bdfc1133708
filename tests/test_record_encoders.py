"""The compiled encoder writes the same messages as the template encoder, and extremes take the exact path.

Data topics (CDR) must be byte-identical; JSON topics equal field by field.
"""

from __future__ import annotations

import dataclasses

import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import synthetic_run as syn
from jsbsim_wake.record import Recorder, load_run
from jsbsim_wake.record.encode import BlockEncoder, RunLayout
from jsbsim_wake.record.encode_fast import EncodedBlock, FastBlockEncoder
from jsbsim_wake.record.topics import (
    AIRCRAFT_SCENE_TOPIC,
    SCENE_TOPIC,
    STATE_COLUMNS,
    AircraftTopic,
    aircraft_topic,
)
from jsbsim_wake.telemetry import AC, PAIR

_MESSAGE = struct.Struct("<BQHIQQ")
#: Scene, transform and fix topics print fixed decimals; the two encoders may round a tie differently.
_FIXED_TOLERANCE = 1.0001e-4

LAYOUT = RunLayout(
    names=("lead", "wing1", "wing2"),
    leader_index=(-1, 0, 0),
    start_time_ns=1_735_787_045_000_000_000,
    spans_m={"lead": 20.0, "wing1": 11.5, "wing2": 9.0},
    phase_names={"wing1": ("join", "hold"), "wing2": ("join", "hold", "contact")},
)
CHANNELS = {topic: k + 1 for k, (topic, _) in enumerate(LAYOUT.topics())}
DATA_CHANNELS = {CHANNELS[aircraft_topic(name, kind)] for name in LAYOUT.names
                 for kind in (AircraftTopic.STATE, AircraftTopic.WAKE, AircraftTopic.AUTOPILOT)
                 if aircraft_topic(name, kind) in CHANNELS}


def random_block(rng: np.random.Generator, rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows of telemetry over many magnitudes, with NaN, zeros of both signs and bad phases sprinkled in."""
    n = LAYOUT.n_aircraft

    def values(shape: tuple[int, ...]) -> np.ndarray:
        x = rng.normal(size=shape) * 10.0 ** rng.uniform(-12.0, 12.0, size=shape)
        pick = rng.uniform(size=shape)
        x[pick < 0.05] = np.nan
        x[(pick >= 0.05) & (pick < 0.07)] = 0.0
        x[(pick >= 0.07) & (pick < 0.09)] = -0.0
        return x

    aircraft = values((rows, n, len(AC)))
    aircraft[:, :, AC.T_S] = (np.arange(rows) * syn.DT_S + 3.0)[:, None]
    aircraft[:, :, AC.PHI_RAD:AC.PSI_RAD + 1] = rng.uniform(-3.0, 3.0, size=(rows, n, 3))
    aircraft[:, :, AC.N_M:AC.D_M + 1] = rng.normal(size=(rows, n, 3)) * 1e3
    aircraft[:, :, AC.LAT_RAD] = rng.uniform(-1.5, 1.5, size=(rows, n))
    aircraft[:, :, AC.LON_RAD] = rng.uniform(-3.0, 3.0, size=(rows, n))
    aircraft[:, :, AC.ALT_M] = rng.uniform(0.0, 1e4, size=(rows, n))
    aircraft[:, :, AC.PHASE] = rng.integers(-1, 5, size=(rows, n))
    aircraft[1, 1, AC.PHASE] = np.nan
    aircraft[2, 2, AC.N_M] = np.nan      # no transform for this aircraft at this row
    aircraft[3, 1, AC.LAT_RAD] = np.nan  # no fix
    filaments = rng.normal(size=(rows, n, 2, 2, 3)) * 300.0
    filaments[4, 0, 1, 0, 2] = np.nan   # the lines of this entity are left empty
    return aircraft, values((rows, n, n, len(PAIR))), filaments


def fast_messages(block: EncodedBlock) -> list[tuple[int, int, bytes]]:
    """(channel id, log ns, body) of every record in ``block``, checking the record framing and index."""
    data = bytes(block.records)
    out = []
    position = 0
    for j in range(len(block.channel_ids)):
        assert block.offsets[j] == position
        opcode, length, channel, sequence, log_ns, publish_ns = _MESSAGE.unpack_from(data, position)
        assert (opcode, sequence, publish_ns) == (0x05, 0, log_ns)
        assert (channel, log_ns) == (block.channel_ids[j], block.log_ns[j])
        end = position + 9 + length
        out.append((channel, log_ns, data[position + _MESSAGE.size:end]))
        position = end
    assert position == len(data)
    return out


def assert_same(a: Any, b: Any, exact: bool, where: str) -> None:
    """Equal JSON trees; floats equal bit for bit when ``exact``.

    ``%.17g`` prints an integral float without a point ("0", "-0", "100"), which
    Python's json reads as an int: such a template value is compared as a
    float, except for the sign of zero, which "-0" loses there (the compiled
    encoder writes "-0.0" and keeps it).
    """
    if isinstance(a, float) and isinstance(b, int) and not isinstance(b, bool):
        assert a == float(b), f"{where}: {a!r} vs {b!r}"
        assert a != 0.0 or b == 0, where
        return
    assert type(a) is type(b), f"{where}: {a!r} vs {b!r}"
    if isinstance(a, dict):
        assert list(a) == list(b), f"{where}: fields {list(a)} vs {list(b)}"
        for key in a:
            assert_same(a[key], b[key], exact, f"{where}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, exact, f"{where}[{k}]")
    elif isinstance(a, float) and not exact:
        assert math.isclose(a, b, rel_tol=0.0, abs_tol=_FIXED_TOLERANCE), f"{where}: {a!r} vs {b!r}"
    elif isinstance(a, float):
        assert a.hex() == b.hex(), f"{where}: {a!r} vs {b!r}"
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


@pytest.mark.parametrize(("seed", "visual_every", "row0"), [(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 4, 0), (5, 3, 7)])
def test_compiled_encoder_equals_template_encoder_field_by_field(seed: int, visual_every: int, row0: int) -> None:
    rows = 40
    layout = dataclasses.replace(LAYOUT, visual_every=visual_every)
    aircraft, pairs, filaments = random_block(np.random.default_rng(seed), rows)
    block = FastBlockEncoder(layout, CHANNELS).encode(aircraft, pairs, filaments, row0=row0)
    assert block is not None
    fast = fast_messages(block)
    template = BlockEncoder(layout).encode(aircraft, pairs, filaments, row0=row0)
    assert [(c, t) for c, t, _ in fast] == [(CHANNELS[topic], t) for topic, t, _ in template]
    for (channel, t_ns, body), (topic, _, expected) in zip(fast, template):
        if channel in DATA_CHANNELS:
            assert body == expected, f"{topic}@{t_ns}"
        else:
            assert_same(json.loads(body), json.loads(expected), False, f"{topic}@{t_ns}")
    # every state value is in its message, NaN and the sign of zero included: 4-byte header, 8-byte stamp, float64s
    lead_state = [b for c, _, b in fast if c == CHANNELS["/aircraft/lead/state"]]
    for r, message in enumerate(lead_state):
        values = np.frombuffer(message, dtype="<f8", offset=12)
        wanted = aircraft[r, 0, [int(c) for c in STATE_COLUMNS]]
        assert values.view(np.uint64).tolist() == wanted.view(np.uint64).tolist()
    # the aircraft shapes come once, with the first row; the filaments on the visual rows (run row index
    # row0 + r a multiple of visual_every); the state every row
    counts = {topic: sum(1 for c, _, _ in fast if c == CHANNELS[topic])
              for topic in (AIRCRAFT_SCENE_TOPIC, SCENE_TOPIC, "/aircraft/lead/state")}
    visual = [r for r in range(rows) if (row0 + r) % visual_every == 0]
    assert counts == {AIRCRAFT_SCENE_TOPIC: 1, SCENE_TOPIC: len(visual), "/aircraft/lead/state": rows}
    scene_times = [t for c, t, _ in fast if c == CHANNELS[SCENE_TOPIC]]
    state_times = [t for c, t, _ in fast if c == CHANNELS["/aircraft/lead/state"]]
    assert scene_times == [state_times[r] for r in visual]


EXTREMES = [1e-250, -3e250, 5e-324, 1.7976931348623157e308, math.inf]


@pytest.mark.parametrize("extreme", EXTREMES)
def test_any_float_of_a_data_topic_takes_the_compiled_path(extreme: float) -> None:
    aircraft, pairs, filaments = random_block(np.random.default_rng(7), 6)
    aircraft[1, 2, AC.THRUST_N] = extreme
    assert FastBlockEncoder(LAYOUT, CHANNELS).encode(aircraft, pairs, filaments) is not None


@pytest.mark.parametrize("extreme", EXTREMES[:4])
def test_a_position_outside_the_fixed_decimal_range_is_left_out_of_the_viewer_topics(
        tmp_path: Path, extreme: float) -> None:
    aircraft, pairs, filaments = random_block(np.random.default_rng(7), 6)
    aircraft[1, 2, AC.N_M] = 0.0
    plain = fast_messages(FastBlockEncoder(LAYOUT, CHANNELS).encode(aircraft, pairs, filaments))
    aircraft[1, 2, AC.N_M] = 1e40  # /tf prints 4 decimals: 1e44 is beyond 2**52
    fast = fast_messages(FastBlockEncoder(LAYOUT, CHANNELS).encode(aircraft, pairs, filaments))
    template = BlockEncoder(LAYOUT).encode(aircraft, pairs, filaments)
    # both encoders leave out the same transform and nothing else; the data topics are byte-identical
    assert [(c, t) for c, t, _ in fast] == [(CHANNELS[topic], t) for topic, t, _ in template]
    for (channel, _, body), (_, _, expected) in zip(fast, template):
        if channel in DATA_CHANNELS:
            assert body == expected
    tf = [json.loads(b) for c, _, b in fast if c == CHANNELS["/tf"]]
    assert len(tf) == sum(c == CHANNELS["/tf"] for c, _, _ in plain) - 1
    # end to end: the recorder's one (compiled) encoder writes the block; every data value reads back exactly
    # (step 4 carries the visual topics at the default 30 Hz, so /tf has to print the position)
    path = tmp_path / "extreme.mcap"
    tel = syn.make_telemetry(1)
    with Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S) as rec:
        for step in syn.steps(tel, 0.1):
            tel.aircraft[1, AC.THRUST_N] = extreme if step == 4 else float(step)
            if step == 4:
                tel.aircraft[1, AC.N_M] = 1e40
            rec.record(tel)
    run = load_run(path)
    wing = run.topic("wing1", AircraftTopic.STATE)
    assert wing["thrust_n"][4] == extreme and wing["thrust_n"][5] == 5.0 and len(wing["thrust_n"]) == 13
    assert wing["n_m"][4] == 1e40 and run.counts["/tf"] == 2 * 4 - 1  # rows 0, 4, 8, 12; wing1's at row 4 left out
