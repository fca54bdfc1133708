"""The shared turbulence field's cost in the real step loop, side by side with the field off.

    PYTHONPATH=. python scripts/bench_turbulence_loop.py [--scenario refueling] [--seconds 30] [--repeats 3]

Runs the scenario's :class:`~jsbsim_wake.sim.loop.StepLoop` (no recording, as
fast as possible) with ``turbulence_field = "jsbsim"`` and no turbulence, and
with ``turbulence_field = "shared"`` (severity 3, 15 m/s at 20 ft), repeats
interleaved; reports the median wall and CPU (process) time per step, their
difference per aircraft, the real-time factors, and the field's generation
time as the loop builds it.  On a shared machine the wall time includes other
processes' share of the cores: read the CPU column.
"""

from __future__ import annotations

import argparse
import statistics
import time
import tomllib

from jsbsim_wake.scenario import bundled_scenarios, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.sim.solo import SoloMode

ATM = '[atmosphere]\nwind_ned_mps = [0.0, 0.0, 0.0]\nturbulence = "none"\n'
SHARED = 'turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_wind_20ft_mps = 15.0\nseed = 1\n'


class _Timed(StepLoop):
    def _build_turbulence(self):
        t0 = time.perf_counter()
        bridge = super()._build_turbulence()
        self.build_s = time.perf_counter() - t0
        return bridge


def one(text: str, seconds: float) -> tuple[float, float, float, float]:
    """(wall us/step, cpu us/step, real-time factor, field build s) of ``seconds`` of stepping."""
    sc = parse_scenario(tomllib.loads(text), name="bench", source_text=text)
    loop = _Timed(sc, RunOptions(duration_s=seconds + 1.0, solo=SoloMode.CONSTANT))   # the loop alone
    loop.build_s = 0.0
    assert loop.start(), loop.reason
    for _ in range(120):                    # warm up: one simulated second
        loop.act()
    n = int(round(seconds / sc.dt_s))
    w0, c0 = time.perf_counter(), time.process_time()
    act = loop.act
    for _ in range(n):
        act()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    assert not loop.done or loop.ok, loop.reason
    loop.finish()
    return 1e6 * wall / n, 1e6 * cpu / n, seconds / wall, loop.build_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="refueling")
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    base = bundled_scenarios()[args.scenario].read_text()
    if ATM not in base:
        raise SystemExit(f"{args.scenario}: no calm [atmosphere] table to edit")
    texts = {"off": base, "shared": base.replace(ATM, ATM + SHARED)}
    n_aircraft = base.count("[[aircraft]]")
    res: dict[str, list[tuple[float, float, float, float]]] = {k: [] for k in texts}
    one(texts["shared"], 1.0)                # compile everything once
    for _ in range(args.repeats):
        for k, text in texts.items():
            res[k].append(one(text, args.seconds))
    med = {k: [statistics.median(r[j] for r in v) for j in range(4)] for k, v in res.items()}
    print(f"step loop of {args.scenario!r} ({n_aircraft} aircraft), {args.seconds:g} s stepped, "
          f"median of {args.repeats} interleaved repeats, no recording")
    for k, (w, c, rt, _) in med.items():
        print(f"  field {k:<7} {w:8.1f} us/step wall  {c:8.1f} us/step CPU  {rt:6.1f}x real time")
    dw = (med["shared"][0] - med["off"][0]) / n_aircraft
    dc = (med["shared"][1] - med["off"][1]) / n_aircraft
    print(f"  shared field costs {dw:+.1f} us wall, {dc:+.1f} us CPU per aircraft per step")
    print(f"  field generation in the loop: {statistics.median(r[3] for r in res['shared']):.2f} s (median)")


if __name__ == "__main__":
    main()
