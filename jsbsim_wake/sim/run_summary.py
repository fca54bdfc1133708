"""What a run is asked to do (:class:`RunOptions`) and what it reports (:class:`RunSummary`).

:class:`RunStats` accumulates the summary's statistics at every step, in one
compiled call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from jsbsim_wake.record.handoff import BackPressure
from jsbsim_wake.record.process import WriterFactory
from jsbsim_wake.scenario import Scenario
from jsbsim_wake.sim.telemetry import AC


@dataclass(frozen=True)
class RunOptions:
    duration_s: float | None = None     #: None: the scenario's
    wake: bool = True
    out_path: Path | None = None        #: None: no recording
    record_rate_hz: float | None = None
    visual_rate_hz: float | None = None  #: rate of /tf, /scene, fix; None: the recorder's default (30 Hz)
    writer_factory: WriterFactory | None = None  #: gives the recorder's writer process (e.g. EarlyWriter); None: start one
    stream: object | None = None        #: jsbsim_wake.cli.mavlink_args.MavlinkConfig
    speed: float | None = None          #: wall-clock pacing factor; None: as fast as possible
    verbose: bool = False


@dataclass
class RunSummary:
    scenario: str
    reason: str
    ok: bool
    sim_time_s: float
    wall_time_s: float
    steps: int
    min_separation_m: float
    peak_wake_wind_mps: float
    peak_p_eff_rad_s: float
    station_keeping_rms_m: dict[str, float]
    thrust_change_pct: dict[str, float]
    out_path: Path | None
    backpressure: BackPressure | None = None  #: waits for the recorder's writer; None: not recorded

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def text(self) -> str:
        lines = [f"scenario        {self.scenario}",
                 f"stopped         {self.reason}",
                 f"simulated       {self.sim_time_s:.2f} s in {self.wall_time_s:.2f} s wall "
                 f"({self.realtime_factor:.0f}x real time, {self.steps} steps)",
                 f"min separation  {self.min_separation_m:.2f} m",
                 f"peak |W_eff|    {self.peak_wake_wind_mps:.3f} m/s",
                 f"peak |p_eff|    {self.peak_p_eff_rad_s:.3f} rad/s"]
        for name, rms in self.station_keeping_rms_m.items():
            if not math.isfinite(rms):
                lines.append(f"{name:<15} station keeping: n/a (the run is shorter than {RunStats.SETTLE_S:.0f} s)")
                continue
            dthrust = self.thrust_change_pct.get(name, math.nan)
            lines.append(f"{name:<15} station-keeping RMS {rms:.3f} m after {RunStats.SETTLE_S:.0f} s; "
                         f"mean thrust {dthrust:+.1f}% against solo trim")
        if self.out_path is not None:
            lines.append(f"recorded        {self.out_path}")
        if self.backpressure is not None:
            lines.append(f"writer waits    {self.backpressure.waits} ({self.backpressure.seconds:.3f} s)")
        return "\n".join(lines)


class RunStats:
    """Running summary statistics, cheap per step."""

    SETTLE_S = 10.0

    def __init__(self, tel) -> None:
        n = tel.n_aircraft
        self.n = 0
        self.t_last = 0.0
        self._acc = np.array([math.inf, 0.0, 0.0])   # min separation, peak |W|, peak |p_eff|
        self.err2 = np.zeros(n)
        self.thrust = np.zeros(n)
        self.count = 0
        self._tel = tel

    def update(self, t: float) -> bool:
        """Accumulate the step at time ``t`` (s); False if a state is not a number."""
        self.n += 1
        self.t_last = t
        settled = t >= self.SETTLE_S
        if settled:
            self.count += 1
        return _accumulate(self._tel.aircraft, settled, self._acc, self.err2, self.thrust)

    @property
    def min_sep(self) -> float:
        return float(self._acc[0])

    @property
    def peak_w(self) -> float:
        return float(self._acc[1])

    @property
    def peak_p(self) -> float:
        return float(self._acc[2])

    def rms(self, tel) -> dict[str, float]:
        out = {}
        for i, name in enumerate(tel.names):
            if tel.leader_index[i] >= 0:
                out[name] = math.sqrt(self.err2[i] / self.count) if self.count else math.nan
        return out

    def thrust_change(self, tel, solo) -> dict[str, float]:
        out = {}
        for i, name in enumerate(tel.names):
            ref = solo.get(name, {}).get("thrust_n")
            if tel.leader_index[i] >= 0 and ref and self.count:
                out[name] = 100.0 * (self.thrust[i] / self.count - ref) / ref
        return out


@njit(cache=True)
def _accumulate(rows, settled, acc, err2, thrust):
    """One step of the statistics; returns whether every kinematic state is finite."""
    n = rows.shape[0]
    finite = True
    for i in range(n):
        for c in range(AC.N_M, AC.R_RAD_S + 1):
            if not math.isfinite(rows[i, c]):
                finite = False
        for j in range(i + 1, n):
            d2 = 0.0
            for c in range(3):
                dx = rows[i, AC.N_M + c] - rows[j, AC.N_M + c]
                d2 += dx * dx
            if math.sqrt(d2) < acc[0]:
                acc[0] = math.sqrt(d2)
        for c in range(3):
            w = abs(rows[i, AC.WIND_BX_MPS + c])
            if w > acc[1]:
                acc[1] = w
        p = abs(rows[i, AC.P_EFF_RAD_S])
        if p > acc[2]:
            acc[2] = p
        if settled:
            e2 = 0.0
            for c in range(3):
                e = rows[i, AC.REL_X_M + c] - rows[i, AC.CMD_X_M + c]
                if not math.isnan(e):
                    e2 += e * e
            err2[i] += e2
            thrust[i] += rows[i, AC.THRUST_N]
    return finite


def model_text(sc: Scenario, opts: RunOptions) -> str:
    m = sc.coupling
    parts = [f"vortex={m.vortex.model.value}", f"weighting={m.weighting.value}",
             f"rate_terms={m.rate_terms}", f"wake={'on' if opts.wake else 'off'}",
             f"wake_mode={sc.wake.value}"]
    if m.vortex.core_coefficient_m_per_sqrt_s is not None:
        parts.append(f"core_coefficient={m.vortex.core_coefficient_m_per_sqrt_s}")
    if m.vortex.viscosity_m2_s is not None:
        parts.append(f"viscosity_m2_s={m.vortex.viscosity_m2_s}")
    return ", ".join(parts)
