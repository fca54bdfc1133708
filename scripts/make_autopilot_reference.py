"""Fly real scenarios with the Python autopilots and check the compiled kernel against them.

Needs the Python autopilots (``LeaderAutopilot``, ``StationKeeper``), which
were deleted once the compiled kernel replaced them: run this at the commit
named in ``tests/data/README.md``::

    git worktree add /tmp/ap-ref <commit>
    cd /tmp/ap-ref && PYTHONPATH=$PWD python scripts/make_autopilot_reference.py

Each case is a real ``Runner`` run (wake on, no recording) whose controllers
are the Python autopilots.  At every step the same telemetry rows go to the
compiled :func:`~jsbsim_wake.control.kernel.autopilot_step` (state carried
along in lockstep), and the script commands and phases of
:class:`~jsbsim_wake.sim.script.ScriptTables` are compared with the
Python scripts'.  The controls must agree to ``TOLERANCE``, the commands and
phases exactly, and at the start of each saved window the kernel's state
must equal the Python controllers' internals.

With ``--out`` the windows of each case are written to a compressed ``.npz``
(``tests/data/autopilot_reference.npz``): the rows' columns the autopilots
read, the commands, phases and controls of the Python autopilots, the
kernel state at the window's start, the gains the Python loops used, the
trim points and the gain files' TOML text.  Windows start mid-run from the
saved state, so they can be short although the controllers are stateful.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

try:
    import jsbsim_wake.sim.run as run_mod
    from jsbsim_wake.control.leader import LateralMode as PyLateralMode
    from jsbsim_wake.control.leader import LeaderAutopilot
    from jsbsim_wake.control.pid import Pid
    from jsbsim_wake.control.station_keeping import StationKeeper
except ImportError as exc:  # the Python autopilots are gone at HEAD
    sys.exit(f"make_autopilot_reference: this needs the Python autopilots ({exc}); "
             "check out the commit named in tests/data/README.md")

from jsbsim_wake.control.kernel import autopilot_step
from jsbsim_wake.control.layout import CMD, CTL, PID_LOOPS, S, TR, LateralMode, PidTerm
from jsbsim_wake.control.pack import new_commands, new_state, pack_gains, pack_leader_command, pack_roles, pack_trim
from jsbsim_wake.scenario import Role, Scenario, bundled_scenarios, parse_scenario
from jsbsim_wake.sim.run import Runner, RunOptions
from jsbsim_wake.sim.script import ScriptTables
from jsbsim_wake.telemetry import AC

TOLERANCE = 1e-12

#: The telemetry columns the autopilots read (the replay fills only these).
READ_COLUMNS = (AC.ALT_M, AC.VN_MPS, AC.VE_MPS, AC.VD_MPS, AC.PHI_RAD, AC.THETA_RAD, AC.PSI_RAD,
                AC.P_RAD_S, AC.Q_RAD_S, AC.R_RAD_S, AC.ALPHA_RAD, AC.BETA_RAD, AC.VTAS_MPS,
                AC.REL_X_M, AC.REL_Y_M, AC.REL_Z_M)


@dataclass(frozen=True)
class Case:
    scenario: str
    duration_s: float
    windows_s: tuple[tuple[float, float], ...]   #: saved [t0, t1) windows
    base: str | None = None     #: a bundled scenario to modify (then ``scenario`` names the result)
    modify: Callable[[dict], None] | None = None   #: edits the parsed TOML of ``base``


def _steps(doc: dict) -> None:
    """formation with steps that saturate: a 90 deg heading step of the leader, and
    trailer offsets that jump (ramp 0) 3 m sideways and back, then 2 m down."""
    doc["aircraft"][0]["script"] = [
        {"name": "north", "at_s": 0.0, "heading_deg": 0.0},
        {"name": "east", "at_s": 3.0, "heading_deg": 90.0}]
    doc["aircraft"][1]["unit"] = "m"
    doc["aircraft"][1]["start"] = [1.76, 1.32, 0.0]
    doc["aircraft"][1]["script"] = [
        {"name": "hold", "at_s": 0.0, "to": [1.76, 1.32, 0.0]},
        {"name": "jump right", "at_s": 1.0, "to": [1.76, 4.32, 0.0]},
        {"name": "jump back", "at_s": 5.0, "to": [1.76, 1.32, 0.0], "ramp_s": 1.0},
        {"name": "jump down", "at_s": 6.5, "to": [1.0, 1.32, 2.0]}]


CASES = (
    # start from trim (surfaces saturate), then the first lateral sweep
    Case("formation", 30.0, ((0.0, 5.0), (24.5, 28.0))),
    # the f16 leaves observation for pre-contact at 15 s
    Case("refueling", 25.0, ((0.0, 4.0), (14.5, 18.5))),
    # three aircraft, a chained leader, two trailers closing in
    Case("echelon", 20.0, ((9.5, 12.0), (14.5, 17.0))),
    # the tanker switches from heading hold to turn rate at 45 s
    Case("refueling-racetrack", 52.0, ((44.0, 50.0),)),
    # steps that saturate the loops (anti-windup) and a leader heading step
    Case("formation-steps", 10.0, ((0.5, 8.5),), base="formation", modify=_steps),
)

_PY_MODE = {None: LateralMode.NONE, PyLateralMode.HEADING: LateralMode.HEADING,
            PyLateralMode.TURN_RATE: LateralMode.TURN_RATE, PyLateralMode.BANK: LateralMode.BANK}


class _PidCounter:
    """Counts PID calls whose output was clipped (saturation), patched onto ``Pid.update``."""

    calls = 0
    clipped = 0
    original = Pid.update

    @classmethod
    def install(cls) -> None:
        def update(pid: Pid, error: float, error_rate: float, dt_s: float) -> float:
            u = cls.original(pid, error, error_rate, dt_s)
            cls.calls += 1
            if u == pid._g.out_min or u == pid._g.out_max:
                cls.clipped += 1
            return u
        Pid.update = update  # type: ignore[method-assign]


@dataclass
class Probe:
    """Collects the Python controllers' calls and steps the kernel alongside."""

    case: Case
    runner: Runner
    controllers: list = field(default_factory=list)      #: (kind, ctl) in aircraft order
    outputs: dict = field(default_factory=dict)          #: i -> Controls of this step
    py_commands: dict = field(default_factory=dict)      #: i -> (packed cmd row, phase)
    t_s: float = math.nan
    step: int = 0
    max_err: float = 0.0
    clipped_controls: int = 0
    mode_switches: int = 0
    windows: list = field(default_factory=list)
    pre_state: dict = field(default_factory=dict)        #: i -> Python state before this step

    def setup_kernel(self) -> None:
        r, sc = self.runner, self.runner.scenario
        n = len(self.controllers)
        trims = [ctl._trim for _, ctl in self.controllers]
        gsets = [ctl._g for _, ctl in self.controllers]
        self.gains = pack_gains(gsets, trims)
        self.trim = pack_trim(trims)
        self.roles = pack_roles(gsets)
        self.leader_index = np.array(r.sim.telemetry.leader_index, dtype=np.int64)
        self.state = new_state(n)
        self.commands = new_commands(n)
        self.phases = np.zeros(n, np.int64)
        self.controls = np.zeros((n, len(CTL)))
        lead = next(a for a in sc.aircraft if a.role is Role.LEADER)
        alt0 = lead.altitude_m if lead.altitude_m is not None else sc.origin_alt_m
        self.leader_span_m = {a.name: r.spans_m[a.leader] for a in sc.aircraft if a.role is Role.TRAILER}
        self.leader_start = (lead.airspeed_mps, alt0)
        self.tables = ScriptTables.build(sc.aircraft, self.leader_span_m, *self.leader_start)
        self.py_gains = np.stack([_python_gains(kind, ctl) for kind, ctl in self.controllers])
        np.testing.assert_array_equal(self.gains, self.py_gains)
        self.windows = [dict(t0=t0, t1=t1, rows=[], commands=[], phases=[], controls=[], t=[],
                             state=None) for t0, t1 in self.case.windows_s]
        self.last_mode = [None] * n

    def before_update(self, i: int) -> None:
        """Snapshot controller ``i``'s memory before its update at a window's start."""
        if any(w["state"] is None and self.t_s >= w["t0"] - 1e-9 for w in self.windows):
            self.pre_state[i] = _python_state(*self.controllers[i])

    def on_update(self, i: int, controls) -> None:
        self.outputs[i] = controls
        if i == len(self.controllers) - 1:
            self._kernel_step()

    def _kernel_step(self) -> None:
        r = self.runner
        dt = r.scenario.dt_s
        t = self.t_s
        rows = r.sim.telemetry.aircraft
        n = len(self.controllers)
        # the state before this step, against the Python controllers' internals
        for w in self.windows:
            if w["state"] is None and t >= w["t0"] - 1e-9:
                py_state = np.stack([self.pre_state[i] for i in range(n)])
                known = ~np.isnan(py_state)
                np.testing.assert_array_equal(self.state[known], py_state[known],
                                              err_msg=f"state at {t} s")
                w["state"] = self.state.copy()
        self.tables.evaluate(t, self.commands, self.phases)
        for i in range(n):
            ref, phase = self.py_commands[i]
            cols = _command_columns(self.controllers[i][0])
            np.testing.assert_array_equal(self.commands[i, cols], ref[cols], err_msg=f"cmd {i} at {t}")
            if self.phases[i] != phase:
                raise AssertionError(f"phase of aircraft {i} at {t} s: {self.phases[i]} != {phase}")
        autopilot_step(rows, self.leader_index, self.roles, self.gains, self.trim, self.state,
                       self.commands, dt, self.controls)
        expected = np.array([[c.aileron, c.elevator, c.rudder, c.throttle]
                             for c in (self.outputs[i] for i in range(n))])
        err = float(np.max(np.abs(self.controls - expected)))
        self.max_err = max(self.max_err, err)
        if not err <= TOLERANCE:
            raise AssertionError(f"{self.case.scenario}: controls differ by {err:.3g} at {t} s:\n"
                                 f"kernel {self.controls}\npython {expected}")
        for i, (kind, ctl) in enumerate(self.controllers):
            if kind == "leader":
                if ctl.mode is not self.last_mode[i] and self.last_mode[i] is not None:
                    self.mode_switches += 1
                self.last_mode[i] = ctl.mode
        lims = np.stack([np.full(n, -1.0), np.full(n, 1.0)])
        for col in (CTL.AILERON, CTL.ELEVATOR, CTL.RUDDER):
            self.clipped_controls += int(np.sum((expected[:, col] == lims[0]) | (expected[:, col] == lims[1])))
        for w in self.windows:
            if w["t0"] - 1e-9 <= t < w["t1"] - 1e-9:
                w["rows"].append(rows[:, list(READ_COLUMNS)].copy())
                packed = np.full((n, len(CMD)), np.nan)
                for i in range(n):
                    packed[i] = self.py_commands[i][0]
                w["commands"].append(packed)
                w["phases"].append([self.py_commands[i][1] for i in range(n)])
                w["controls"].append(expected)
                w["t"].append(t)
        self.step += 1


