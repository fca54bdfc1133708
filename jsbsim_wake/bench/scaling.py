"""Cost of the step loop against the number of aircraft, wake and full recording on.

Formations of N paper UAVs in right echelon, every wing referenced to the
lead (wing k at k x [2, 0.85] spans behind and outboard), flown by
:class:`~jsbsim_wake.sim.loop.StepLoop` exactly as ``run`` flies them.  For
each N the loops run interleaved in blocks, in one process, and the median
microseconds per step are reported, with the bare lockstep of the same FDMs
beside them.

The pair count grows as N^2: every receiver evaluates every generator, and a
generator that is not ahead of it is skipped after the vortex-age test, before
any line integral.  The marginal cost per added aircraft is the slope of the
loop's cost between the largest two N.
"""

from __future__ import annotations

import copy
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from jsbsim_wake.scenario import Scenario, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.tomlfile import read_named_toml

SIZES = (2, 4, 8)


@dataclass(frozen=True)
class ScalingBench:
    n_aircraft: tuple[int, ...]
    loop_us_per_step: tuple[float, ...]    #: the loop run uses, wake and full recording on
    bare_us_per_step: tuple[float, ...]    #: the FDMs' run() alone
    marginal_us_per_aircraft: float        #: slope of the loop between the largest two sizes
    realtime_factor: tuple[float, ...]

    def as_dict(self) -> dict:
        return asdict(self)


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


def run(sizes: tuple[int, ...] = SIZES, steps: int = 240, repeats: int = 5) -> ScalingBench:
    loop_us, bare_us = [], []
    with tempfile.TemporaryDirectory(prefix="jsbsim-wake-scaling-") as tmp:
        for n in sizes:
            sc = echelon(n, duration_s=(steps * (repeats + 1) + 120) * 1.0 / 120.0 + 1.0)
            loop = StepLoop(sc, RunOptions(out_path=Path(tmp) / f"n{n}.mcap"))
            bare = StepLoop(sc, RunOptions())
            for lp in (loop, bare):
                if not lp.start():
                    raise RuntimeError(f"bench: {sc.name} did not start: {lp.reason}")
            for _ in range(120):
                loop.act()
            loop._recorder.sync()
            lt, bt = [], []
            for _ in range(repeats):
                t0 = time.perf_counter()
                for _ in range(steps):
                    loop.act()
                lt.append((time.perf_counter() - t0) / steps * 1e6)
                t0 = time.perf_counter()
                for _ in range(steps):
                    bare.sim.step_bare()
                bt.append((time.perf_counter() - t0) / steps * 1e6)
            if loop.done:
                raise RuntimeError(f"bench: {sc.name} stopped early: {loop.reason}")
            loop.finish()
            bare.finish()
            loop_us.append(float(np.median(lt)))
            bare_us.append(float(np.median(bt)))
    slope = (loop_us[-1] - loop_us[-2]) / (sizes[-1] - sizes[-2])
    return ScalingBench(n_aircraft=tuple(sizes), loop_us_per_step=tuple(loop_us),
                        bare_us_per_step=tuple(bare_us), marginal_us_per_aircraft=slope,
                        realtime_factor=tuple((1.0 / 120.0) / (u * 1e-6) for u in loop_us))
