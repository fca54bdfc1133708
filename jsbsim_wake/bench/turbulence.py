"""Cost of the shared turbulence field: generation, memory, and the per-step kernel.

``python -m jsbsim_wake.bench.turbulence`` (or ``jsbsim-wake bench --turbulence``).

The formation is the bundled ``refueling`` pair (737 tanker and F-16
receiver) at 25,000 ft, severity 4, the default design (finest spacing = the
smaller span / 50: six levels of 128^3 for the F-16's 9.1 m).  Generation
does not depend on the run's duration: the tiled boxes serve a 600 s run as
well as a 60 s one.  Generation includes the design of each aircraft's p
filter (MIL-F-8785C p_g from the field's spectrum).

Per-step cost: the compiled :func:`~jsbsim_wake.physics.turbulence.sample.turbulence_step`
called from a compiled loop, as the fused step kernel will call it, with the
aircraft advancing 1/120 s per step (so that the cache behaves as in a run),
side by side with the vortex kernel for the same pair
(:func:`~jsbsim_wake.physics.coupling.evaluate`, tanker -> receiver).  Wall
and CPU (process) time are both reported: on a shared machine the wall time
includes other processes' share of the cores.
"""

from __future__ import annotations

import argparse
import json
import math
import time
import tracemalloc
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from jsbsim_wake.physics.coupling import (DIAG_SIZE, OUT_SIZE, CouplingModel, ReceiverTables, evaluate)
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geometry import Geometry, effective_tips_b
from jsbsim_wake.physics.turbulence.sample import turbulence_step
from jsbsim_wake.physics.turbulence.shared import SharedTurbulence, SharedTurbulenceConfig

DEG = math.pi / 180.0
#: The refueling scenario's geometries (spans and chords: JSBSim's 737 and f16 metrics).
TANKER = Geometry(span_m=28.86, mean_chord_m=4.17, sweep_rad=25 * DEG, dihedral_rad=6 * DEG,
                  body_aft_m=17.9, body_fwd_m=15.5, body_half_height_m=1.9)
RECEIVER = Geometry(span_m=9.144, mean_chord_m=3.45, sweep_rad=32 * DEG, body_aft_m=7.7,
                    body_fwd_m=7.3, body_half_height_m=1.3)
ALTITUDE_M = 7620.0
AIRSPEED_MPS = 149.19
DT_S = 1.0 / 120.0
#: Track of the benchmark's straight leg, 20 deg from north.
COS_TRACK = math.cos(math.radians(20.0))
SIN_TRACK = math.sin(math.radians(20.0))


@dataclass(frozen=True)
class TurbulenceBench:
    n_levels: int
    period_m: float
    finest_m: float
    memory_mb: float
    generation_peak_mb: float
    generation_wall_s: float
    generation_cpu_s: float
    turbulence_us_per_aircraft_wall: float
    turbulence_us_per_aircraft_cpu: float
    wake_us_per_pair_wall: float
    wake_us_per_pair_cpu: float

    @property
    def ratio(self) -> float:
        """Turbulence per aircraft over the vortex kernel per pair (CPU time)."""
        return self.turbulence_us_per_aircraft_cpu / self.wake_us_per_pair_cpu


@njit(cache=True)
def _turbulence_loop(n_steps, field, rotary, positions, R_b, airspeed, out, v_step):
    acc = 0.0
    for i in range(n_steps):
        for a in range(positions.shape[0]):
            positions[a, 0] += v_step * COS_TRACK
            positions[a, 1] += v_step * SIN_TRACK
        turbulence_step(field, rotary, i * DT_S, DT_S, positions, R_b, airspeed, out)
        acc += out[0, 0]
    return acc


@njit(cache=True)
def _wake_loop(n_steps, rx_state, lines, model, gen_state, tips, out, diag, v_step):
    acc = 0.0
    for i in range(n_steps):
        rx_state[0] += v_step
        gen_state[0, 0] += v_step
        evaluate(rx_state, lines, model, gen_state, tips, out, diag)
        acc += out[0]
    return acc


def _timed(fn, *args) -> tuple[float, float]:
    c0 = time.process_time()
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0, time.process_time() - c0


