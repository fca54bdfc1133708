"""What a worker does: one batch of runs in, one result row per run out.

These functions run in the worker processes (or in the calling process in
serial mode).  They never raise for a run's own trouble: an exception inside
a run becomes a row with status ``failed`` and the error text, and a run the
runner stopped early (divergence, trim failure) is a row with status
``diverged`` and its reason, with the metrics of what was simulated.

A run reads its models from the files carried in its task
(:mod:`jsbsim_wake.sweep.models`), so a worker needs only the package.  Each
process writes a set of carried models to disk once and keeps the FDMs of
its clean runs for the next run of the same models (reset, not reloaded:
:mod:`jsbsim_wake.jsbsim_io.pool`).  With
``keep = "mcap"`` the run records into a temporary file on the worker and its
bytes come back in the :class:`BatchResult`; the client writes them under its
``--out`` folder.  A recording larger than :data:`MAX_RECORDING_BYTES` is not
sent back: the run is then ``failed`` with that reason (its metrics are kept).
"""

from __future__ import annotations

import functools
import json
import math
import tempfile
import time
import traceback
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any


from jsbsim_wake.sweep.metrics import MetricSpec, Samples, evaluate_columns, history_columns, metric_columns
from jsbsim_wake.sweep.spec import DynamicRun, RunSpec, SweepKind
from jsbsim_wake.sweep.static import StaticPoint, evaluate_static

Row = dict[str, Any]

#: the largest recording a worker sends back to the client (one message of that size)
MAX_RECORDING_BYTES = 256 * 1024 * 1024
#: simulated time of a warm-up run (enough steps to pass every periodic check once)
WARM_UP_S = 0.1


class Status(str, Enum):
    COMPLETED = "completed"   #: ran to the end
    DIVERGED = "diverged"     #: stopped early for a stated reason (a result, not an error)
    FAILED = "failed"         #: an exception; the error text says which (rerun on resume)


@dataclass(frozen=True)
class Batch:
    """One task: several runs of one sweep, with what the worker needs to evaluate them."""

    kind: SweepKind
    runs: tuple[RunSpec, ...]
    metrics: tuple[MetricSpec, ...] = ()
    static_metrics: tuple[str, ...] = ()
    record: bool = False                   #: keep = "mcap": send each run's recording back
    record_rate_hz: float | None = None


@dataclass(frozen=True)
class BatchResult:
    """What a task returns: one row per run, and the recordings by run key (keep = "mcap")."""

    rows: list[Row]
    recordings: dict[str, bytes] = field(default_factory=dict)


def _base_row(run: RunSpec) -> Row:
    return {"run": run.index, "key": run.key, **run.param_dict(), "status": Status.FAILED.value,
            "reason": "", "error": "", "sim_time_s": math.nan, "wall_time_s": math.nan, "mcap": ""}


def _error_text(exc: BaseException) -> str:
    last = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
    where = f" (at {Path(last[0].filename).name}:{last[0].lineno})" if last else ""
    return f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")


def run_static(run: RunSpec, metric_names: tuple[str, ...]) -> Row:
    row = _base_row(run)
    t0 = time.perf_counter()
    try:
        point: StaticPoint = run.payload
        values = evaluate_static(point)
        row.update({name: values[name] for name in metric_names})
        row["status"] = Status.COMPLETED.value
    except Exception as exc:  # one bad point never stops the sweep
        row.update({name: math.nan for name in metric_names})
        row["error"] = _error_text(exc)
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _scenario(job: DynamicRun, aircraft_dir: Path | None):
    """The run's scenario, on the carried models (``aircraft_dir``) instead of the client's folder."""
    from jsbsim_wake.scenario import parse_scenario

    doc = {k: x for k, x in job.scenario_doc.items() if k != "aircraft_dir"}
    if aircraft_dir is not None:
        doc["aircraft_dir"] = str(aircraft_dir)
    # the recording keeps the scenario as the user wrote it (aircraft_dir included)
    text = json.dumps(job.scenario_doc, indent=1, default=str)
    return parse_scenario(doc, name=job.scenario_name, source_text=text)


class _ProcessCache:
    """What a worker process keeps from one run to the next: the carried models on disk, the FDMs and
    the recorder's writer process.

    Built on first use, one per process (each Dask worker, or the client in
    serial mode).  A run on a reused FDM equals the run on a fresh one bit
    for bit (:mod:`jsbsim_wake.jsbsim_io.pool`), so the table does not
    depend on which worker ran what after what.
    """

    def __init__(self) -> None:
        from jsbsim_wake.jsbsim_io.pool import FdmPool
        from jsbsim_wake.record.process import WriterPool
        from jsbsim_wake.sweep.models import ModelFolders

        self.fdms = FdmPool()
        self.models = ModelFolders()
        self.writers = WriterPool()     # keep = "mcap": one writer process serves run after run


