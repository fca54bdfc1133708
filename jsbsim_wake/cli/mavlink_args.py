"""Command-line options of a MAVLink output, shared by every subcommand that streams.

:func:`add_mavlink_arguments` adds ``--mavlink URL``, ``--mavlink-rate HZ``,
``--mavlink-key FILE`` / ``--mavlink-passphrase TEXT`` and ``--sysid NAME=ID``
(repeatable) to a parser; :func:`mavlink_config` turns the parsed values into
a validated :class:`MavlinkConfig`, raising :class:`InputError` for anything
wrong (so the command exits with status 2 before it runs or streams).
Options are kept as raw strings by argparse on purpose: every message about
them then comes from one place, names the option, and is one line.
"""

from __future__ import annotations

import argparse
import math

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink import SigningConfig
from jsbsim_wake.mavlink.config import DEFAULT_RATE_HZ, MAX_RATE_HZ, MAX_SYSID, MIN_SYSID, MavlinkConfig
from jsbsim_wake.mavlink.endpoint import parse_endpoint

__all__ = ["MavlinkConfig", "add_mavlink_arguments", "flag_names", "mavlink_config"]


def add_mavlink_arguments(parser: argparse.ArgumentParser, *, url_required: bool = False) -> None:
    """Add the MAVLink output options to ``parser`` (values are checked by :func:`mavlink_config`)."""
    group = parser.add_argument_group("MAVLink output")
    group.add_argument(
        "--mavlink", metavar="URL", required=url_required, default=None,
        help="stream to a ground station: udpout:HOST:PORT (QGroundControl: udpout:127.0.0.1:14550), "
             "udpin:, udpbcast:, tcp:HOST:PORT or tcpin:HOST:PORT")
    group.add_argument(
        "--mavlink-rate", metavar="HZ", default=None,
        help=f"state messages per simulated second (default {DEFAULT_RATE_HZ:g}; "
             "HEARTBEAT and SYS_STATUS are always 1 Hz)")
    signing = group.add_mutually_exclusive_group()
    signing.add_argument(
        "--mavlink-key", metavar="FILE", default=None,
        help="sign every packet with the key in FILE (32 raw bytes or 64 hex digits)")
    signing.add_argument(
        "--mavlink-passphrase", metavar="TEXT", default=None,
        help="sign with SHA-256(TEXT), the key MAVProxy's 'signing setup TEXT' uses "
             "(visible to other users in the process list; prefer --mavlink-key)")
    group.add_argument(
        "--sysid", metavar="NAME=ID", action="append", default=None,
        help="MAVLink system id (1..255) of aircraft NAME; repeatable "
             "(default: as recorded, else 1..N in scenario order)")


def parse_sysid(text: str) -> tuple[str, int]:
    """``"NAME=ID"`` -> (name, id); InputError naming the option when malformed."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise InputError(f"--sysid {text!r}: expected NAME=ID")
    try:
        sysid = int(value)
    except ValueError:
        raise InputError(f"--sysid {text!r}: {value!r} is not an integer") from None
    if not MIN_SYSID <= sysid <= MAX_SYSID:
        raise InputError(f"--sysid {text!r}: the id must be in {MIN_SYSID}..{MAX_SYSID}")
    return name, sysid


def parse_rate_hz(text: str) -> float:
    """``--mavlink-rate`` value, Hz, in (0, MAX_RATE_HZ]."""
    try:
        rate_hz = float(text)
    except ValueError:
        raise InputError(f"--mavlink-rate {text!r}: not a number") from None
    if not (math.isfinite(rate_hz) and 0.0 < rate_hz <= MAX_RATE_HZ):
        raise InputError(f"--mavlink-rate {text!r}: must be > 0 and <= {MAX_RATE_HZ:g} Hz")
    return rate_hz


def mavlink_config(args: argparse.Namespace) -> MavlinkConfig | None:
    """The validated output of parsed options; None when ``--mavlink`` was not given.

    Raises InputError when an option is malformed, when the URL cannot be
    parsed or resolved, when the key cannot be read, or when another MAVLink
    option is given without ``--mavlink``.
    """
    url: str | None = args.mavlink
    if url is None:
        for option, value in (("--mavlink-rate", args.mavlink_rate), ("--mavlink-key", args.mavlink_key),
                              ("--mavlink-passphrase", args.mavlink_passphrase), ("--sysid", args.sysid)):
            if value is not None:
                raise InputError(f"{option}: needs --mavlink URL")
        return None
    endpoint = parse_endpoint(url)
    rate_hz = DEFAULT_RATE_HZ if args.mavlink_rate is None else parse_rate_hz(args.mavlink_rate)
    signing: SigningConfig | None = None
    if args.mavlink_key is not None:
        signing = SigningConfig.from_key_file(args.mavlink_key)
    elif args.mavlink_passphrase is not None:
        signing = SigningConfig.from_passphrase(args.mavlink_passphrase)
    overrides = tuple(parse_sysid(text) for text in args.sysid or ())
    seen: set[str] = set()
    for name, _ in overrides:
        if name in seen:
            raise InputError(f"--sysid {name}: given more than once")
        seen.add(name)
    return MavlinkConfig(endpoint=endpoint, rate_hz=rate_hz, signing=signing, sysid_overrides=overrides)


def flag_names(exc: InputError) -> InputError:
    """``exc`` with the library's field name of the system ids replaced by this option's flag."""
    text = str(exc)
    return InputError("--sysid" + text[len("sysid_overrides"):]) if text.startswith("sysid_overrides") else exc