def run(steps: int = 12000, repeats: int = 5, seed: int = 1) -> TurbulenceBench:
    model = CouplingModel.paper_best()
    spans = [TANKER.span_m, RECEIVER.span_m]
    speeds = [AIRSPEED_MPS, AIRSPEED_MPS]
    build = SharedTurbulence.build
    gen = []
    for r in range(repeats if repeats < 3 else 3):
        # another seed each time, as each run of a sweep draws one (the p filters' designs are cached)
        cfg = SharedTurbulenceConfig(severity=4, wind_20ft_mps=15.0, seed=seed + r)
        if r == 0:
            build(cfg, ALTITUDE_M, (5.0, -3.0, 0.0), spans, speeds, DT_S)     # warm the caches
            tracemalloc.start()
        c0, t0 = time.process_time(), time.perf_counter()
        shared = build(cfg, ALTITUDE_M, (5.0, -3.0, 0.0), spans, speeds, DT_S)
        gen.append((time.perf_counter() - t0, time.process_time() - c0))
        if r == 0:
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
    f = shared.field
    field, rotary = shared.arrays, shared.rotary
    # a generic start and track, as a run's would be (not on the tiles' edges, not along their axes)
    positions = np.array([[1234.5, 6789.0, -ALTITUDE_M], [1234.5 - 28.0 * COS_TRACK, 6789.0 - 28.0 * SIN_TRACK,
                                                          -ALTITUDE_M + 10.0]])
    R_b = np.stack([R_b_from_ned(0.0, 0.05, 0.0), R_b_from_ned(0.0, 0.06, 0.0)])
    out = shared.new_output()
    v_step = AIRSPEED_MPS * DT_S
    airspeed = np.array(speeds)
    _turbulence_loop(10, field, rotary, positions, R_b, airspeed, out, v_step)
    tables = ReceiverTables.build(RECEIVER, model)
    rx_state = np.array([-28.0, 0.0, -ALTITUDE_M + 10.0, 0.0, 0.06, 0.0])
    gen_state = np.array([[0.0, 0.0, -ALTITUDE_M, 0.0, 0.05, 0.0, 0.05, 0.0, AIRSPEED_MPS, 150.0]])
    tips = effective_tips_b(TANKER)[None]
    w_out, diag = np.empty(OUT_SIZE), np.empty((1, DIAG_SIZE))
    wake_args = (rx_state, tables.lines, tables.model, gen_state, tips, w_out, diag, v_step)
    _wake_loop(10, *wake_args)
    turb, wake = [], []
    for _ in range(repeats):       # interleaved, median of each
        turb.append(_timed(_turbulence_loop, steps, field, rotary, positions, R_b, airspeed, out, v_step))
        wake.append(_timed(_wake_loop, steps, *wake_args))
    turb_a = np.median(np.array(turb), axis=0) / (steps * positions.shape[0]) * 1e6
    wake_a = np.median(np.array(wake), axis=0) / steps * 1e6
    gen_a = np.min(np.array(gen), axis=0)
    return TurbulenceBench(f.design.n_levels, f.design.period_m, f.design.finest_m,
                           f.design.memory_bytes / 1e6, peak / 1e6, float(gen_a[0]), float(gen_a[1]),
                           float(turb_a[0]), float(turb_a[1]), float(wake_a[0]), float(wake_a[1]))


def report(r: TurbulenceBench) -> str:
    return "\n".join([
        "shared turbulence field: refueling pair (737 + F-16), 25,000 ft, severity 4, von Karman",
        f"  design          {r.n_levels} levels of 128^3, period {r.period_m / 1000:.1f} km, "
        f"finest {r.finest_m:.2f} m",
        f"  memory          {r.memory_mb:.0f} MB stored (float32), {r.generation_peak_mb:.0f} MB peak "
        "while generating",
        f"  generation      {r.generation_wall_s:.2f} s wall, {r.generation_cpu_s:.2f} s CPU "
        "(once per run, any duration: the boxes are tiled)",
        f"  per aircraft    {r.turbulence_us_per_aircraft_wall:.2f} us wall, "
        f"{r.turbulence_us_per_aircraft_cpu:.2f} us CPU per step (target 5 us)",
        f"  vortex kernel   {r.wake_us_per_pair_wall:.2f} us wall, {r.wake_us_per_pair_cpu:.2f} us CPU "
        f"per pair; turbulence / wake = {r.ratio:.2f} (CPU)",
    ])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m jsbsim_wake.bench.turbulence", description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=12000, help="steps per timing repeat (default 12000 = 100 s)")
    p.add_argument("--repeats", type=int, default=5, help="interleaved timing repeats (median reported)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--recorded", metavar="SPECTRUM", choices=("von_karman", "dryden"),
                   help="instead: recorded refueling runs against the handbook's spectra")
    p.add_argument("--seeds", type=int, default=4, help="--recorded: seeds (default 4)")
    p.add_argument("--seconds", type=float, default=300.0, help="--recorded: seconds a run (default 300)")
    p.add_argument("--whole-script", action="store_true",
                   help="--recorded: the receiver flies the whole script (joins, contact in the wake)")
    args = p.parse_args(argv)
    if args.recorded:
        rs = recorded_statistics(args.recorded, args.seeds, args.seconds, args.whole_script)
        print(json.dumps(asdict(rs), indent=2) if args.json else recorded_report(rs))
        return 0
    r = run(steps=args.steps, repeats=args.repeats)
    print(json.dumps({**asdict(r), "ratio": r.ratio}, indent=2) if args.json else report(r))
    return 0