@functools.cache
def _process_cache() -> _ProcessCache:
    """This process's cache, made on first use."""
    return _ProcessCache()


def _simulate(run: RunSpec, job: DynamicRun, metrics: tuple[MetricSpec, ...],
              out: Path | None, record_rate_hz: float | None, row: Row) -> None:
    from jsbsim_wake.sim.run import RunOptions, Runner

    cache = _process_cache()
    scenario = _scenario(job, None if job.models is None else cache.models.folder(job.models))
    runner = Runner(scenario, RunOptions(duration_s=job.duration_s, wake=job.wake_coupling,
                                         out_path=out, record_rate_hz=record_rate_hz,
                                         history_columns=history_columns(metrics), fdm_pool=cache.fdms,
                                         solo=job.solo,
                                         writer_factory=None if out is None else cache.writers))
    summary = runner.run()
    samples = Samples(runner.history, tuple(runner.sim.telemetry.names),
                      {n: tuple(s.phase_names) for n, s in runner.trailer_scripts.items()},
                      dict(getattr(runner, "solo", {})), scenario.dt_s, runner.solo_history,
                      {e.follower: e.figures for e in summary.severity})
    for m in metrics:
        row.update(evaluate_columns(m, samples))
    row["sim_time_s"] = summary.sim_time_s
    if summary.ok:
        row["status"] = Status.COMPLETED.value
    elif summary.reason in ("interrupted",) or summary.reason.startswith("error:"):
        row["error"] = summary.reason
    else:
        row["status"] = Status.DIVERGED.value
        row["reason"] = summary.reason


def run_dynamic(run: RunSpec, metrics: tuple[MetricSpec, ...], record: bool,
                record_rate_hz: float | None) -> tuple[Row, bytes | None]:
    """One dynamic run: its row, and its recording's bytes (``record``; also a partial one)."""
    row = _base_row(run)
    row.update({c: math.nan for m in metrics for c in metric_columns(m)})
    recording = None
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="jsbsim_wake_run_") as tmp:
        out = Path(tmp) / f"{run.key}.mcap" if record else None
        try:
            _simulate(run, run.payload, metrics, out, record_rate_hz, row)
        except Exception as exc:  # one failing run never stops the sweep
            row["error"] = _error_text(exc)
        if out is not None and out.is_file():
            size = out.stat().st_size
            if size > MAX_RECORDING_BYTES:
                row["status"] = Status.FAILED.value
                row["error"] = (f"recording of {size / 2**20:.0f} MiB is larger than the "
                                f"{MAX_RECORDING_BYTES // 2**20} MiB a worker sends back "
                                "(lower record_rate_hz or duration_s)")
            else:
                recording = out.read_bytes()
    row["wall_time_s"] = time.perf_counter() - t0
    return row, recording


def execute(batch: Batch) -> BatchResult:
    """Evaluate every run of ``batch`` (the function the workers are given)."""
    _defer_scipy_linalg()
    if batch.kind is SweepKind.STATIC:
        return BatchResult([run_static(r, batch.static_metrics) for r in batch.runs])
    result = BatchResult([])
    for r in batch.runs:
        row, recording = run_dynamic(r, batch.metrics, batch.record, batch.record_rate_hz)
        result.rows.append(row)
        if recording is not None:
            result.recordings[r.key] = recording
    return result


def _defer_scipy_linalg() -> None:
    """A worker process is not started by our command line: keep numba's BLAS probe from importing
    scipy.linalg here too (:mod:`jsbsim_wake.startup`; about 0.3 s per worker)."""
    from jsbsim_wake.startup import defer_scipy_linalg

    defer_scipy_linalg()


def warm_up(batch: Batch) -> float:
    """Run the first run of ``batch`` for :data:`WARM_UP_S` and discard it; returns the wall time (s).

    Loads (or compiles) the numba kernels, imports JSBSim and reads the models
    once in this process, so that the first real run is timed like the others.
    """
    t0 = time.perf_counter()
    _defer_scipy_linalg()
    run = batch.runs[0]
    if batch.kind is SweepKind.STATIC:
        run_static(run, batch.static_metrics)
    else:
        short = replace(run, payload=replace(run.payload, duration_s=WARM_UP_S))
        run_dynamic(short, batch.metrics, batch.record, batch.record_rate_hz)
    return time.perf_counter() - t0
