"""``jsbsim-wake run SCENARIO`` and ``jsbsim-wake scenarios``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from jsbsim_wake.errors import InputError

from jsbsim_wake.record.process import EarlyWriter


def will_record(argv: Sequence[str]) -> bool:
    """Whether the command line ``argv`` (without the program name) is a ``run`` that records.

    Decided before parsing, which needs the heavy imports this serves to
    overlap; a wrong guess costs time only (an unused writer is stopped, a
    missing one is started by the run itself).  argparse takes unique
    prefixes of long options, so ``--no-rec`` is ``--no-record``.
    """
    if not argv or argv[0] != "run":
        return False
    for token in argv[1:]:
        if token == "--":
            break
        if token in ("-h", "--help") or (len(token) > len("--no-") and "--no-record".startswith(token)):
            return False
    return True


def early_writer(argv: Sequence[str]) -> EarlyWriter | None:
    """The recorder's writer, started now, when ``argv`` is a recording ``run``; else None."""
    return EarlyWriter() if will_record(argv) else None


def _progress_printer(enabled: bool):
    if not enabled:
        return None
    width = 40

    def show(t: float, total: float) -> None:
        frac = min(1.0, t / total)
        bar = "#" * int(frac * width)
        sys.stderr.write(f"\r[{bar:<{width}}] {t:7.1f} / {total:.0f} s")
        sys.stderr.flush()
    return show


#: The library's names of the run's inputs (its InputError messages start with them) -> this command's flags.
_FLAGS = {"duration_s": "--duration", "speed": "--speed", "record_rate_hz": "--record-rate",
          "visual_rate_hz": "--visual-rate", "out_path": "--out"}


def _flag_names(exc: InputError) -> InputError:
    """``exc`` with a leading library argument name replaced by the command-line flag."""
    from jsbsim_wake.cli.flags import with_flags
    from jsbsim_wake.cli.mavlink_args import flag_names

    renamed = with_flags(exc, _FLAGS)
    return renamed if renamed is not exc else flag_names(exc)


def run(args: argparse.Namespace) -> int:
    from jsbsim_wake.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    made: list[Path] = []
    try:
        return _run(args, scenario, made)
    except InputError as exc:
        # bad input leaves nothing behind: not even the default runs/ folder this command created
        for folder in made:
            try:
                folder.rmdir()
            except OSError:
                pass
        raise _flag_names(exc) from None


def _run(args: argparse.Namespace, scenario, made: list[Path]) -> int:
    from jsbsim_wake.cli.foxglove_args import foxglove_config
    from jsbsim_wake.cli.mavlink_args import mavlink_config
    from jsbsim_wake.outputs import check_file
    from jsbsim_wake.sim.run import RunOptions, Runner, default_out_path
    from jsbsim_wake.sim.solo import SoloMode

    stream = mavlink_config(args)
    live = foxglove_config(args)
    speed = args.speed
    if speed is None and (stream is not None or live is not None):
        speed = 1.0          # streaming or serving live implies wall-clock pacing
    if args.no_record:
        out = None
    elif args.out is not None:
        out = check_file(args.out, "--out")
    else:
        out = check_file(default_out_path(scenario), "--out")
        if not out.parent.is_dir():
            out.parent.mkdir(parents=True, exist_ok=True)
            made.append(out.parent)
    options = RunOptions(duration_s=args.duration, wake=not args.no_wake, out_path=out,
                         record_rate_hz=args.record_rate, visual_rate_hz=args.visual_rate,
                         solo=SoloMode(args.solo),
                         writer_factory=getattr(args, "writer_factory", None), stream=stream, speed=speed,
                         verbose=args.verbose, live=live, before_build=getattr(args, "before_build", None))
    runner = Runner(scenario, options)
    if runner.live_url is not None:
        # also with --quiet: the address (the port chosen for --foxglove 0) is what a viewer needs
        print(f"foxglove: serving {runner.live_url} (Foxglove: Open connection -> Foxglove WebSocket)",
              file=sys.stderr, flush=True)
    show = _progress_printer(sys.stderr.isatty() and not args.quiet)
    summary = runner.run(progress=show)
    if show is not None:
        sys.stderr.write("\n")
    if not args.quiet:
        print(summary.text())
    if not summary.ok:
        if summary.traceback is not None and args.verbose:
            print(summary.traceback, file=sys.stderr, end="")
        if args.quiet or not sys.stdout.isatty():
            # the summary already states the reason on a terminal; say it once
            hint = "" if summary.traceback is None or args.verbose else " (--verbose shows the traceback)"
            print(f"jsbsim-wake run: stopped: {summary.reason}{hint}", file=sys.stderr)
        return 130 if summary.reason == "interrupted" else 3
    return 0


def list_scenarios(args: argparse.Namespace) -> int:
    from jsbsim_wake.scenario import bundled_scenarios, load_scenario
    names = sorted(bundled_scenarios())
    width = max(map(len, names))
    for name in names:
        print(f"{name:<{width}}  {load_scenario(name).description}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a formation or refuelling scenario",
                       description="Run a scenario (a bundled name or a TOML path) in lockstep JSBSim "
                                   "with the wake coupling; record it to MCAP.")
    p.add_argument("scenario", metavar="SCENARIO", help="bundled scenario name or TOML file")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default: the scenario's)")
    p.add_argument("--out", metavar="RUN.mcap", help="recording path (default runs/<scenario>-<UTC>.mcap)")
    p.add_argument("--no-record", action="store_true", help="do not record")
    p.add_argument("--record-rate", type=float, metavar="HZ", help="decimate the recording to HZ")
    p.add_argument("--visual-rate", type=float, metavar="HZ",
                   help="rate of the Foxglove visual topics /tf, /scene, /aircraft/NAME/fix (default 30; "
                        "must divide the step rate); the data topics stay at the recording rate")
    p.add_argument("--no-wake", action="store_true", help="switch the wake coupling off")
    p.add_argument("--solo", choices=("auto", "flown", "constant"), default="auto",
                   help="the reference of 'against solo': the run flown again with the wake off through the "
                        "same air ('flown'; 'auto', the default: in turbulence only), or the solo state one "
                        "step after the trim ('constant', biased in turbulence)"),
    p.add_argument("--speed", type=float, metavar="X", help="pace to X times the wall clock "
                   "(default: as fast as possible; 1 when streaming MAVLink or serving Foxglove)")
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar and no summary (the --foxglove address is still shown, on stderr)")
    p.add_argument("--verbose", action="store_true", help="show JSBSim's console output")
    from jsbsim_wake.cli.mavlink_args import add_mavlink_arguments
    add_mavlink_arguments(p)
    from jsbsim_wake.cli.foxglove_args import add_foxglove_arguments
    add_foxglove_arguments(p)
    p.set_defaults(func=run)
    s = sub.add_parser("scenarios", help="list the bundled scenarios")
    s.set_defaults(func=list_scenarios)
