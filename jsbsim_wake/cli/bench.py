"""``jsbsim-wake bench``: measured costs, side by side in one process."""

from __future__ import annotations

import argparse
import json


#: timing repeats unless --repeats is given (a whole sweep takes seconds, not microseconds)
DEFAULT_REPEATS = 7
DEFAULT_SWEEP_REPEATS = 3


def run(args: argparse.Namespace) -> int:
    from jsbsim_wake.errors import InputError

    if args.repeats is None:
        args.repeats = DEFAULT_SWEEP_REPEATS if args.sweep is not None or args.rl else DEFAULT_REPEATS
    if args.repeats < 1:
        raise InputError(f"--repeats: must be >= 1, got {args.repeats}")
    if args.limit is not None and (args.sweep is None or args.limit < 1):
        raise InputError(f"--limit: must be >= 1 and given with --sweep, got {args.limit}")
    if args.coupling:
        return _coupling(args)
    if args.scaling:
        return _scaling(args)
    if args.sweep is not None:
        return _sweep(args)
    if args.rl:
        return _rl(args)
    if args.turbulence:
        from jsbsim_wake.bench import turbulence as tb
        r = tb.run(repeats=args.repeats)
        print(json.dumps({**tb.asdict(r), "ratio": r.ratio}, indent=2) if args.json else tb.report(r))
        return 0
    from jsbsim_wake.bench import cosim
    from jsbsim_wake.bench import path as path_bench
    r = cosim.run(args.scenario, repeats=args.repeats)
    # the kernel's error against the brute-force reference costs under a second: measured, never NaN
    pr = path_bench.run(path_bench.DEFAULT_SCENARIO, accuracy=True)
    # issue 23: the long-lived wake, 180 s of history (pair motion), in contact and on the approach
    from dataclasses import replace as _replace
    from jsbsim_wake.scenario import load_scenario
    pr180 = path_bench.run(path_bench.DEFAULT_SCENARIO, accuracy=False,
                           config=_replace(load_scenario(path_bench.DEFAULT_SCENARIO).wake_path, history_s=180.0))
    pra = path_bench.run("approach", accuracy=False)
    if args.json:
        d = r.as_dict()
        keys = ("scenario", "bare_us_per_step", "loop_us_per_step", "loop_ratio", "session_us_per_step",
                "env_steps_per_s", "cosim_us_per_step", "ratio", "realtime_factor", "coupling_us_per_pair")
        print(json.dumps({**{k: d[k] for k in keys}, **{k: v for k, v in d.items() if k not in keys},
                          "path_mode": pr.as_dict(), "path_mode_180s": pr180.as_dict(),
                          "path_mode_approach": pra.as_dict()}, indent=2))
        return 0
    print(f"the step loop of `run`, scenario {r.scenario!r} (median of {args.repeats} interleaved repeats)")
    print(f"  bare lockstep (FDMs alone)      {r.bare_us_per_step:8.2f} us/step")
    print(f"  the loop run uses               {r.loop_us_per_step:8.2f} us/step   ratio {r.loop_ratio:.2f}"
          f"   {r.realtime_factor:.0f}x real time")
    print(f"    of which recording (MCAP)     {r.record_us_per_step:8.2f} us/step   "
          f"+{100 * r.recording_overhead:.0f}% (writer caught up {r.record_finish_s:.2f} s after)")
    print(f"    of which autopilots           {r.autopilot_us_per_step:8.2f} us/step")
    print(f"  Session, one Python controller  {r.session_us_per_step:8.2f} us/step   "
          f"{r.session_overhead_us:+.2f} us against the loop")
    print(f"  Gymnasium env, agent_hz 30      {r.env_steps_per_s:8.0f} env steps/s")
    print(f"  coupling kernel per pair        {r.coupling_us_per_pair:8.2f} us")
    print(f"  whole runs of {r.run_seconds:g} s             {r.run_wall_s_record:8.2f} s recorded, "
          f"{r.run_wall_s_no_record:.2f} s not ({r.run_wall_ratio:.2f}x)")
    print(f"  path-mode wake bridge           {pr.path_us_per_step:8.2f} us/step   "
          f"{pr.ratio:.2f}x the straight bridge ({pr.straight_us_per_step:.2f} us), "
          f"{pr.history_s:g} s history, scenario {pr.scenario!r}")
    print(f"    its error against the fine reference {pr.max_rel_error:.2e} (merging off: "
          f"{pr.max_rel_error_no_merge:.2e}); {pr.us_per_pair_step:.2f} us per pair (amortised)")
    for b in (pr180, pra):
        print(f"  path-mode wake, {b.history_s:g} s history  {b.us_per_pair_step:8.2f} us per generator-receiver "
              f"pair per step (amortised; median {b.path_us_per_step:.2f} us/step, {b.nodes_per_generator} nodes, "
              f"scenario {b.scenario!r})")
    return 0


