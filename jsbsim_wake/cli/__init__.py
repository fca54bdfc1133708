"""The ``jsbsim-wake`` command line.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a
callable ``(args) -> int``.  :func:`main` turns every
:class:`~jsbsim_wake.errors.InputError` into one line on stderr and exit
status 2, with no traceback.  A ``run`` that will record gets its
recorder's writer process started before anything else
(:func:`jsbsim_wake.cli.run.early_writer`), as ``args.writer_factory``.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Sequence
from contextlib import nullcontext

from jsbsim_wake import __version__
from jsbsim_wake.cli.run import early_writer, will_record
from jsbsim_wake.errors import InputError, WakeError
from jsbsim_wake.record.process import EarlyWriter

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS: tuple[str, ...] = (
    "run",
    "coupling",
    "bench",
    "inspect",
    "plot",
    "export",
    "replay",
    "sweep",
    "paper",
    "layout",
)


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="jsbsim-wake",
        description="JSBSim co-simulation of aircraft that fly in each other's wake.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in SUBCOMMANDS:
        importlib.import_module(f"jsbsim_wake.cli.{name}").register(sub)
    return parser


#: Subcommands that step the co-simulation (their first run compiles the kernels).
_COMPILING = frozenset({"run", "sweep", "bench"})


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    # A command that will record starts the recorder's writer process before anything heavy is imported
    # (building the parser already imports numpy; running, numba and jsbsim), so that the writer's start-up
    # overlaps all of it.  It is stopped on the way out if the command did not take it.
    with early_writer(argv) or nullcontext() as writers:
        return _dispatch(argv, writers)


def _dispatch(argv: list[str], writers: EarlyWriter | None) -> int:
    """Parse and run one command; ``writers`` (``args.writer_factory``) gives an early-started writer."""
    from jsbsim_wake.startup import cold_cache_message, defer_scipy_linalg

    defer_scipy_linalg()
    parser = build_parser()
    args = parser.parse_args(argv)
    args.writer_factory = writers
    # a recording run (and bench, which records) also waits for the writer process's first compile
    recording = (will_record(argv) if args.command == "run" else
                 args.command == "bench" and not (args.coupling or args.turbulence))
    notice = cold_cache_message(recording) if args.command in _COMPILING else None
    announce = (lambda: print(notice, file=sys.stderr, flush=True)) if notice is not None else None
    if args.command in ("run", "sweep"):
        args.before_build = announce      # after the scenario's or sweep's checks: bad input stays one line
    elif announce is not None:
        announce()
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"jsbsim-wake {args.command}: {exc}", file=sys.stderr)
        return InputError.exit_status
    except WakeError as exc:
        print(f"jsbsim-wake {args.command}: {exc}", file=sys.stderr)
        return int(getattr(exc, "exit_status", 1))
    except KeyboardInterrupt:
        print(f"jsbsim-wake {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


def entry() -> None:  # pragma: no cover  (the console script; ends the process)
    """The ``jsbsim-wake`` console script: :func:`main`, then exit without interpreter teardown.

    Every command has closed its files when :func:`main` returns (recordings
    finished, tables written, sockets and clusters closed), so after flushing
    stdout and stderr nothing is left for the teardown to do but numba's and
    the other extension modules' clean-up, about 0.3 s.  ``os._exit`` skips it.
    """
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (BrokenPipeError, OSError, ValueError):
            pass
    logging.shutdown()
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    entry()
