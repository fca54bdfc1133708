"""Synthetic telemetry for the recorder tests, and a child-process run for the kill test.

A leader flies straight and level north at 100 m/s; one or two trailers hold
a commanded offset behind and beside it with a small sinusoidal wander, feel
a plausible wake, and switch script phases at fixed times.  Values are
deterministic functions of the step index so tests can compare exactly.

Run as a script: ``python synthetic_run.py OUT.mcap --seconds S [--sync-at T] [--hold]``
records S simulated seconds; with ``--sync-at`` it waits, at time T, until the
writer has flushed, prints ``synced <t> <writer_pid>`` and, with ``--hold``,
then sleeps until it is killed.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Iterator
from datetime import datetime, timezone

import numpy as np

from jsbsim_wake.record import LogLevel, Recorder, RunMetadata
from jsbsim_wake.telemetry import AC, Telemetry

DT_S = 1.0 / 120.0
SPEED_MPS = 100.0
PHASES = ("join", "hold", "contact")
PHASE_START_S = (0.0, 2.0, 4.0)
SPAN_M = 20.0
ORIGIN_LAT_RAD = math.radians(37.0)
ORIGIN_LON_RAD = math.radians(-122.0)
ORIGIN_ALT_M = 3000.0
R_EARTH_M = 6_371_000.0


def make_telemetry(n_trailers: int = 1) -> Telemetry:
    names = ("lead",) + tuple(f"wing{i + 1}" for i in range(n_trailers))
    return Telemetry(
        names=names,
        roles=("leader",) + ("trailer",) * n_trailers,
        leader_index=(-1,) + (0,) * n_trailers,
        origin_lat_rad=ORIGIN_LAT_RAD, origin_lon_rad=ORIGIN_LON_RAD, origin_alt_m=ORIGIN_ALT_M,
        filament_length_m=200.0,
    )


def make_metadata(tel: Telemetry) -> RunMetadata:
    trailers = tel.names[1:]
    return RunMetadata(
        scenario_name="synthetic",
        scenario_text="# synthetic scenario\n[leader]\nspeed_mps = 100\n",
        coupling_model="dogan2005",
        start_time_utc=datetime(2025, 1, 2, 3, 4, 5, tzinfo=timezone.utc),
        spans_m={name: SPAN_M for name in tel.names},
        phase_names={name: PHASES for name in trailers},
        solo_reference={trailers[0]: {"thrust_n": 4000.0, "fuel_flow_kg_s": 0.1}},
    )


def phase_at(t_s: float) -> int:
    return max(i for i, start in enumerate(PHASE_START_S) if t_s >= start)


def fill(tel: Telemetry, step: int) -> None:
    """Overwrite ``tel`` in place with the values of step ``step`` (as the engine does)."""
    t = step * DT_S
    a = tel.aircraft
    for i in range(tel.n_aircraft):
        cmd = np.array([0.0, 0.0, 0.0]) if i == 0 else np.array([30.0 * i, 15.0 * (-1) ** i, -2.0])
        wander = np.zeros(3) if i == 0 else np.array(
            [math.sin(0.7 * t + i), 0.5 * math.cos(0.9 * t), 0.2 * math.sin(1.3 * t)])
        rel = cmd + wander
        # leader heading frame = NED here (leader flies north): x behind -> -north, y right -> east
        n_m = SPEED_MPS * t - rel[0]
        e_m = rel[1]
        d_m = rel[2]
        a[i, AC.T_S] = t
        a[i, AC.LAT_RAD] = ORIGIN_LAT_RAD + n_m / R_EARTH_M
        a[i, AC.LON_RAD] = ORIGIN_LON_RAD + e_m / (R_EARTH_M * math.cos(ORIGIN_LAT_RAD))
        a[i, AC.ALT_M] = ORIGIN_ALT_M - d_m
        a[i, AC.N_M:AC.D_M + 1] = (n_m, e_m, d_m)
        a[i, AC.VN_MPS:AC.VD_MPS + 1] = (SPEED_MPS, 0.45 * math.sin(0.9 * t), 0.26 * math.cos(1.3 * t))
        a[i, AC.PHI_RAD] = 0.05 * math.sin(0.5 * t + i)
        a[i, AC.THETA_RAD] = 0.04 + 0.01 * math.sin(0.3 * t)
        a[i, AC.PSI_RAD] = 0.01 * math.sin(0.2 * t) % (2 * math.pi)
        a[i, AC.P_RAD_S:AC.R_RAD_S + 1] = (0.025 * math.cos(0.5 * t + i), 0.003 * math.cos(0.3 * t), 0.0)
        a[i, AC.ALPHA_RAD] = 0.04
        a[i, AC.BETA_RAD] = 0.001 * i
        a[i, AC.VTAS_MPS] = SPEED_MPS
        a[i, AC.VCAS_MPS] = 0.85 * SPEED_MPS
        a[i, AC.AILERON_CMD:AC.THROTTLE_CMD + 1] = (0.1 * math.sin(t), -0.05, 0.01 * i, 0.6 + 0.05 * i)
        a[i, AC.THRUST_N] = 4000.0 - 150.0 * i + 20.0 * math.sin(t)
        a[i, AC.FUEL_FLOW_KG_S] = math.nan if i == 0 else 0.095 + 0.001 * math.sin(t)
        if i == 0:
            a[i, AC.WIND_BX_MPS:AC.R_EFF_RAD_S + 1] = 0.0
            a[i, AC.CMD_X_M:AC.REL_Z_M + 1] = math.nan
            a[i, AC.PHASE] = -1
        else:
            w = 2.0 + 0.5 * math.sin(t)
            a[i, AC.WIND_BX_MPS:AC.WIND_BZ_MPS + 1] = (0.1, 0.3, -w)
            a[i, AC.WIND_N_MPS:AC.WIND_D_MPS + 1] = (0.1, 0.3, -w)
            a[i, AC.DWX_DY_PER_S:AC.DWZ_DY_PER_S + 1] = 0.01 * np.arange(1, 7) * math.cos(t)
            a[i, AC.P_EFF_RAD_S:AC.R_EFF_RAD_S + 1] = (0.08 * math.sin(2 * t), 0.01, -0.005)
            a[i, AC.CMD_X_M:AC.CMD_Z_M + 1] = cmd
            a[i, AC.REL_X_M:AC.REL_Z_M + 1] = rel
            a[i, AC.PHASE] = phase_at(t)
    tel.pairs[:] = np.nan
    for i in range(1, tel.n_aircraft):
        dist = float(np.hypot(a[i, AC.E_M] - a[0, AC.E_M] - SPAN_M * math.pi / 8, a[i, AC.D_M]))
        tel.pairs[i, 0] = (30.0 * i / SPEED_MPS, 120.0, 1.5, dist)
    b_eff = SPAN_M * math.pi / 4
    for k in range(tel.n_aircraft):
        n_m, e_m, d_m = a[k, AC.N_M:AC.D_M + 1]
        for side, sign in ((0, 1.0), (1, -1.0)):
            tip = np.array([n_m, e_m + sign * b_eff / 2, d_m])
            tel.filaments_ned_m[k, side, 0] = tip
            tel.filaments_ned_m[k, side, 1] = tip - np.array([tel.filament_length_m, 0.0, 0.0])


def steps(tel: Telemetry, seconds: float) -> Iterator[int]:
    """Fill ``tel`` for each step of ``seconds`` simulated seconds, yielding the step index."""
    for step in range(int(round(seconds / DT_S)) + 1):
        fill(tel, step)
        yield step


def record(path: str, seconds: float, n_trailers: int = 1, record_rate_hz: float | None = None,
           visual_rate_hz: float | None = None) -> Telemetry:
    """Record a synthetic run in this process; returns the Telemetry (holding the last step)."""
    tel = make_telemetry(n_trailers)
    with Recorder.open(path, telemetry=tel, metadata=make_metadata(tel), dt_s=DT_S,
                       record_rate_hz=record_rate_hz, visual_rate_hz=visual_rate_hz) as rec:
        last_phase = -1
        for _ in steps(tel, seconds):
            rec.record(tel)
            phase = int(tel.aircraft[1, AC.PHASE])
            if phase != last_phase:
                rec.event(tel.t_s, LogLevel.INFO, f"phase '{PHASES[phase]}' begins")
                last_phase = phase
    return tel


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("path")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--trailers", type=int, default=1)
    parser.add_argument("--sync-at", type=float, default=None)
    parser.add_argument("--hold", action="store_true")
    args = parser.parse_args(argv)
    tel = make_telemetry(args.trailers)
    rec = Recorder.open(args.path, telemetry=tel, metadata=make_metadata(tel), dt_s=DT_S)
    for _ in steps(tel, args.seconds):
        rec.record(tel)
        if args.sync_at is not None and abs(tel.t_s - args.sync_at) < DT_S / 2:
            rec.sync()
            print(f"synced {tel.t_s!r} {rec.writer_pid}", flush=True)
            if args.hold:
                while True:
                    time.sleep(1.0)
    rec.finish("completed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
