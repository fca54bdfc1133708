"""Run a sweep: serially, on a LocalCluster of worker processes, or on a given cluster.

Dask distributes :func:`jsbsim_wake.sweep.tasks.execute` over batches of
runs.  By default a :class:`~dask.distributed.LocalCluster` of N worker
processes with one thread each is started (JSBSim and numba then run in the
workers, one run per process at a time); ``scheduler`` connects to an
existing cluster instead (its workers need the same jsbsim_wake installed,
nothing else: the model files travel with the tasks and recordings come back
to this process).  Before any task is sent the cluster is checked and every
worker warmed up (:mod:`.cluster`).  A worker that dies is replaced by its
nanny and the scheduler gives its task to another worker; a task that kills
workers repeatedly ends as failed rows.

Recordings (``keep = "mcap"``) are written by this process under
``OUT/runs/<key>.mcap`` (atomically), before their row enters the journal.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from jsbsim_wake.errors import InputError
from jsbsim_wake.sweep.cluster import DEFAULT_WORKER_WAIT_S
from jsbsim_wake.sweep.metrics import metric_columns
from jsbsim_wake.sweep.spec import RESERVED_COLUMNS, Keep, RunSpec, SweepSpec
from jsbsim_wake.sweep.table import Journal, build_columns, write_tables
from jsbsim_wake.sweep.tasks import Batch, BatchResult, Row, Status, execute

#: Settings of the local cluster's workers.  Dask's defaults serve its dashboard: a statistical profiler
#: that samples the running task's stack every 10 ms, an event-loop watchdog every 20 ms and a system
#: monitor every 0.5 s, all in the worker's process, where they take the GIL from the run.  The local
#: cluster has no dashboard; with these settings a run on a worker costs what it costs serially
#: (measured: formation-map 12.2 -> 10.0 s on 2 workers, 22.6 -> 18.5 s on 1).
LOCAL_WORKER_CONFIG: dict[str, object] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}
SOURCE_COPY_NAME = "sweep.toml"
RECORDINGS_DIR = "runs"


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class ExecOptions:
    out_dir: Path
    workers: int = field(default_factory=default_workers)   #: 0: serial, in this process
    scheduler: str | None = None                            #: address of an existing cluster
    limit: int | None = None                                #: only the first N runs of the design
    progress: bool = False                                  #: show a progress bar on stderr
    worker_wait_s: float = DEFAULT_WORKER_WAIT_S            #: how long to wait for the first worker


@dataclass(frozen=True)
class SweepResult:
    spec: SweepSpec
    out_dir: Path
    n_runs: int                       #: runs in this sweep (after --limit)
    n_skipped: int                    #: runs already finished in the journal
    counts: dict[str, int]            #: status -> rows, over the whole table
    wall_time_s: float
    files: tuple[Path, ...]
    columns: dict[str, list[Any]]
    n_ran: int = 0                    #: runs executed by this call (unique, not skipped)
    n_workers: int = 0                #: 0: serial

    @property
    def runs_per_s(self) -> float:
        """Runs executed per second of this call's wall time (set-up included)."""
        return self.n_ran / self.wall_time_s if self.wall_time_s > 0 else float("nan")

    @property
    def n_failed(self) -> int:
        return self.counts.get(Status.FAILED.value, 0)

    def first_error(self) -> tuple[int, str] | None:
        """(run, error) of the first failed run in design order."""
        for run, status, error in zip(self.columns["run"], self.columns["status"], self.columns["error"]):
            if status == Status.FAILED.value:
                return run, error or "no error text"
        return None


def _batches(spec: SweepSpec, runs: list[RunSpec]) -> Iterator[Batch]:
    for i in range(0, len(runs), spec.batch):
        yield Batch(spec.kind, tuple(runs[i:i + spec.batch]), spec.metrics, spec.static_metrics,
                    spec.keep is Keep.MCAP, spec.record_rate_hz)


def _failed_rows(batch: Batch, error: str) -> list[Row]:
    rows = []
    for run in batch.runs:
        rows.append({"run": run.index, "key": run.key, **run.param_dict(),
                     **{m: float("nan") for m in (batch.static_metrics
                                                  or [c for m in batch.metrics for c in metric_columns(m)])},
                     "status": Status.FAILED.value, "reason": "", "error": error,
                     "sim_time_s": float("nan"), "wall_time_s": float("nan"), "mcap": ""})
    return rows


def _progress_bar(total: int, enabled: bool, name: str):
    from tqdm import tqdm
    return tqdm(total=total, desc=name, unit="run", disable=not enabled, file=sys.stderr,
                dynamic_ncols=True)


class _Sink:
    """Takes each task's result: writes its recordings, then appends its rows to the journal."""

    def __init__(self, journal: Journal, out_dir: Path, bar) -> None:
        self.journal, self.bar = journal, bar
        self.recordings = out_dir / RECORDINGS_DIR

    def __call__(self, result: BatchResult) -> None:
        for row in result.rows:
            data = result.recordings.get(row["key"])
            if data is not None:
                self._write(row, data)
        self.journal.append(result.rows)
        self.bar.update(len(result.rows))

    def _write(self, row: Row, data: bytes) -> None:
        name = f"{row['key']}.mcap"
        path, tmp = self.recordings / name, self.recordings / f".{name}.tmp"
        try:
            self.recordings.mkdir(parents=True, exist_ok=True)
            tmp.write_bytes(data)
            os.replace(tmp, path)       # a rerun replaces the partial recording of a failed run
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            row["status"] = Status.FAILED.value
            row["error"] = f"cannot write the recording {str(path)!r}: {exc.strerror or exc}"
            return
        row["mcap"] = f"{RECORDINGS_DIR}/{name}"


