"""Every JSON message in a run file validates against the JSON Schema its channel names; the data topics are CDR.

The CDR messages themselves are decoded independently in test_record_cdr.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from jsonschema import Draft202012Validator
from mcap.reader import make_reader

import synthetic_run as syn
from jsbsim_wake.record import cdr
from jsbsim_wake.record.frames import quat_enu_from_body
from jsbsim_wake.record.schemas import schema_dict
from jsbsim_wake.record.topics import SchemaName


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("schemas") / "run.mcap"
    syn.record(str(path), 1.5, n_trailers=2, solo=True)
    return path


def test_every_message_validates(run_file: Path) -> None:
    validators: dict[int, Draft202012Validator] = {}
    seen: set[str] = set()
    with run_file.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            seen.add(schema.name)
            if schema.name in cdr.ROS2_TYPE.values():
                assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
                assert message.data[:4] == b"\x00\x01\x00\x00"
                continue
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            if schema.id not in validators:
                document = json.loads(schema.data)
                Draft202012Validator.check_schema(document)
                validators[schema.id] = Draft202012Validator(document)
            validators[schema.id].validate(json.loads(message.data))
    assert seen == {cdr.ROS2_TYPE.get(s, s.value) for s in SchemaName}
    assert set(cdr.ROS2_TYPE) == {SchemaName.STATE, SchemaName.WAKE, SchemaName.AUTOPILOT, SchemaName.SOLO}


def test_scene_draws_aircraft_and_filaments(run_file: Path) -> None:
    with run_file.open("rb") as f:
        shapes = [(m.log_time, json.loads(m.data)) for _, _, m in make_reader(f).iter_messages(topics=["/scene/aircraft"])]
    with run_file.open("rb") as f:
        lines = [(m.log_time, json.loads(m.data)) for _, _, m in make_reader(f).iter_messages(topics=["/scene"])]
    # the aircraft shapes (fixed in their own frames, moved by /tf, never expiring) come once per simulated second
    start_ns = lines[0][0]
    assert [t - start_ns for t, _ in shapes] == [0, 1_000_000_000]
    untimed = [[{k: v for k, v in e.items() if k != "timestamp"} for e in scene["entities"]] for _, scene in shapes]
    assert untimed[0] == untimed[1]
    ids = [e["id"] for e in shapes[0][1]["entities"]]
    assert ids == ["lead", "wing1", "wing2"]
    lead = shapes[0][1]["entities"][0]
    assert lead["frame_id"] == "lead" and lead["frame_locked"] and len(lead["cubes"]) == 3
    assert lead["lifetime"] == {"sec": 0, "nsec": 0}
    wing_span = max(c["size"]["y"] for c in lead["cubes"])
    assert wing_span == pytest.approx(syn.SPAN_M)
    # the filaments (world frame) at the visual rate, 30 Hz by default: every 4th step from the first
    assert [t - start_ns for t, _ in lines] == [round(k * 4 * syn.DT_S * 1e9) for k in range(46)]
    scene = lines[0][1]
    assert [e["id"] for e in scene["entities"]] == ["lead/wake", "wing1/wake", "wing2/wake"]
    assert scene["entities"][0]["frame_id"] == "world" and not scene["entities"][0]["frame_locked"]
    line = scene["entities"][0]["lines"][0]
    assert line["type"] == 2 and len(line["points"]) == 4
    # right tip of the leader at t = 0 (NED (0, +b'/2, 0)) is at ENU x = east = b'/2
    assert line["points"][0]["x"] == pytest.approx(syn.SPAN_M * np.pi / 8, abs=1e-4)


def test_frame_transform_quaternion_matches_rotation_matrix() -> None:
    rng = np.random.default_rng(3)
    phi, theta, psi = rng.uniform(-1.0, 1.0, 3)
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    r_ned_from_b = np.array([
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ])
    r_enu_from_ned = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    x, y, z, w = quat_enu_from_body(np.array(phi), np.array(theta), np.array(psi))
    r_q = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    np.testing.assert_allclose(r_q, r_enu_from_ned @ r_ned_from_b, atol=1e-12)


def test_schema_files_are_valid_and_foxglove_names_are_the_well_known_ones() -> None:
    for name in SchemaName:
        document = schema_dict(name)
        Draft202012Validator.check_schema(document)
        assert document["title"] == name.value
    assert schema_dict(SchemaName.LOG)["properties"]["level"]["oneOf"][2] == {"title": "INFO", "const": 2}
