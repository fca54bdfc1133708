"""A recording whose process is killed keeps everything up to its last flushed second."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

import pytest

import synthetic_run as syn
from jsbsim_wake.errors import RunFault
from jsbsim_wake.record import BackPressure, ReadMode, Recorder, WriterProcess, load_run
from jsbsim_wake.record.topics import LOST_PARENT_REASON, AircraftTopic
from jsbsim_wake.telemetry import AC

HERE = Path(__file__).parent
JSBSIM_WAKE = Path(sys.executable).parent / "jsbsim-wake"
SYNC_AT_S = 4.0


def start_held_run(path: Path) -> tuple[subprocess.Popen, int]:
    """Start a synthetic run that syncs at SYNC_AT_S and then waits to be killed; (process, writer pid)."""
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "synthetic_run.py"), str(path), "--seconds", "60",
         "--sync-at", str(SYNC_AT_S), "--hold"],
        stdout=subprocess.PIPE, text=True, start_new_session=True,
    )
    line = proc.stdout.readline().split()  # type: ignore[union-attr]
    assert line[0] == "synced", line
    return proc, int(line[2])


def wait_gone(pid: int) -> None:
    """Wait (generously) until process ``pid`` has exited; it is not our child, so poll /proc."""
    deadline = time.monotonic() + 60.0
    status = Path(f"/proc/{pid}/status")
    while time.monotonic() < deadline:
        try:
            if "\nState:\tZ" in status.read_text():
                return
        except FileNotFoundError:
            return
        time.sleep(0.05)
    raise AssertionError(f"process {pid} still running")


def assert_recovered_up_to_sync(run_path: Path) -> None:
    run = load_run(run_path)
    assert not run.complete
    state = run.topic("wing1", AircraftTopic.STATE)
    expected_rows = int(round(SYNC_AT_S / syn.DT_S)) + 1
    assert state["t_s"].size == expected_rows
    assert state["t_s"][-1] == (expected_rows - 1) * syn.DT_S
    tel = syn.make_telemetry(1)
    syn.fill(tel, expected_rows - 1)
    np.testing.assert_array_equal(state["n_m"][-1], tel.aircraft[1, AC.N_M])


def test_sigkill_of_the_whole_run_leaves_a_readable_truncated_file(tmp_path: Path) -> None:
    path = tmp_path / "killed.mcap"
    proc, writer_pid = start_held_run(path)
    os.killpg(proc.pid, signal.SIGKILL)  # the run's own session: the synthetic run and its writer
    proc.wait()
    wait_gone(writer_pid)
    with path.open("rb") as f:
        assert f.read()[-8:] != b"\x89MCAP0\r\n"  # no footer magic: the file really was cut off
    assert_recovered_up_to_sync(path)
    assert load_run(path, ReadMode.STREAMING).status == ""
    out = subprocess.run([str(JSBSIM_WAKE), "inspect", str(path), "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["complete"] is False
    assert doc["duration_s"] == SYNC_AT_S
    text = subprocess.run([str(JSBSIM_WAKE), "inspect", str(path)], capture_output=True, text=True).stdout
    assert "INCOMPLETE" in text


def test_writer_finishes_the_file_when_its_parent_is_killed(tmp_path: Path) -> None:
    path = tmp_path / "orphan.mcap"
    proc, writer_pid = start_held_run(path)
    os.kill(proc.pid, signal.SIGKILL)  # the parent only
    proc.wait()
    wait_gone(writer_pid)
    run = load_run(path, ReadMode.SEEKING)  # the writer wrote a summary
    assert run.status == LOST_PARENT_REASON
    assert_recovered_up_to_sync(path)


def test_a_parent_gone_before_the_writer_replied_leaves_a_finished_file_and_no_traceback(tmp_path: Path) -> None:
    """The recorder reads the writer's READY lazily; a parent that exits first breaks the reply pipe."""
    path = tmp_path / "early.mcap"
    script = (f"import os, sys; sys.path.insert(0, {str(HERE)!r}); import synthetic_run as syn\n"
              "from jsbsim_wake.record import Recorder\n"
              "tel = syn.make_telemetry(1)\n"
              f"rec = Recorder.open({str(path)!r}, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S)\n"
              "os._exit(0)\n")
    # stderr is shared with the writer: communicate() returns once the writer has exited too
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0
    assert "Traceback" not in proc.stderr, proc.stderr
    run = load_run(path, ReadMode.SEEKING)
    assert run.status == LOST_PARENT_REASON


def test_writer_ignores_sigint(tmp_path: Path) -> None:
    path = tmp_path / "sigint.mcap"
    tel = syn.make_telemetry(1)
    with Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S) as rec:
        os.kill(rec.writer_pid, signal.SIGINT)  # as a Ctrl-C to the terminal's process group would
        for _ in syn.steps(tel, 2.0):
            rec.record(tel)
    run = load_run(path, ReadMode.SEEKING)
    assert run.complete and run.status == "completed"
    assert run.counts["/aircraft/wing1/state"] == 241


