"""Whole sweeps as a user runs them: ``jsbsim-wake sweep NAME --workers N``, N side by side.

Every repeat runs the command once per worker count, interleaved (so that a
slow spell of the machine hits every count alike), each in a fresh process
and a fresh output folder, and times it from the outside: interpreter start,
cluster start and stop, the runs, the tables and plots.  The median over the
repeats is reported per worker count, with the speed-ups against one worker
and against the serial run (``--workers 0``: no Dask at all).

Each repeat also runs two serial sweeps at once, in two processes that share
nothing.  Twice the serial time over the time the pair takes is what two
cores of this machine give for this very work with no coordination at all:
the *parallel ceiling*.  A 2-worker sweep cannot beat it, so the speed-up is
reported beside it.  (Virtual CPUs on a shared host, hyperthreads and a
shared memory bus put it well below 2.)  The ceiling is measured in the same
repeats as the sweeps, so other work on a shared machine lowers both alike;
the 1-minute load average before each command is kept beside its time.

``limit``: only the first N runs of the sweep (``--limit N`` on every command),
for sweeps too large to time whole (the encounter Monte Carlo's 200 runs).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

DEFAULT_SWEEP = "formation-map"
WORKER_COUNTS = (0, 1, 2)


@dataclass(frozen=True)
class SweepBench:
    sweep: str
    n_runs: int
    workers: tuple[int, ...]
    wall_s: tuple[float, ...]            #: median whole-command wall time per worker count
    all_wall_s: tuple[tuple[float, ...], ...]
    pair_wall_s: float | None = None     #: median time of two serial sweeps run at once (None: not run)
    all_pair_wall_s: tuple[float, ...] = ()
    limit: int | None = None             #: only the first ``limit`` runs were flown (None: all)
    #: the 1-minute load average before each command, per worker count (and of the pairs)
    all_load: tuple[tuple[float, ...], ...] = ()
    all_pair_load: tuple[float, ...] = ()

    @property
    def parallel_ceiling(self) -> float | None:
        """2 x serial time / time of two serial sweeps at once: two cores' throughput over one's."""
        if self.pair_wall_s is None or 0 not in self.workers:
            return None
        return 2.0 * self.wall_of(0) / self.pair_wall_s

    def runs_per_s(self, workers: int) -> float:
        """Runs per second of the whole command with ``workers`` workers (0: serial)."""
        return self.n_runs / self.wall_of(workers)

    def ceiling_fraction(self) -> float | None:
        """The 2-worker speed-up over 1 worker as a fraction of the parallel ceiling (None: not measured)."""
        c = self.parallel_ceiling
        if c is None or 1 not in self.workers or 2 not in self.workers:
            return None
        return self.speedup(2, 1) / c

    def wall_of(self, workers: int) -> float:
        return self.wall_s[self.workers.index(workers)]

    def speedup(self, workers: int, against: int) -> float:
        """Wall time with ``against`` workers over that with ``workers`` (0: serial)."""
        return self.wall_of(against) / self.wall_of(workers)

    def as_dict(self) -> dict:
        d = asdict(self)
        if 1 in self.workers and 2 in self.workers:
            d["speedup_2_over_1"] = self.speedup(2, 1)
        if 0 in self.workers and 2 in self.workers:
            d["speedup_2_over_serial"] = self.speedup(2, 0)
        d["parallel_ceiling"] = self.parallel_ceiling
        d["speedup_2_over_1_of_ceiling"] = self.ceiling_fraction()
        d["runs_per_s"] = {str(w): self.runs_per_s(w) for w in self.workers}
        return d


def _command(sweep: str, workers: int, out: Path, limit: int | None = None) -> list[str]:
    cmd = [sys.executable, "-c", "import sys; from jsbsim_wake.cli import entry; sys.argv[0] = 'jsbsim-wake'; "
           "entry()", "sweep", sweep, "--workers", str(workers), "--out", str(out), "--quiet"]
    return cmd if limit is None else cmd + ["--limit", str(limit)]


def _load() -> float:
    """The 1-minute load average (NaN where the platform has none)."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return float("nan")


def _check(proc: subprocess.Popen, stderr: str, sweep: str, workers: int) -> None:
    """A failing command raises with its own one-line reason (e.g. matplotlib missing for the plots)."""
    from jsbsim_wake.errors import InputError, WakeError

    if proc.returncode != 0:
        last = (stderr.strip().splitlines() or ["no message"])[-1]
        last = last.removeprefix("jsbsim-wake sweep: ")
        error = InputError if proc.returncode == InputError.exit_status else WakeError
        raise error(f"`jsbsim-wake sweep {sweep} --workers {workers}` exited {proc.returncode}: {last}")


def _timed(commands: list[list[str]], sweep: str, workers: int) -> float:
    """Wall time until every command (started together) has finished, s."""
    t0 = time.perf_counter()
    procs = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for c in commands]
    errs = [p.communicate()[1] for p in procs]
    elapsed = time.perf_counter() - t0
    for p, e in zip(procs, errs):
        _check(p, e, sweep, workers)
    return elapsed


def run(sweep: str = DEFAULT_SWEEP, workers: tuple[int, ...] = WORKER_COUNTS, repeats: int = 3,
        ceiling: bool = True, limit: int | None = None) -> SweepBench:
    """Median wall times of ``jsbsim-wake sweep SWEEP --workers W [--limit N]`` per W, and with
    ``ceiling`` of two serial sweeps at once; a failing command raises
    :class:`~jsbsim_wake.errors.InputError` (its exit status 2) or
    :class:`~jsbsim_wake.errors.WakeError` with the command's last line."""
    from jsbsim_wake.sweep import load_sweep

    n_runs = len(load_sweep(sweep).runs)
    if limit is not None:
        n_runs = min(n_runs, limit)
    times: dict[int, list[float]] = {w: [] for w in workers}
    loads: dict[int, list[float]] = {w: [] for w in workers}
    pair: list[float] = []
    pair_loads: list[float] = []
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-bench-sweep-") as tmp:
        for k in range(repeats):
            for w in workers:
                loads[w].append(_load())
                times[w].append(_timed([_command(sweep, w, Path(tmp) / f"r{k}-w{w}", limit)], sweep, w))
            if ceiling:
                pair_loads.append(_load())
                pair.append(_timed([_command(sweep, 0, Path(tmp) / f"r{k}-pair{j}", limit) for j in (0, 1)],
                                   sweep, 0))
    return SweepBench(sweep, n_runs, tuple(workers), tuple(statistics.median(times[w]) for w in workers),
                      tuple(tuple(times[w]) for w in workers),
                      statistics.median(pair) if pair else None, tuple(pair), limit,
                      tuple(tuple(loads[w]) for w in workers), tuple(pair_loads))
