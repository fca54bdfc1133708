"""Round trip of the MCAP recorder: what is recorded is what is read, bit for bit."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import NonSeekingReader, make_reader

import synthetic_run as syn
from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.record import ReadMode, Recorder, load_run
from jsbsim_wake.record.topics import (
    LOST_PARENT_REASON,
    STATE_COLUMNS,
    WAKE_COLUMNS,
    AUTOPILOT_COLUMNS,
    AircraftTopic,
    field_name,
    generator_column,
)
from jsbsim_wake.telemetry import AC, PAIR

SECONDS = 4.5


def expected(n_trailers: int, seconds: float, every: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Telemetry rows the synthetic run produces: aircraft (rows, n, AC), pairs (rows, n, n, PAIR)."""
    tel = syn.make_telemetry(n_trailers)
    ac, pairs = [], []
    for step in syn.steps(tel, seconds):
        if step % every == 0:
            ac.append(tel.aircraft.copy())
            pairs.append(tel.pairs.copy())
    return np.stack(ac), np.stack(pairs)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rt") / "run.mcap"
    syn.record(str(path), SECONDS, n_trailers=2)
    return path


def assert_bits(actual: np.ndarray, wanted: np.ndarray, err_msg: str = "") -> None:
    """Equal float64 bit patterns (so -0.0 differs from 0.0, and NaN is compared too)."""
    np.testing.assert_array_equal(np.asarray(actual, dtype=np.float64).view(np.uint64),
                                  np.ascontiguousarray(wanted, dtype=np.float64).view(np.uint64), err_msg=err_msg)


def test_every_field_reads_back_exactly(run_file: Path) -> None:
    run = load_run(run_file)
    ac, pairs = expected(2, SECONDS)
    assert run.complete and run.status == "completed"
    assert run.names == ("lead", "wing1", "wing2")
    for i, name in enumerate(run.names):
        state = run.topic(name, AircraftTopic.STATE)
        for c in STATE_COLUMNS:
            assert_bits(state[field_name(c)], ac[:, i, c], err_msg=f"{name} {c.name}")
        wake = run.topic(name, AircraftTopic.WAKE)
        for c in WAKE_COLUMNS:
            assert_bits(wake[field_name(c)], ac[:, i, c], err_msg=f"{name} {c.name}")
        for k, gen in enumerate(run.names):
            if k != i:
                for c in PAIR:
                    assert_bits(wake[generator_column(gen, c)], pairs[:, i, k, c])
        if i > 0:
            ap = run.topic(name, AircraftTopic.AUTOPILOT)
            for c in AUTOPILOT_COLUMNS:
                assert_bits(ap[field_name(c)], ac[:, i, c])
            np.testing.assert_array_equal(ap["phase"], ac[:, i, AC.PHASE].astype(int))
            assert list(dict.fromkeys(ap["phase_name"])) == list(syn.PHASES)
    # the leader has no fuel-flow model: NaN is stored (CDR) and read back as NaN
    assert np.isnan(run.topic("lead", AircraftTopic.STATE)["fuel_flow_kg_s"]).all()


def test_metadata_and_events(run_file: Path) -> None:
    run = load_run(run_file)
    meta = run.metadata
    assert meta["scenario_text"].startswith("# synthetic scenario")
    assert meta["coupling_model"] == "dogan2005"
    assert float(meta["dt_s"]) == syn.DT_S
    assert meta["start_time_utc"] == "2025-01-02T03:04:05+00:00"
    assert {"package_version", "jsbsim_version", "python_version"} <= meta.keys()
    assert run.phase_names("wing1") == syn.PHASES
    assert run.span_m("lead") == syn.SPAN_M
    assert list(run.events["message"]) == [f"phase '{p}' begins" for p in syn.PHASES]
    np.testing.assert_allclose(run.events["t_s"], syn.PHASE_START_S, atol=1e-9)


