"""``jsbsim-wake sweep SWEEP`` and ``jsbsim-wake sweeps``.

Exit status: 0 when every run is a result (completed or diverged: physical
outcomes), 1 when any run failed (an exception; the table is written all the
same and the summary names the first error), 2 for bad input or a cluster
that cannot run the sweep (one line on stderr).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

#: seconds to wait for the first worker (jsbsim_wake.sweep.cluster.DEFAULT_WORKER_WAIT_S; not
#: imported here: the command line must not import the sweep machinery to build its parser)
DEFAULT_WORKER_WAIT_S = 15.0


def _summary_lines(result) -> list[str]:
    spec, cols = result.spec, result.columns
    status = ", ".join(f"{n} {s}" for s, n in sorted(result.counts.items()))
    where = f"{result.n_workers} workers" if result.n_workers else "serial"
    lines = [f"sweep           {spec.name} ({spec.kind.value}, {result.n_runs} runs: {status})",
             f"skipped         {result.n_skipped} already finished",
             f"wall time       {result.wall_time_s:.1f} s for {result.n_ran} runs ({where})"
             + (f", {result.runs_per_s:.2f} runs/s" if result.n_ran else "")]
    first = result.first_error()
    if first is not None:
        lines.append(f"failed          {result.n_failed} of {result.n_runs} runs; "
                     f"first: run {first[0]}: {first[1]}")
    ok = [i for i, s in enumerate(cols["status"]) if s == "completed"]
    for name in spec.metric_names:
        values = [cols[name][i] for i in ok if cols[name][i] is not None and math.isfinite(cols[name][i])]
        if not values:
            lines.append(f"{name:<28} no finite values")
            continue
        mean = sum(values) / len(values)
        lines.append(f"{name:<28} mean {mean:11.5g}  min {min(values):11.5g}  max {max(values):11.5g}"
                     f"  (n = {len(values)})")
    for m in spec.metrics:
        if m.kind.value == "exceeds":
            values = [cols[m.name][i] for i in ok if math.isfinite(cols[m.name][i])]
            if values:
                lo, hi = _wilson(sum(values), len(values))
                lines.append(f"P({m.name})  {sum(values) / len(values):.3f} "
                             f"(95% interval {lo:.3f}-{hi:.3f}, {len(values)} runs)")
    for path in result.files:
        lines.append(f"wrote           {path}")
    return lines


def _wilson(k: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n."""
    p = k / n
    d = 1.0 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


#: the sweep library's names of its options (its InputError messages start with them) -> this command's flags
_FLAGS = {"scheduler": "--scheduler", "out_dir": "--out", "workers": "--workers", "limit": "--limit",
          "worker_wait_s": "--worker-wait"}


def sweep(args: argparse.Namespace) -> int:
    from jsbsim_wake.cli.flags import with_flags
    from jsbsim_wake.errors import InputError
    from jsbsim_wake.outputs import check_dir
    from jsbsim_wake.sweep import ExecOptions, load_sweep, run_sweep
    from jsbsim_wake.sweep.executor import default_workers

    if args.scheduler is not None and args.workers is not None:
        raise InputError("--workers: not with --scheduler (the cluster has its own workers)")
    spec = load_sweep(args.sweep)
    out = check_dir(Path(args.out) if args.out is not None else Path("sweeps") / spec.name, "--out")
    if not (args.worker_wait > 0 and math.isfinite(args.worker_wait)):
        raise InputError(f"--worker-wait: must be > 0 s, got {args.worker_wait}")
    options = ExecOptions(out_dir=out, workers=default_workers() if args.workers is None else args.workers,
                          scheduler=args.scheduler, limit=args.limit,
                          progress=sys.stderr.isatty() and not args.quiet,
                          worker_wait_s=args.worker_wait)
    before_build = getattr(args, "before_build", None)
    if before_build is not None:
        before_build()
    try:
        result = run_sweep(spec, options)
    except InputError as exc:
        raise with_flags(exc, _FLAGS) from None
    if not args.quiet:
        print("\n".join(_summary_lines(result)))
    if result.n_failed:
        first = result.first_error()
        print(f"jsbsim-wake sweep: {result.n_failed} of {result.n_runs} runs failed "
              f"(first: run {first[0]}: {first[1]}); the table is written, a rerun retries them",
              file=sys.stderr)
        return 1
    return 0


def list_sweeps(args: argparse.Namespace) -> int:
    from jsbsim_wake.sweep import bundled_sweeps, load_sweep
    for name in sorted(bundled_sweeps()):
        spec = load_sweep(name)
        print(f"{name:<22} {len(spec.runs):>5} runs  {spec.description}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a parameter sweep or Monte Carlo study in parallel",
                       description="Run every run of a sweep file (a bundled name or a TOML path) on "
                                   "Dask: a local cluster of worker processes by default, or an "
                                   "existing cluster. Writes results.parquet and results.csv (one row "
                                   "per run) into the output directory; a rerun skips finished runs.")
    p.add_argument("sweep", metavar="SWEEP", help="bundled sweep name or sweep TOML file")
    p.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing Dask scheduler "
                   "(e.g. tcp://10.0.0.5:8786)")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: the "
                   "number of CPUs; 0: run serially in this process)")
    p.add_argument("--out", metavar="DIR", help="output directory (default sweeps/<name>)")
    p.add_argument("--limit", type=int, metavar="N", help="only the first N runs of the design")
    p.add_argument("--worker-wait", type=float, metavar="S", default=DEFAULT_WORKER_WAIT_S,
                   help="seconds to wait for the first worker of the cluster (default "
                        f"{DEFAULT_WORKER_WAIT_S:.0f}); then exit 2")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(func=sweep)
    s = sub.add_parser("sweeps", help="list the bundled sweeps")
    s.set_defaults(func=list_sweeps)
