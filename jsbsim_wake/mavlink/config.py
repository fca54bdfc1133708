"""A validated MAVLink output: where, how often, signed or not, and which system ids.

The library's form of a ground-station link (``Session(mavlink=...)``,
``RunOptions.stream``); the command line builds it from its options in
:mod:`jsbsim_wake.cli.mavlink_args`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.endpoint import Endpoint
from jsbsim_wake.mavlink.params import ParameterSource
from jsbsim_wake.mavlink.signing import SigningConfig
from jsbsim_wake.mavlink.status import FuelSource
from jsbsim_wake.mavlink.streamer import MavlinkStreamer
from jsbsim_wake.telemetry import Telemetry

DEFAULT_RATE_HZ = 10.0
MAX_RATE_HZ = 1000.0
MIN_SYSID, MAX_SYSID = 1, 255


@dataclass(frozen=True)
class MavlinkConfig:
    """A validated MAVLink output: where, how often, signed or not, and which system ids.

    ``rate_hz`` is the state-message rate in simulation time, Hz.
    ``sysid_overrides`` holds (aircraft name, system id) pairs that replace the defaults
    (the command line's ``--sysid NAME=ID``, in its order).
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
                raise InputError(f"sysid_overrides {name}: no aircraft of that name (aircraft: {', '.join(known)})")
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
                raise InputError(f"sysid_overrides: aircraft {owners[sysid]!r} and {name!r} would share system id {sysid}")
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