def test_seeking_and_streaming_paths_agree(run_file: Path) -> None:
    seeking = load_run(run_file, ReadMode.SEEKING)
    streaming = load_run(run_file, ReadMode.STREAMING)
    assert seeking.counts == streaming.counts
    assert seeking.complete and streaming.complete
    for topic, columns in seeking.columns.items():
        for key, values in columns.items():
            if values.dtype == object:
                assert list(values) == list(streaming.columns[topic][key])
            else:
                np.testing.assert_array_equal(values, streaming.columns[topic][key])
    # and the mcap library's own readers see the same message counts
    with run_file.open("rb") as f:
        summary = make_reader(f).get_summary()
        by_id = {cid: ch.topic for cid, ch in summary.channels.items()}
        counts = {by_id[c]: n for c, n in summary.statistics.channel_message_counts.items()}
    with run_file.open("rb") as f:
        streamed: dict[str, int] = {}
        for _, channel, _ in NonSeekingReader(f).iter_messages():
            streamed[channel.topic] = streamed.get(channel.topic, 0) + 1
    assert counts == streamed == seeking.counts
    rows = int(round(SECONDS / syn.DT_S)) + 1
    # the data topics every step (120 Hz), the visual ones on every 4th row from the first (30 Hz by default)
    visual_rows = len(range(0, rows, 4))
    assert counts["/aircraft/wing2/state"] == rows and counts["/aircraft/wing2/autopilot"] == rows
    assert counts["/tf"] == 3 * visual_rows and counts["/scene"] == visual_rows
    assert counts["/aircraft/wing2/fix"] == visual_rows and counts["/scene/aircraft"] == 5


def test_one_chunk_per_simulated_second(run_file: Path) -> None:
    with run_file.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert all(c.compression == "zstd" for c in summary.chunk_indexes)
    # 541 rows at 120 rows per block: four full seconds and a last partial block
    assert len(summary.chunk_indexes) == 5


def test_decimation(tmp_path: Path) -> None:
    path = tmp_path / "dec.mcap"
    syn.record(str(path), 3.0, n_trailers=1, record_rate_hz=30.0)
    run = load_run(path)
    ac, _ = expected(1, 3.0, every=4)
    np.testing.assert_array_equal(run.topic("wing1", AircraftTopic.STATE)["t_s"], ac[:, 1, AC.T_S])
    assert run.counts["/aircraft/lead/state"] == 91
    assert float(run.metadata["record_rate_hz"]) == 30.0


@pytest.mark.parametrize("rate_hz", [50.0, 240.0, 0.0])
def test_rate_that_does_not_divide_the_step_rate_is_refused(tmp_path: Path, rate_hz: float) -> None:
    tel = syn.make_telemetry(1)
    with pytest.raises(InputError, match="record_rate_hz"):
        Recorder.open(tmp_path / "x.mcap", telemetry=tel, metadata=syn.make_metadata(tel),
                      dt_s=syn.DT_S, record_rate_hz=rate_hz)
    assert not (tmp_path / "x.mcap").exists()


def test_unwritable_path_raises_before_anything_is_written(tmp_path: Path) -> None:
    tel = syn.make_telemetry(1)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for path, message in ((tmp_path / "missing" / "run.mcap", "does not exist"),
                          (blocker / "run.mcap", "does not exist"),
                          (tmp_path, "is a directory")):
        with pytest.raises(InputError, match=message):
            Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.parametrize(("error", "reason"), [
    (KeyboardInterrupt(), "interrupted"),
    (RunFault("diverged: alpha out of range"), "diverged: alpha out of range"),
    (ValueError("boom"), "error: ValueError: boom"),
])
def test_context_manager_finishes_on_every_exit_path(tmp_path: Path, error: BaseException, reason: str) -> None:
    path = tmp_path / "exit.mcap"
    tel = syn.make_telemetry(1)
    with pytest.raises(type(error)):
        with Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S) as rec:
            for _ in syn.steps(tel, 0.5):
                rec.record(tel)
            raise error
    run = load_run(path, ReadMode.SEEKING)
    assert run.complete and run.status == reason
    assert run.counts["/aircraft/wing1/state"] == 61
    assert reason != LOST_PARENT_REASON
    assert json.loads(run.metadata["aircraft"])[1]["role"] == "trailer"


def test_bench_measures_a_real_recording(tmp_path: Path) -> None:
    from jsbsim_wake.record.bench import measure_record_cost

    cost = measure_record_cost(n_aircraft=2, sim_seconds=2.0, directory=str(tmp_path))
    assert cost.steps == 240 and cost.file_bytes > 0
    assert cost.record_us_per_step > 0 and cost.writer_us_per_step >= cost.record_us_per_step


def test_open_returns_before_the_writer_is_ready_and_a_late_failure_is_a_run_fault(tmp_path: Path) -> None:
    tel = syn.make_telemetry(1)
    meta = syn.make_metadata(tel)

    def vanishing(name: str) -> tuple[Recorder, Path]:
        # the path passes the checks, then its directory goes away before the writer (still importing) opens it
        directory = tmp_path / name
        directory.mkdir()
        rec = Recorder.open(directory / "run.mcap", telemetry=tel, metadata=meta, dt_s=syn.DT_S)
        directory.rmdir()
        return rec, directory

    rec, directory = vanishing("at_finish")
    for _ in syn.steps(tel, 2.5):  # two hand-offs wait in the pipe
        rec.record(tel)
    with pytest.raises(RunFault, match=r"cannot write .*at_finish.run\.mcap: .*No such file or directory"):
        rec.finish()
    assert rec.finished
    rec.finish("again")  # idempotent
    rec, directory = vanishing("at_sync")
    with pytest.raises(RunFault, match=r"cannot write .*at_sync.run\.mcap: .*No such file or directory"):
        rec.sync()
    with pytest.raises(RunFault, match="cannot write .*at_sync"):
        for _ in syn.steps(tel, 1.5):  # and so does the next hand-off, and finish
            rec.record(tel)
    with pytest.raises(RunFault, match="cannot write .*at_sync"):
        rec.finish()
    assert not directory.exists()