# --- recorded runs against the handbook ---------------------------------------------------------------

#: The refueling scenario with the shared field at severity 4 (sigma_w = 2.01 m/s at 25,000 ft).
_SHARED_ATMOSPHERE = ('turbulence_field = "shared"\nturbulence_severity = 4\nturbulence_wind_20ft_mps = 15.0\n'
                      'turbulence_spectrum = "{spectrum}"\n')


@dataclass(frozen=True)
class RecordedStatistics:
    """Recorded p, q, r of each aircraft against MIL-F-8785C, and its gusts against the point spectra.

    rms: {aircraft: {"p"|"q"|"r": (recorded, handbook)}} rad/s; bands: {aircraft: {component:
    [(lo_hz, hi_hz, recorded / handbook)]}} in octaves from V/(64 b) to V/b, components u, v, w
    (body axes, m/s) and p, q, r.
    """

    spectrum: str
    seeds: int
    seconds: float
    whole_script: bool
    rms: dict
    bands: dict

    def worst_band_error(self, components: str) -> float:
        return max(abs(r - 1.0) for per in self.bands.values() for c, rows in per.items()
                   if c in components for _, _, r in rows)

    def worst_rms_error(self) -> float:
        return max(abs(rec / hb - 1.0) for per in self.rms.values() for rec, hb in per.values())


