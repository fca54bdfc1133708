"""Measures what recording costs the engine: ``python -m jsbsim_wake.record.bench``.

:func:`measure_record_cost` records ``sim_seconds`` of telemetry for
``n_aircraft`` aircraft to a temporary file and times, in this process, the
``record()`` calls (including the once-per-second hand-offs), then
``finish()`` (which waits for the writer to catch up) separately.  The
writer's own CPU time per step (Linux: from ``/proc``) is read between a sync
after start-up and a sync before ``finish()``, so it covers encoding,
compression and writing only.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jsbsim_wake.record.metadata import RunMetadata
from jsbsim_wake.record.recorder import Recorder
from jsbsim_wake.telemetry import AC, Telemetry


@dataclass(frozen=True)
class RecordCost:
    """Result of :func:`measure_record_cost`; times are wall-clock."""

    n_aircraft: int
    steps: int
    record_us_per_step: float       #: mean cost of one ``record()`` call in the engine's process, us
    finish_s: float                 #: time ``finish()`` waited for the writer to drain, s
    writer_us_per_step: float       #: wall time from the first record() to the end of finish(), per step: the writer's sustained cost, us
    file_bytes: int
    bytes_per_sim_minute: float
    writer_start_s: float = float("nan")  #: from Recorder.open until the writer has answered a sync, s (not in the above)
    writer_cpu_us_per_step: float = float("nan")  #: CPU time (user + system) of the writer process per step, us (NaN off Linux)


def _cpu_s(pid: int) -> float:
    """User + system CPU time of process ``pid``, s; NaN where /proc is not available."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    # fields after the command name: utime and stime are the 12th and 13th (stat(5) fields 14 and 15)
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _telemetry(n_aircraft: int, rng: np.random.Generator) -> Telemetry:
    names = tuple(f"ac{i}" for i in range(n_aircraft))
    tel = Telemetry(names=names, roles=("leader",) + ("trailer",) * (n_aircraft - 1),
                    leader_index=(-1,) + (0,) * (n_aircraft - 1), origin_lat_rad=0.6,
                    origin_lon_rad=-2.1, origin_alt_m=3000.0, filament_length_m=200.0)
    tel.aircraft[:] = rng.normal(size=tel.aircraft.shape)
    tel.pairs[:] = rng.normal(size=tel.pairs.shape)
    tel.filaments_ned_m[:] = rng.normal(size=tel.filaments_ned_m.shape) * 100.0
    tel.aircraft[:, AC.PHASE] = 0
    return tel


def measure_record_cost(n_aircraft: int = 2, sim_seconds: float = 60.0, dt_s: float = 1.0 / 120.0,
                        record_rate_hz: float | None = None, directory: str | None = None) -> RecordCost:
    """Record ``sim_seconds`` of random telemetry and time it (see the module docstring)."""
    rng = np.random.default_rng(1)
    tel = _telemetry(n_aircraft, rng)
    steps = int(round(sim_seconds / dt_s))
    # Values change every step, like the engine's, so compression is not flattered.
    noise = rng.normal(size=(64, *tel.aircraft.shape))
    with tempfile.TemporaryDirectory(dir=directory) as tmp:
        path = Path(tmp) / "bench.mcap"
        meta = RunMetadata(scenario_name="bench", scenario_text="", coupling_model="bench")
        start = time.perf_counter()
        rec = Recorder.open(path, telemetry=tel, metadata=meta, dt_s=dt_s, record_rate_hz=record_rate_hz)
        rec.sync()  # open does not wait for the writer's start-up; an engine overlaps it with its own
        writer_start_s = time.perf_counter() - start
        cpu_start_s = _cpu_s(rec.writer_pid)
        record = rec.record
        aircraft = tel.aircraft
        elapsed = 0.0
        wall_start = time.perf_counter()
        for step in range(steps):
            np.copyto(aircraft, noise[step & 63])  # stands in for the engine; not timed
            aircraft[:, AC.T_S] = step * dt_s
            start = time.perf_counter()
            record(tel)
            elapsed += time.perf_counter() - start
        rec.sync()
        writer_cpu_s = _cpu_s(rec.writer_pid) - cpu_start_s
        start = time.perf_counter()
        rec.finish("completed")
        finish_s = time.perf_counter() - start
        wall_s = time.perf_counter() - wall_start
        size = path.stat().st_size
    return RecordCost(
        n_aircraft=n_aircraft, steps=steps,
        record_us_per_step=1e6 * elapsed / steps,
        finish_s=finish_s,
        writer_us_per_step=1e6 * wall_s / steps,
        file_bytes=size,
        bytes_per_sim_minute=size * 60.0 / sim_seconds,
        writer_start_s=writer_start_s,
        writer_cpu_us_per_step=1e6 * writer_cpu_s / steps,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aircraft", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--rate", type=float, default=None, help="record rate, Hz (default: every step)")
    args = parser.parse_args(argv)
    cost = measure_record_cost(args.aircraft, args.seconds, record_rate_hz=args.rate)
    print(f"{cost.n_aircraft} aircraft, {cost.steps} steps: record() {cost.record_us_per_step:.2f} us/step "
          f"in the engine's process; writer {cost.writer_us_per_step:.1f} us/step sustained, "
          f"{cost.writer_cpu_us_per_step:.1f} us/step CPU "
          f"(finish waited {cost.finish_s:.2f} s); {cost.bytes_per_sim_minute / 1e6:.2f} MB per simulated minute; "
          f"writer start-up {cost.writer_start_s:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
