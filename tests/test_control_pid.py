"""PID term, relative-rate kinematics and leader modes of the compiled autopilot: known answers by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.control.gains import PidGains, load_gains
from jsbsim_wake.control.kernel import autopilot_step, pid_update, relative_rate_mps, reset_state
from jsbsim_wake.control.layout import CMD, CTL, G, PID_LOOPS, S, LateralMode, PidTerm, ReferenceMode
from jsbsim_wake.control.pack import build_pilot, new_state, pack_leader_command
from jsbsim_wake.control.signals import LeaderCommand, TrimPoint
from jsbsim_wake.telemetry import AC


class OnePid:
    """One PID loop (the roll loop's columns) of a one-aircraft gains/state pair."""

    def __init__(self, g: PidGains) -> None:
        self.gains = np.full((1, len(G)), np.nan)
        base = PID_LOOPS["roll"]
        for term, value in ((PidTerm.KP, g.kp), (PidTerm.KI, g.ki), (PidTerm.KD, g.kd),
                            (PidTerm.I_LIMIT, g.i_limit), (PidTerm.OUT_MIN, g.out_min),
                            (PidTerm.OUT_MAX, g.out_max)):
            self.gains[0, base + term] = value
        self.state = new_state(1)

    @property
    def integral(self) -> float:
        return float(self.state[0, S.ROLL_I])

    def update(self, error: float, error_rate: float, dt_s: float) -> float:
        return pid_update(self.gains, self.state, 0, G.ROLL_KP, S.ROLL_I, error, error_rate, dt_s)


def test_proportional_and_derivative_terms() -> None:
    pid = OnePid(PidGains(kp=2.0, kd=0.5))
    assert pid.update(0.3, -0.4, 0.01) == pytest.approx(2.0 * 0.3 + 0.5 * -0.4)


def test_integral_accumulates_ki_e_dt() -> None:
    pid = OnePid(PidGains(kp=0.0, ki=0.5))
    for _ in range(100):
        out = pid.update(2.0, 0.0, 0.01)
    assert out == pytest.approx(0.5 * 2.0 * 1.0)   # ki * e * t


def test_integral_is_bounded_by_i_limit() -> None:
    pid = OnePid(PidGains(kp=0.0, ki=1.0, i_limit=0.2))
    for _ in range(1000):
        pid.update(1.0, 0.0, 0.01)
    assert pid.integral == pytest.approx(0.2)


def test_no_windup_while_saturated_then_immediate_recovery() -> None:
    pid = OnePid(PidGains(kp=1.0, ki=1.0, out_min=-0.5, out_max=0.5))
    for _ in range(1000):      # 10 s of error 1: output pinned at 0.5
        assert pid.update(1.0, 0.0, 0.01) == 0.5
    assert pid.integral < 0.01  # it did not wind up while saturated
    # the error reverses: the output follows at once (no unwinding delay)
    assert pid.update(-0.2, 0.0, 0.01) == pytest.approx(-0.2 + pid.integral, abs=1e-12)


def test_reset_clears_the_integral() -> None:
    pid = OnePid(PidGains(kp=0.0, ki=1.0))
    pid.update(1.0, 0.0, 0.1)
    assert pid.integral == pytest.approx(0.1)
    reset_state(pid.state)
    assert pid.integral == 0.0
    assert pid.state[0, S.MODE] == LateralMode.NONE and math.isnan(pid.state[0, S.V_PREV_MPS])


def _rows(*rows: dict[str, float]) -> np.ndarray:
    out = np.zeros((len(rows), len(AC)))
    for i, values in enumerate(rows):
        for name, v in values.items():
            out[i, AC[name]] = v
    return out


def test_relative_rate_in_the_leader_heading_frame() -> None:
    # leader flying east at 20 m/s; trailer 1 m/s slower and drifting 0.5 m/s north
    rows = _rows(dict(PSI_RAD=math.pi / 2, VE_MPS=20.0), dict(VE_MPS=19.0, VN_MPS=0.5, VD_MPS=0.2))
    x_dot, y_dot, z_dot = relative_rate_mps(rows, 1, 0)
    assert x_dot == pytest.approx(1.0)      # falling behind
    assert y_dot == pytest.approx(-0.5)     # north is left of an eastbound leader
    assert z_dot == pytest.approx(0.2)


def test_relative_rate_includes_the_rotating_frame() -> None:
    # same velocities, leader turning right at r: its frame turns under a trailer
    # 10 m behind and 2 m right, which drifts right at r x and forward at r y
    r = 0.1
    rows = _rows(dict(PSI_RAD=0.0, VN_MPS=20.0, R_RAD_S=r),
                 dict(VN_MPS=20.0, REL_X_M=10.0, REL_Y_M=2.0))
    x_dot, y_dot, _ = relative_rate_mps(rows, 1, 0)
    assert y_dot == pytest.approx(r * 10.0)
    assert x_dot == pytest.approx(-r * 2.0)


# --- a leader in level trimmed flight: the outer loops see zero error ----------

TRIM = TrimPoint(elevator=0.0, aileron=0.0, rudder=0.0, throttle=0.5, airspeed_mps=20.0,
                 alt_m=150.0, theta_rad=0.04, alpha_rad=0.04)
DT_S = 1.0 / 120.0


class Leader:
    def __init__(self) -> None:
        self.g = load_gains("paper_uav").leader
        self.pilot = build_pilot([self.g], [TRIM], [-1])
        self.gains, self.trim, self.state = self.pilot.gains, self.pilot.trim, self.pilot.state
        self.commands, self.controls = self.pilot.commands, self.pilot.controls
        self.rows = _rows(dict(ALT_M=TRIM.alt_m, THETA_RAD=TRIM.theta_rad, VTAS_MPS=TRIM.airspeed_mps,
                               VN_MPS=TRIM.airspeed_mps, ALPHA_RAD=TRIM.alpha_rad, PSI_RAD=0.3))

    def step(self, cmd: LeaderCommand) -> np.ndarray:
        pack_leader_command(cmd, self.commands[0])
        autopilot_step(self.rows, self.pilot, DT_S)
        return self.controls[0]


def test_bank_mode_flies_the_bank_command_through_the_roll_loop() -> None:
    lead = Leader()
    bank = 0.2
    c = lead.step(LeaderCommand(TRIM.airspeed_mps, TRIM.alt_m, bank_rad=bank))
    roll = lead.g.attitude.roll
    # wings level, no rates: roll error = bank, the integral took one step of ki e dt
    assert c[CTL.AILERON] == pytest.approx(roll.kp * bank + roll.ki * bank * DT_S, rel=1e-12)
    assert lead.state[0, S.MODE] == LateralMode.BANK
    # on the altitude and speed of the trim: elevator and throttle stay at trim
    assert c[CTL.ELEVATOR] == pytest.approx(TRIM.elevator - lead.g.attitude.load_factor_elevator
                                            * (1.0 / math.cos(bank) - 1.0), abs=1e-15)
    assert c[CTL.THROTTLE] == pytest.approx(TRIM.throttle, abs=1e-15)


def test_turn_rate_mode_starts_its_reference_at_the_heading_and_resets_the_heading_loop() -> None:
    lead = Leader()
    lead.step(LeaderCommand(TRIM.airspeed_mps, TRIM.alt_m, heading_rad=0.5))
    assert lead.state[0, S.MODE] == LateralMode.HEADING
    lead.state[0, S.HEADING_I] = 0.1            # as if a heading integral had built up
    roll_i = lead.state[0, S.ROLL_I]            # the roll loop's, from the first step
    rate = math.radians(6.0)
    c = lead.step(LeaderCommand(TRIM.airspeed_mps, TRIM.alt_m, turn_rate_rad_s=rate))
    assert lead.state[0, S.MODE] == LateralMode.TURN_RATE
    assert lead.state[0, S.PSI_REF_RAD] == pytest.approx(0.3 + rate * DT_S, rel=1e-15)
    assert lead.state[0, S.HEADING_I] == 0.0    # paper_uav's heading loop has ki = 0
    # bank command: the coordinated-turn bank plus kp on the reference's lead
    # and kd on the rate error (wings level: psi' = 0)
    hg = lead.g.heading
    phi_cmd = math.atan(TRIM.airspeed_mps * rate / 9.80665) + hg.kp * rate * DT_S + hg.kd * rate
    roll = lead.g.attitude.roll
    assert c[CTL.AILERON] == pytest.approx(roll.kp * phi_cmd + roll_i + roll.ki * phi_cmd * DT_S,
                                           rel=1e-12)
    # the reference integrates on while the mode holds
    lead.step(LeaderCommand(TRIM.airspeed_mps, TRIM.alt_m, turn_rate_rad_s=rate))
    assert lead.state[0, S.PSI_REF_RAD] == pytest.approx(0.3 + 2 * rate * DT_S, rel=1e-15)
    assert lead.commands[0, CMD.LATERAL_MODE] == LateralMode.TURN_RATE


def test_build_pilot_checks_leaders_and_is_what_the_kernel_flies() -> None:
    from jsbsim_wake.control.pack import build_pilot
    from jsbsim_wake.errors import InputError
    g = load_gains("paper_uav")
    with pytest.raises(InputError, match="trailer 1 has no valid leader"):
        build_pilot([g.leader, g.trailer], [TRIM, TRIM], [-1, 1])
    with pytest.raises(InputError, match="leader indices"):
        build_pilot([g.leader, g.trailer], [TRIM, TRIM], [-1])
    with pytest.raises(InputError, match="needs R_vl_from_ecef"):
        build_pilot([g.leader, g.trailer], [TRIM, TRIM], [-1, 0], [ReferenceMode.PREDECESSOR, ReferenceMode.BLEND])
    pilot = build_pilot([g.leader], [TRIM], [-1])
    assert pilot.state[0, S.ROLL_I] == 0.0 and pilot.state[0, S.MODE] == LateralMode.NONE
    lead = Leader()
    cmd = LeaderCommand(TRIM.airspeed_mps, TRIM.alt_m, bank_rad=0.1)
    pack_leader_command(cmd, pilot.commands[0])
    autopilot_step(lead.rows.copy(), pilot, DT_S)
    np.testing.assert_array_equal(pilot.controls, lead.step(cmd)[None])
    assert pilot.state[0, S.MODE] == LateralMode.BANK
