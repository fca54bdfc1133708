"""Path-mode wake: cost against straight mode side by side, and accuracy.

``python -m jsbsim_wake.bench.path [--plot PNG]``

* **cost** - one trimmed co-simulation of a scenario (default
  ``refueling-racetrack``, receiver in contact 28 m behind the tanker) is
  flown; at every step both strategies of the coupling stage run on the same
  sensed states, interleaved, into telemetry of their own:
  :func:`~jsbsim_wake.sim.couple.couple_straight` and
  :func:`~jsbsim_wake.sim.couple.couple_path` (history update, wake of every
  generator on every receiver, filaments) with a path wake of its own.  The
  path history is the scenario's (3 s by default).  Each call is timed alone
  and the medians are reported.
* **accuracy** - the compiled path kernel on the bench's final states against
  a fine reference: the same wake without merging, each half-line integrated
  with 2000 Gauss-Legendre points (250 panels of 8), every native segment
  summed in numpy.
* **plot** - a top view of the path wake in a turn (leader track, filaments,
  receiver), from a run of the scenario through its first turn.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from jsbsim_wake.bench.coupling import relative_error
from jsbsim_wake.physics.averaging import combine
from jsbsim_wake.physics.coupling import OUT_SIZE, Lines, Model
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.path_wake import (NearField, PathWakeConfig, Vertices, WakeHistory, gather_vertices,
                                           path_evaluate)
from jsbsim_wake.physics.vortex import core_parameters
from jsbsim_wake.scenario import WakeMode, load_scenario
from jsbsim_wake.sim.couple import PathWake, couple_path, couple_straight, lines_of, new_path_wake
from jsbsim_wake.sim.structures import StepParts, Tel, new_wake_out
from jsbsim_wake.telemetry import AC, PAIR


DEFAULT_SCENARIO = "refueling-racetrack"


@dataclass(frozen=True)
class PathBench:
    scenario: str
    history_s: float
    nodes_per_generator: int
    straight_us_per_step: float      #: the straight coupling stage (all pairs, their telemetry)
    path_us_per_step: float          #: the path coupling stage (history, all pairs, their telemetry)
    ratio: float                     #: path / straight
    evaluations_per_step: int        #: Biot-Savart field evaluations of the path kernel
    max_rel_error: float | None           #: path kernel against the fine reference (merging on); None: not measured
    max_rel_error_no_merge: float | None  #: the same with merging off (quadrature alone); None: not measured

    def as_dict(self) -> dict:
        """The fields, without the accuracy ones when they were not measured (strict JSON: no NaN)."""
        return {k: v for k, v in asdict(self).items() if v is not None}


def run(scenario: str = DEFAULT_SCENARIO, steps: int = 600, config: PathWakeConfig | None = None,
        accuracy: bool = True) -> PathBench:
    """Measure the two coupling strategies side by side (see the module docstring)."""
    from jsbsim_wake.sim.loop import StepLoop
    from jsbsim_wake.sim.run_summary import RunOptions
    sc = load_scenario(scenario)
    cfg = config or sc.wake_path
    # the loop flies straight mode; both strategies run beside it on its sensed states
    loop = StepLoop(replace(sc, wake=WakeMode.STRAIGHT), RunOptions(duration_s=(steps + 2) * sc.dt_s))
    if not loop.start():
        raise RuntimeError(f"bench: {sc.name} did not start: {loop.reason}")
    sim = loop.sim
    parts = sim.parts
    n = len(sim.vehicles)
    path, history = new_path_wake(cfg, n, sim.dt_s, parts.run.span_eff_m, sim.wind_ned_mps)
    tel = Tel(parts.tel.aircraft.copy(), parts.tel.pairs.copy(), parts.tel.filaments_ned_m.copy())
    wake = new_wake_out(n)

    def straight() -> None:
        couple_straight(parts.run, parts.frames, tel, parts.receivers, wake)

    def flown() -> None:
        couple_path(parts.run, parts.frames, tel, parts.receivers, wake, path)

    tel.aircraft[:] = parts.tel.aircraft
    straight()
    flown()      # compile / load caches; seeds the history
    t_straight, t_path, evals = [], [], []
    clock = time.perf_counter_ns
    for _ in range(steps):
        loop.act()             # the next step, sensed by the loop itself
        if loop.done:
            raise RuntimeError(f"bench: {sc.name} stopped: {loop.reason}")
        tel.aircraft[:] = parts.tel.aircraft
        t0 = clock()
        straight()
        t1 = clock()
        flown()
        t2 = clock()
        t_straight.append(t1 - t0)
        t_path.append(t2 - t1)
        evals.append(int(path.evaluations[0]))
    s_us = float(np.median(t_straight)) / 1e3
    p_us = float(np.median(t_path)) / 1e3
    err = err_nm = None
    if accuracy:
        err = kernel_error(parts, tel, path, history, cfg)
        err_nm = kernel_error(parts, tel, path, history, replace(cfg, merge_ratio=1e-9))
    loop.finish()
    return PathBench(scenario=sc.name, history_s=cfg.history_s,
                     nodes_per_generator=int(history.count.max()),
                     straight_us_per_step=s_us, path_us_per_step=p_us, ratio=p_us / s_us,
                     evaluations_per_step=int(np.median(evals)), max_rel_error=err,
                     max_rel_error_no_merge=err_nm)


# ----------------------------------------------------------------------------- accuracy

def _segment_velocity_np(A: np.ndarray, B: np.ndarray, gamma: np.ndarray, family: int, c: float,
                         P: np.ndarray) -> np.ndarray:
    """Regularised Biot-Savart of segments A->B (m, 3) at points P (n, 3), summed: (n, 3).

    Zero-length segments (a node just laid at the tips) contribute nothing."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _segment_velocity_sum(A, B, gamma, family, c, P)


