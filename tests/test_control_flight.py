"""Autopilots flying real JSBSim models in lockstep (dt = 1/120 s, still air).

Each test trims a leader and a trailer, steps both FDMs in the same loop,
fills one telemetry row per aircraft the way the engine does (NED from the
ECEF difference to a common origin, the relative position in the leader's
heading frame from the ECEF difference at the leader), and checks the
controllers' real behaviour: station-keeping RMS after settling, a lateral
ramp followed with bounded lag, leader altitude, speed and heading holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from jsbsim_wake.control import LeaderCommand, load_gains
from jsbsim_wake.control.kernel import autopilot_step, fill_relative_rates
from jsbsim_wake.control.layout import CMD, CTL
from jsbsim_wake.control.pack import build_pilot, pack_leader_command
from jsbsim_wake.control.signals import Controls, TrimPoint
from jsbsim_wake.control.trim import capture_trim
from jsbsim_wake.jsbsim_io.loader import load_model
from jsbsim_wake.jsbsim_io.properties import P, bind, per_engine
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import M_PER_FT, MPS_PER_KT

DT_S = 1.0 / 120.0
EARTH_R_M = 6_378_137.0
ORIGIN_LAT_RAD, ORIGIN_LON_RAD = math.radians(37.0), math.radians(-122.0)
PAPER_B_M = 0.8796
TANKER_ALT_M = 25_000.0 * M_PER_FT
TANKER_V_MPS = 290.0 * MPS_PER_KT


def ned_from_ecef(lat_rad: float, lon_rad: float) -> np.ndarray:
    """R_ned_from_ecef at a geodetic position, shape (3, 3)."""
    sl, cl, so, co = math.sin(lat_rad), math.cos(lat_rad), math.sin(lon_rad), math.cos(lon_rad)
    return np.array([[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]])


_READ = (P.SIM_TIME_S, P.LAT_GEOD_RAD, P.LON_RAD, P.ALT_SL_FT, P.ECEF_X_FT, P.ECEF_Y_FT,
         P.ECEF_Z_FT, P.V_NORTH_FPS, P.V_EAST_FPS, P.V_DOWN_FPS, P.PHI_RAD, P.THETA_RAD,
         P.PSI_RAD, P.P_RAD_S, P.Q_RAD_S, P.R_RAD_S, P.ALPHA_RAD, P.BETA_RAD, P.VTAS_FPS,
         P.VCAS_FPS)
_ROW = (AC.T_S, AC.LAT_RAD, AC.LON_RAD, AC.ALT_M, None, None, None, AC.VN_MPS, AC.VE_MPS,
        AC.VD_MPS, AC.PHI_RAD, AC.THETA_RAD, AC.PSI_RAD, AC.P_RAD_S, AC.Q_RAD_S, AC.R_RAD_S,
        AC.ALPHA_RAD, AC.BETA_RAD, AC.VTAS_MPS, AC.VCAS_MPS)


class Flying:
    """One trimmed JSBSim aircraft with cached nodes and a telemetry row."""

    def __init__(self, model: str, n_engines: int, alt_m: float, v_mps: float,
                 psi_rad: float, north_m: float = 0.0, east_m: float = 0.0) -> None:
        fdm = load_model(model, dt_s=DT_S).fdm
        if alt_m < 200.0:   # paper_uav flies at sea level: keep the ground well clear
            fdm["ic/terrain-elevation-ft"] = -500.0
        fdm["ic/lat-geod-rad"] = ORIGIN_LAT_RAD + north_m / EARTH_R_M
        fdm["ic/long-gc-rad"] = ORIGIN_LON_RAD + east_m / (EARTH_R_M * math.cos(ORIGIN_LAT_RAD))
        fdm["ic/h-sl-ft"] = alt_m / M_PER_FT
        fdm["ic/vt-fps"] = v_mps / M_PER_FT
        fdm["ic/psi-true-rad"] = psi_rad
        with captured_fds():
            fdm.run_ic()
            for i in range(n_engines):
                fdm[f"propulsion/engine[{i}]/set-running"] = 1
                fdm[f"fcs/throttle-cmd-norm[{i}]"] = 0.6
            fdm["gear/gear-cmd-norm"] = 0.0
            fdm["simulation/do_simple_trim"] = 1
        self.fdm = fdm
        self.trim: TrimPoint = capture_trim(fdm)
        nodes = bind(fdm, _READ)
        self._read = [(nodes[p].get_double_value, p.unit.si_per_unit, col)
                      for p, col in zip(_READ, _ROW)]
        w = bind(fdm, (P.AILERON_CMD, P.ELEVATOR_CMD, P.RUDDER_CMD)
                 + per_engine((P.THROTTLE_CMD,), n_engines))
        self._surfaces = [w[P.AILERON_CMD].set_double_value, w[P.ELEVATOR_CMD].set_double_value,
                          w[P.RUDDER_CMD].set_double_value]
        self._throttles = [w[P.THROTTLE_CMD.at(i)].set_double_value for i in range(n_engines)]
        self.row = np.full(len(AC), np.nan)
        self.ecef_m = np.zeros(3)

    def read(self, origin_ecef_m: np.ndarray, r_ned_from_ecef: np.ndarray) -> None:
        """Fill the row; N/E/D from the ECEF difference to the origin."""
        row, ecef = self.row, self.ecef_m
        k = 0
        for get, si, col in self._read:
            if col is None:
                ecef[k] = get() * si
                k += 1
            else:
                row[col] = get() * si
        row[AC.N_M:AC.D_M + 1] = r_ned_from_ecef @ (ecef - origin_ecef_m)

    def apply(self, ctl: Controls) -> None:
        for put, v in zip(self._surfaces, (ctl.aileron, ctl.elevator, ctl.rudder)):
            put(v)
        for put in self._throttles:
            put(ctl.throttle)


class Autopilots:
    """The compiled autopilots of a leader (row 0) and its trailer (row 1)."""

    def __init__(self, pair: Pair, lead: Flying, trail: Flying) -> None:
        sets = [load_gains(pair.leader_model).leader, load_gains(pair.trailer_model).trailer]
        self.pilot = build_pilot(sets, [lead.trim, trail.trim], [-1, 0])
        self.commands, self.controls = self.pilot.commands, self.pilot.controls
        self.rows = np.full((2, len(AC)), np.nan)

    def update(self, lead: Flying, trail: Flying, lcmd: LeaderCommand, cmd: np.ndarray,
               rate: np.ndarray) -> tuple[Controls, Controls]:
        self.rows[0], self.rows[1] = lead.row, trail.row
        pack_leader_command(lcmd, self.commands[0])
        self.commands[1, CMD.X_M:CMD.Z_M + 1] = cmd
        self.commands[1, CMD.X_RATE_MPS:CMD.Z_RATE_MPS + 1] = rate
        fill_relative_rates(self.rows, self.pilot.leader_index)
        autopilot_step(self.rows, self.pilot, DT_S)
        c = self.controls
        return (Controls(*(float(c[0, k]) for k in CTL)), Controls(*(float(c[1, k]) for k in CTL)))


def relative_position_m(trailer: Flying, leader: Flying) -> np.ndarray:
    """Trailer relative to leader, leader heading frame (x behind, y right, z down), m."""
    lr = leader.row
    d_ned = ned_from_ecef(lr[AC.LAT_RAD], lr[AC.LON_RAD]) @ (trailer.ecef_m - leader.ecef_m)
    c, s = math.cos(lr[AC.PSI_RAD]), math.sin(lr[AC.PSI_RAD])
    return np.array([-(d_ned[0] * c + d_ned[1] * s), -d_ned[0] * s + d_ned[1] * c, d_ned[2]])


@dataclass(frozen=True)
class Pair:
    """A leader/trailer case."""

    leader_model: str
    leader_engines: int
    trailer_model: str
    trailer_engines: int
    alt_m: float
    v_mps: float
    station_m: tuple[float, float, float]


PAPER = Pair("paper_uav", 1, "paper_uav", 1, 0.0, 19.8171, (2 * PAPER_B_M, PAPER_B_M, 0.0))
REFUEL = Pair("737", 2, "f16", 1, TANKER_ALT_M, TANKER_V_MPS, (18.0, 0.0, 9.0))


@dataclass
class Run:
    t_s: np.ndarray
    rel_m: np.ndarray        #: (n, 3) actual relative position
    cmd_m: np.ndarray        #: (n, 3) commanded
    leader: np.ndarray       #: (n, len(AC)) leader rows
    trailer: np.ndarray


def fly(pair: Pair, duration_s: float, start_offset_m=(0.5, -0.6, 0.5),
        command=None, leader_command=None, psi0_rad: float = 0.4) -> Run:
    """Trim both, place the trailer off station, step in lockstep, record."""
    st = np.array(pair.station_m)
    off = st + np.array(start_offset_m)
    # trailer's initial NED offset: behind = -forward, right along psi + 90 deg
    c, s = math.cos(psi0_rad), math.sin(psi0_rad)
    dn, de = -off[0] * c - off[1] * s, -off[0] * s + off[1] * c
    lead = Flying(pair.leader_model, pair.leader_engines, pair.alt_m, pair.v_mps, psi0_rad)
    trail = Flying(pair.trailer_model, pair.trailer_engines, pair.alt_m - off[2], pair.v_mps,
                   psi0_rad, dn, de)
    autopilots = Autopilots(pair, lead, trail)
    lead.read(np.zeros(3), np.eye(3))
    origin = lead.ecef_m.copy()
    r_ned = ned_from_ecef(ORIGIN_LAT_RAD, ORIGIN_LON_RAD)
    hold = LeaderCommand(airspeed_mps=lead.trim.airspeed_mps, altitude_m=lead.trim.alt_m,
                         heading_rad=psi0_rad)
    n = int(round(duration_s / DT_S))
    out = Run(np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, len(AC))),
              np.zeros((n, len(AC))))
    rate = np.zeros(3)
    for k in range(n):
        lead.read(origin, r_ned)
        trail.read(origin, r_ned)
        trail.row[AC.REL_X_M:AC.REL_Z_M + 1] = relative_position_m(trail, lead)
        t = lead.row[AC.T_S]
        cmd, rate = (st, rate) if command is None else command(t)
        lcmd = hold if leader_command is None else leader_command(t)
        lead_ctl, trail_ctl = autopilots.update(lead, trail, lcmd, cmd, rate)
        lead.apply(lead_ctl)
        trail.apply(trail_ctl)
        out.t_s[k] = t
        out.rel_m[k] = trail.row[AC.REL_X_M:AC.REL_Z_M + 1]
        out.cmd_m[k] = cmd
        out.leader[k] = lead.row
        out.trailer[k] = trail.row
        lead.fdm.run()
        trail.fdm.run()
    return out


def rms_3d_m(run: Run, last_s: float) -> float:
    sel = run.t_s >= run.t_s[-1] - last_s
    err = run.rel_m[sel] - run.cmd_m[sel]
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


# --- the runs (each flown once per session, several tests read them) -------------

def _turn_script(pair: Pair, rate_rad_s: float, psi0_rad: float = 0.4):
    """Straight 10 s, turn at ``rate_rad_s`` for 30 s, then hold the new heading."""
    def command(t_s: float) -> LeaderCommand:
        if t_s < 10.0:
            return LeaderCommand(pair.v_mps, pair.alt_m, heading_rad=psi0_rad)
        if t_s < 40.0:
            return LeaderCommand(pair.v_mps, pair.alt_m, turn_rate_rad_s=rate_rad_s)
        return LeaderCommand(pair.v_mps, pair.alt_m, heading_rad=psi0_rad + 30.0 * rate_rad_s)
    return command


TURN_RATE_RAD_S = {"paper": math.radians(6.0), "refuel": math.radians(1.5)}
PAIRS = {"paper": PAPER, "refuel": REFUEL}


@pytest.fixture(scope="module")
def straight_runs() -> dict[str, Run]:
    return {k: fly(p, 60.0) for k, p in PAIRS.items()}


@pytest.fixture(scope="module")
def turn_runs() -> dict[str, Run]:
    return {k: fly(p, 70.0, leader_command=_turn_script(p, TURN_RATE_RAD_S[k]))
            for k, p in PAIRS.items()}


@pytest.mark.parametrize("case", ["paper", "refuel"])
def test_station_keeping_settles_below_0_3_m_rms(straight_runs: dict[str, Run],
                                                 case: str) -> None:
    run = straight_runs[case]
    err0 = np.linalg.norm(run.rel_m[0] - run.cmd_m[0])
    assert err0 > 0.8                      # it really started about 1 m off station
    rms = rms_3d_m(run, last_s=20.0)
    print(f"{case}: station-keeping RMS over the last 20 s of 60 s = {rms:.4f} m")
    assert rms < 0.3


@pytest.mark.parametrize("case", ["paper", "refuel"])
def test_leader_holds_altitude_and_speed_for_60_s(straight_runs: dict[str, Run],
                                                  case: str) -> None:
    lead = straight_runs[case].leader
    alt_dev = np.abs(lead[:, AC.ALT_M] - PAIRS[case].alt_m).max()
    v_dev = np.abs(lead[:, AC.VTAS_MPS] - lead[0, AC.VTAS_MPS]).max()
    psi_dev = np.abs(lead[:, AC.PSI_RAD] - 0.4).max()
    assert alt_dev < 2.0
    assert v_dev < 0.5
    assert psi_dev < math.radians(0.5)


@pytest.mark.parametrize("case", ["paper", "refuel"])
def test_leader_flies_the_commanded_turn_rate_then_the_new_heading(
        turn_runs: dict[str, Run], case: str) -> None:
    run, rate = turn_runs[case], TURN_RATE_RAD_S[case]
    lead = run.leader
    in_turn = (run.t_s > 20.0) & (run.t_s < 40.0)
    psi_dot = np.gradient(np.unwrap(lead[:, AC.PSI_RAD]), run.t_s)
    assert psi_dot[in_turn].mean() == pytest.approx(rate, rel=0.03)
    # the coordinated-turn bank atan(V psi_dot / g)
    bank = math.atan(PAIRS[case].v_mps * rate / 9.80665)
    assert lead[in_turn, AC.PHI_RAD].mean() == pytest.approx(bank, abs=math.radians(1.5))
    final = (lead[-1, AC.PSI_RAD] - (0.4 + 30.0 * rate) + math.pi) % (2 * math.pi) - math.pi
    assert abs(final) < math.radians(0.5)
    assert np.abs(lead[:, AC.ALT_M] - PAIRS[case].alt_m).max() < 3.0
    assert np.abs(lead[:, AC.VTAS_MPS] - lead[0, AC.VTAS_MPS]).max() < 0.6


@pytest.mark.parametrize("case", ["paper", "refuel"])
def test_trailer_stays_in_formation_through_the_turn(turn_runs: dict[str, Run],
                                                     case: str) -> None:
    run = turn_runs[case]
    err = np.linalg.norm(run.rel_m - run.cmd_m, axis=1)
    in_turn = (run.t_s > 20.0) & (run.t_s < 40.0)
    rms_turn = float(np.sqrt(np.mean(err[in_turn] ** 2)))
    print(f"{case}: RMS in the steady turn = {rms_turn:.3f} m, "
          f"max after 10 s = {err[run.t_s > 10.0].max():.3f} m")
    assert err[run.t_s > 10.0].max() < 2.5
    assert rms_turn < 1.0


def test_lateral_ramp_is_followed_with_bounded_lag() -> None:
    """1.5 b -> 0.5 b right over 20 s, with the ramp rate as feed-forward."""
    b = PAPER_B_M
    x_m, y0_m, y1_m, t0_s, ramp_s = 2 * b, 1.5 * b, 0.5 * b, 10.0, 20.0
    rate = np.array([0.0, (y1_m - y0_m) / ramp_s, 0.0])

    def command(t_s: float) -> tuple[np.ndarray, np.ndarray]:
        if t_s < t0_s:
            return np.array([x_m, y0_m, 0.0]), np.zeros(3)
        if t_s < t0_s + ramp_s:
            return np.array([x_m, y0_m + rate[1] * (t_s - t0_s), 0.0]), rate
        return np.array([x_m, y1_m, 0.0]), np.zeros(3)

    run = fly(PAPER, 45.0, start_offset_m=(0.0, 0.5 * b, 0.0), command=command)
    err = run.rel_m - run.cmd_m
    ramp = (run.t_s > t0_s + 2.0) & (run.t_s < t0_s + ramp_s)
    print(f"ramp: max lateral lag {np.abs(err[ramp, 1]).max():.3f} m")
    assert np.abs(err[ramp, 1]).max() < 0.15
    assert run.rel_m[ramp, 1][-1] < run.rel_m[ramp, 1][0] - 0.8 * b   # it did move
    settled = run.t_s > 40.0
    assert np.linalg.norm(err[settled], axis=1).max() < 0.05