def test_a_writer_started_early_records_the_run_or_is_stopped_on_bad_input(tmp_path: Path) -> None:
    from jsbsim_wake.record import WriterProcess

    tel = syn.make_telemetry(1)
    meta = syn.make_metadata(tel)
    writer = WriterProcess()
    pid = writer._process.pid  # type: ignore[union-attr]
    with Recorder.open(tmp_path / "early.mcap", telemetry=tel, metadata=meta, dt_s=syn.DT_S, writer=writer) as rec:
        assert rec.writer_pid == pid
        for _ in syn.steps(tel, 1.0):
            rec.record(tel)
    run = load_run(tmp_path / "early.mcap")
    assert run.complete and run.counts["/aircraft/wing1/state"] == 121
    with pytest.raises(ValueError, match="already used"):
        Recorder.open(tmp_path / "again.mcap", telemetry=tel, metadata=meta, dt_s=syn.DT_S, writer=writer)
    # bad input: the early writer is stopped (it has exited) and nothing is written
    unused = WriterProcess()
    process = unused._process
    with pytest.raises(InputError, match="does not exist"):
        Recorder.open(tmp_path / "missing" / "x.mcap", telemetry=tel, metadata=meta, dt_s=syn.DT_S, writer=unused)
    assert process is not None and process.poll() is not None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["early.mcap"]


@pytest.mark.parametrize(("visual_rate_hz", "every"), [(120.0, 1), (40.0, 3), (1.0, 120), (None, 4)])
def test_visual_topics_at_their_rate_data_topics_at_full_rate(tmp_path: Path, visual_rate_hz: float | None,
                                                              every: int) -> None:
    path = tmp_path / "visual.mcap"
    syn.record(str(path), 2.5, n_trailers=1, visual_rate_hz=visual_rate_hz)
    run = load_run(path)
    rows = int(round(2.5 / syn.DT_S)) + 1
    t_s = run.topic("wing1", AircraftTopic.STATE)["t_s"]
    assert t_s.size == rows and run.counts["/aircraft/lead/wake"] == rows
    assert run.counts["/tf"] == 2 * len(range(0, rows, every))
    assert run.counts["/scene"] == run.counts["/aircraft/wing1/fix"] == len(range(0, rows, every))
    assert run.counts["/scene/aircraft"] == 3
    assert float(run.metadata["visual_rate_hz"]) == 120.0 / every
    assert "/tf" in run.metadata["visual_topics"]
    # the visual messages are those of every `every`-th step, the first one included
    with path.open("rb") as f:
        times: dict[str, list[int]] = {}
        for _, channel, message in make_reader(f).iter_messages(topics=["/aircraft/wing1/state", "/tf", "/scene"]):
            times.setdefault(channel.topic, []).append(message.log_time)
    assert times["/scene"] == times["/aircraft/wing1/state"][::every] == times["/tf"][::2]


@pytest.mark.parametrize(("visual_rate_hz", "record_rate_hz", "message"), [
    (7.0, None, "visual_rate_hz: must divide the step rate 120 Hz evenly, got 7"),
    (0.0, None, "visual_rate_hz: must be > 0"),
    (math.nan, None, "visual_rate_hz: must be > 0"),
    (240.0, None, "visual_rate_hz: must be > 0 and <= the step rate 120 Hz, got 240"),
    (30.0, 40.0, "visual_rate_hz: must divide the recording rate 40 Hz evenly, got 30"),
])
def test_a_bad_visual_rate_is_refused_before_anything_is_written(tmp_path: Path, visual_rate_hz: float,
                                                                 record_rate_hz: float | None, message: str) -> None:
    tel = syn.make_telemetry(1)
    with pytest.raises(InputError, match=re.escape(message)):
        Recorder.open(tmp_path / "x.mcap", telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S,
                      record_rate_hz=record_rate_hz, visual_rate_hz=visual_rate_hz)
    assert not (tmp_path / "x.mcap").exists()
