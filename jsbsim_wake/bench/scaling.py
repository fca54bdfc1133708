"""Cost of the step loop against the number of aircraft, wake and full recording on.

Formations of N paper UAVs in right echelon, every wing referenced to the
lead (wing k at k x [2, 0.85] spans behind and outboard), and the bundled
nine-ship ``v-formation``, flown by :class:`~jsbsim_wake.sim.loop.StepLoop`
exactly as ``run`` flies them.  For each formation the loop runs interleaved
in blocks with its *floor* -- the same FDMs' ``run()`` and the property reads
and writes of a step through JSBSim's Python binding, nothing else -- in one
process, and the medians in microseconds per step are reported.  Inside the
loop the sensed half (reads, wake of every evaluated pair, scripts and
autopilots in one compiled call) is timed apart, so the table shows what the
pairs cost.

The pair count grows as N^2: every receiver evaluates every generator, and a
generator that is not ahead of it is skipped after the vortex-age test, before
any line integral; ``pairs`` counts the evaluated ones.  The marginal cost per
added aircraft is the slope of the loop's cost between the largest two
echelons.
"""

from __future__ import annotations

import copy
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from jsbsim_wake.scenario import Scenario, load_scenario, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import PAIR
from jsbsim_wake.tomlfile import read_named_toml

SIZES = (2, 4, 8)
#: the bundled formation reported beside the echelons
V_FORMATION = "v-formation"


@dataclass(frozen=True)
class FormationCost:
    """One formation's cost per step, us (medians over interleaved blocks)."""

    name: str
    n_aircraft: int
    pairs: int                  #: generator-receiver pairs evaluated per step (generator ahead)
    loop_us: float              #: the loop run uses, wake and full recording on
    sense_us: float             #: of which the sensed half: reads, wake pairs, scripts, autopilots
    floor_us: float             #: the FDMs' run() and the property reads and writes alone
    bare_us: float              #: the FDMs' run() alone
    dt_s: float                 #: the scenario's step

    @property
    def realtime_factor(self) -> float:
        return self.dt_s / (self.loop_us * 1e-6)

    @property
    def floor_realtime_factor(self) -> float:
        """The most real time any wake code could reach with these FDMs through the binding."""
        return self.dt_s / (self.floor_us * 1e-6)


@dataclass(frozen=True)
class ScalingBench:
    formations: tuple[FormationCost, ...]
    marginal_us_per_aircraft: float        #: slope of the loop between the largest two echelons
    marginal_floor_us_per_aircraft: float  #: the same slope of the floor

    def as_dict(self) -> dict:
        d = asdict(self)
        for f, row in zip(self.formations, d["formations"]):
            row["realtime_factor"] = f.realtime_factor
            row["floor_realtime_factor"] = f.floor_realtime_factor
        return d


def echelon(n: int, spacing_span: tuple[float, float] = (2.0, 0.85), duration_s: float = 60.0) -> Scenario:
    """A right echelon of ``n`` paper UAVs, every wing referenced to the lead, no script."""
    src = read_named_toml("echelon", "scenarios", "scenario")
    doc = copy.deepcopy(src.doc)
    lead, wing = doc["aircraft"][0], doc["aircraft"][1]
    aircraft = [lead]
    for k in range(1, n):
        w = copy.deepcopy(wing)
        w.pop("script", None)
        w.update(name=f"wing{k}", leader="lead", start=[spacing_span[0] * k, spacing_span[1] * k, 0.0])
        aircraft.append(w)
    doc.update(aircraft=aircraft, name=f"echelon-{n}", duration_s=duration_s)
    doc.setdefault("limits", {})["max_separation_m"] = 1000.0
    return parse_scenario(doc, name=f"echelon-{n}")


def _measure(sc: Scenario, tmp: Path, steps: int, repeats: int) -> FormationCost:
    loop = StepLoop(sc, RunOptions(out_path=tmp / f"{sc.name}.mcap", profile=True))
    bare = StepLoop(sc, RunOptions())
    for lp in (loop, bare):
        if not lp.start():
            raise RuntimeError(f"bench: {sc.name} did not start: {lp.reason}")
    for _ in range(120):
        loop.act()
    loop.flush()
    sim = bare.sim
    getters, setters = sim.io.getters, sim.io.setters
    reads, writes = sim.io.arrays.reads, sim.io.arrays.writes
    pairs = int(np.isfinite(loop.sim.telemetry.pairs[:, :, PAIR.TAU_S]).sum())
    pc = time.perf_counter
    lt, st, ft, bt = [], [], [], []
    for _ in range(repeats):
        sense0 = loop.sense_seconds
        t0 = pc()
        for _ in range(steps):
            loop.act()
        lt.append((pc() - t0) / steps * 1e6)
        st.append((loop.sense_seconds - sense0) / steps * 1e6)
        t0 = pc()
        for _ in range(steps):     # the floor: the property reads and writes of a step and run(), nothing else
            reads[:] = [g() for g in getters]
            for setter, value in zip(setters, writes.tolist()):
                setter(value)
            sim.run_fdms(0.0)
        ft.append((pc() - t0) / steps * 1e6)
        t0 = pc()
        for _ in range(steps):
            sim.run_fdms(0.0)
        bt.append((pc() - t0) / steps * 1e6)
    if loop.done:
        raise RuntimeError(f"bench: {sc.name} stopped early: {loop.reason}")
    loop.finish()
    bare.finish()
    med = lambda x: float(np.median(x))  # noqa: E731
    return FormationCost(sc.name, len(sc.aircraft), pairs, med(lt), med(st), med(ft), med(bt), sc.dt_s)


def run(sizes: tuple[int, ...] = SIZES, steps: int = 240, repeats: int = 5,
        v_formation: bool = True) -> ScalingBench:
    """Echelons of ``sizes`` aircraft, then the bundled V (``v_formation``); see the module docstring."""
    n_steps = steps * (repeats + 1) + 120          # the blocks, and the 120 settling steps before them
    dt_s = echelon(2).dt_s
    scenarios = [echelon(n, duration_s=n_steps * dt_s + 1.0) for n in sizes]
    if v_formation:
        v = load_scenario(V_FORMATION)
        if v.duration_s < n_steps * v.dt_s:
            raise RuntimeError(f"bench: {V_FORMATION} is shorter than {n_steps * v.dt_s:.0f} s")
        scenarios.append(v)
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-scaling-") as tmp:
        costs = tuple(_measure(sc, Path(tmp), steps, repeats) for sc in scenarios)
    a, b = costs[len(sizes) - 2], costs[len(sizes) - 1]
    dn = b.n_aircraft - a.n_aircraft
    return ScalingBench(formations=costs, marginal_us_per_aircraft=(b.loop_us - a.loop_us) / dn,
                        marginal_floor_us_per_aircraft=(b.floor_us - a.floor_us) / dn)
