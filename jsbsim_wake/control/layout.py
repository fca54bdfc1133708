"""Column sets of the packed arrays the compiled autopilot works on.

Every array has one row per aircraft (the telemetry's order) and is indexed
by the members below, never by bare numbers, also inside the kernels (numba
treats IntEnum members as compile-time constants).

``gains``     (n, len(G))    float64: every loop's terms, :func:`~.pack.pack_gains`
``trim``      (n, len(TR))   float64: the trim point, :func:`~.pack.pack_trim`
``state``     (n, len(S))    float64: integrals, filters, mode memory, :func:`~.pack.new_state`
``commands``  (n, len(CMD))  float64: what each aircraft is asked to fly this step
``controls``  (n, len(CTL))  float64: the normalised commands out
``role_code`` (n,)           int64:   :class:`RoleCode` per aircraft (GUIDED: :mod:`~.guidance`)
``leader_index`` (n,)        int64:   each aircraft's leader (-1 for a leader)
``reference`` (n, len(REF))  float64: each trailer's station reference, :func:`~.pack.pack_reference`

A PID loop's six terms are consecutive columns in :class:`PidTerm` order,
starting at the loop's ``*_KP`` member; the kernels address them as
``base + PidTerm.KI`` (checked at import below).
"""

from __future__ import annotations

from enum import IntEnum


class RoleCode(IntEnum):
    """Which control laws fly an aircraft."""

    LEADER = 0      #: airspeed, altitude and a lateral mode (:class:`LateralMode`)
    TRAILER = 1     #: station keeping relative to ``leader_index``
    GUIDED = 2      #: a path (approach, departure, crossing track): :mod:`~.guidance`, skipped by the formation kernels


class LateralMode(IntEnum):
    """The leader's lateral command in force (``CMD.LATERAL_MODE``)."""

    NONE = -1       #: state only: no update yet (a mode switch is due at the first)
    HEADING = 0     #: hold ``CMD.HEADING_RAD``
    TURN_RATE = 1   #: turn at ``CMD.TURN_RATE_RAD_S``
    BANK = 2        #: hold ``CMD.BANK_RAD``


class ReferenceMode(IntEnum):
    """What a trailer's station is measured from (``REF.MODE``; see :mod:`~.kernel`)."""

    PREDECESSOR = 0   #: its own leader only (the original law, bit for bit)
    LEADER = 1        #: the formation leader (root of its chain), at the chain's summed offsets
    BLEND = 2         #: both: weight ``REF.PREDECESSOR_WEIGHT`` on the predecessor, the rest on the root


class REF(IntEnum):
    """Columns of ``reference`` (float64 rows; the mode and index stored as exact floats,
    like ``CMD.LATERAL_MODE``)."""

    MODE = 0                #: a ReferenceMode
    ROOT = 1                #: index of the formation leader at the root of the chain of leaders
    PREDECESSOR_WEIGHT = 2  #: w in [0, 1): share of the predecessor-referenced error (BLEND)


class PidTerm(IntEnum):
    """Offsets of one PID loop's terms from its ``*_KP`` column (units in gains.py)."""

    KP = 0
    KI = 1          #: per second
    KD = 2          #: seconds
    I_LIMIT = 3     #: bound of |ki * integral(e)|, output units
    OUT_MIN = 4     #: output range after narrowing to the trim (see pack_gains)
    OUT_MAX = 5


class G(IntEnum):
    """Columns of ``gains``.  PID limits are the ones the loop really sees:
    narrowed to the surface or throttle range left around the trim."""

    ROLL_KP = 0                 #: bank error, rad -> aileron
    ROLL_KI = 1
    ROLL_KD = 2
    ROLL_I_LIMIT = 3
    ROLL_OUT_MIN = 4
    ROLL_OUT_MAX = 5
    PITCH_KP = 6                #: pitch error, rad -> nose-up elevator (minus the delta)
    PITCH_KI = 7
    PITCH_KD = 8
    PITCH_I_LIMIT = 9
    PITCH_OUT_MIN = 10
    PITCH_OUT_MAX = 11
    SIDESLIP_KP = 12            #: sideslip, rad -> minus the rudder delta
    SIDESLIP_KI = 13
    SIDESLIP_KD = 14
    SIDESLIP_I_LIMIT = 15
    SIDESLIP_OUT_MIN = 16
    SIDESLIP_OUT_MAX = 17
    SPEED_KP = 18               #: leader: airspeed error, m/s -> throttle
    SPEED_KI = 19
    SPEED_KD = 20
    SPEED_I_LIMIT = 21
    SPEED_OUT_MIN = 22
    SPEED_OUT_MAX = 23
    ALTITUDE_KP = 24            #: leader: altitude error, m -> pitch, rad
    ALTITUDE_KI = 25
    ALTITUDE_KD = 26
    ALTITUDE_I_LIMIT = 27
    ALTITUDE_OUT_MIN = 28
    ALTITUDE_OUT_MAX = 29
    HEADING_KP = 30             #: leader: heading error, rad -> bank, rad
    HEADING_KI = 31
    HEADING_KD = 32
    HEADING_I_LIMIT = 33
    HEADING_OUT_MIN = 34
    HEADING_OUT_MAX = 35
    VERTICAL_KP = 36            #: trailer: station error down, m -> pitch up, rad
    VERTICAL_KI = 37
    VERTICAL_KD = 38
    VERTICAL_I_LIMIT = 39
    VERTICAL_OUT_MIN = 40
    VERTICAL_OUT_MAX = 41
    LATERAL_KP = 42             #: trailer: station error right, m -> bank left, rad
    LATERAL_KI = 43
    LATERAL_KD = 44
    LATERAL_I_LIMIT = 45
    LATERAL_OUT_MIN = 46
    LATERAL_OUT_MAX = 47
    LONGITUDINAL_KP = 48        #: trailer: station error behind, m -> throttle
    LONGITUDINAL_KI = 49
    LONGITUDINAL_KD = 50
    LONGITUDINAL_I_LIMIT = 51
    LONGITUDINAL_OUT_MIN = 52
    LONGITUDINAL_OUT_MAX = 53
    BANK_LIMIT_RAD = 54         #: largest bank command, rad
    PITCH_LIMIT_RAD = 55        #: largest pitch command away from trim, rad
    YAW_RATE_K = 56             #: rudder per rad/s of stability-axis yaw rate beyond the turn's
    ROLL_RATE_FF = 57           #: aileron per rad/s of commanded bank rate
    LOAD_FACTOR_ELEVATOR = 58   #: nose-up elevator per unit of load factor above 1
    TURN_RUDDER = 59            #: rudder per rad/s of steady-turn yaw rate
    THROTTLE_MIN = 60           #: throttle range the autopilot may command
    THROTTLE_MAX = 61
    THROTTLE_LOAD_FACTOR = 62   #: throttle per unit of load factor above 1


