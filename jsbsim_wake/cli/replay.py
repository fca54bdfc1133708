"""``jsbsim-wake replay RUN.mcap --mavlink URL [--speed X]``: stream a recorded run to a GCS.

Every input is checked before the first packet leaves (exit status 2 and one
line on stderr otherwise): the speed, the MAVLink options, the file and the
system ids.  A recording that was cut off is replayed up to its last
recovered step, after a warning on stderr.  Ctrl-C stops the stream, closes
the socket and exits with status 130.
"""

from __future__ import annotations

import argparse
import math
import sys

from jsbsim_wake.cli.mavlink_args import add_mavlink_arguments, flag_names, mavlink_config
from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.recorded_params import RecordedParameters
from jsbsim_wake.mavlink.replay import RunReplay, recorded_sysids, stream_replay
from jsbsim_wake.record.reader import load_run

#: Exit status after Ctrl-C (128 + SIGINT), as the dispatcher uses.
INTERRUPTED_EXIT_STATUS = 130


def run(args: argparse.Namespace) -> int:
    speed = parse_speed(args.speed)
    config = mavlink_config(args)
    if config is None:  # the parser requires --mavlink; this guards a caller building args by hand
        raise InputError("--mavlink URL: required")
    recording = load_run(args.file)
    replay = RunReplay(recording)
    recorded = recorded_sysids(recording)
    try:
        sysids = config.sysids(recording.names, recorded)
    except InputError as exc:
        raise flag_names(exc) from None
    prog = f"jsbsim-wake {args.command}"
    if not recording.complete:
        why = f"finish status {recording.status!r}" if recording.status else "the recording was cut off"
        print(f"{prog}: warning: {args.file} is incomplete ({why}); streaming the "
              f"{replay.duration_s:.2f} s that were recovered", file=sys.stderr)
    vehicles = ", ".join(f"{n}={s}" for n, s in zip(recording.names, sysids, strict=True))
    pace = "as fast as possible" if speed == 0.0 else f"at {speed:g}x real time"
    parameters = RecordedParameters(recording, replay.telemetry)
    streamer = config.open_streamer(replay.telemetry, recorded, parameters)
    try:
        print(f"{prog}: streaming {replay.duration_s:.2f} s to {config.url} {pace}; sysids {vehicles}",
              file=sys.stderr, flush=True)
        result = stream_replay(replay, streamer, speed)
    except KeyboardInterrupt:
        stats = streamer.stats
        print(f"{prog}: interrupted at t = {replay.telemetry.t_s:.2f} s "
              f"({stats.packets_sent} packets sent)", file=sys.stderr)
        return INTERRUPTED_EXIT_STATUS
    finally:
        streamer.close()
    stats = streamer.stats
    print(f"replayed {result.steps} steps to t = {result.last_t_s:.3f} s: "
          f"{stats.packets_sent} packets sent, {stats.packets_dropped} dropped")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay", help="stream a recorded run to a MAVLink ground station",
        description="Send a recorded run to a ground station (QGroundControl, MAVProxy) as if it "
                    "were live: one vehicle per aircraft, paced to the wall clock.")
    p.add_argument("file", metavar="RUN.mcap")
    p.add_argument("--speed", metavar="X", default="1",
                   help="simulated seconds per wall second (default 1 = real time; 0 = as fast as possible)")
    add_mavlink_arguments(p, url_required=True)
    p.set_defaults(func=run)


def parse_speed(text: str) -> float:
    """``--speed`` value: simulated seconds per wall second, or 0 for as fast as possible."""
    try:
        speed = float(text)
    except ValueError:
        raise InputError(f"--speed {text!r}: not a number") from None
    if not (math.isfinite(speed) and speed >= 0.0):
        raise InputError(f"--speed {text!r}: must be a finite number >= 0 (0 = as fast as possible)")
    return speed
