"""``jsbsim-wake inspect RUN.mcap [--json]``: what a run file holds and its key metrics."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from jsbsim_wake.metrics.solo import format_table
from jsbsim_wake.record.metrics import NOT_AVAILABLE, phase_tables, run_metrics, solo_text
from jsbsim_wake.record.reader import Run, load_run
from jsbsim_wake.record import severity as sev
from jsbsim_wake.sim.summary import user_code_lines


def _clean(value: Any) -> Any:
    """Replace non-finite floats by None so the output is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


#: ages at which ``inspect`` reports each generator's circulation, s
REPORT_AGES_S = (30.0, 60.0, 120.0, 180.0)


def wake_vortices(run: Run) -> dict[str, Any]:
    """Each generator's Gamma0, b0, w0 and Gamma at :data:`REPORT_AGES_S` of age, from its last
    ``/aircraft/<name>/vortices`` message (path mode; {} otherwise).

    Gamma0 and b0 are the circulation and the tip spacing at age 0 (the generator now), w0 =
    Gamma0 / (2 pi b0); Gamma at an age is the recorded one there (linear between samples; None
    beyond the oldest node kept)."""
    import numpy as np
    out: dict[str, Any] = {}
    for name, messages in run.vortices.items():
        t_s, f = messages[-1]
        if f["age_s"].size == 0:
            continue
        gamma0 = float(f["gamma_right_m2_s"][0])
        b0 = math.dist((f["right_n_m"][0], f["right_e_m"][0], f["right_d_m"][0]),
                       (f["left_n_m"][0], f["left_e_m"][0], f["left_d_m"][0]))
        ages = f["age_s"]
        gamma = 0.5 * (f["gamma_right_m2_s"] + f["gamma_left_m2_s"])
        at = {f"{a:g}": (float(np.interp(a, ages, gamma)) if a <= ages[-1] + 1e-9 else None)
              for a in REPORT_AGES_S}
        out[name] = {"t_s": t_s, "gamma0_m2_s": gamma0, "b0_m": b0,
                     "w0_mps": gamma0 / (2.0 * math.pi * b0) if b0 > 0 else None,
                     "oldest_age_s": float(ages[-1]), "gamma_at_age_m2_s": at}
    return out


def _encounters(run: Run) -> list:
    """The run's encounters recomputed from its states, when it recorded its followers' roll authority."""
    authorities = sev.recorded_authorities(run)
    if not authorities or not run.rows:
        return []
    return sev.recompute_severity(run, authorities=authorities, thresholds=sev.recorded_thresholds(run),
                                  followers=[n for n in run.names if n in authorities])


def summary(run: Run) -> dict[str, Any]:
    """The ``--json`` document (``severity`` only for runs that recorded their followers' roll authority)."""
    doc = {
        "scenario": run.scenario_name,
        "duration_s": run.duration_s,
        "complete": run.complete,
        "aircraft": list(run.names),
        "topics": run.counts,
        "metrics": run_metrics(run),
        "user_code": run.user_code,
        "wake_vortices": wake_vortices(run),
    }
    encounters = _encounters(run)
    if encounters:
        doc["severity"] = sev.summary_rows(encounters)
    return _clean(doc)


def _fmt(value: float | None, unit: str, digits: int = 2) -> str:
    return NOT_AVAILABLE if value is None else f"{value:.{digits}f} {unit}"


def _text(run: Run, doc: dict[str, Any]) -> str:
    m = doc["metrics"]
    state = "complete" if run.complete else "INCOMPLETE"
    status = f" ({run.status})" if run.status else " (no final status: the recording was cut off)"
    lines = [
        f"{run.path}: scenario '{doc['scenario']}', coupling {run.metadata.get('coupling_model', '?')}, "
        f"{doc['duration_s']:.2f} s simulated, {state}{status}",
        *([] if run.rows else ["no steps recorded: the run stopped before its first step"]),
        "aircraft: " + ", ".join(
            f"{n} ({r}{'' if k < 0 else ' of ' + run.names[k]})"
            for n, r, k in zip(run.names, run.roles, run.leader_index)),
        *[f"flown by user code: {line}" for line in user_code_lines(doc["user_code"], run.steps)],
        "topics:",
        *[f"  {topic:<32} {count:>8}" for topic, count in doc["topics"].items()],
        "metrics:",
    ]
    for pair, sep in m["separation_m"].items():
        lines.append(f"  separation {pair}: min {_fmt(sep['min_m'], 'm')}, max {_fmt(sep['max_m'], 'm')}")
    lines.append("  peak |W|: " + ", ".join(f"{n} {_fmt(v, 'm/s', 3)}" for n, v in m["peak_wind_mps"].items()))
    lines.append("  peak |p_eff|: " + ", ".join(
        f"{n} {_fmt(v, 'rad/s', 4)}" for n, v in m["peak_p_eff_rad_s"].items()))
    for name, phases in m["station_keeping_rms_m"].items():
        for phase, rms in phases.items():
            lines.append(
                f"  station keeping RMS {name} '{phase}': {rms['total_m']:.3f} m "
                f"(x {rms['x_m']:.3f}, y {rms['y_m']:.3f}, z {rms['z_m']:.3f}) over {rms['duration_s']:.2f} s")
    for name, w in doc.get("wake_vortices", {}).items():
        ages = ", ".join(f"{a} s {_fmt(g, 'm^2/s', 1)}" for a, g in w["gamma_at_age_m2_s"].items())
        lines.append(f"  wake of {name} (t = {w['t_s']:.1f} s): Gamma0 {_fmt(w['gamma0_m2_s'], 'm^2/s', 1)}, "
                     f"b0 {_fmt(w['b0_m'], 'm')}, w0 {_fmt(w['w0_mps'], 'm/s', 3)}; Gamma at age {ages} "
                     f"(oldest node {w['oldest_age_s']:.0f} s)")
    solo = m["change_against_solo"]
    if not run.rows:
        lines.append("  thrust / fuel flow against solo: no steps")
    elif solo == NOT_AVAILABLE:
        lines.append(f"  thrust / fuel flow against solo: {NOT_AVAILABLE}")
    else:
        lines.append(f"  solo: {solo_text(run)}")
        lines.append("  against solo, per phase, ± one standard error (constant reference: " + "; ".join(
            f"{name}: thrust {e['solo']['thrust_n']:.4g} N"
            + (f", fuel {e['solo']['fuel_flow_kg_s']:.4g} kg/s" if "fuel_flow_kg_s" in e["solo"] else "")
            for name, e in solo.items() if "thrust_n" in e["solo"]) + "):")
        lines += ["    " + line for line in format_table(phase_tables(run))]
    encounters = _encounters(run) if "severity" in doc else []
    if encounters:
        lines.append("  severity (recomputed from the recorded states):")
        lines += ["    " + line for line in sev.text_lines(encounters)]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    loaded = load_run(args.file)
    doc = summary(loaded)
    print(json.dumps(doc, indent=2) if args.json else _text(loaded, doc))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="summarise a recorded run (MCAP)",
                       description="Scenario, duration, completeness, topics and key metrics of a run file.")
    p.add_argument("file", metavar="RUN.mcap")
    p.add_argument("--json", action="store_true", help="print one JSON document instead of text")
    p.set_defaults(func=run)
