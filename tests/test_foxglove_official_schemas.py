"""A real run's Foxglove messages validate against Foxglove's own published schemas.

The JSON Schemas of ``foxglove.FrameTransform``, ``LocationFix``,
``SceneUpdate`` and ``Log`` are taken from the ``@foxglove/schemas`` npm
package (the source of the schemas Foxglove itself uses), independently of
the schema files this project writes into ``jsbsim_wake/schemas/``.
Skipped unless node can load the package (``npm ci`` in ``tests/node``).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from jsonschema import Draft7Validator
from mcap.reader import make_reader

NODE = shutil.which("node")
NODE_ENV = {**os.environ, "NODE_PATH": os.pathsep.join(
    p for p in (str(Path(__file__).resolve().parent / "node" / "node_modules"), os.environ.get("NODE_PATH", "")) if p)}
NAMES = ("FrameTransform", "LocationFix", "SceneUpdate", "Log")


def _official_schemas() -> dict[str, dict] | None:
    if NODE is None:
        return None
    script = ("const s = require('@foxglove/schemas/jsonschema');"
              f"console.log(JSON.stringify(Object.fromEntries({list(NAMES)!r}.map(n => [n, s[n]]))));")
    done = subprocess.run([NODE, "-e", script], capture_output=True, text=True, env=NODE_ENV)
    if done.returncode != 0:
        return None
    return {f"foxglove.{k}": v for k, v in json.loads(done.stdout).items()}


SCHEMAS = _official_schemas()
pytestmark = pytest.mark.skipif(SCHEMAS is None, reason="node with @foxglove/schemas not available")


def test_every_foxglove_message_of_a_run_validates_against_foxglove_s_own_schemas(tmp_path):
    rec = tmp_path / "run.mcap"
    out = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", "formation", "--duration", "2",
                          "--out", str(rec), "--quiet"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    validators = {name: Draft7Validator(schema) for name, schema in SCHEMAS.items()}
    counts: dict[str, int] = {}
    with rec.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if schema is None or schema.name not in validators:
                continue
            assert channel.message_encoding == "json"
            doc = json.loads(message.data)
            errors = list(validators[schema.name].iter_errors(doc))
            assert not errors, (channel.topic, errors[0].message)
            counts[schema.name] = counts.get(schema.name, 0) + 1
    # every kind was there: transforms and fixes at the visual rate (30 Hz: 60 of the 240 steps), the scene,
    # the run's events
    assert set(counts) == set(SCHEMAS), counts
    assert counts["foxglove.FrameTransform"] >= 2 * 60
