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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink import MavlinkStreamer, SigningConfig
from jsbsim_wake.mavlink.endpoint import Endpoint, parse_endpoint
from jsbsim_wake.mavlink.params import ParameterSource
from jsbsim_wake.mavlink.status import FuelSource
from jsbsim_wake.telemetry import Telemetry

DEFAULT_RATE_HZ = 10.0
MAX_RATE_HZ = 1000.0
MIN_SYSID, MAX_SYSID = 1, 255


@dataclass(frozen=True)
class MavlinkConfig:
    """A validated MAVLink output: where, how often, signed or not, and which system ids.

    ``rate_hz`` is the state-message rate in simulation time, Hz.
    ``sysid_overrides`` holds the ``--sysid NAME=ID`` pairs in command-line order.
    """

    endpoint: Endpoint
    rate_hz: float = DEFAULT_RATE_HZ
    signing: SigningConfig | None = None
    sysid_overrides: tuple[tuple[str, int], ...] = ()

    @property
    def url(self) -> str:
        return self.endpoint.url

    def sysids(self, names: Sequence[str], recorded: Mapping[str, int] | None = None) -> tuple[int, ...]:
        """One system id per aircraft of ``names``, in that order.

        The base is ``recorded`` (name -> id, e.g. from a run file) when given,
        else 1..N by position; each ``--sysid`` override then replaces its
        aircraft's id.  Raises InputError for an unknown name or clashing ids.
        """
        known = list(names)
        for name, _ in self.sysid_overrides:
            if name not in known:
                raise InputError(f"--sysid {name}: no aircraft of that name (aircraft: {', '.join(known)})")
        if recorded is not None:
            missing = [n for n in known if n not in recorded]
            if missing:
                raise InputError(f"recorded mavlink sysids: no id for aircraft {missing[0]!r}")
            chosen = {n: int(recorded[n]) for n in known}
        else:
            chosen = {n: k + 1 for k, n in enumerate(known)}
        chosen.update(dict(self.sysid_overrides))
        owners: dict[int, str] = {}
        for name in known:
            sysid = chosen[name]
            if sysid in owners:
                raise InputError(f"--sysid: aircraft {owners[sysid]!r} and {name!r} would share system id {sysid}")
            owners[sysid] = name
        return tuple(chosen[n] for n in known)

    def open_streamer(self, telemetry: Telemetry,
                      recorded_sysids: Mapping[str, int] | None = None,
                      parameters: ParameterSource | None = None,
                      fuel: FuelSource | None = None) -> MavlinkStreamer:
        """Open the link for ``telemetry``'s aircraft (see :meth:`sysids`) exposing ``parameters``
        and reporting ``fuel`` as each vehicle's battery (None: unknown)."""
        return MavlinkStreamer.open(
            self.url, telemetry=telemetry, sysids=self.sysids(telemetry.names, recorded_sysids),
            rate_hz=self.rate_hz, signing=self.signing, parameters=parameters, fuel=fuel)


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
