"""A scripted run: scenario -> trimmed co-simulation -> control -> record/stream.

Everything that bad input can break (scenario, gains, aircraft names, the
output path, the MAVLink URL) is checked in :meth:`Runner.__init__`, before
anything runs or is written.  During :meth:`Runner.run` a fault (trim failure,
divergence, a crashed FDM, Ctrl-C) stops the run cleanly: the reason is
stated, and everything recorded up to that moment is kept.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from numba import njit

from jsbsim_wake.control import LeaderAutopilot, StationKeeper, load_gains
from jsbsim_wake.control.trim import capture_trim
from jsbsim_wake.errors import InputError, RunFault, WakeError
from jsbsim_wake.jsbsim_io.loader import find_model
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.record.metadata import LogLevel
from jsbsim_wake.scenario import Role, Scenario, Turbulence
from jsbsim_wake.sim.engine import AircraftSetup, CoSimulation
from jsbsim_wake.sim.script import LeaderScript, TrailerScript
from jsbsim_wake.sim.telemetry import AC

#: Checks other than NaN run at this fraction of the steps (NaN: every step).
CHECK_EVERY_STEPS = 12


@dataclass(frozen=True)
class RunOptions:
    duration_s: float | None = None     #: None: the scenario's
    wake: bool = True
    out_path: Path | None = None        #: None: no recording
    record_rate_hz: float | None = None
    stream: object | None = None        #: jsbsim_wake.cli.mavlink_args.MavlinkConfig
    speed: float | None = None          #: wall-clock pacing factor; None: as fast as possible
    live: object | None = None          #: jsbsim_wake.live.LiveConfig: serve the run live in Foxglove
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
    live: object | None = None      #: jsbsim_wake.live.LiveStats of a run served live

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
                lines.append(f"{name:<15} station keeping: n/a (the run is shorter than {_Stats.SETTLE_S:.0f} s)")
                continue
            dthrust = self.thrust_change_pct.get(name, math.nan)
            lines.append(f"{name:<15} station-keeping RMS {rms:.3f} m after {_Stats.SETTLE_S:.0f} s; "
                         f"mean thrust {dthrust:+.1f}% against solo trim")
        if self.out_path is not None:
            lines.append(f"recorded        {self.out_path}")
        if self.live is not None:
            lines.append(f"foxglove        {self.live.text()}")
        return "\n".join(lines)


def default_out_path(scenario: Scenario, now: datetime | None = None) -> Path:
    now = now or datetime.now(timezone.utc)
    return Path("runs") / f"{scenario.name}-{now.strftime('%Y%m%dT%H%M%SZ')}.mcap"


class Runner:
    """Owns one scripted run."""

    def __init__(self, scenario: Scenario, options: RunOptions = RunOptions()) -> None:
        self.scenario = scenario
        self.options = options
        self.duration_s = options.duration_s if options.duration_s is not None else scenario.duration_s
        if not (self.duration_s > 0):
            raise InputError(f"--duration: must be > 0, got {self.duration_s}")
        if options.speed is not None and not options.speed > 0:
            raise InputError(f"--speed: must be > 0, got {options.speed}")
        leaders = [a for a in scenario.aircraft if a.role is Role.LEADER]
        if len(leaders) != 1:
            raise InputError(f"aircraft: exactly one leader is supported, got {len(leaders)}")
        self.gains = {}
        for i, a in enumerate(scenario.aircraft):
            find_model(a.model, scenario.aircraft_dir)   # InputError naming an unknown aircraft
            try:
                self.gains[a.name] = load_gains(a.gains or a.model)
            except InputError as exc:
                raise InputError(f"aircraft[{i}].gains: {exc}") from None
        self._recorder = None
        self._stream = None
        self._live = None
        self.scenario_sysids = {a.name: (a.sysid or i + 1) for i, a in enumerate(scenario.aircraft)}
        self.sysids = tuple(self.scenario_sysids.values())
        if options.stream is not None:
            # validates --sysid against the aircraft now, before anything runs
            self.sysids = options.stream.sysids([a.name for a in scenario.aircraft], self.scenario_sysids)
        if options.out_path is not None:
            from jsbsim_wake.record import recorder
            recorder._check_path(Path(options.out_path))
            recorder._decimation(scenario.dt_s, options.record_rate_hz)
        self._live_process = None
        if options.live is not None:
            # start the live server process now: its start-up (SDK, compiled kernel) overlaps the FDM loading
            from jsbsim_wake.live.sink import LiveProcess
            self._live_process = LiveProcess()
        self._writer = None
        try:
            self._build()
            if options.out_path is not None:
                # start the recorder's writer process now: its start-up overlaps the trim
                from jsbsim_wake.record import WriterProcess
                self._writer = WriterProcess()
            if options.stream is not None:
                self._stream = options.stream.open_streamer(self.sim.telemetry, self.scenario_sysids)
        except BaseException:
            if self._live_process is not None:
                self._live_process.close()
            if self._writer is not None:
                self._writer.close()
            raise
        # one start time for every sink: live and recorded messages carry the same log times
        self._start_time_utc = datetime.now(timezone.utc)
        if options.live is not None:
            self._open_live()

    def _open_live(self) -> None:
        """Start the live Foxglove server (InputError if it cannot listen); stop the other outputs if so."""
        from jsbsim_wake.live import LiveSink
        from jsbsim_wake.record import RunMetadata
        sc = self.scenario
        meta = RunMetadata(scenario_name=sc.name, scenario_text=sc.source_text,
                           coupling_model=_model_text(sc, self.options), start_time_utc=self._start_time_utc,
                           spans_m=dict(self.spans_m),
                           phase_names={n: tuple(s.phase_names) for n, s in self.trailer_scripts.items()})
        try:
            self._live = LiveSink.open(self.options.live, telemetry=self.sim.telemetry, metadata=meta,
                                       dt_s=sc.dt_s, process=self._live_process)
        except BaseException:
            if self._writer is not None:
                self._writer.close()
                self._writer = None
            if self._stream is not None:
                self._stream.close()
                self._stream = None
            raise

    @property
    def live_url(self) -> str | None:
        """The address of the live Foxglove server (``ws://host:port``), if the run is served live."""
        return self._live.url if self._live is not None else None

    # --------------------------------------------------------------- set-up
    def _build(self) -> None:
        sc = self.scenario
        by_name = {a.name: a for a in sc.aircraft}
        lead = next(a for a in sc.aircraft if a.role is Role.LEADER)
        alt0 = lead.altitude_m if lead.altitude_m is not None else sc.origin_alt_m
        heading = lead.heading_rad
        setups = [AircraftSetup(a.name, a.model, (0.0, 0.0, 0.0), lead.airspeed_mps, heading,
                                role=a.role.value, leader=a.leader, geometry=a.geometry)
                  for a in sc.aircraft]
        self.sim = CoSimulation(setups, sc.coupling, origin_lat_rad=sc.origin_lat_rad,
                                origin_lon_rad=sc.origin_lon_rad, origin_alt_m=sc.origin_alt_m,
                                dt_s=sc.dt_s, wake=self.options.wake, verbose=self.options.verbose,
                                wake_mode=sc.wake, path_config=sc.wake_path,
                                aircraft_dir=sc.aircraft_dir)
        # metres per span of each aircraft: the override, else the model's metrics
        spans = {a.name: a.geometry.get("span_m", P.SPAN_FT.to_si(v.fdm[P.SPAN_FT.name]))
                 for a, v in zip(sc.aircraft, self.sim.vehicles)}
        positions: dict[str, np.ndarray] = {lead.name: np.array([0.0, 0.0, sc.origin_alt_m - alt0])}
        self.trailer_scripts: dict[str, TrailerScript] = {}

        def place(name: str) -> np.ndarray:
            if name in positions:
                return positions[name]
            cfg = by_name[name]
            script = TrailerScript.build(cfg, spans[cfg.leader])
            self.trailer_scripts[name] = script
            off = script.offsets_m[0]
            base = place(cfg.leader)
            c, s = math.cos(heading), math.sin(heading)
            positions[name] = base + np.array([-c * off[0] - s * off[1], -s * off[0] + c * off[1], off[2]])
            return positions[name]

        for a in sc.aircraft:
            place(a.name)
        self.sim.setups = tuple(replace(st, position_ned_m=tuple(positions[st.name]))  # type: ignore[arg-type]
                                for st in self.sim.setups)
        self.leader_script = LeaderScript.build(lead, lead.airspeed_mps, alt0)
        self.lead_index = sc.index(lead.name)
        self.spans_m = spans

    def _open_outputs(self) -> None:
        opts, sc, tel = self.options, self.scenario, self.sim.telemetry
        if opts.stream is not None and self._stream is None:
            self._stream = opts.stream.open_streamer(tel, self.scenario_sysids)
        if opts.out_path is not None:
            from jsbsim_wake.mavlink.replay import sysids_metadata
            from jsbsim_wake.record import Recorder, RunMetadata
            phase_names = {name: tuple(s.phase_names) for name, s in self.trailer_scripts.items()}
            meta = RunMetadata(
                scenario_name=sc.name, scenario_text=sc.source_text, coupling_model=_model_text(sc, opts),
                start_time_utc=self._start_time_utc, spans_m=dict(self.spans_m), phase_names=phase_names,
                solo_reference=self._solo_reference if hasattr(self, "_solo_reference") else {},
                extra={"dt_s": repr(sc.dt_s), "wake": "on" if opts.wake else "off",
                       **sysids_metadata(tel.names, self.sysids)})
            self._recorder = Recorder.open(opts.out_path, telemetry=tel, metadata=meta, dt_s=sc.dt_s,
                                           record_rate_hz=opts.record_rate_hz, writer=self._writer)
            self._writer = None

    # ------------------------------------------------------------------ run
    def run(self, progress: Callable[[float, float], None] | None = None) -> RunSummary:
        sc, opts, sim = self.scenario, self.options, self.sim
        tel = sim.telemetry
        wall0 = time.perf_counter()
        reason, ok = "completed", True
        stats = _Stats(tel)
        try:
            sim.initialise(sc.atmosphere.wind_ned_mps)
            self._solo_reference = {}
            trims = {}
            for v in sim.vehicles:
                trims[v.name] = capture_trim(v.fdm)
            sim.read_states()
            sim.couple()
            for i, v in enumerate(sim.vehicles):
                self._solo_reference[v.name] = {"thrust_n": float(tel.aircraft[i, AC.THRUST_N])}
                ff = float(tel.aircraft[i, AC.FUEL_FLOW_KG_S])
                if math.isfinite(ff):
                    self._solo_reference[v.name]["fuel_flow_kg_s"] = ff
        except RunFault as exc:
            self._open_outputs_safely()
            return self._stop(f"trim failed: {exc.reason}", False, wall0, stats)
        self._open_outputs()
        if sc.atmosphere.turbulence is not Turbulence.NONE:
            sim.set_turbulence(sc.atmosphere.turbulence.jsbsim_code, sc.atmosphere.turbulence_severity,
                               sc.atmosphere.turbulence_wind_20ft_mps, sc.atmosphere.seed)
        controllers = []
        for i, a in enumerate(sc.aircraft):
            g = self.gains[a.name]
            if a.role is Role.LEADER:
                controllers.append(("leader", LeaderAutopilot(g.leader, trims[a.name]), None))
            else:
                controllers.append(("trailer", StationKeeper(g.trailer, trims[a.name]),
                                    (sc.index(a.leader), self.trailer_scripts[a.name])))
        pacer = None
        if opts.speed is not None:
            from jsbsim_wake.mavlink import Pacer
            pacer = Pacer(opts.speed)
        dt = sc.dt_s
        n_steps = int(round(self.duration_s / dt))
        init_speed = np.array([t.airspeed_mps for t in trims.values()])
        limits = sc.limits
        phases = [-1] * len(controllers)
        rows = tel.aircraft
        wall0 = time.perf_counter()       # the real-time factor is that of the stepping loop
        try:
            for step in range(n_steps):
                t = step * dt
                sim.read_states()
                sim.couple()
                for i, (kind, ctl, extra) in enumerate(controllers):
                    row = rows[i]
                    if kind == "leader":
                        cmd, phase = self.leader_script.command(t)
                        c = ctl.update(row, cmd, dt)
                    else:
                        L, script = extra
                        off, rate, phase = script.command(t)
                        row[AC.CMD_X_M] = off[0]
                        row[AC.CMD_Y_M] = off[1]
                        row[AC.CMD_Z_M] = off[2]
                        c = ctl.update(row, rows[L], off, rate, dt)
                    row[AC.PHASE] = phase if kind == "trailer" else -1
                    if phase != phases[i]:
                        phases[i] = phase
                        if step > 0:
                            self._phase_event(t, i, kind, phase)
                    sim.vehicles[i].write_controls(c.aileron, c.elevator, c.rudder, c.throttle)
                if self._recorder is not None:
                    self._recorder.record(tel)
                if self._stream is not None:
                    self._stream.update(tel)
                if self._live is not None:
                    self._live.update(tel)
                stats.update(t)
                if not np.isfinite(rows[:, AC.N_M:AC.R_RAD_S + 1]).all():
                    raise RunFault("diverged: a state is not a number", t)
                if step % CHECK_EVERY_STEPS == 0:
                    self._check_limits(t, init_speed, limits)
                    if progress is not None:
                        progress(t, self.duration_s)
                sim.write_wake()
                for v in sim.vehicles:
                    if not v.run():
                        raise RunFault(f"JSBSim stopped aircraft {v.name!r}", t)
                if pacer is not None:
                    pacer.pace(t + dt)
        except RunFault as exc:
            reason, ok = str(exc), False
        except KeyboardInterrupt:
            reason, ok = "interrupted", False
        except Exception as exc:  # a crash inside one FDM or a controller: stop cleanly, keep the record
            reason, ok = f"error: {type(exc).__name__}: {exc}", False
        return self._stop(reason, ok, wall0, stats)

    def _phase_event(self, t: float, i: int, kind: str, phase: int) -> None:
        name = self.sim.vehicles[i].name
        names = self.trailer_scripts[name].phase_names if kind == "trailer" else self.leader_script.phase_names
        message = f"{name}: phase {names[phase]!r}"
        if self._recorder is not None:
            self._recorder.event(t, LogLevel.INFO, message)
        if self._live is not None:
            self._live.event(t, LogLevel.INFO, message)

    def _open_outputs_safely(self) -> None:
        try:
            self._open_outputs()
        except WakeError:
            pass

    def _check_limits(self, t: float, init_speed: np.ndarray, limits) -> None:
        rows, sim = self.sim.telemetry.aircraft, self.sim
        for i, v in enumerate(sim.vehicles):
            r = rows[i]
            if r[AC.ALPHA_RAD] > limits.max_alpha_rad:
                raise RunFault(f"diverged: {v.name} stalled (alpha {math.degrees(r[AC.ALPHA_RAD]):.1f} deg)", t)
            if r[AC.VTAS_MPS] < limits.min_airspeed_fraction * init_speed[i]:
                raise RunFault(f"diverged: {v.name} too slow ({r[AC.VTAS_MPS]:.1f} m/s)", t)
            if r[AC.VTAS_MPS] > limits.max_airspeed_fraction * init_speed[i]:
                raise RunFault(f"diverged: {v.name} overspeed ({r[AC.VTAS_MPS]:.1f} m/s)", t)
            if v.agl_m() < limits.min_agl_m:
                raise RunFault(f"diverged: {v.name} hit the ground", t)
            L = sim.telemetry.leader_index[i]
            if L >= 0:
                d = math.dist(r[AC.N_M:AC.D_M + 1], rows[L, AC.N_M:AC.D_M + 1])
                if d > limits.max_separation_m:
                    raise RunFault(f"diverged: {v.name} is {d:.0f} m from its leader "
                                   f"(limit {limits.max_separation_m:.0f} m)", t)

    def _stop(self, reason: str, ok: bool, wall0: float, stats: "_Stats") -> RunSummary:
        t_end = stats.t_last
        if self._writer is not None:       # never used (the run stopped before recording)
            self._writer.close()
            self._writer = None
        if self._recorder is not None:
            try:
                self._recorder.event(t_end, LogLevel.INFO if ok else LogLevel.ERROR, f"run stopped: {reason}")
                self._recorder.finish(reason)
            except WakeError as exc:       # the recording failed late: say so, the run is not ok
                reason, ok = (f"{reason}; {exc}" if not ok else str(exc)), False
        if self._stream is not None:
            self._stream.close()
        live = None
        if self._live is not None:
            self._live.event(t_end, LogLevel.INFO if ok else LogLevel.ERROR, f"run stopped: {reason}")
            live = self._live.close()
        solo = getattr(self, "_solo_reference", {})
        return RunSummary(
            scenario=self.scenario.name, reason=reason, ok=ok, sim_time_s=t_end,
            wall_time_s=time.perf_counter() - wall0, steps=stats.n, min_separation_m=stats.min_sep,
            peak_wake_wind_mps=stats.peak_w, peak_p_eff_rad_s=stats.peak_p,
            station_keeping_rms_m=stats.rms(self.sim.telemetry),
            thrust_change_pct=stats.thrust_change(self.sim.telemetry, solo),
            out_path=self.options.out_path, live=live)


class _Stats:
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

    def update(self, t: float) -> None:
        self.n += 1
        self.t_last = t
        settled = t >= self.SETTLE_S
        if settled:
            self.count += 1
        _accumulate(self._tel.aircraft, settled, self._acc, self.err2, self.thrust)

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
    n = rows.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            d2 = 0.0
            for c in range(3):
                dx = rows[i, _N + c] - rows[j, _N + c]
                d2 += dx * dx
            if math.sqrt(d2) < acc[0]:
                acc[0] = math.sqrt(d2)
        for c in range(3):
            w = abs(rows[i, _WIND + c])
            if w > acc[1]:
                acc[1] = w
        p = abs(rows[i, _PEFF])
        if p > acc[2]:
            acc[2] = p
        if settled:
            e2 = 0.0
            for c in range(3):
                e = rows[i, _REL + c] - rows[i, _CMD + c]
                if not math.isnan(e):
                    e2 += e * e
            err2[i] += e2
            thrust[i] += rows[i, _THRUST]


_N, _WIND, _PEFF, _REL, _CMD, _THRUST = (int(AC.N_M), int(AC.WIND_BX_MPS), int(AC.P_EFF_RAD_S),
                                         int(AC.REL_X_M), int(AC.CMD_X_M), int(AC.THRUST_N))


def _model_text(sc: Scenario, opts: RunOptions) -> str:
    m = sc.coupling
    parts = [f"vortex={m.vortex.model.value}", f"weighting={m.weighting.value}",
             f"rate_terms={m.rate_terms}", f"wake={'on' if opts.wake else 'off'}",
             f"wake_mode={sc.wake.value}"]
    if m.vortex.core_coefficient_m_per_sqrt_s is not None:
        parts.append(f"core_coefficient={m.vortex.core_coefficient_m_per_sqrt_s}")
    if m.vortex.viscosity_m2_s is not None:
        parts.append(f"viscosity_m2_s={m.vortex.viscosity_m2_s}")
    return ", ".join(parts)