def _command_columns(kind: str) -> list[int]:
    if kind == "leader":
        return [CMD.AIRSPEED_MPS, CMD.ALTITUDE_M, CMD.LATERAL_MODE, CMD.HEADING_RAD,
                CMD.TURN_RATE_RAD_S, CMD.BANK_RAD]
    return [CMD.X_M, CMD.Y_M, CMD.Z_M, CMD.X_RATE_MPS, CMD.Y_RATE_MPS, CMD.Z_RATE_MPS]


def _pids(kind: str, ctl) -> dict[str, Pid]:
    att = ctl._attitude
    pids = {"roll": att._roll, "pitch": att._pitch, "sideslip": att._sideslip}
    if kind == "leader":
        pids.update(speed=ctl._speed, altitude=ctl._altitude, heading=ctl._heading)
    else:
        pids.update(vertical=ctl._vertical, lateral=ctl._lateral, longitudinal=ctl._longitudinal)
    return pids


def _python_gains(kind: str, ctl) -> np.ndarray:
    """The gains the Python loops really use, in the kernel's layout (G)."""
    from jsbsim_wake.control.layout import G
    row = np.full(len(G), np.nan)
    for loop, pid in _pids(kind, ctl).items():
        g = pid._g
        for term, value in ((PidTerm.KP, g.kp), (PidTerm.KI, g.ki), (PidTerm.KD, g.kd),
                            (PidTerm.I_LIMIT, g.i_limit), (PidTerm.OUT_MIN, g.out_min),
                            (PidTerm.OUT_MAX, g.out_max)):
            row[PID_LOOPS[loop] + term] = value
    att, thr = ctl._attitude._g, ctl._g.throttle
    row[G.BANK_LIMIT_RAD], row[G.PITCH_LIMIT_RAD] = att.bank_limit_rad, att.pitch_limit_rad
    row[G.YAW_RATE_K], row[G.ROLL_RATE_FF] = att.yaw_rate_k, att.roll_rate_ff
    row[G.LOAD_FACTOR_ELEVATOR], row[G.TURN_RUDDER] = att.load_factor_elevator, att.turn_rudder
    row[G.THROTTLE_MIN], row[G.THROTTLE_MAX] = thr.min, thr.max
    row[G.THROTTLE_LOAD_FACTOR] = thr.load_factor
    return row


