"""Dynamic sweeps on real JSBSim runs: serial vs a real LocalCluster, a killed worker, resume,
diverged and failing runs."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.sweep import ExecOptions, load_sweep, read_table, run_sweep
from jsbsim_wake.sweep.table import JOURNAL_NAME

SWEEP = """\
name = "small"
scenario = "formation"
[set]
duration_s = 8.0
"aircraft.wing.script" = [{ name = "hold", at_s = 0.0, to = [2.0, 1.0, 0.0] }]
[grid]
trailer_z_span = [0.0, 0.1]
trailer_y_span = [1.0, 1.1, 1.25, 1.5]
[[metrics]]
kind = "thrust_change_pct"
after_s = 4.0
[[metrics]]
kind = "max_abs_roll_rad"
[[metrics]]
kind = "station_keeping_rms_m"
phase = "hold"
[[metrics]]
kind = "mean"
name = "mean_alpha_rad"
column = "alpha_rad"
"""
N_RUNS = 8


def _cli(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "import sys; from jsbsim_wake.cli import main; "
                             "sys.exit(main(sys.argv[1:]))", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _comparable(cols: dict) -> dict:
    """The table without wall times, NaN made comparable."""
    return {k: ["nan" if isinstance(x, float) and math.isnan(x) else x for x in v]
            for k, v in cols.items() if k != "wall_time_s"}


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("sweep") / "small.toml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def serial(sweep_file, tmp_path_factory):
    """The reference: every run in this process, one after the other."""
    out = tmp_path_factory.mktemp("serial")
    result = run_sweep(load_sweep(str(sweep_file)), ExecOptions(out_dir=out, workers=0))
    return out, result


def test_serial_sweep_gives_one_row_per_run(serial):
    out, result = serial
    cols = read_table(out / "results.parquet")
    assert result.counts == {"completed": N_RUNS}
    assert cols["run"] == list(range(N_RUNS))
    assert cols["trailer_y_span"][:4] == [1.0, 1.1, 1.25, 1.5]
    assert all(abs(t - 8.0) < 0.05 for t in cols["sim_time_s"])
    # the trailer's right wing in the leader's upwash needs less thrust than solo
    assert all(x < 0 for x in cols["thrust_change_pct"])
    assert all(math.isfinite(x) for x in cols["mean_alpha_rad"])
    assert len((out / "results.csv").read_text().splitlines()) == N_RUNS + 1


def test_local_cluster_of_two_workers_gives_the_serial_table(serial, sweep_file, tmp_path):
    proc = _cli("sweep", str(sweep_file), "--workers", "2", "--out", str(tmp_path), "--quiet")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert _comparable(read_table(tmp_path / "results.parquet")) == \
        _comparable(read_table(serial[0] / "results.parquet"))


def test_sweep_survives_a_killed_worker(serial, sweep_file, tmp_path):
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        pids_before = set(client.run(os.getpid).values())
        proc = _cli("sweep", str(sweep_file), "--scheduler", cluster.scheduler_address,
                    "--out", str(tmp_path), "--quiet")
        journal = tmp_path / JOURNAL_NAME
        rows_at_kill = None
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None:
            if journal.exists() and journal.read_text().count("\n") >= 1:
                rows_at_kill = journal.read_text().count("\n")
                os.kill(sorted(pids_before)[0], signal.SIGKILL)
                break
            time.sleep(0.02)
        _, err = proc.communicate(timeout=120)
        assert rows_at_kill is not None and rows_at_kill < N_RUNS, "the kill came too late"
        assert proc.returncode == 0, err
        client.wait_for_workers(2, timeout=30)
        assert set(client.run(os.getpid).values()) != pids_before     # the nanny replaced it
    assert _comparable(read_table(tmp_path / "results.parquet")) == \
        _comparable(read_table(serial[0] / "results.parquet"))


def test_rerun_skips_finished_rows(serial, sweep_file, tmp_path):
    out = tmp_path / "resume"
    out.mkdir()
    lines = (serial[0] / JOURNAL_NAME).read_text().splitlines()
    (out / JOURNAL_NAME).write_text("\n".join(lines[:5]) + "\n" + lines[5][:20])   # last line cut by a kill
    spec = load_sweep(str(sweep_file))
    result = run_sweep(spec, ExecOptions(out_dir=out, workers=0))
    assert result.n_skipped == 5
    assert (out / JOURNAL_NAME).read_text().count('"status"') == 5 + (N_RUNS - 5)
    assert _comparable(read_table(out / "results.parquet")) == \
        _comparable(read_table(serial[0] / "results.parquet"))
    again = run_sweep(spec, ExecOptions(out_dir=out, workers=0))
    assert again.n_skipped == N_RUNS


def test_diverged_and_failed_runs_do_not_stop_the_sweep(tmp_path):
    text = textwrap.dedent("""\
        scenario = "formation"
        keep = "mcap"
        record_rate_hz = 30.0
        [set]
        duration_s = 6.0
        [[cases]]
        trailer_y_span = 1.2
        [[cases]]
        trailer_y_span = 1.3
        "limits.max_separation_m" = 1.0
        [[cases]]
        trailer_y_span = 1.4
        [[metrics]]
        kind = "thrust_change_pct"
        after_s = 2.0
        """)
    path = tmp_path / "s.toml"
    path.write_text(text)
    spec = load_sweep(str(path))
    out = tmp_path / "out"
    (out / "runs" / f"{spec.runs[2].key}.mcap").mkdir(parents=True)   # cannot be written
    result = run_sweep(spec, ExecOptions(out_dir=out, workers=0))
    cols = read_table(out / "results.parquet")
    assert cols["status"] == ["completed", "diverged", "failed"]
    assert "from its leader" in cols["reason"][1]
    assert cols["error"][2] and cols["error"][0] == "" and cols["error"][1] == ""
    assert result.counts == {"completed": 1, "diverged": 1, "failed": 1}
    # the kept recording agrees with the sampled metric (10 Hz samples vs 30 Hz recording)
    run = load_run(out / cols["mcap"][0])
    state = run.topic("wing", AircraftTopic.STATE)
    ref = run.solo_reference("wing")["thrust_n"]
    mask = state["t_s"] >= 2.0
    from_mcap = 100.0 * (np.mean(state["thrust_n"][mask]) / ref - 1.0)
    assert abs(from_mcap - cols["thrust_change_pct"][0]) < 0.3
    # a rerun tries the failed run again, and only that one
    os.rmdir(out / "runs" / f"{spec.runs[2].key}.mcap")
    again = run_sweep(spec, ExecOptions(out_dir=out, workers=0))
    assert again.n_skipped == 2 and again.counts == {"completed": 2, "diverged": 1}


def test_the_local_clusters_workers_run_without_the_dashboards_samplers(tmp_path):
    """The profiler and monitors that serve Dask's dashboard are off (or slow) in our local workers."""
    import dask

    from jsbsim_wake.sweep.executor import LOCAL_WORKER_CONFIG, _batches, _dask_client

    spec = load_sweep("paper-static")
    batch = next(_batches(spec, list(spec.runs[:1])))
    with _dask_client(ExecOptions(out_dir=tmp_path, workers=1), batch) as (client, n_workers):
        got = client.run(lambda: {k: dask.config.get(k) for k in LOCAL_WORKER_CONFIG})
        # warmed up (the coupling kernels loaded) without numba's BLAS probe importing scipy.linalg
        linalg = client.run(lambda: ("numba.np.arraymath" in sys.modules, "scipy.linalg" in sys.modules))
    assert n_workers == 1 and list(got.values()) == [LOCAL_WORKER_CONFIG]
    assert list(linalg.values()) == [(True, False)]
    assert LOCAL_WORKER_CONFIG["distributed.worker.profile.enabled"] is False
