"""Turn one aircraft's telemetry row into MAVLink 2 packets.

One :class:`VehicleEncoder` per simulated vehicle owns a pymavlink ``MAVLink``
object (its sysid, compid 1, its own sequence number and signing state) and
appends finished wire packets to a list.  Field units follow the MAVLink
common dialect: degE7, mm, cm/s NED, cdeg, rad, rad/s.  Values a field cannot
hold (NaN, out of range) are clamped or replaced by the field's "unknown"
value, so a wild telemetry value can never raise inside the run.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from jsbsim_wake.mavlink.signing import SigningConfig
from jsbsim_wake.mavlink.status import AUTOPILOT, BASE_MODE, UNKNOWN_BATTERY, Battery, FlightMode
from jsbsim_wake.physics.frames import quat_ned_from_body
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import DEG_PER_RAD

COMPONENT_ID = mavlink2.MAV_COMP_ID_AUTOPILOT1

#: NAMED_VALUE_FLOAT names (at most 10 characters) and the telemetry column each carries.
WAKE_VALUES: tuple[tuple[str, AC], ...] = (
    ("wake_wx", AC.WIND_BX_MPS),    # effective wake wind, body x, m/s
    ("wake_wy", AC.WIND_BY_MPS),
    ("wake_wz", AC.WIND_BZ_MPS),
    ("wake_p", AC.P_EFF_RAD_S),     # effective wake rates, rad/s
    ("wake_q", AC.Q_EFF_RAD_S),
    ("wake_r", AC.R_EFF_RAD_S),
)

# A simulated airframe "has" the sensors and loops a real autopilot would report.
_SENSORS = (
    mavlink2.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink2.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mavlink2.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mavlink2.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mavlink2.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
    | mavlink2.MAV_SYS_STATUS_SENSOR_GPS
    | mavlink2.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mavlink2.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mavlink2.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | mavlink2.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | mavlink2.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
)
#: Health bit 1 means "no error" (common.xml); nothing here ever fails, so every defined bit
#: is set, also of subsystems that are not present: clients such as MAVProxy's fence module
#: read a clear GEOFENCE health bit as a breach.
_HEALTH = 0
for _bit in mavlink2.enums["MAV_SYS_STATUS_SENSOR"]:
    if _bit not in (mavlink2.MAV_SYS_STATUS_EXTENSION_USED, mavlink2.MAV_SYS_STATUS_SENSOR_ENUM_END):
        _HEALTH |= _bit
_WAKE_NAMES = tuple(name.encode("ascii") for name, _ in WAKE_VALUES)
_WAKE_COLUMNS = np.array([column for _, column in WAKE_VALUES])
_STATE_COLUMNS = np.array([
    AC.T_S, AC.LAT_RAD, AC.LON_RAD, AC.ALT_M, AC.VN_MPS, AC.VE_MPS, AC.VD_MPS,
    AC.PHI_RAD, AC.THETA_RAD, AC.PSI_RAD, AC.P_RAD_S, AC.Q_RAD_S, AC.R_RAD_S,
    AC.VCAS_MPS, AC.THROTTLE_CMD])
_UINT16_MAX = 0xFFFF
_INT16_UNKNOWN = 0x7FFF        # BATTERY_STATUS.temperature: unknown
#: STATUSTEXT.text holds 50 characters; a longer text goes out in chunks (MAVLink 2 id / chunk_seq).
STATUSTEXT_CHARS = 50
_UINT32_MAX = 0xFFFFFFFF
_INT16_MIN, _INT16_MAX = -0x8000, 0x7FFF
_INT32_MIN, _INT32_MAX = -0x80000000, 0x7FFFFFFF


def _int(value: float, scale: float, lo: int, hi: int, unknown: int) -> int:
    """round(value * scale) clamped to [lo, hi]; ``unknown`` for NaN/inf."""
    scaled = value * scale
    if not math.isfinite(scaled):
        return unknown
    return min(hi, max(lo, round(scaled)))


def _cdeg(angle_rad: float) -> int:
    """Angle as centidegrees in 0..35999 (UINT16_MAX when unknown)."""
    if not math.isfinite(angle_rad):
        return _UINT16_MAX
    return round(math.degrees(angle_rad) * 100.0) % 36000


def _wrap_pi(angle_rad: float) -> float:
    """Angle in [-pi, pi), as ATTITUDE.yaw expects."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def quaternion_from_euler_321(phi_rad: float, theta_rad: float, psi_rad: float
                              ) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) rotating NED into body for 3-2-1 Euler angles, rad.

    Non-finite angles give an all-NaN quaternion (math.cos would raise on inf).
    """
    if not math.isfinite(phi_rad + theta_rad + psi_rad):
        return (math.nan, math.nan, math.nan, math.nan)
    w, x, y, z = quat_ned_from_body(phi_rad, theta_rad, psi_rad)
    return (float(w), float(x), float(y), float(z))


class StateMessage(IntEnum):
    """The state messages streamed at ``rate_hz`` (each can be re-timed by SET_MESSAGE_INTERVAL).

    Values are the MAVLink message ids.
    """

    GPS_RAW_INT = mavlink2.MAVLINK_MSG_ID_GPS_RAW_INT
    GLOBAL_POSITION_INT = mavlink2.MAVLINK_MSG_ID_GLOBAL_POSITION_INT
    ATTITUDE = mavlink2.MAVLINK_MSG_ID_ATTITUDE
    ATTITUDE_QUATERNION = mavlink2.MAVLINK_MSG_ID_ATTITUDE_QUATERNION
    VFR_HUD = mavlink2.MAVLINK_MSG_ID_VFR_HUD
    NAMED_VALUE_FLOAT = mavlink2.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT   #: the wake values


class _PacketSink:
    """File-like target of pymavlink's ``MAVLink.send``: collects wire packets."""

    def __init__(self) -> None:
        self.packets: list[bytes] = []

    def write(self, buf: bytes) -> None:
        self.packets.append(buf)