def _python_state(kind: str, ctl) -> np.ndarray:
    """The Python controller's memory in the kernel's layout (S); NaN where it has none."""
    st = np.full(len(S), np.nan)
    for loop, pid in _pids(kind, ctl).items():
        st[S[f"{loop.upper()}_I"]] = pid.integral
    if kind == "leader":
        st[S.MODE] = _PY_MODE[ctl._mode]
        st[S.PSI_REF_RAD] = ctl._psi_ref_rad
        st[S.V_PREV_MPS] = ctl._v_prev_mps
        return st
    ff = ctl._turn
    for lag, init, prevs, values in (
            (ff._accel_leader, S.ACCEL_INIT, (S.ACCEL_PREV_N_MPS, S.ACCEL_PREV_E_MPS),
             (S.ACCEL_N_MPS2, S.ACCEL_E_MPS2)),
            (ff._heading_accel, S.HEADING_ACCEL_INIT, (S.HEADING_ACCEL_PREV_RAD_S,),
             (S.HEADING_ACCEL_RAD_S2,)),
            (ff._bank_rate, S.BANK_RATE_INIT, (S.BANK_RATE_PREV_RAD,), (S.BANK_RATE_RAD_S,))):
        st[init] = 0.0 if lag._prev is None else 1.0
        if lag._prev is not None:
            for k, (p, v) in enumerate(zip(prevs, values)):
                st[p] = lag._prev[k]
                st[v] = lag.value[k]
    return st


