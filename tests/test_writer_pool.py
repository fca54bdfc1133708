"""One writer process records run after run (record.process.WriterPool), as a sweep worker's does.

Real runs, real writer processes, real MCAP files read back: the files of a
pooled writer hold what a fresh writer's hold, a writer that died while
idle is replaced, and a failed recording does not send its writer back.
"""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from jsbsim_wake.record import load_run
from jsbsim_wake.record.process import WriterPool
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.sim.run import Runner
from jsbsim_wake.sim.run_summary import RunOptions
from test_fdm_pool import _scenario


def _record(path, writers=None, y_span: float = 1.0):
    sc = _scenario("formation", 3.0, hold=[2.0, y_span, 0.0])
    summary = Runner(sc, RunOptions(out_path=path, writer_factory=writers)).run()
    assert summary.ok, summary.reason
    return load_run(path)


def _same_data(a, b) -> None:
    for name in ("lead", "wing"):
        ta, tb = a.topic(name, AircraftTopic.STATE), b.topic(name, AircraftTopic.STATE)
        assert set(ta) == set(tb)
        for key in ta:
            if key != "stamp_ns":     # the wall-clock start differs from file to file
                assert np.array_equal(ta[key], tb[key], equal_nan=True), (name, key)


@pytest.fixture
def pool():
    writers = WriterPool()
    yield writers
    writers.close()


def test_one_writer_records_several_runs_as_fresh_writers_do(tmp_path, pool):
    fresh = _record(tmp_path / "fresh.mcap", None, 1.0)
    runs = [_record(tmp_path / f"pooled{k}.mcap", pool, y) for k, y in enumerate((0.8, 1.0, 0.9))]
    assert pool.started == 1 and pool.reused == 2
    _same_data(runs[1], fresh)
    assert all(r.duration_s > 2.9 for r in runs)
    lead = runs[0].topic("lead", AircraftTopic.STATE)
    assert len(next(iter(lead.values()))) == 360             # 3 s at 120 Hz, every step recorded


def test_a_writer_that_died_while_idle_is_replaced(tmp_path, pool):
    _record(tmp_path / "a.mcap", pool)
    (idle,) = pool._idle
    os.kill(idle.pid, signal.SIGKILL)
    idle.wait(timeout=10)
    run = _record(tmp_path / "b.mcap", pool)
    assert pool.started == 2 and pool.reused == 0 and run.duration_s > 2.9


def test_a_writer_handed_out_for_a_bad_path_serves_the_next_run(tmp_path, pool):
    from jsbsim_wake.errors import InputError

    _record(tmp_path / "a.mcap", pool)
    sc = _scenario("formation", 1.0, hold=[2.0, 1.0, 0.0])
    with pytest.raises(InputError, match="does not exist"):
        Runner(sc, RunOptions(out_path=tmp_path / "no-such-dir" / "b.mcap", writer_factory=pool)).run()
    run = _record(tmp_path / "c.mcap", pool)
    assert pool.started == 1 and pool.reused == 1 and run.duration_s > 2.9    # no writer was lost