def test_the_loop_does_not_wait_for_a_stopped_writer_until_the_queue_is_full(tmp_path: Path) -> None:
    path = tmp_path / "stopped.mcap"
    tel = syn.make_telemetry(1)
    steps = syn.steps(tel, 40.0)
    rows = 0

    def record_block() -> None:
        nonlocal rows
        for _ in range(120):
            next(steps)
            rec.record(tel)
            rows += 1

    rec = Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S, max_queued_blocks=3)
    record_block()
    rec.sync()  # the writer is up and reading
    pid = rec.writer_pid
    os.kill(pid, signal.SIGSTOP)
    watchdog = threading.Timer(60.0, os.kill, (pid, signal.SIGCONT))  # never leave it stopped
    watchdog.start()
    try:
        # first the pipe fills, then the queue: no hand-off waits (a wait would last until the watchdog)
        blocks = 0
        while rec.queued_blocks < rec.max_queued_blocks:
            record_block()
            blocks += 1
            assert blocks < 100, "the pipe never filled"
        assert rec.backpressure == BackPressure(0, 0.0)
        assert blocks > rec.max_queued_blocks  # the pipe itself took some blocks first
        # one more block and every buffer is queued: that hand-off waits until the writer runs again
        threading.Timer(0.5, os.kill, (pid, signal.SIGCONT)).start()
        record_block()
        assert rec.backpressure.waits == 1 and rec.backpressure.seconds >= 0.45
    finally:
        os.kill(pid, signal.SIGCONT)
        watchdog.cancel()
    record_block()
    rec.finish("completed")
    assert rec.backpressure.waits == 1
    # nothing was lost or overwritten while queued: every row, bit for bit
    run = load_run(path, ReadMode.SEEKING)
    assert run.complete and run.status == "completed"
    state = run.topic("wing1", AircraftTopic.STATE)
    assert state["t_s"].size == rows
    np.testing.assert_array_equal(state["t_s"], np.arange(rows) * syn.DT_S)
    for step in (0, 121, rows // 2, rows - 1):
        syn.fill(tel, step)
        assert state["n_m"][step] == tel.aircraft[1, AC.N_M] and state["t_s"][step] == tel.aircraft[1, AC.T_S]


def test_a_killed_writer_is_a_run_fault_and_the_flushed_seconds_are_kept(tmp_path: Path) -> None:
    path = tmp_path / "writer_killed.mcap"
    tel = syn.make_telemetry(1)
    steps = syn.steps(tel, 30.0)
    rec = Recorder.open(path, telemetry=tel, metadata=syn.make_metadata(tel), dt_s=syn.DT_S)
    for _ in range(int(round(SYNC_AT_S / syn.DT_S)) + 1):
        next(steps)
        rec.record(tel)
    rec.sync()
    os.kill(rec.writer_pid, signal.SIGKILL)
    wait_gone(rec.writer_pid)
    with pytest.raises(RunFault, match="writer process for .*writer_killed.mcap died"):
        for _ in steps:
            rec.record(tel)
    with pytest.raises(RunFault, match="died"):
        rec.finish("completed")
    assert rec.finished
    assert_recovered_up_to_sync(path)


def test_a_run_whose_writer_is_killed_stops_with_a_run_fault(tmp_path: Path) -> None:
    from jsbsim_wake.scenario import load_scenario
    from jsbsim_wake.sim.run import RunOptions, Runner

    path = tmp_path / "run.mcap"
    writers: list[WriterProcess] = []

    def factory() -> WriterProcess:
        writers.append(WriterProcess())
        return writers[-1]

    def kill_at_3_s(t_s: float, total_s: float) -> None:
        if t_s >= 3.0 and writers[0].pid is None and not killed:
            # the loop flies 3 s in a few tens of milliseconds: have the writer put everything so far in
            # the file first, so that what the file must keep is known
            runner.loop._recorder.sync()
            synced.append(runner.loop.history.n)
            killed.append(True)
            os.kill(pids[0], signal.SIGKILL)
            runner.loop._recorder._process.wait(timeout=30)    # dead before the next hand-off

    killed: list[bool] = []
    synced: list[int] = []
    runner = Runner(load_scenario("formation"), RunOptions(duration_s=8.0, out_path=path, writer_factory=factory))
    pids = [writers[0].pid]
    summary = runner.run(progress=kill_at_3_s)
    assert killed and not summary.ok
    assert "recorder: the writer process for" in summary.reason and "died" in summary.reason
    assert 3.0 <= summary.sim_time_s < 5.0
    run = load_run(path)  # everything the writer had put in the file before it was killed
    t_s = run.topic("lead", AircraftTopic.STATE)["t_s"]
    assert not run.complete and t_s.size == synced[0]
    np.testing.assert_allclose(np.diff(t_s), 1.0 / 120.0, rtol=0, atol=1e-9)  # no step missing