def _segment_velocity_sum(A, B, gamma, family, c, P):
    r1 = P[:, None, :] - A[None]
    r2 = P[:, None, :] - B[None]
    cr = np.cross(r1, r2)
    cr2 = np.einsum("nmk,nmk->nm", cr, cr)
    r0 = (B - A)[None]
    L2 = np.einsum("nmk,nmk->nm", r0 + 0 * r1, r0 + 0 * r1)
    n1 = np.linalg.norm(r1, axis=2)
    n2 = np.linalg.norm(r2, axis=2)
    K = np.einsum("nmk,nmk->nm", r0 + 0 * r1, r1 / n1[..., None] - r2 / n2[..., None])
    if family == 0 or c <= 0:
        fac = 1.0 / (cr2 + c * L2)
    else:
        fac = -np.expm1(-cr2 / (L2 * c)) / cr2
    s = gamma[None] / (4 * math.pi) * fac * K
    return np.nansum(s[..., None] * cr, axis=1)


def reference_outputs(vertices: Vertices, near_field: NearField, R_b_from_local: np.ndarray, lines: Lines,
                      model: Model, panels: int = 250) -> np.ndarray:
    """The 12 outputs of the lifting-line path wake (receiver at the origin) by brute force."""
    I0, I1 = reference_integrals(vertices, near_field, R_b_from_local, lines.segments_b, model, panels)
    out = np.empty(OUT_SIZE)
    combine(I0, I1, lines.w_alpha, lines.w_beta, lines.lengths_m, model.rate_terms, out)
    return out


