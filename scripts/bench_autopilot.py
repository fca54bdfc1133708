"""Cost of the compiled autopilots per step, for a leader and n - 1 trailers.

Times :func:`~jsbsim_wake.control.kernel.autopilot_step` called from Python
(what ``Runner.run`` does) and from inside another compiled function (what
a fused step does), on a trimmed 737 tanker and f16 receivers 45 m behind
it; reports the median of repeats in us per step.  A benchmark, not a test:
the numbers depend on the machine and its load.

    PYTHONPATH=. python scripts/bench_autopilot.py --aircraft 2 8
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

from jsbsim_wake.control.gains import load_gains
from jsbsim_wake.control.kernel import autopilot_step
from jsbsim_wake.control.layout import CMD, CTL
from jsbsim_wake.control.pack import (new_commands, new_state, pack_gains, pack_leader_command,
                                      pack_roles, pack_trim)
from jsbsim_wake.control.signals import LeaderCommand, TrimPoint
from jsbsim_wake.telemetry import AC

V_MPS, ALT_M = 149.19, 7620.0
TANKER = TrimPoint(elevator=0.0, aileron=0.0, rudder=0.0, throttle=0.62, airspeed_mps=V_MPS,
                   alt_m=ALT_M, theta_rad=0.035, alpha_rad=0.035)
RECEIVER = TrimPoint(elevator=-0.01, aileron=0.0, rudder=0.0, throttle=0.45, airspeed_mps=V_MPS,
                     alt_m=ALT_M - 14.0, theta_rad=0.05, alpha_rad=0.05)


@njit(cache=True)
def _repeat(k, rows, leader_index, roles, gains, trim, state, commands, dt_s, controls):
    for _ in range(k):
        autopilot_step(rows, leader_index, roles, gains, trim, state, commands, dt_s, controls)


def setup(n: int):
    sets = [load_gains("737").leader] + [load_gains("f16").trailer] * (n - 1)
    trims = [TANKER] + [RECEIVER] * (n - 1)
    rows = np.full((n, len(AC)), np.nan)
    for i, t in enumerate(trims):   # slightly off trim, so that every loop works
        r = rows[i]
        r[[AC.PHI_RAD, AC.P_RAD_S, AC.Q_RAD_S, AC.R_RAD_S, AC.BETA_RAD]] = [0.02, 0.001, 0.002, 0.001, 0.001]
        r[AC.THETA_RAD], r[AC.ALPHA_RAD], r[AC.PSI_RAD] = t.theta_rad, t.alpha_rad, math.pi / 2
        r[AC.VTAS_MPS], r[AC.ALT_M] = t.airspeed_mps + 0.1, t.alt_m + 0.2
        r[AC.VN_MPS], r[AC.VE_MPS], r[AC.VD_MPS] = 0.1, V_MPS, 0.05
        r[AC.REL_X_M], r[AC.REL_Y_M], r[AC.REL_Z_M] = 45.2, 0.3 * i, 14.1
    commands = new_commands(n)
    pack_leader_command(LeaderCommand(V_MPS, ALT_M, heading_rad=math.pi / 2), commands[0])
    commands[1:, CMD.X_M:CMD.Z_M + 1] = [45.0, 0.0, 14.0]
    commands[1:, CMD.X_RATE_MPS:CMD.Z_RATE_MPS + 1] = 0.0
    return (rows, np.array([-1] + [0] * (n - 1), dtype=np.int64), pack_roles(sets),
            pack_gains(sets, trims), pack_trim(trims), new_state(n), commands, 1.0 / 120.0,
            np.zeros((n, len(CTL))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aircraft", type=int, nargs="+", default=[2, 8])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    for n in args.aircraft:
        a = setup(n)
        _repeat(1, *a)
        py, inner = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            for _ in range(20000):
                autopilot_step(*a)
            py.append((time.perf_counter() - t0) / 20000 * 1e6)
            t0 = time.perf_counter()
            _repeat(100000, *a)
            inner.append((time.perf_counter() - t0) / 100000 * 1e6)
        print(f"{n} aircraft: {np.median(py):.2f} us/step called from Python, "
              f"{np.median(inner):.2f} us/step inside a compiled loop "
              f"(median of {args.repeats}; min {min(py):.2f} / {min(inner):.2f})")


if __name__ == "__main__":
    main()
