"""Cost of a co-simulation step against the bare lockstep, side by side.

Both loops run on the same trimmed FDMs in one process, interleaved, and the
median over repeats is reported:

* **bare**: every FDM's ``run()`` alone;
* **cosim**: read every state from cached nodes, the compiled wake bridge
  (every receiver from every generator), write the gusts and wake rates,
  record the step to MCAP at full rate, then ``run()`` every FDM.

The autopilots are not part of either loop (they are the same compiled call in
both and would only blur the ratio); their cost is reported apart.

The interleaved loops hide the writer process, which works on another core
(or, on a busy machine, on this one).  So whole scripted runs of the same
scenario (``RUN_SECONDS`` simulated, autopilots, checks, start-up and the
final wait for the writer included) are also timed with and without
recording, alternately, and the ratio of the median wall times is reported.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from jsbsim_wake.physics.coupling import DIAG_SIZE, OUT_SIZE
from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.run import RunOptions, Runner

#: Simulated seconds of each whole run timed for the end-to-end ratio.
RUN_SECONDS = 20.0


@dataclass(frozen=True)
class CosimBench:
    scenario: str
    bare_us_per_step: float
    cosim_us_per_step: float
    ratio: float
    realtime_factor: float
    coupling_us_per_pair: float
    cosim_no_record_us_per_step: float
    record_us_per_step: float
    recording_overhead: float            #: (cosim - cosim without recording) / cosim without recording
    record_finish_s: float               #: time finish() waited for the writer after the timed loops
    autopilot_us_per_step: float
    run_seconds: float = math.nan           #: simulated seconds of each whole run timed below
    run_wall_s_no_record: float = math.nan  #: median wall time of a whole run without recording, s
    run_wall_s_record: float = math.nan     #: median wall time of a whole run recorded at full rate, s
    run_wall_ratio: float = math.nan        #: recorded / unrecorded run wall time

    def as_dict(self) -> dict:
        return asdict(self)


def run(scenario: str = "refueling", steps: int = 600, repeats: int = 7, run_repeats: int = 3) -> CosimBench:
    sc = load_scenario(scenario)
    tmp = tempfile.TemporaryDirectory(prefix="jsbsim-wake-bench-")
    runner = Runner(sc, RunOptions(out_path=Path(tmp.name) / "bench.mcap"))
    sim = runner.sim
    sim.initialise(sc.atmosphere.wind_ned_mps)
    runner._solo_reference = {}
    runner._open_outputs()
    rec = runner._recorder
    tel = sim.telemetry

    bare = sim.step_bare

    def cosim(record: bool) -> None:
        # CoSimulation.step(), with the recorder where the run loop has it
        sim.read_states()
        sim.couple()
        sim.write_wake()
        if record:
            rec.record(tel)
        sim.step_bare()

    def clock(fn, *args) -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            fn(*args)
        return (time.perf_counter() - t0) / steps * 1e6

    cosim(True)   # compile / warm caches
    rec.sync()    # Recorder.open does not wait for the writer's start-up; the loops time the steady state
    bare_t, cosim_t, norec_t = [], [], []
    for _ in range(repeats):
        bare_t.append(clock(bare))
        cosim_t.append(clock(cosim, True))
        norec_t.append(clock(cosim, False))
    t0 = time.perf_counter()
    rec.finish("benchmark")
    finish_s = time.perf_counter() - t0
    coupling = _coupling_us_per_pair(sim)
    autopilot = _autopilot_us(runner)
    tmp.cleanup()
    wall_norec, wall_rec = _whole_runs(sc, run_repeats)
    b, c, nr = (float(np.median(x)) for x in (bare_t, cosim_t, norec_t))
    return CosimBench(scenario=sc.name, bare_us_per_step=b, cosim_us_per_step=c, ratio=c / b,
                      realtime_factor=sc.dt_s / (c * 1e-6), coupling_us_per_pair=coupling,
                      cosim_no_record_us_per_step=nr, record_us_per_step=c - nr,
                      recording_overhead=(c - nr) / nr, record_finish_s=finish_s,
                      autopilot_us_per_step=autopilot, run_seconds=RUN_SECONDS,
                      run_wall_s_no_record=wall_norec, run_wall_s_record=wall_rec,
                      run_wall_ratio=wall_rec / wall_norec)


def _whole_runs(sc, repeats: int) -> tuple[float, float]:
    """Median wall time, s, of whole runs of ``sc`` without and with recording, alternated."""
    times: dict[bool, list[float]] = {False: [], True: []}
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-bench-") as tmp:
        for _ in range(max(1, repeats)):
            for record in (False, True):
                out = Path(tmp) / "run.mcap" if record else None
                t0 = time.perf_counter()
                Runner(sc, RunOptions(duration_s=RUN_SECONDS, out_path=out)).run()
                times[record].append(time.perf_counter() - t0)
    return float(np.median(times[False])), float(np.median(times[True]))


def _coupling_us_per_pair(sim, loops: int = 3000) -> float:
    """The compiled coupling kernel for every ordered pair with the receiver behind."""
    from jsbsim_wake.physics.coupling import ReceiverTables
    from jsbsim_wake.physics.geometry import effective_tips_b
    from jsbsim_wake.sim.telemetry import AC
    rows = sim.telemetry.aircraft
    timings = []
    for i, rx in enumerate(sim.vehicles):
        for k, gen in enumerate(sim.vehicles):
            tau = sim.telemetry.pairs[i, k, 0]
            if i == k or not tau > 0:
                continue
            tables = ReceiverTables.build(rx.geometry, sim.model)
            rx_state = np.array([rows[i, AC.N_M], rows[i, AC.E_M], rows[i, AC.D_M],
                                 rows[i, AC.PHI_RAD], rows[i, AC.THETA_RAD], rows[i, AC.PSI_RAD]])
            gstate = np.array([[rows[k, AC.N_M], rows[k, AC.E_M], rows[k, AC.D_M], rows[k, AC.PHI_RAD],
                                rows[k, AC.THETA_RAD], rows[k, AC.PSI_RAD], rows[k, AC.ALPHA_RAD],
                                rows[k, AC.BETA_RAD], rows[k, AC.VTAS_MPS], sim.telemetry.pairs[i, k, 1]]])
            tips = effective_tips_b(gen.geometry)[None]
            out, diag = np.empty(OUT_SIZE), np.empty((1, DIAG_SIZE))
            tables.evaluate(rx_state, gstate, tips, out, diag)
            t0 = time.perf_counter()
            for _ in range(loops):
                tables.evaluate(rx_state, gstate, tips, out, diag)
            timings.append((time.perf_counter() - t0) / loops * 1e6)
    return float(np.mean(timings)) if timings else math.nan


def _autopilot_us(runner, loops: int = 2000) -> float:
    """Script commands and the compiled autopilots of every aircraft, one step, us (Python calls)."""
    from jsbsim_wake.control.pack import Autopilots
    from jsbsim_wake.control.trim import capture_trim
    from jsbsim_wake.scenario import Role
    sim, sc, tables = runner.sim, runner.scenario, runner.scripts
    rows = sim.telemetry.aircraft
    ap = Autopilots.build([runner.gains[a.name].leader if a.role is Role.LEADER
                           else runner.gains[a.name].trailer for a in sc.aircraft],
                          [capture_trim(v.fdm) for v in sim.vehicles], sim.telemetry.leader_index)
    phases = np.zeros(len(sc.aircraft), np.int64)

    def step() -> None:
        tables.evaluate(0.0, ap.commands, phases)
        ap.step(rows, sc.dt_s)

    step()   # compile outside the timing
    t0 = time.perf_counter()
    for _ in range(loops):
        step()
    return (time.perf_counter() - t0) / loops * 1e6
