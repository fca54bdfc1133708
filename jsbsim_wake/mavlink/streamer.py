"""Stream a co-simulation to MAVLink ground stations, and answer them.

Every aircraft of a :class:`~jsbsim_wake.telemetry.Telemetry` is a
vehicle of its own (sysid, compid 1, MAVLink 2):

* HEARTBEAT, SYS_STATUS, EXTENDED_SYS_STATE and BATTERY_STATUS at 1 Hz of
  WALL-CLOCK time, whatever the simulation's pace (a ground station drops a
  vehicle whose heartbeats stop, by the wall clock: a replay at 0.25x must
  not look dead); the heartbeat's mode and the fuel as the battery are
  described in :mod:`.status`;
* GPS_RAW_INT, GLOBAL_POSITION_INT, ATTITUDE, ATTITUDE_QUATERNION, VFR_HUD and
  the wake values as NAMED_VALUE_FLOAT (see :data:`encode.WAKE_VALUES`) at
  ``rate_hz`` of SIMULATION time, each re-timed per vehicle by a ground
  station's SET_MESSAGE_INTERVAL (see :mod:`.responder`).

STATUSTEXT goes out when the loop has news (:meth:`MavlinkStreamer.announce`:
a phase change, the end of the run).

Requests are answered by :class:`~jsbsim_wake.mavlink.responder.Responder`.
A PARAM_SET that passes validation is queued as a
:class:`~jsbsim_wake.mavlink.params.ParamChange`; the step loop drains the
queue with :meth:`MavlinkStreamer.take_changes` and applies it.  The
streamer itself never changes the simulation.

:meth:`MavlinkStreamer.update` is called once per physics step.  When nothing
is due it costs one array read, a clock read and two comparisons.  Input is
polled on every state tick and at least every :data:`POLL_INTERVAL_S` of wall
time, at most :data:`INPUT_BUDGET_BYTES` and
:data:`~jsbsim_wake.mavlink.responder.MAX_MESSAGES` messages per poll, so a
flooding ground station can slow the wall clock pacing a little but never
block a step; answers go out on the same non-blocking transport (what the
socket cannot take is dropped and counted).
"""

from __future__ import annotations

import math
import struct
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as package_version
from types import TracebackType

from pymavlink.dialects.v20 import common as mavlink2

from jsbsim_wake.errors import InputError
from jsbsim_wake.mavlink.encode import StateMessage, VehicleEncoder
from jsbsim_wake.mavlink.endpoint import Endpoint, parse_endpoint
from jsbsim_wake.mavlink.params import ParamChange, ParameterSource, ParamTable
from jsbsim_wake.mavlink.responder import HOME_POSITION_ID as _HOME_ID
from jsbsim_wake.mavlink.responder import Origin, Responder, Schedule
from jsbsim_wake.mavlink.signing import SigningConfig, signing_timestamp_now
from jsbsim_wake.mavlink.status import UNKNOWN_BATTERY, Battery, FuelSource, mode_of
from jsbsim_wake.mavlink.transport import LinkOptions, Transport, open_transport
from jsbsim_wake.record.metadata import LogLevel
from jsbsim_wake.telemetry import AC, Telemetry

#: HEARTBEAT / SYS_STATUS / EXTENDED_SYS_STATE period, s of wall time.
STATUS_PERIOD_S = 1.0
#: Input is polled at least this often, s of wall time (also between state ticks).
POLL_INTERVAL_S = 0.05
#: Bytes read from the link per poll (the rest waits in the kernel's buffer).
INPUT_BUDGET_BYTES = 4096
_monotonic = time.monotonic
#: Slot tolerance, in slots: a step that lands a hair before k / rate (float
#: rounding of k * dt) still counts as slot k.
_SLOT_TOLERANCE = 1e-6
#: Column of the simulation time, as a plain int (an enum lookup costs more than the rest of an idle update).
_T_COLUMN = int(AC.T_S)
_FUEL_FLOW_COLUMN = int(AC.FUEL_FLOW_KG_S)
_SEVERITY = {LogLevel.DEBUG: mavlink2.MAV_SEVERITY_DEBUG, LogLevel.INFO: mavlink2.MAV_SEVERITY_INFO,
             LogLevel.WARNING: mavlink2.MAV_SEVERITY_WARNING, LogLevel.ERROR: mavlink2.MAV_SEVERITY_ERROR,
             LogLevel.FATAL: mavlink2.MAV_SEVERITY_CRITICAL}


