"""``jsbsim-wake layout SCENARIO``: the Foxglove layout of a scenario's live view or recording."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def scenario_layout(scenario) -> str:
    """The layout JSON of ``scenario`` (its FDMs are loaded for the spans, nothing runs)."""
    from jsbsim_wake.live.layout import layout_json
    from jsbsim_wake.sim.run import Runner

    runner = Runner(scenario)
    tel = runner.sim.telemetry
    return layout_json(tel.names, tel.leader_index, runner.loop.spans_m)


def run(args: argparse.Namespace) -> int:
    from jsbsim_wake.errors import InputError
    from jsbsim_wake.live.sink import _require_sdk
    from jsbsim_wake.scenario import load_scenario

    _require_sdk()
    scenario = load_scenario(args.scenario)
    if args.out is not None:
        out = Path(args.out)
        if out.is_dir() or not out.parent.is_dir():
            raise InputError(f"--out {out}: not a file in an existing directory")
    text = scenario_layout(scenario)
    if args.out is None:
        sys.stdout.write(text)
    else:
        Path(args.out).write_text(text)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("layout", help="write the Foxglove layout of a scenario",
                       description="Write the Foxglove layout (3-D view following a trailer, map, wake-rate "
                                   "and relative-position plots) for a scenario's aircraft; import it in "
                                   "Foxglove with Layouts -> Import from file.")
    p.add_argument("scenario", metavar="SCENARIO", help="bundled scenario name or TOML file")
    p.add_argument("--out", metavar="FILE.json", help="write here (default: standard output)")
    p.set_defaults(func=run)