class VehicleEncoder:
    """Packets of one simulated vehicle (one sysid, compid 1, MAVLink 2)."""

    def __init__(self, sysid: int, signing: SigningConfig | None) -> None:
        self.sysid = sysid
        self._sink = _PacketSink()
        self._mav = mavlink2.MAVLink(self._sink, srcSystem=sysid, srcComponent=COMPONENT_ID)
        if signing is not None:
            self._mav.signing.secret_key = signing.key
            self._mav.signing.link_id = signing.link_id
            self._mav.signing.sign_outgoing = True

    def bind(self, out: list[bytes]) -> None:
        """Append this vehicle's next packets to ``out``."""
        self._sink.packets = out

    def advance_signing_clock(self, timestamp: int) -> None:
        """Keep the signature timestamp >= wall time while it only ever grows."""
        signing = self._mav.signing
        if signing.sign_outgoing and timestamp > signing.timestamp:
            signing.timestamp = timestamp

    @property
    def mav(self) -> mavlink2.MAVLink:
        """The pymavlink object (sysid, compid 1, sequence, signing) of this vehicle."""
        return self._mav

    def send(self, message: mavlink2.MAVLink_message) -> None:
        """Pack (and sign) any message as this vehicle into the bound packet list."""
        self._mav.send(message)

    def encode_status(self, errors_comm: int, mode: FlightMode = FlightMode.MISSION,
                      battery: Battery = UNKNOWN_BATTERY) -> None:
        """The 1 Hz group: HEARTBEAT (``mode``), SYS_STATUS, EXTENDED_SYS_STATE and BATTERY_STATUS (``battery``).

        ``errors_comm``: packets dropped so far.  See :mod:`.status` for the
        mode numbering and for the fuel reported as the battery.
        """
        mav = self._mav
        mav.send(mav.heartbeat_encode(
            mavlink2.MAV_TYPE_FIXED_WING, AUTOPILOT, BASE_MODE, mode.custom_mode, mavlink2.MAV_STATE_ACTIVE))
        mav.send(mav.sys_status_encode(
            _SENSORS, _SENSORS, _HEALTH,
            0,              # load: the simulated autopilot has no CPU
            _UINT16_MAX,    # voltage_battery: not sent (nothing measures a voltage)
            -1,             # current_battery: not sent
            battery.remaining_pct,
            0, min(errors_comm, _UINT16_MAX), 0, 0, 0, 0))
        # not a VTOL (UNDEFINED, as the enum defines for other airframes), always flying
        mav.send(mav.extended_sys_state_encode(mavlink2.MAV_VTOL_STATE_UNDEFINED,
                                               mavlink2.MAV_LANDED_STATE_IN_AIR))
        mav.send(mav.battery_status_encode(
            0, mavlink2.MAV_BATTERY_FUNCTION_PROPULSION, mavlink2.MAV_BATTERY_TYPE_UNKNOWN,
            _INT16_UNKNOWN,                 # temperature: unknown
            [_UINT16_MAX] * 10,             # cell voltages: none known, not even the total
            -1, -1, -1,                     # current, charge and energy consumed: not measured
            battery.remaining_pct,
            battery.time_remaining_s,
            mavlink2.MAV_BATTERY_CHARGE_STATE_UNDEFINED,   # no low-fuel thresholds are defined
            [0] * 4,                        # cells 11-14: not supported
            0, 0))                          # mode: normal use; no fault reporting

    def encode_text(self, text: str, severity: int = mavlink2.MAV_SEVERITY_INFO, text_id: int = 0) -> None:
        """STATUSTEXT ``text`` (ASCII; other characters become '?'), in chunks of 50 under ``text_id`` if longer."""
        raw = text.encode("ascii", errors="replace")
        chunks = [raw[k:k + STATUSTEXT_CHARS] for k in range(0, max(len(raw), 1), STATUSTEXT_CHARS)]
        if len(chunks) > 1 and len(chunks[-1]) == STATUSTEXT_CHARS:
            chunks.append(b"")      # a final chunk shorter than 50 ends the text
        ident = text_id if len(chunks) > 1 else 0
        mav = self._mav
        for seq, chunk in enumerate(chunks[:256]):      # chunk_seq is a uint8
            mav.send(mav.statustext_encode(severity, chunk, ident, seq))

    def encode_home(self, origin_lat_rad: float, origin_lon_rad: float, origin_alt_m: float,
                    t_s: float) -> None:
        """HOME_POSITION at the run's origin (the VL frame's origin, so local x = y = z = 0)."""
        mav = self._mav
        mav.send(mav.home_position_encode(
            _int(origin_lat_rad, 1e7 * DEG_PER_RAD, _INT32_MIN, _INT32_MAX, 0),
            _int(origin_lon_rad, 1e7 * DEG_PER_RAD, _INT32_MIN, _INT32_MAX, 0),
            _int(origin_alt_m, 1e3, _INT32_MIN, _INT32_MAX, 0),
            0.0, 0.0, 0.0, (1.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0,
            _int(t_s, 1e6, 0, 2**64 - 1, 0)))

    def encode_state(self, row: np.ndarray, origin_alt_m: float,
                     kinds: frozenset[StateMessage] | None = None) -> None:
        """The state messages of one ``Telemetry.aircraft`` row (``kinds``; None: all of them)."""
        mav = self._mav
        every = kinds is None
        (t_s, lat_rad, lon_rad, alt_m, vn, ve, vd, phi, theta, psi, p, q, r, vcas,
         throttle) = row[_STATE_COLUMNS].tolist()
        boot_ms = _int(t_s, 1e3, 0, _UINT32_MAX, 0)
        lat_e7 = _int(lat_rad, 1e7 * DEG_PER_RAD, _INT32_MIN, _INT32_MAX, 0)
        lon_e7 = _int(lon_rad, 1e7 * DEG_PER_RAD, _INT32_MIN, _INT32_MAX, 0)
        alt_mm = _int(alt_m, 1e3, _INT32_MIN, _INT32_MAX, 0)
        ground_mps = math.hypot(vn, ve)
        heading_cdeg = _cdeg(psi)

        if every or StateMessage.GPS_RAW_INT in kinds:
            course_cdeg = _cdeg(math.atan2(ve, vn)) if ground_mps > 0.1 else _UINT16_MAX
            mav.send(mav.gps_raw_int_encode(
                _int(t_s, 1e6, 0, 2**64 - 1, 0), mavlink2.GPS_FIX_TYPE_3D_FIX,
                lat_e7, lon_e7, alt_mm,
                _UINT16_MAX, _UINT16_MAX,                         # eph, epv: unknown
                _int(ground_mps, 1e2, 0, _UINT16_MAX - 1, _UINT16_MAX),
                course_cdeg,
                255))                                             # satellites: unknown
        if every or StateMessage.GLOBAL_POSITION_INT in kinds:
            mav.send(mav.global_position_int_encode(
                boot_ms, lat_e7, lon_e7, alt_mm,
                _int(alt_m - origin_alt_m, 1e3, _INT32_MIN, _INT32_MAX, 0),
                _int(vn, 1e2, _INT16_MIN, _INT16_MAX, 0),
                _int(ve, 1e2, _INT16_MIN, _INT16_MAX, 0),
                _int(vd, 1e2, _INT16_MIN, _INT16_MAX, 0),
                heading_cdeg))
        if every or StateMessage.ATTITUDE in kinds:
            mav.send(mav.attitude_encode(boot_ms, phi, theta, _wrap_pi(psi), p, q, r))
        if every or StateMessage.ATTITUDE_QUATERNION in kinds:
            qw, qx, qy, qz = quaternion_from_euler_321(phi, theta, psi)
            mav.send(mav.attitude_quaternion_encode(boot_ms, qw, qx, qy, qz, p, q, r))
        if every or StateMessage.VFR_HUD in kinds:
            mav.send(mav.vfr_hud_encode(
                vcas, ground_mps,
                round(heading_cdeg / 100.0) % 360 if heading_cdeg != _UINT16_MAX else 0,
                _int(min(max(throttle, 0.0), 1.0), 100.0, 0, 100, 0),
                alt_m, -vd))
        if every or StateMessage.NAMED_VALUE_FLOAT in kinds:
            for name, value in zip(_WAKE_NAMES, row[_WAKE_COLUMNS].tolist()):
                mav.send(mav.named_value_float_encode(boot_ms, name, value))