@dataclass(frozen=True)
class StreamStats:
    """Counters of a stream since it was opened."""

    packets_sent: int       #: MAVLink packets handed to the transport and not dropped
    packets_dropped: int    #: packets dropped (no peer yet, no connection, full socket/backlog)
    bytes_received: int     #: incoming bytes read
    connections: int        #: TCP connections established (0 for UDP)
    requests_handled: int = 0   #: incoming messages answered or acted on
    requests_dropped: int = 0   #: incoming messages beyond the per-poll budget
    bad_bytes: int = 0          #: incoming bytes that were no valid (or no correctly signed) packet


def _default_sysids(n_aircraft: int) -> tuple[int, ...]:
    return tuple(range(1, n_aircraft + 1))


def _check_sysids(sysids: Sequence[int], n_aircraft: int) -> tuple[int, ...]:
    ids = tuple(sysids)
    if len(ids) != n_aircraft:
        raise InputError(f"mavlink sysids: need one per aircraft ({n_aircraft}), got {len(ids)}")
    for sysid in ids:
        if isinstance(sysid, bool) or not isinstance(sysid, int) or not 1 <= sysid <= 255:
            raise InputError(f"mavlink sysids: {sysid!r} is not an integer in 1..255")
    if len(set(ids)) != len(ids):
        raise InputError(f"mavlink sysids: must be distinct, got {list(ids)}")
    return ids


def _slot(t_s: float, rate_hz: float) -> float:
    return math.floor(t_s * rate_hz + _SLOT_TOLERANCE)


def _package_version() -> str:
    try:
        return package_version("jsbsim-wake")
    except PackageNotFoundError:     # running from a source tree that was never installed
        from jsbsim_wake import __version__
        return str(__version__)


