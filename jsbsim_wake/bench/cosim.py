"""Cost of the step loop that ``jsbsim-wake run`` uses, against the bare lockstep, side by side.

Every loop runs in one process on its own trimmed FDMs of the same models,
interleaved in blocks, and the median over repeats is reported:

* **bare**: every FDM's ``run()`` alone;
* **loop**: :meth:`StepLoop.act <jsbsim_wake.sim.loop.StepLoop.act>` as
  ``run`` calls it: states, wake bridge, script commands, built-in
  autopilots, statistics and fault checks, MCAP recording at full rate,
  ``run()`` every FDM (``loop_us_per_step``; ``cosim_us_per_step`` is the same
  figure under its old name);
* the same loop without recording (``cosim_no_record_us_per_step``);
* **session**: a :class:`~jsbsim_wake.session.Session` (recording too)
  whose trivial Python controller flies the receiver with the built-in
  controls of its observation (``session_us_per_step``).

The writer processes work on another core (or, on a busy machine, on this
one), so whole scripted runs of the same scenario (``RUN_SECONDS``
simulated, start-up and the final wait for the writer included) are also
timed with and without recording, alternately.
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
from jsbsim_wake.sim.loop import StepLoop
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
    recording_overhead: float            #: (loop - loop without recording) / loop without recording
    record_finish_s: float               #: time finish() waited for the writer after the timed loops
    autopilot_us_per_step: float         #: the built-in autopilots of every aircraft (inside the loop)
    loop_us_per_step: float = math.nan   #: the loop ``run`` uses, full recording
    loop_ratio: float = math.nan         #: loop / bare
    session_us_per_step: float = math.nan  #: a Session with one trivial Python controller, full recording
    session_overhead_us: float = math.nan  #: session - loop
    env_steps_per_s: float = math.nan      #: the Gymnasium env at agent_hz 30 (no recording)
    run_seconds: float = math.nan           #: simulated seconds of each whole run timed below
    run_wall_s_no_record: float = math.nan  #: median wall time of a whole run without recording, s
    run_wall_s_record: float = math.nan     #: median wall time of a whole run recorded at full rate, s
    run_wall_ratio: float = math.nan        #: recorded / unrecorded run wall time

    def as_dict(self) -> dict:
        return asdict(self)


def run(scenario: str = "refueling", steps: int = 600, repeats: int = 7, run_repeats: int = 3) -> CosimBench:
    from jsbsim_wake.session import Session
    sc = load_scenario(scenario)
    warm = 120
    duration_s = (warm + (repeats + 1) * steps) * sc.dt_s
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-bench-") as tmp:
        loop = StepLoop(sc, RunOptions(duration_s=duration_s, out_path=Path(tmp) / "loop.mcap"))
        norec = StepLoop(sc, RunOptions(duration_s=duration_s))
        bare = StepLoop(sc, RunOptions(duration_s=duration_s))
        session = Session(sc, out=Path(tmp) / "session.mcap", duration_s=duration_s)
        for lp in (loop, norec, bare):
            if not lp.start():
                raise RuntimeError(f"bench: {sc.name} did not start: {lp.reason}")
        trailer = next(a.name for a in sc.aircraft if a.leader)
        obs = [session.reset()]

        def session_step() -> None:
            o = obs[0]
            obs[0] = session.step({trailer: o[trailer].builtin_controls})

        def bare_step() -> None:        # the FDMs' run() alone: the floor
            bare.sim.run_fdms(0.0)

        def clock(fn) -> float:
            t0 = time.perf_counter()
            for _ in range(steps):
                fn()
            return (time.perf_counter() - t0) / steps * 1e6

        for _ in range(warm):          # compile, warm caches, let the writers start
            loop.act(); norec.act(); session_step(); bare_step()
        loop.flush()
        session.loop.flush()
        bare_t, loop_t, norec_t, session_t = [], [], [], []
        for _ in range(repeats):
            bare_t.append(clock(bare_step))
            loop_t.append(clock(loop.act))
            norec_t.append(clock(norec.act))
            session_t.append(clock(session_step))
        for lp in (loop, norec, session.loop):
            if lp.done:
                raise RuntimeError(f"bench: the {sc.name} loop stopped early: {lp.reason}")
        t0 = time.perf_counter()
        loop.finish()
        finish_s = time.perf_counter() - t0
        session.close()
        norec.finish()
        autopilot = _autopilot_us(bare)
        coupling = _coupling_us_per_pair(bare.sim)
        bare.finish()
    wall_norec, wall_rec = _whole_runs(sc, run_repeats)
    b, c, nr, se = (float(np.median(x)) for x in (bare_t, loop_t, norec_t, session_t))
    env_rate = _env_steps_per_s(scenario)
    return CosimBench(scenario=sc.name, bare_us_per_step=b, cosim_us_per_step=c, ratio=c / b,
                      realtime_factor=sc.dt_s / (c * 1e-6), coupling_us_per_pair=coupling,
                      cosim_no_record_us_per_step=nr, record_us_per_step=c - nr,
                      recording_overhead=(c - nr) / nr, record_finish_s=finish_s,
                      autopilot_us_per_step=autopilot, loop_us_per_step=c, loop_ratio=c / b,
                      session_us_per_step=se, session_overhead_us=se - c, env_steps_per_s=env_rate,
                      run_seconds=RUN_SECONDS, run_wall_s_no_record=wall_norec, run_wall_s_record=wall_rec,
                      run_wall_ratio=wall_rec / wall_norec)


def _env_steps_per_s(scenario: str) -> float:
    try:
        from jsbsim_wake.rl.bench import env_steps_per_s
    except ImportError:     # the rl extra is not installed
        return math.nan
    env_steps_per_s(scenario, agent_hz=30.0, seconds=1.0)     # load the env's kernels first: not timed
    return env_steps_per_s(scenario, agent_hz=30.0, seconds=20.0)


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
    from jsbsim_wake.telemetry import AC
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


def _autopilot_us(loop: StepLoop, loops: int = 2000) -> float:
    """Script commands and the built-in autopilots of every aircraft, once, called alone
    (:func:`~jsbsim_wake.sim.step_kernel.control_stage` on copies: the loop's own state does not move)."""
    from jsbsim_wake.sim.step_kernel import control_stage
    ap = loop.autopilots
    pilot = ap.pilot._replace(state=ap.pilot.state.copy(), controls=ap.pilot.controls.copy(),
                              commands=ap.pilot.commands.copy())
    script = ap.script._replace(phases=ap.script.phases.copy(), prev_phases=ap.script.prev_phases.copy())
    rows = loop.sim.telemetry.aircraft.copy()
    t, dt = loop.t_s, loop.scenario.dt_s
    control_stage(t, dt, rows, script, pilot)
    t0 = time.perf_counter()
    for _ in range(loops):
        control_stage(t, dt, rows, script, pilot)
    return (time.perf_counter() - t0) / loops * 1e6
