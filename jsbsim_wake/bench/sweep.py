"""Whole sweeps as a user runs them: ``jsbsim-wake sweep NAME --workers N``, N side by side.

Every repeat runs the command once per worker count, interleaved (so that a
slow spell of the machine hits every count alike), each in a fresh process
and a fresh output folder, and times it from the outside: interpreter start,
cluster start and stop, the runs, the tables and plots.  The median over the
repeats is reported per worker count, with the speed-ups against one worker
and against the serial run (``--workers 0``: no Dask at all).
"""

from __future__ import annotations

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
        return d


def _command(sweep: str, workers: int, out: Path) -> list[str]:
    return [sys.executable, "-c", "import sys; from jsbsim_wake.cli import entry; sys.argv[0] = 'jsbsim-wake'; "
            "entry()", "sweep", sweep, "--workers", str(workers), "--out", str(out), "--quiet"]


def run(sweep: str = DEFAULT_SWEEP, workers: tuple[int, ...] = WORKER_COUNTS, repeats: int = 3) -> SweepBench:
    """Median wall times of ``jsbsim-wake sweep SWEEP --workers W`` per W; a failing command raises
    :class:`~jsbsim_wake.errors.InputError` (its exit status 2) or :class:`~jsbsim_wake.errors.WakeError`
    with the command's last line."""
    from jsbsim_wake.errors import InputError, WakeError
    from jsbsim_wake.sweep import load_sweep

    n_runs = len(load_sweep(sweep).runs)
    times: dict[int, list[float]] = {w: [] for w in workers}
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-bench-sweep-") as tmp:
        for k in range(repeats):
            for w in workers:
                out = Path(tmp) / f"r{k}-w{w}"
                t0 = time.perf_counter()
                proc = subprocess.run(_command(sweep, w, out), capture_output=True, text=True)
                times[w].append(time.perf_counter() - t0)
                if proc.returncode != 0:      # its own one-line reason, e.g. matplotlib missing for the plots
                    last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
                    last = last.removeprefix("jsbsim-wake sweep: ")
                    error = InputError if proc.returncode == InputError.exit_status else WakeError
                    raise error(f"`jsbsim-wake sweep {sweep} --workers {w}` exited {proc.returncode}: {last}")
    return SweepBench(sweep, n_runs, tuple(workers), tuple(statistics.median(times[w]) for w in workers),
                      tuple(tuple(times[w]) for w in workers))