def _scaling(args: argparse.Namespace) -> int:
    from jsbsim_wake.bench import scaling
    r = scaling.run(repeats=args.repeats)
    if args.json:
        print(json.dumps({"scaling": r.as_dict()}, indent=2))
        return 0
    print("the step loop against the number of aircraft (paper UAVs, wake and full recording on), us/step;")
    print("floor: the same FDMs' run() and property reads and writes alone, the most any wake code can reach")
    print(f"{'formation':<14}{'aircraft':>9}{'pairs':>7}{'loop':>9}{'sensed':>9}{'floor':>9}{'bare':>9}"
          f"{'real time':>11}{'floor rt':>10}")
    for f in r.formations:
        print(f"{f.name:<14}{f.n_aircraft:>9}{f.pairs:>7}{f.loop_us:>9.1f}{f.sense_us:>9.1f}{f.floor_us:>9.1f}"
              f"{f.bare_us:>9.1f}{f.realtime_factor:>10.0f}x{f.floor_realtime_factor:>9.0f}x")
    print(f"marginal cost of an added aircraft (echelons): {r.marginal_us_per_aircraft:.1f} us/step, "
          f"of which the floor {r.marginal_floor_us_per_aircraft:.1f}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from jsbsim_wake.bench import sweep as sb
    from jsbsim_wake.sweep import load_sweep

    load_sweep(args.sweep)            # a wrong name is one line, before anything runs
    r = sb.run(args.sweep, repeats=args.repeats, limit=args.limit)
    if args.json:
        print(json.dumps({"sweep": r.as_dict()}, indent=2))
        return 0
    what = f"the first {r.n_runs} runs" if r.limit is not None else f"{r.n_runs} runs"
    print(f"`jsbsim-wake sweep {r.sweep}{'' if r.limit is None else f' --limit {r.limit}'}` ({what}), "
          f"whole command, median of {args.repeats} interleaved repeats")
    for w, t, loads in zip(r.workers, r.wall_s, r.all_load):
        label = "serial (--workers 0)" if w == 0 else f"{w} local worker{'s' if w > 1 else ''}"
        print(f"  {label:<22}{t:8.2f} s   {r.n_runs / t:6.2f} runs/s   load before {_loads(loads)}")
    if 1 in r.workers and 2 in r.workers:
        print(f"  speed-up of 2 workers over 1: {r.speedup(2, 1):.2f}x")
    if 0 in r.workers and 2 in r.workers:
        print(f"  speed-up of 2 workers over the serial run: {r.speedup(2, 0):.2f}x")
    c = r.parallel_ceiling
    if c is not None:
        print(f"  two serial sweeps at once   {r.pair_wall_s:8.2f} s   parallel ceiling of this machine "
              f"{c:.2f}x (2 x serial / this)   load before {_loads(r.all_pair_load)}")
        if 1 in r.workers and 2 in r.workers:
            print(f"  2 workers over 1 reach {r.speedup(2, 1) / c:.0%} of the ceiling, "
                  f"over the serial run {r.speedup(2, 0) / c:.0%}")
    return 0


def _loads(loads) -> str:
    """The 1-minute load averages before each repeat, e.g. "5.6-7.1"."""
    if not loads:
        return "-"
    lo, hi = min(loads), max(loads)
    return f"{lo:.1f}" if abs(hi - lo) < 0.05 else f"{lo:.1f}-{hi:.1f}"


def _rl(args: argparse.Namespace) -> int:
    try:
        from jsbsim_wake.rl import bench as rb
    except ModuleNotFoundError as exc:
        from jsbsim_wake.errors import InputError
        raise InputError(f"--rl: needs the rl extra (pip install 'jsbsim-wake[rl]'): {exc}") from None
    from jsbsim_wake.errors import InputError
    from jsbsim_wake.rl.tasks import TASKS
    if args.rl_task not in TASKS:
        raise InputError(f"--rl-task: no task named {args.rl_task!r} (tasks: {', '.join(TASKS)})")
    r = rb.vector_throughput(args.rl_task, repeats=args.repeats)
    print(json.dumps({"rl": r.as_dict()}, indent=2) if args.json else rb.report(r))
    return 0


def _coupling(args: argparse.Namespace) -> int:
    from jsbsim_wake.bench import coupling as cb
    rows = cb.run(repeats=args.repeats, accuracy=not args.no_accuracy)
    if args.json:
        print(json.dumps({"coupling": [
            {"model": r.model, "us_per_pair": r.us_per_pair, "max_rel_error": r.max_rel_error}
            for r in rows]}, indent=2))
        return 0
    print("coupling core: one generator-receiver evaluation (paper pair, weighting scaled_1, 2 terms)")
    print(f"{'model':<14}{'us/pair':>10}{'max rel. error':>18}")
    for r in rows:
        if r.max_rel_error is not None:
            err = f"{r.max_rel_error:.2e}"
        else:
            err = "skipped" if args.no_accuracy else "n/a (no scipy)"
        print(f"{r.model:<14}{r.us_per_pair:>10.2f}{err:>18}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="measure the co-simulation step and the coupling core",
                       description="Benchmarks measured side by side, interleaved. Default: the "
                                   "co-simulation step against the bare lockstep, in one process; --coupling: "
                                   "the coupling core per vortex model with its error against quadrature; "
                                   "--sweep: whole sweep commands, serial and on 1 and 2 local workers.")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--coupling", action="store_true", help="benchmark the coupling core per vortex model")
    p.add_argument("--scaling", action="store_true",
                   help="the step loop for 2, 4 and 8 aircraft and the nine-ship V (wake and recording on), "
                        "against the floor of its FDMs and property I/O")
    p.add_argument("--sweep", nargs="?", const="formation-map", default=None, metavar="SWEEP",
                   help="time a whole sweep command serially and on 1 and 2 local workers "
                        "(default formation-map), each command in a fresh process")
    p.add_argument("--limit", type=int, default=None, metavar="N",
                   help="with --sweep: only the first N runs of the sweep (--limit N on every command)")
    p.add_argument("--turbulence", action="store_true",
                   help="benchmark the shared turbulence field (generation, memory, per-aircraft step)")
    p.add_argument("--rl", action="store_true",
                   help="the RL environments: AsyncVectorEnv with 1 and 2 environments against the machine's "
                        "parallel ceiling (two lone processes at once), interleaved")
    p.add_argument("--rl-task", default="station-keeping", help="task of --rl (default station-keeping)")
    p.add_argument("--scenario", default="refueling", help="scenario of the co-simulation bench")
    p.add_argument("--repeats", type=int, default=None,
                   help=f"timing repeats, the median is reported (default {DEFAULT_REPEATS}, "
                        f"{DEFAULT_SWEEP_REPEATS} with --sweep or --rl)")
    p.add_argument("--no-accuracy", action="store_true", help="with --coupling: skip the error check")
    p.set_defaults(func=run)