def reference_integrals(vertices: Vertices, near_field: NearField, R_b_from_local: np.ndarray,
                        segments_b: np.ndarray, model: Model, panels: int = 250
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Half-line integrals I0, I1 (6, 3), receiver body axes, m/s, by brute force: every
    native segment of the unmerged wake (``vertices``, receiver c.m. at the local origin),
    ``panels`` panels of 8 Gauss-Legendre points per half-line."""
    verts, age, gamma0, gamma = vertices
    if near_field is not NearField.LIFTING_LINE:
        raise ValueError("the reference covers the lifting-line near field")
    # vortex age at the receiver, as the kernel defines it
    best, tau, g0 = np.inf, 0.0, gamma0[0]
    for f in range(2):
        A, B = verts[:-1, f], verts[1:, f]
        d = B - A
        dd = np.einsum("mk,mk->m", d, d)
        t = np.clip(np.einsum("mk,mk->m", -A, d) / np.where(dd > 0, dd, 1.0), 0, 1)
        dist = np.linalg.norm(A + t[:, None] * d, axis=1)
        j = int(np.argmin(dist))
        if dist[j] < best:
            best = dist[j]
            tau = age[j] + t[j] * (age[j + 1] - age[j])
            g0 = gamma0[j] + t[j] * (gamma0[j + 1] - gamma0[j])
    fam, _, c = core_parameters(model.model_code, model.core_coefficient, model.viscosity_m2_s, tau, g0)
    g_seg = 0.5 * (gamma[:-1] + gamma[1:])
    As = np.concatenate([verts[:-1, 0], verts[1:, 1], verts[:1, 1]])
    Bs = np.concatenate([verts[1:, 0], verts[:-1, 1], verts[:1, 0]])
    Gs = np.concatenate([g_seg, g_seg, gamma[:1]])
    xg, wg = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0.0, 1.0, panels + 1)
    s = ((edges[:-1, None] + edges[1:, None]) / 2 + (edges[1:, None] - edges[:-1, None]) / 2 * xg).ravel()
    w = ((edges[1:, None] - edges[:-1, None]) / 2 * wg).ravel()
    I0, I1 = np.zeros((6, 3)), np.zeros((6, 3))
    for q in range(6):
        p0 = R_b_from_local.T @ segments_b[q, 0]
        e = R_b_from_local.T @ (segments_b[q, 1] - segments_b[q, 0])
        P = p0[None] + s[:, None] * e[None]
        u = _segment_velocity_np(As, Bs, Gs, fam, c, P)
        I0[q] = R_b_from_local @ (w @ u)
        I1[q] = R_b_from_local @ ((w * s) @ u)
    return I0, I1


def kernel_error(parts: StepParts, tel: Tel, path: PathWake, history: WakeHistory, cfg: PathWakeConfig) -> float:
    """Worst relative error (wind, gradients, rates groups) of the path kernel with ``cfg``'s merging,
    every pair coupled in ``tel``, against :func:`reference_outputs`."""
    frames, run, receivers, rows = parts.frames, parts.run, parts.receivers, tel.aircraft
    worst = 0.0
    vertices = Vertices.empty(history.capacity + 1)
    n = rows.shape[0]
    for i in range(n):
        for k in range(n):
            if i == k or not np.isfinite(tel.pairs[i, k, PAIR.TAU_S]):
                continue
            tips_w = frames.ecef_m[k] + run.tips_b[k] @ frames.R_b_from_ecef[k]
            nv = gather_vertices(path.nodes, k, rows[k, AC.T_S], tips_w, rows[k, AC.GAMMA_M2_S],
                                 frames.R_ned_from_ecef[i], frames.ecef_m[i], vertices)
            R_bi = frames.R_b_from_ned[i]
            out, diag = np.empty(OUT_SIZE), np.empty(4)
            lines = lines_of(receivers, i)
            path_evaluate(np.zeros(3), R_bi, lines, receivers.model, vertices, nv, cfg.options(),
                          np.array([1.0, 0.0, 0.0]), out, diag)
            used = Vertices(*(a[:nv] for a in vertices))
            ref = reference_outputs(used, cfg.near_field, R_bi, lines, receivers.model)
            worst = max(worst, relative_error(out, ref))
    return worst


# ----------------------------------------------------------------------------- plot

def plot_turn(out_png: Path, scenario: str = "refueling-racetrack", t_end_s: float = 75.0) -> Path:
    """Top view of the path wake in the scenario's first turn, at t_end_s (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsbsim_wake.sim.loop import StepLoop
    from jsbsim_wake.sim.run_summary import RunOptions
    sc = load_scenario(scenario)
    loop = StepLoop(replace(sc, wake=WakeMode.PATH), RunOptions(duration_s=t_end_s))
    track: list[np.ndarray] = []
    sim = loop.sim
    if loop.start():
        while not loop.done:           # record the tracks as the run goes
            track.append(sim.telemetry.aircraft[:, AC.N_M:AC.D_M + 1].copy())
            loop.act()
    summary = loop.finish()
    tel = sim.telemetry
    tr = np.array(track)
    h = sim.history
    lead = 0
    n = int(h.count[lead])
    idx = [(int(h.head[lead]) - q) % h.capacity for q in range(n)]
    nodes_ned = (h.pos_w[lead, idx] - sim.origin_ecef_m) @ sim.R_ned0_from_ecef.T
    from jsbsim_wake.physics.geometry import effective_tips_b
    row = tel.aircraft[lead]
    p_lead = row[AC.N_M:AC.D_M + 1]
    R_lead = R_b_from_ned(*row[AC.PHI_RAD:AC.PSI_RAD + 1])
    tips_now = p_lead + effective_tips_b(sim.vehicles[lead].geometry) @ R_lead
    # the tanker's course (ground track = air path, no wind): the straight-mode
    # filaments run along its velocity, which in the turn is yawed from its heading
    course = math.atan2(row[AC.VE_MPS], row[AC.VN_MPS])
    c, s = math.cos(course), math.sin(course)

    def heading_frame(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = np.asarray(p)[..., :2] - p_lead[:2]
        return -(c * d[..., 0] + s * d[..., 1]), -s * d[..., 0] + c * d[..., 1]

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 6.5), gridspec_kw={"width_ratios": [1.6, 1]})
    recent = tr[-int(round(sim.path_config.history_s / sim.dt_s)) - 1:]
    L = 0.0
    for f, colr, name in ((0, "tab:red", "right"), (1, "tab:blue", "left")):
        fil = np.vstack([tips_now[f][None], nodes_ned[:, f]])        # live segment + nodes
        xb, yr = heading_frame(fil)
        ax.plot(xb, yr, ".-", color=colr, ms=3, lw=1.0, label=f"{name} filament, path mode")
        L = max(L, float(xb.max()))
        xt, yt = heading_frame(tips_now[f])
        ax.plot([xt, L], [yt, yt], color=colr, lw=0.8, ls=":",
                label=f"{name} filament, straight mode" if f == 0 else None)
        ax2.plot(fil[:, 1], fil[:, 0], ".-", color=colr, ms=3, lw=1.0)
        d = np.array([c, s])
        ax2.plot([tips_now[f][1], tips_now[f][1] - L * d[1]], [tips_now[f][0], tips_now[f][0] - L * d[0]],
                 color=colr, lw=0.8, ls=":")
    for arr, colr, ls, name in ((recent[:, 0], "0.4", "-", "tanker c.m. track, last 3 s"),
                                (recent[:, 1], "tab:green", "--", "receiver c.m. track, last 3 s")):
        xb, yr = heading_frame(arr)
        ax.plot(xb, yr, color=colr, lw=1.0, ls=ls, label=name)
        ax2.plot(arr[:, 1], arr[:, 0], color=colr, lw=1.0, ls=ls)
    rx = tel.aircraft[1, AC.N_M:AC.D_M + 1]
    xr, yr_ = heading_frame(rx)
    ax.plot([0.0], [0.0], "k^", ms=9, label="tanker")
    ax.plot([xr], [yr_], "s", color="tab:green", ms=8, label="receiver")
    ax.set_xlabel("distance behind the tanker along its course, m")
    ax.set_ylabel("right of the tanker's course, m (scale stretched)")
    ax.invert_yaxis()      # looking down with north up and heading to the left: right is down
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(f"{sc.name}, t = {tel.t_s:.1f} s, 30 s into a 1.5 deg/s right turn: "
                 f"the wake bends away from the tangent", fontsize=10)
    ax2.plot(p_lead[1], p_lead[0], "k^", ms=9)
    ax2.plot(rx[1], rx[0], "s", color="tab:green", ms=8)
    ax2.set_xlim(rx[1] - 50, rx[1] + 50)
    ax2.set_ylim(rx[0] - 50, rx[0] + 50)
    ax2.set_aspect("equal")
    ax2.grid(alpha=0.3)
    ax2.set_xlabel("east of origin, m")
    ax2.set_ylabel("north of origin, m")
    ax2.set_title("top view, true scale, 100 m around the receiver", fontsize=10)
    p_eff = tel.aircraft[1, AC.P_EFF_RAD_S]
    beta = math.degrees((row[AC.PSI_RAD] - course + math.pi) % (2 * math.pi) - math.pi)
    fig.suptitle(f"path-mode wake in a turn (run {summary.reason}); receiver in contact, "
                 f"p_eff = {p_eff:+.4f} rad/s, vortex age {tel.pairs[1, 0, 0]:.2f} s; "
                 f"tanker heading - course = {beta:+.1f} deg")
    fig.tight_layout()
    out_png = Path(out_png)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    return out_png


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m jsbsim_wake.bench.path", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="refueling-racetrack")
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-accuracy", action="store_true")
    ap.add_argument("--plot", type=Path, help="also write the top-view PNG of the wake in a turn")
    args = ap.parse_args(argv)
    r = run(args.scenario, args.steps, accuracy=not args.no_accuracy)
    if args.json:
        print(json.dumps(r.as_dict(), indent=2))
    else:
        print(format_text(r))
    if args.plot:
        print(f"plot: {plot_turn(args.plot, args.scenario)}")
    return 0


def format_text(r: PathBench) -> str:
    return "\n".join([
        f"path-mode wake, scenario {r.scenario!r}, {r.history_s:g} s of history "
        f"({r.nodes_per_generator} nodes per generator); medians over the steps",
        f"  coupling, straight (paper filaments)  {r.straight_us_per_step:8.2f} us/step",
        f"  coupling, path                        {r.path_us_per_step:8.2f} us/step   ratio {r.ratio:.2f}"
        f"   ({r.evaluations_per_step} field evaluations/step)",
        f"  kernel vs fine reference           " + ("not measured (--no-accuracy)" if r.max_rel_error is None else
                                                     f"{r.max_rel_error:.2e} (merging off: {r.max_rel_error_no_merge:.2e})")])


if __name__ == "__main__":
    raise SystemExit(main())