def scenario_doc(case: Case) -> dict:
    """The parsed TOML of the scenario a case flies."""
    doc = tomllib.loads(bundled_scenarios()[case.base or case.scenario].read_text())
    if case.modify is not None:
        case.modify(doc)
    return doc


def scenario_of(case: Case) -> Scenario:
    """The scenario a case flies."""
    return parse_scenario(scenario_doc(case), name=case.scenario)


def fly(case: Case) -> Probe:
    """One case with the Python autopilots, the kernel checked at every step."""
    runner = Runner(scenario_of(case), RunOptions(duration_s=case.duration_s))
    probe = Probe(case, runner)

    class Leader(LeaderAutopilot):
        def __init__(self, gains, trim):
            super().__init__(gains, trim)
            self._i = len(probe.controllers)
            probe.controllers.append(("leader", self))

        def update(self, row, cmd, dt_s):
            probe.before_update(self._i)
            c = super().update(row, cmd, dt_s)
            probe.on_update(self._i, c)
            return c

    class Trailer(StationKeeper):
        def __init__(self, gains, trim):
            super().__init__(gains, trim)
            self._i = len(probe.controllers)
            probe.controllers.append(("trailer", self))
            if self._i == len(runner.scenario.aircraft) - 1:
                probe.setup_kernel()

        def update(self, row, leader_row, off, rate, dt_s):
            probe.before_update(self._i)
            c = super().update(row, leader_row, off, rate, dt_s)
            probe.on_update(self._i, c)
            return c

    names = [a.name for a in runner.scenario.aircraft]
    lead_i = runner.lead_index
    leader_cmd = runner.leader_script.command

    def lead_command(t_s):
        probe.t_s = t_s
        cmd, phase = leader_cmd(t_s)
        packed = np.full(len(CMD), np.nan)
        pack_leader_command(cmd, packed)
        probe.py_commands[lead_i] = (packed, phase)
        return cmd, phase

    runner.leader_script.command = lead_command   # type: ignore[method-assign]
    for name, script in runner.trailer_scripts.items():
        i = names.index(name)

        def trailer_command(t_s, _script=script, _cmd=script.command, _i=i):
            off, rate, phase = _cmd(t_s)
            packed = np.full(len(CMD), np.nan)
            packed[CMD.X_M:CMD.Z_M + 1] = off
            packed[CMD.X_RATE_MPS:CMD.Z_RATE_MPS + 1] = rate
            probe.py_commands[_i] = (packed, phase)
            return off, rate, phase

        script.command = trailer_command   # type: ignore[method-assign]
    # the leader is built first only if it is listed first: check the order is the aircraft's
    saved = run_mod.LeaderAutopilot, run_mod.StationKeeper
    run_mod.LeaderAutopilot, run_mod.StationKeeper = Leader, Trailer
    try:
        if runner.scenario.aircraft[-1].role is Role.LEADER:
            raise SystemExit(f"{case.scenario}: the last aircraft must be a trailer")
        summary = runner.run()
    finally:
        run_mod.LeaderAutopilot, run_mod.StationKeeper = saved
    if not summary.ok:
        raise AssertionError(f"{case.scenario}: {summary.reason}")
    expected_steps = int(round(case.duration_s / runner.scenario.dt_s))
    if probe.step != expected_steps:
        raise AssertionError(f"{case.scenario}: kernel stepped {probe.step} of {expected_steps}")
    return probe


