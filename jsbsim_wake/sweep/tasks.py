"""What a worker does: one batch of runs in, one result row per run out.

These functions run in the worker processes (or in the calling process in
serial mode).  They never raise for a run's own trouble: an exception inside
a run becomes a row with status ``failed`` and the error text, and a run the
runner stopped early (divergence, trim failure) is a row with status
``diverged`` and its reason, with the metrics of what was simulated.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any


from jsbsim_wake.sweep.metrics import MetricSpec, Samples, evaluate, history_columns
from jsbsim_wake.sweep.spec import DynamicRun, RunSpec, SweepKind
from jsbsim_wake.sweep.static import StaticPoint, evaluate_static

Row = dict[str, Any]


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
    mcap_dir: str | None = None            #: keep = "mcap": OUT/runs
    record_rate_hz: float | None = None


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


def run_dynamic(run: RunSpec, metrics: tuple[MetricSpec, ...], mcap_dir: str | None,
                record_rate_hz: float | None) -> Row:
    from jsbsim_wake.scenario import parse_scenario
    from jsbsim_wake.sim.run import RunOptions, Runner

    row = _base_row(run)
    row.update({m.name: math.nan for m in metrics})
    t0 = time.perf_counter()
    try:
        job: DynamicRun = run.payload
        text = json.dumps(job.scenario_doc, indent=1, default=str)
        scenario = parse_scenario(job.scenario_doc, name=job.scenario_name, source_text=text)
        out = None
        if mcap_dir is not None:
            out = Path(mcap_dir) / f"{run.key}.mcap"
            out.parent.mkdir(parents=True, exist_ok=True)
            out.unlink(missing_ok=True)       # a rerun of a failed run overwrites its partial file
        runner = Runner(scenario, RunOptions(duration_s=job.duration_s, wake=job.wake_coupling,
                                             out_path=out, record_rate_hz=record_rate_hz,
                                             history_columns=history_columns(metrics)))
        summary = runner.run()
        samples = Samples(runner.history, tuple(runner.sim.telemetry.names),
                          {n: tuple(s.phase_names) for n, s in runner.trailer_scripts.items()},
                          dict(getattr(runner, "solo", {})), scenario.dt_s)
        row.update({m.name: evaluate(m, samples) for m in metrics})
        row["sim_time_s"] = summary.sim_time_s
        row["mcap"] = "" if out is None else str(Path("runs") / out.name)
        if summary.ok:
            row["status"] = Status.COMPLETED.value
        elif summary.reason in ("interrupted",) or summary.reason.startswith("error:"):
            row["error"] = summary.reason
        else:
            row["status"] = Status.DIVERGED.value
            row["reason"] = summary.reason
    except Exception as exc:  # one failing run never stops the sweep
        row["error"] = _error_text(exc)
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def execute(batch: Batch) -> list[Row]:
    """Evaluate every run of ``batch`` (the function the workers are given)."""
    if batch.kind is SweepKind.STATIC:
        return [run_static(r, batch.static_metrics) for r in batch.runs]
    return [run_dynamic(r, batch.metrics, batch.mcap_dir, batch.record_rate_hz) for r in batch.runs]