def _run_serial(batches: list[Batch], sink: _Sink) -> None:
    for batch in batches:
        sink(execute(batch))


@contextmanager
def _dask_client(options: ExecOptions, first: Batch,
                 closing: list[threading.Thread] | None = None) -> Iterator[tuple[Any, int]]:
    """(client, number of workers) of a checked and warmed-up cluster; closed on exit.

    With ``closing``, a clean exit closes the client and the local cluster in
    a thread appended to it (join it: stopping the workers then overlaps the
    writing of the tables and plots); an exception closes them at once.
    """
    from dask.distributed import Client, LocalCluster

    from jsbsim_wake.sweep.cluster import check_workers, connect, warm_workers

    import dask

    cluster = None
    if options.scheduler is not None:
        client = connect(options.scheduler)
        where = f"scheduler {client.scheduler.address}"
    else:
        with dask.config.set(LOCAL_WORKER_CONFIG):   # the nannies hand this config to their workers
            cluster = LocalCluster(n_workers=options.workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None,
                                   silence_logs=logging.CRITICAL)
        client = Client(cluster)
        where = "local cluster"

    def close() -> None:
        client.close()
        if cluster is not None:
            cluster.close()

    try:
        n_workers = check_workers(client, where, options.worker_wait_s)
        warm_workers(client, first)
        yield client, n_workers
    except BaseException:
        close()
        raise
    if closing is None:
        close()
    else:
        closing.append(threading.Thread(target=close, name="jsbsim-wake-cluster-close"))
        closing[-1].start()


def _run_dask(client, batches: list[Batch], sink: _Sink) -> None:
    from dask.distributed import as_completed

    futures = client.map(execute, batches, pure=False)
    origin = {f.key: b for f, b in zip(futures, batches)}
    for future in as_completed(futures):
        if future.status == "finished":
            result = future.result()
        else:   # the task itself died (e.g. it killed its workers again and again)
            exc = future.exception()
            result = BatchResult(_failed_rows(origin[future.key],
                                              f"{type(exc).__name__}: {exc}".replace("\n", " ")))
        sink(result)
        future.release()


def _prepare_out(spec: SweepSpec, out_dir: Path) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"out_dir: cannot create {str(out_dir)!r}: {exc.strerror or exc}") from None
    if spec.source_text:
        (out_dir / SOURCE_COPY_NAME).write_text(spec.source_text)


def table_columns(spec: SweepSpec, runs: list[RunSpec], rows: dict[str, Row]) -> dict[str, list[Any]]:
    """The results table of ``runs`` (design order) from the journal's rows."""
    names = ["run", "key", *spec.parameters, *spec.metric_names,
             *(c for c in RESERVED_COLUMNS if c not in ("run", "key"))]
    ordered = []
    for run in runs:
        row = rows.get(run.key)
        if row is None:          # cannot happen after a completed sweep; kept for safety
            row = _failed_rows(Batch(spec.kind, (run,), spec.metrics, spec.static_metrics),
                               "not run")[0]
        ordered.append({**row, "run": run.index})
    return build_columns(ordered, names)


def run_sweep(spec: SweepSpec, options: ExecOptions) -> SweepResult:
    """Run every unfinished run of ``spec`` and write the tables (and plots) into the out dir."""
    if options.workers < 0:
        raise InputError(f"workers: must be >= 0, got {options.workers}")
    if options.limit is not None and options.limit < 1:
        raise InputError(f"limit: must be >= 1, got {options.limit}")
    if not options.worker_wait_s > 0:
        raise InputError(f"worker_wait_s: must be > 0 s, got {options.worker_wait_s}")
    out_dir = Path(options.out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"out_dir: {str(out_dir)!r} exists and is not a directory")
    if spec.plots:                       # matplotlib itself is imported when the plots are drawn
        from jsbsim_wake.paper.figures import check_pyplot
        check_pyplot()
    runs = list(spec.runs[:options.limit] if options.limit else spec.runs)
    wall0 = time.perf_counter()
    journal = Journal(out_dir)
    finished = journal.finished_keys()
    # a design may hold the same run twice (e.g. where two grids cross): it runs once
    todo = list({r.key: r for r in reversed(runs) if r.key not in finished}.values())[::-1]
    batches = list(_batches(spec, todo))
    n_workers = 0
    closing: list[threading.Thread] = []
    # the output folder is made only once the cluster is known to work: a bad address or
    # cluster leaves nothing behind
    with _progress_bar(len(todo), options.progress, spec.name) as bar:
        sink = _Sink(journal, out_dir, bar)
        if not batches:
            _prepare_out(spec, out_dir)
        elif options.workers == 0 and options.scheduler is None:
            _prepare_out(spec, out_dir)
            _run_serial(batches, sink)
        else:
            with _dask_client(options, batches[0], closing) as (client, n_workers):
                _prepare_out(spec, out_dir)
                _run_dask(client, batches, sink)
    try:             # the workers stop meanwhile
        columns = table_columns(spec, runs, journal.read())
        files = write_tables(columns, out_dir)
        if spec.metrics:                 # dynamic sweeps: the encounter statistics, when it is one
            from jsbsim_wake.sweep.encounter_stats import write_encounter_statistics
            files += write_encounter_statistics(spec, columns, out_dir)
            from jsbsim_wake.sweep.pairwise import write_pairwise_separations
            files += write_pairwise_separations(spec, columns, out_dir)
        if spec.plots:
            from jsbsim_wake.sweep.plot import write_heatmaps
            files += write_heatmaps(spec, columns, out_dir)
    finally:
        for thread in closing:
            thread.join()
    counts = dict(Counter(columns["status"]))
    return SweepResult(spec, out_dir, len(runs), sum(r.key in finished for r in runs), counts,
                       time.perf_counter() - wall0, tuple(files), columns, len(todo), n_workers)