class MavlinkStreamer:
    """One MAVLink output (one URL) carrying every aircraft of a run."""

    def __init__(self, endpoint: Endpoint, transport: Transport, sysids: tuple[int, ...],
                 telemetry: Telemetry, rate_hz: float, signing: SigningConfig | None,
                 parameters: ParameterSource | None = None, fuel: FuelSource | None = None) -> None:
        """Use :meth:`open`; this only assembles validated parts."""
        self.endpoint = endpoint
        self.sysids = sysids
        self._transport = transport
        self._origin_alt_m = float(telemetry.origin_alt_m)
        self._signed = signing is not None
        self._encoders = [VehicleEncoder(sysid, signing) for sysid in sysids]
        self._schedules = [Schedule(rate_hz) for _ in sysids]
        self._params = ParamTable(parameters, telemetry.names)
        self._origin = Origin(float(telemetry.origin_lat_rad), float(telemetry.origin_lon_rad),
                              self._origin_alt_m)
        self._leaders = tuple(int(k) < 0 for k in telemetry.leader_index)
        self._user_flown: frozenset[int] = frozenset()
        self._fuel = fuel
        self._batteries: list[Battery] = [UNKNOWN_BATTERY] * len(sysids)
        self._texts = 0               # STATUSTEXT ids of chunked texts
        self._responder = Responder(self._encoders, telemetry.names, self._params, self._schedules,
                                    self._origin, _package_version(), signing, self._send_status)
        self._floor_s = -math.inf     # time of the last tick; earlier times restart the schedule
        self._next_due_s = -math.inf  # next state slot, s of simulation time
        self._next_status_wall_s = -math.inf
        self._next_poll_wall_s = -math.inf
        self._next_wall_s = -math.inf  # the earlier of the two above
        self._sent = 0
        self._dropped = 0
        self._closed = False

    @classmethod
    def open(cls, url: str, telemetry: Telemetry, sysids: Sequence[int] | None = None,
             rate_hz: float = 10.0, signing: SigningConfig | None = None,
             options: LinkOptions | None = None,
             parameters: ParameterSource | None = None, fuel: FuelSource | None = None) -> MavlinkStreamer:
        """Validate everything and open the link; raise InputError before any run.

        ``url`` is a pymavlink connection string (udpout:, udpin:, udp:, udpbcast:,
        tcp:, tcpin:).  ``sysids`` gives one MAVLink system id per aircraft
        (default 1..N).  ``rate_hz`` is the rate of the state messages in
        simulation time, Hz.  ``telemetry`` provides the aircraft (names), the
        origin (HOME_POSITION, GLOBAL_POSITION_INT.relative_alt).
        ``parameters`` is what the vehicles expose as MAVLink parameters
        (None: none; the vehicles still answer the parameter protocol, with 0 parameters).
        ``fuel`` tells each aircraft's fuel, reported as its battery (None:
        unknown, as in a replay); see :mod:`.status`.
        """
        n_aircraft = telemetry.n_aircraft
        if n_aircraft < 1:
            raise InputError("mavlink: the telemetry has no aircraft")
        ids = _check_sysids(_default_sysids(n_aircraft) if sysids is None else sysids, n_aircraft)
        if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and 0.0 < rate_hz <= 1000.0):
            raise InputError(f"mavlink rate_hz: must be in (0, 1000], got {rate_hz!r}")
        for key in ("origin_lat_rad", "origin_lon_rad", "origin_alt_m"):
            if not math.isfinite(getattr(telemetry, key)):
                raise InputError(f"mavlink: {key} must be finite, got {getattr(telemetry, key)}")
        endpoint = parse_endpoint(url)
        transport = open_transport(endpoint, options or LinkOptions())
        return cls(endpoint, transport, ids, telemetry, float(rate_hz), signing, parameters, fuel)

    def update(self, telemetry: Telemetry) -> None:
        """Send whatever is due at the telemetry's simulation time, answer requests (call every step)."""
        t_s = telemetry.aircraft.item(0, _T_COLUMN)   # a Python float: cheaper compares
        if self._floor_s <= t_s < self._next_due_s and _monotonic() < self._next_wall_s:
            return
        self._tick(telemetry, t_s)

    def take_changes(self) -> list[ParamChange]:
        """The validated PARAM_SETs since the last call, oldest first (the loop applies them)."""
        return self._params.take_changes()

    def flown_by_user(self, aircraft: Iterable[int]) -> None:
        """The aircraft (indices) that user code flies now: they report OFFBOARD (see :mod:`.status`)."""
        self._user_flown = frozenset(aircraft)

    def announce(self, aircraft: int | None, text: str, level: LogLevel = LogLevel.INFO) -> None:
        """Send ``text`` as STATUSTEXT from vehicle ``aircraft`` (None: from every vehicle), now.

        ``level`` (as on ``/events``) becomes the MAV_SEVERITY.  Like every
        packet, the text is dropped (and counted) if the link cannot take it at once.
        """
        if self._closed:
            return
        severity = _SEVERITY.get(level, mavlink2.MAV_SEVERITY_INFO)
        self._texts = self._texts % 255 + 1
        if self._signed:
            stamp = signing_timestamp_now()
            for encoder in self._encoders:
                encoder.advance_signing_clock(stamp)
        packets: list[bytes] = []
        for index in (range(len(self._encoders)) if aircraft is None else (aircraft,)):
            encoder = self._encoders[index]
            encoder.bind(packets)
            encoder.encode_text(text, severity, self._texts)
        dropped = self._transport.send(packets)
        self._dropped += dropped
        self._sent += len(packets) - dropped

    def _send_status(self, index: int, encoder: VehicleEncoder, rows) -> None:
        """Vehicle ``index``'s 1 Hz group into ``encoder``'s bound packets (the batteries as last read)."""
        mode = mode_of(self._leaders[index], index in self._user_flown)
        encoder.encode_status(self._dropped, mode, self._batteries[index])

    def _read_batteries(self, rows) -> None:
        if self._fuel is None:
            return
        for index, fuel in enumerate(self._fuel.fuel()):
            self._batteries[index] = Battery.of(fuel, float(rows[index, _FUEL_FLOW_COLUMN]))

    def _tick(self, telemetry: Telemetry, t_s: float) -> None:
        if self._closed or not math.isfinite(t_s):
            return
        if t_s < self._floor_s:
            # simulation time went backwards (a replay restarted): start over
            for schedule in self._schedules:
                schedule.restart()
            self._next_due_s = -math.inf
        self._floor_s = t_s
        now_s = _monotonic()
        packets: list[bytes] = []
        if self._signed:
            stamp = signing_timestamp_now()
            for encoder in self._encoders:
                encoder.advance_signing_clock(stamp)
        rows = telemetry.aircraft
        received = self._transport.service(now_s, INPUT_BUDGET_BYTES)
        if received:
            self._responder.handle(received, t_s, rows, packets, self._transport.datagrams)
        self._next_poll_wall_s = now_s + POLL_INTERVAL_S
        status_due = now_s >= self._next_status_wall_s
        if status_due:
            # anchored schedule; after a stall (a debugger, a suspended process) restart from now
            self._next_status_wall_s = max(self._next_status_wall_s + STATUS_PERIOD_S,
                                           now_s + 0.5 * STATUS_PERIOD_S)
        if status_due or t_s >= self._next_due_s:
            self._emit(rows, t_s, status_due, packets)
        self._next_wall_s = min(self._next_poll_wall_s, self._next_status_wall_s)
        if packets:
            dropped = self._transport.send(packets)
            self._dropped += dropped
            self._sent += len(packets) - dropped

    def _emit(self, rows, t_s: float, status_due: bool, packets: list[bytes]) -> None:
        next_due = math.inf
        origin = self._origin
        if status_due:
            self._read_batteries(rows)
        for index, (encoder, schedule) in enumerate(zip(self._encoders, self._schedules)):
            encoder.bind(packets)
            kinds = []
            home_due = False
            for msg_id, rate_hz in schedule.rate_hz.items():
                if rate_hz <= 0.0:
                    continue
                slot = _slot(t_s, rate_hz)
                if slot >= schedule.next_slot[msg_id]:
                    schedule.next_slot[msg_id] = slot + 1
                    if msg_id == _HOME_ID:
                        home_due = True
                    else:
                        kinds.append(StateMessage(msg_id))
                next_due = min(next_due, (schedule.next_slot[msg_id] - _SLOT_TOLERANCE) / rate_hz)
            try:
                if status_due:
                    self._send_status(index, encoder, rows)
                if kinds:
                    encoder.encode_state(rows[index], self._origin_alt_m, frozenset(kinds))
                if home_due:
                    encoder.encode_home(origin.lat_rad, origin.lon_rad, origin.alt_m, t_s)
            except (OverflowError, struct.error):
                # a value beyond float32 (a diverging run): skip the rest of this
                # vehicle's tick rather than stop the physics
                self._dropped += 1
        self._next_due_s = next_due

    @property
    def stats(self) -> StreamStats:
        return StreamStats(
            packets_sent=self._sent,
            packets_dropped=self._dropped,
            bytes_received=self._transport.bytes_received,
            connections=self._transport.connections,
            requests_handled=self._responder.messages_handled,
            requests_dropped=self._responder.messages_dropped,
            bad_bytes=self._responder.bad_bytes,
        )

    def close(self) -> None:
        """Close the socket(s); later updates do nothing.  Safe to call twice."""
        if not self._closed:
            self._closed = True
            self._floor_s, self._next_due_s, self._next_wall_s = -math.inf, math.inf, math.inf
            self._transport.close()

    def __enter__(self) -> MavlinkStreamer:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
