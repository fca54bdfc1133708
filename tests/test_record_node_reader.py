"""An independent reader, the MCAP project's TypeScript library ``@mcap/core`` under node, reads our files.

It checks every CRC (data section, summary, each chunk), and both of its
readers (streaming, and indexed through the summary) must find the same
messages per topic as the summary's statistics.  Messages of a ``json``
channel must parse as JSON; those of a ``cdr`` channel (the data topics)
must start with the CDR_LE header and have the size of their layout.
Skipped unless ``node`` is on PATH and can ``require`` ``@mcap/core`` and
``fzstd`` (a zstd decoder), e.g. after
``npm install`` in ``tests/node`` (which ``.ci/run`` does), or with the
packages on ``NODE_PATH``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from mcap.reader import make_reader

from jsbsim_wake.record import cdr

import synthetic_run as syn
from jsbsim_wake.record import load_run

NODE = shutil.which("node")
#: the packages of tests/node/package.json (``npm install`` there; .ci/run does), then NODE_PATH
NODE_ENV = {**os.environ, "NODE_PATH": os.pathsep.join(
    p for p in (str(Path(__file__).resolve().parent / "node" / "node_modules"), os.environ.get("NODE_PATH", "")) if p)}

READER_JS = r"""
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const fzstd = require("fzstd");

const decompressHandlers = { zstd: (data, size) => fzstd.decompress(data, new Uint8Array(Number(size))) };
const bump = (counts, topic) => { counts[topic] = (counts[topic] || 0) + 1; };

async function main(path) {
  const bytes = new Uint8Array(fs.readFileSync(path));
  // streaming: every record in file order, chunk CRCs checked
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const topics = {};
  const encodings = {};
  const cdrSizes = {};
  const streamed = {};
  let dataEnd, footer, chunks = 0;
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Channel") { topics[record.id] = record.topic; encodings[record.id] = record.messageEncoding; }
    else if (record.type === "Message") {
      const topic = topics[record.channelId];
      if (encodings[record.channelId] === "cdr") {
        const d = record.data;
        if (d[0] !== 0 || d[1] !== 1 || d[2] !== 0 || d[3] !== 0) throw new Error(topic + ": not CDR_LE");
        cdrSizes[topic] = [...new Set([...(cdrSizes[topic] || []), d.length])].sort((a, b) => a - b);
      } else if (encodings[record.channelId] === "json") JSON.parse(new TextDecoder().decode(record.data));
      else throw new Error(topic + ": unexpected message encoding " + encodings[record.channelId]);
      bump(streamed, topic);
    }
    else if (record.type === "DataEnd") dataEnd = record;
    else if (record.type === "Footer") footer = record;
  }
  if (!stream.done()) throw new Error("stream reader did not reach the end of the file");
  // data section CRC: everything before the DataEnd record (opcode, length, crc: 13 bytes before the summary)
  const dataEndStart = Number(footer.summaryStart) - 13;
  const dataCrcOk = crc32(bytes.subarray(0, dataEndStart)) === dataEnd.dataSectionCrc;
  // indexed: through the summary (its CRC is checked by Initialize) and the chunk indexes
  const readable = { size: async () => BigInt(bytes.length),
                     read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)) };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const viaIndex = {};
  for await (const message of indexed.readMessages({ validateCrcs: true })) bump(viaIndex, indexed.channelsById.get(message.channelId).topic);
  const statistics = {};
  for (const [id, n] of indexed.statistics.channelMessageCounts) if (n > 0n) statistics[indexed.channelsById.get(id).topic] = Number(n);
  const metadata = [];
  for await (const m of indexed.readMetadata()) metadata.push(m.name);
  console.log(JSON.stringify({ streamed, viaIndex, statistics, dataCrcOk, cdrSizes, dataSectionCrc: dataEnd.dataSectionCrc,
                               chunks: indexed.chunkIndexes.length, metadata }));
}
main(process.argv[2]).catch((e) => { console.error(String(e)); process.exit(1); });
"""


def _node_has_packages() -> bool:
    if NODE is None:
        return False
    probe = subprocess.run([NODE, "-e", "require('@mcap/core'); require('fzstd'); require('@foxglove/crc')"],
                           capture_output=True, env=NODE_ENV)
    return probe.returncode == 0


pytestmark = pytest.mark.skipif(not _node_has_packages(), reason="node with @mcap/core and fzstd not available")


def test_mcap_core_reads_every_message_and_checks_every_crc(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    syn.record(str(path), 2.5, n_trailers=2)
    script = tmp_path / "read.js"
    script.write_text(READER_JS)
    done = subprocess.run([NODE, str(script), str(path)], capture_output=True, text=True,  # type: ignore[list-item]
                          env=NODE_ENV)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    ours = load_run(path).counts
    assert report["dataCrcOk"] and report["dataSectionCrc"] != 0
    assert report["streamed"] == report["viaIndex"] == report["statistics"] == {t: n for t, n in ours.items() if n}
    rows = int(round(2.5 / syn.DT_S)) + 1
    # the data topics every row, the visual topics every 4th (30 Hz), the aircraft shapes once per second
    assert report["statistics"]["/aircraft/wing1/state"] == rows
    assert report["statistics"]["/scene"] == len(range(0, rows, 4)) and report["statistics"]["/scene/aircraft"] == 3
    assert report["chunks"] == 3 and report["metadata"] == ["jsbsim_wake.run", "jsbsim_wake.status"]
    # CDR sizes by the layout rules: header 4, stamp 8, then float64s (8-aligned after the header);
    # a generator: uint32 name length, name + NUL, padding to 8, 4 float64
    def generator_bytes(at: int, name: str) -> int:
        at += 4 + len(name) + 1
        return at + -at % 8 + 32

    def wake_bytes(others: list[str]) -> int:
        at = 8 + len(cdr.WAKE_VALUES) * 8 + 4
        for name in others:
            at += -at % 4
            at = generator_bytes(at, name)
        return 4 + at

    names = ["lead", "wing1", "wing2"]
    expected = {}
    for name in names:
        expected[f"/aircraft/{name}/state"] = [4 + 8 + 26 * 8]
        expected[f"/aircraft/{name}/wake"] = [wake_bytes([n for n in names if n != name])]
    for name in names[1:]:
        # int32 phase, then the string "join"/"hold" (uint32 length, bytes, NUL): 2.5 s covers two phases
        expected[f"/aircraft/{name}/autopilot"] = [4 + 8 + 7 * 8 + 4 + 4 + 5]
    assert report["cdrSizes"] == expected


def test_mcap_core_rejects_a_corrupted_chunk(tmp_path: Path) -> None:
    # the check above would be worthless if the reader did not look at the CRCs: flip one byte in a chunk
    path = tmp_path / "run.mcap"
    syn.record(str(path), 1.0, n_trailers=1)
    with path.open("rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[0]
    data = bytearray(path.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0xFF     # inside the first chunk's records
    path.write_bytes(bytes(data))
    script = tmp_path / "read.js"
    script.write_text(READER_JS)
    done = subprocess.run([NODE, str(script), str(path)], capture_output=True, text=True,  # type: ignore[list-item]
                          env=NODE_ENV)
    assert done.returncode == 1 and done.stderr.strip()