def _gain_text(runner: Runner) -> list[str]:
    from jsbsim_wake.control.gains import load_gains
    return [load_gains(a.gains or a.model).source.read_text() for a in runner.scenario.aircraft]


def save(probes: list[Probe], path: Path) -> None:
    out: dict[str, np.ndarray] = {
        "read_columns": np.array([c.name for c in READ_COLUMNS]),
        "trim_columns": np.array([c.name for c in TR]),
        "state_columns": np.array([c.name for c in S]),
        "command_columns": np.array([c.name for c in CMD]),
        "control_columns": np.array([c.name for c in CTL]),
        "cases": np.array([p.case.scenario for p in probes]),
        "commit": np.array(_commit()),
    }
    from jsbsim_wake.control.layout import G
    out["gain_columns"] = np.array([c.name for c in G])
    for p in probes:
        key = p.case.scenario
        sc = p.runner.scenario
        out[f"{key}__scenario_json"] = np.array(json.dumps(scenario_doc(p.case)))
        out[f"{key}__dt_s"] = np.array(sc.dt_s)
        out[f"{key}__names"] = np.array([a.name for a in sc.aircraft])
        out[f"{key}__roles"] = p.roles
        out[f"{key}__leader_index"] = p.leader_index
        out[f"{key}__gains"] = p.py_gains
        out[f"{key}__trim"] = p.trim
        out[f"{key}__gain_toml"] = np.array(_gain_text(p.runner))
        out[f"{key}__leader_span_m"] = np.array([p.leader_span_m.get(a.name, np.nan) for a in sc.aircraft])
        out[f"{key}__leader_start"] = np.array(p.leader_start)
        out[f"{key}__windows"] = np.array([[w["t0"], w["t1"]] for w in p.windows])
        for k, w in enumerate(p.windows):
            pre = f"{key}__w{k}__"
            out[pre + "t_s"] = np.array(w["t"])
            out[pre + "rows"] = np.array(w["rows"])
            out[pre + "commands"] = np.array(w["commands"])
            out[pre + "phases"] = np.array(w["phases"], dtype=np.int64)
            out[pre + "controls"] = np.array(w["controls"])
            out[pre + "state"] = w["state"]
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **out)


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).resolve().parent, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="write the windows to this .npz")
    ap.add_argument("--case", action="append", help="only these scenarios")
    args = ap.parse_args(argv)
    _PidCounter.install()
    probes = []
    for case in CASES:
        if args.case and case.scenario not in args.case:
            continue
        calls0, clipped0 = _PidCounter.calls, _PidCounter.clipped
        p = fly(case)
        probes.append(p)
        print(f"{case.scenario:<20} {p.step:6d} steps x {len(p.controllers)} aircraft: "
              f"max |kernel - python| = {p.max_err:.3g}; leader mode switches {p.mode_switches}; "
              f"clipped surface commands {p.clipped_controls}; "
              f"clipped PID outputs {_PidCounter.clipped - clipped0} of {_PidCounter.calls - calls0}")
    if args.out is not None:
        save(probes, args.out)
        print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