def recorded_statistics(spectrum: str = "von_karman", seeds: int = 4, seconds: float = 300.0,
                        whole_script: bool = False) -> RecordedStatistics:
    """Fly the bundled ``refueling`` scenario through the shared field, ``seeds`` seeds of ``seconds``,
    through :class:`~jsbsim_wake.session.Session` (no recording), and compare what the aircraft felt,
    the telemetry's ``TURBULENCE_*`` columns, with the handbook.

    By default the receiver holds its first station (observation, 40 m off the tanker's left wing,
    out of its wake): straight and level flight, which the handbook's spectra describe.  With
    ``whole_script`` it flies the scenario's whole script (the joins, the contact in the wake).
    """
    import tempfile
    from pathlib import Path

    from scipy import signal

    from jsbsim_wake.physics.frames import R_b_from_ned as _R
    from jsbsim_wake.physics.turbulence.milspec import Spectrum, milspec_intensity
    from jsbsim_wake.physics.turbulence.rotary import handbook_p_psd, handbook_q_psd, handbook_r_psd
    from jsbsim_wake.physics.turbulence.spectra import psd_longitudinal, psd_per_hz, psd_transverse
    from jsbsim_wake.scenario import bundled_scenarios
    from jsbsim_wake.session import Session
    from jsbsim_wake.telemetry import AC

    sp = Spectrum(spectrum)
    base = bundled_scenarios()["refueling"].read_text()
    if not whole_script:
        # the receiver's first phase only: it holds the observation station
        head, first, rest = base.partition('  [[aircraft.script]]\n  name = "observation"')
        base = head + first + rest.split("  [[aircraft.script]]", 1)[0]
    text = base.replace("[atmosphere]\n", "[atmosphere]\n" + _SHARED_ATMOSPHERE.format(spectrum=sp.value), 1)
    series: dict[str, list[np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "refueling-shared.toml"
        path.write_text(text)
        with Session(path, out=None, duration_s=seconds) as s:
            for seed in range(seeds):
                obs = s.reset(seed=seed)
                rows = {name: [] for name in obs}
                while not s.done:
                    for name, o in obs.items():
                        r = o.row
                        # gust in body axes (u, v, w) and the rotary gusts
                        g_b = _R(r[AC.PHI_RAD], r[AC.THETA_RAD], r[AC.PSI_RAD]) @ r[
                            AC.TURBULENCE_N_MPS:AC.TURBULENCE_D_MPS + 1]
                        rows[name].append(np.concatenate([g_b, r[AC.TURBULENCE_P_RAD_S:AC.TURBULENCE_R_RAD_S + 1],
                                                          [r[AC.VTAS_MPS]]]))
                    obs = s.step()
                if not s.summary or s.reason != "completed":
                    raise RuntimeError(f"seed {seed}: {s.reason}")
                for name, v in rows.items():
                    series.setdefault(name, []).append(np.array(v))
    # the scenario's tanker and receiver: JSBSim's 737 and f16 spans, the field at the tanker's altitude
    spans = {"tanker": TANKER.span_m, "receiver": RECEIVER.span_m}
    intensity = milspec_intensity(ALTITUDE_M, 4, 15.0, sp)
    dt = 1.0 / 120.0
    rms, bands = {}, {}
    for name, runs in series.items():
        data = np.array([r[: min(len(x) for x in runs)] for r in runs])     # (seeds, n, 7)
        V = float(np.mean(data[..., 6]))
        b = float(spans[name])
        sw, L = intensity.sigma_mps[2], intensity.length_m[2]
        f, psd = signal.welch(data[..., :6], fs=1.0 / dt, nperseg=8192, axis=1)
        psd = psd.mean(axis=0)
        om = 2.0 * math.pi * np.maximum(f, 1e-9) / V
        theory = {"u": psd_longitudinal(sp, intensity.sigma_mps[0], intensity.length_m[0], om),
                  "v": psd_transverse(sp, intensity.sigma_mps[1], intensity.length_m[1], om),
                  "w": psd_transverse(sp, sw, L, om), "p": handbook_p_psd(sw, L, b, om),
                  "q": handbook_q_psd(sp, sw, L, b, om),
                  "r": handbook_r_psd(sp, intensity.sigma_mps[1], intensity.length_m[1], b, om)}
        top = V / b
        edges = (top / 64.0) * 2.0 ** np.arange(7)
        per = {}
        for k, c in enumerate("uvwpqr"):
            th = psd_per_hz(theory[c], V)
            per[c] = [(round(float(lo), 3), round(float(hi), 3),
                       float(psd[(f >= lo) & (f < hi), k].sum() / th[(f >= lo) & (f < hi)].sum()))
                      for lo, hi in zip(edges[:-1], edges[1:])]
        grid = np.concatenate([[0.0], np.geomspace(1e-7, 500.0, 40000)])
        hb = {"p": handbook_p_psd(sw, L, b, grid), "q": handbook_q_psd(sp, sw, L, b, grid),
              "r": handbook_r_psd(sp, intensity.sigma_mps[1], intensity.length_m[1], b, grid)}
        rms[name] = {c: (float(np.sqrt(np.mean(data[..., 3 + k] ** 2))), float(math.sqrt(np.trapezoid(hb[c], grid))))
                     for k, c in enumerate("pqr")}
        bands[name] = per
    return RecordedStatistics(sp.value, seeds, seconds, whole_script, rms, bands)


def recorded_report(r: RecordedStatistics) -> str:
    lines = [f"recorded refueling runs in the shared field ({r.spectrum}, severity 4, {r.seeds} seeds x "
             f"{r.seconds:g} s, {'the whole script' if r.whole_script else 'the receiver at observation'}): "
             "p, q, r against MIL-F-8785C, gusts against the point spectra"]
    for name in r.rms:
        lines.append(f"  {name}: " + ", ".join(f"sigma_{c} {rec:.4f} (handbook {hb:.4f}, {rec / hb:.3f})"
                                            for c, (rec, hb) in r.rms[name].items()))
        for c, rows in r.bands[name].items():
            lines.append(f"    {c}: " + " ".join(f"{lo:g}-{hi:g} Hz {x:.2f}" for lo, hi, x in rows))
    lines.append(f"  worst band: u, v, w {r.worst_band_error('uvw'):.3f}, p, q, r {r.worst_band_error('pqr'):.3f}; "
                 f"worst rms {r.worst_rms_error():.3f}")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