#: The ``*_KP`` column of every PID loop, by loop name (lower case).
PID_LOOPS: dict[str, G] = {m.name[:-3].lower(): m for m in G if m.name.endswith("_KP")}


class TR(IntEnum):
    """Columns of ``trim`` (the fields of :class:`~.signals.TrimPoint`)."""

    AILERON = 0             #: normalised, -1..1 (the order of CTL)
    ELEVATOR = 1
    RUDDER = 2
    THROTTLE = 3            #: 0..1
    AIRSPEED_MPS = 4        #: true airspeed, m/s
    ALT_M = 5               #: altitude above MSL, m
    THETA_RAD = 6           #: pitch, rad
    ALPHA_RAD = 7           #: angle of attack, rad


class S(IntEnum):
    """Columns of ``state``: everything an autopilot remembers between steps."""

    ROLL_I = 0              #: each loop's ki * integral(e), output units
    PITCH_I = 1
    SIDESLIP_I = 2
    SPEED_I = 3
    ALTITUDE_I = 4
    HEADING_I = 5
    VERTICAL_I = 6
    LATERAL_I = 7
    LONGITUDINAL_I = 8
    MODE = 9                #: leader: LateralMode of the last step (NONE after a reset)
    PSI_REF_RAD = 10        #: leader, turn-rate mode: integrated heading reference, rad
    V_PREV_MPS = 11         #: leader: airspeed of the last step, m/s (NaN after a reset)
    ACCEL_INIT = 12         #: trailer: 1 once the leader-velocity difference filter has a sample
    ACCEL_PREV_N_MPS = 13   #: leader's vN, vE of the last step, m/s
    ACCEL_PREV_E_MPS = 14
    ACCEL_N_MPS2 = 15       #: filtered difference of the leader's vN, vE, m/s^2
    ACCEL_E_MPS2 = 16
    HEADING_ACCEL_INIT = 17     #: trailer: 1 once the leader heading-rate filter has a sample
    HEADING_ACCEL_PREV_RAD_S = 18   #: leader's psi' of the last step, rad/s
    HEADING_ACCEL_RAD_S2 = 19       #: filtered psi'', rad/s^2
    BANK_RATE_INIT = 20     #: trailer: 1 once the bank feed-forward filter has a sample
    BANK_RATE_PREV_RAD = 21     #: bank feed-forward of the last step, rad
    BANK_RATE_RAD_S = 22        #: filtered rate of the bank feed-forward, rad/s


class CMD(IntEnum):
    """Columns of ``commands``.  Leaders use the first six, trailers the last six."""

    AIRSPEED_MPS = 0        #: leader: true airspeed, m/s
    ALTITUDE_M = 1          #: leader: altitude above MSL, m
    LATERAL_MODE = 2        #: leader: a LateralMode (HEADING, TURN_RATE or BANK)
    HEADING_RAD = 3         #: leader, HEADING: true heading, rad
    TURN_RATE_RAD_S = 4     #: leader, TURN_RATE: heading rate, rad/s (> 0 right)
    BANK_RAD = 5            #: leader, BANK: bank, rad (> 0 right wing down)
    X_M = 6                 #: trailer: station behind the leader, leader heading frame, m
    Y_M = 7                 #: ... right, m
    Z_M = 8                 #: ... down, m
    X_RATE_MPS = 9          #: its rate, m/s (feed-forward)
    Y_RATE_MPS = 10
    Z_RATE_MPS = 11


class CTL(IntEnum):
    """Columns of ``controls``: normalised ``fcs/*-cmd-norm`` values."""

    AILERON = 0             #: -1..1, > 0 rolls right
    ELEVATOR = 1            #: -1..1, > 0 nose down
    RUDDER = 2              #: -1..1, > 0 nose left
    THROTTLE = 3            #: 0..1, every engine alike


def _check_layout() -> None:
    for enum in (G, TR, S, CMD, CTL, REF):
        if [int(m) for m in enum] != list(range(len(enum))):
            raise AssertionError(f"{enum.__name__}: columns must be 0..n-1 in order")
    for loop, kp in PID_LOOPS.items():
        for term in PidTerm:
            if G[f"{loop.upper()}_{term.name}"] != kp + term:
                raise AssertionError(f"G.{loop.upper()}_{term.name}: not at {loop} KP + {term.name}")


_check_layout()

__all__ = ["CMD", "CTL", "G", "PID_LOOPS", "REF", "LateralMode", "PidTerm", "ReferenceMode", "RoleCode",
           "S", "TR"]
