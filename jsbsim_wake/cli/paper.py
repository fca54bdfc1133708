"""``jsbsim-wake paper OUTDIR``: reproduce the paper's wind-tunnel comparison (Sec. VI).

The work is done by :mod:`jsbsim_wake.paper.reproduce`.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def run(args: argparse.Namespace) -> int:
    from jsbsim_wake.cli.flags import with_flags
    from jsbsim_wake.errors import InputError
    from jsbsim_wake.paper import reproduce

    outdir = Path(args.outdir)
    try:
        reproduce.check_options(outdir, args.points)
    except InputError as exc:
        raise with_flags(exc, {"n_points": "--points"}) from None
    return reproduce.run(outdir, args.points)


def register(sub: argparse._SubParsersAction) -> None:
    from jsbsim_wake.paper.reproduce import DEFAULT_POINTS

    p = sub.add_parser("paper", help="reproduce the paper's wind-tunnel comparison (tables and plots)",
                       description="Reproduce the wind-tunnel comparison of Dogan et al. 2005 (Sec. VI): "
                                   "the six cases of Table 1 against lateral and vertical spacing, the "
                                   "effective rates of Fig. 10, the winds of Fig. 13 and the analytic "
                                   "check of Sec. VI.A, as CSV tables and PNG plots in OUTDIR "
                                   "(needs matplotlib: pip install 'jsbsim-wake[plot]').")
    p.add_argument("outdir", metavar="OUTDIR", help="directory for the outputs")
    p.add_argument("--points", type=int, default=DEFAULT_POINTS,
                   help=f"samples per curve (>= 5, default {DEFAULT_POINTS})")
    p.set_defaults(func=run)
