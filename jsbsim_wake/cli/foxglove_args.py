"""Command-line options of the live Foxglove view: ``--foxglove [HOST:]PORT`` and its companions.

:func:`add_foxglove_arguments` adds them to a parser; :func:`foxglove_config`
turns the parsed values into a validated :class:`~jsbsim_wake.live.config.LiveConfig`
(or None when ``--foxglove`` is absent), raising InputError, one line, for
anything wrong.  Nothing of the live package is imported unless ``--foxglove`` is given.
"""

from __future__ import annotations

import argparse

#: The value of a bare ``--foxglove``: the default address.
_DEFAULT = ""


def add_foxglove_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("live view in Foxglove")
    g.add_argument("--foxglove", nargs="?", const=_DEFAULT, metavar="[HOST:]PORT",
                   help="serve the run live to Foxglove (Open connection -> Foxglove WebSocket) on this "
                        "address; bare: 127.0.0.1:8765. Loopback only unless --foxglove-allow-remote; "
                        "paces the run at --speed 1 unless --speed is given")
    g.add_argument("--foxglove-allow-remote", action="store_true",
                   help="allow a --foxglove host that is not loopback (e.g. 0.0.0.0): anyone who can reach "
                        "the port can watch the run")
    g.add_argument("--foxglove-rate", metavar="HZ",
                   help="rate of the 3-D and map topics (/tf, /scene, fixes), Hz of simulated time "
                        "(default 30; the data topics go out every step)")


def foxglove_config(args: argparse.Namespace):
    """The :class:`~jsbsim_wake.live.config.LiveConfig` of ``args``, or None without ``--foxglove``."""
    from jsbsim_wake.errors import InputError

    if args.foxglove is None:
        if args.foxglove_allow_remote or args.foxglove_rate is not None:
            raise InputError("--foxglove-allow-remote and --foxglove-rate need --foxglove")
        return None
    from jsbsim_wake.live.config import parse_live

    rate = None
    if args.foxglove_rate is not None:
        try:
            rate = float(args.foxglove_rate)
        except ValueError:
            raise InputError(f"--foxglove-rate: must be a number, got {args.foxglove_rate!r}") from None
    return parse_live(args.foxglove or None, allow_remote=args.foxglove_allow_remote, rate_hz=rate)
