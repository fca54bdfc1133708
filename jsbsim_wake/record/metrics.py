"""Key numbers of a run (what ``jsbsim-wake inspect`` reports)."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.metrics.solo import Series, SoloReference, WindowStats, phase_table
from jsbsim_wake.record.reader import Run
from jsbsim_wake.record.topics import AircraftTopic

NOT_AVAILABLE = "n/a"


def _finite_max(values: np.ndarray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None


def _positions_ned_m(run: Run, name: str) -> np.ndarray:
    state = run.topic(name, AircraftTopic.STATE)
    return np.stack((state["n_m"], state["e_m"], state["d_m"]), axis=-1)


def separation_m(run: Run) -> dict[str, dict[str, float | None]]:
    """Min and max c.m. distance (m) of every pair of aircraft, over their common steps."""
    out: dict[str, dict[str, float | None]] = {}
    for a, b in itertools.combinations(run.names, 2):
        pa, pb = _positions_ned_m(run, a), _positions_ned_m(run, b)
        rows = min(len(pa), len(pb))
        dist = np.linalg.norm(pa[:rows] - pb[:rows], axis=-1)
        finite = dist[np.isfinite(dist)]
        out[f"{a}-{b}"] = {
            "min_m": float(finite.min()) if finite.size else None,
            "max_m": float(finite.max()) if finite.size else None,
        }
    return out


def peak_wind_mps(run: Run) -> dict[str, float | None]:
    """Peak magnitude of the effective wake wind |W| (m/s) felt by each aircraft."""
    out: dict[str, float | None] = {}
    for name in run.names:
        wake = run.topic(name, AircraftTopic.WAKE)
        w = np.stack((wake["wind_n_mps"], wake["wind_e_mps"], wake["wind_d_mps"]), axis=-1)
        out[name] = _finite_max(np.linalg.norm(w, axis=-1))
    return out


def peak_p_eff_rad_s(run: Run) -> dict[str, float | None]:
    """Peak |p_eff| (rad/s), the effective roll rate of the air, per aircraft."""
    return {name: _finite_max(np.abs(run.topic(name, AircraftTopic.WAKE)["p_eff_rad_s"])) for name in run.names}


def station_keeping_rms_m(run: Run) -> dict[str, dict[str, dict[str, float]]]:
    """RMS of actual minus commanded relative position (m) per trailer and script phase."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for name in run.names:
        ap = run.topic(name, AircraftTopic.AUTOPILOT)
        if not ap or ap["t_s"].size == 0:
            continue
        err = np.stack([ap[f"rel_{a}_m"] - ap[f"cmd_{a}_m"] for a in "xyz"], axis=-1)
        names = run.phase_names(name)
        per_phase: dict[str, dict[str, float]] = {}
        for phase in dict.fromkeys(ap["phase"].tolist()):
            mask = (ap["phase"] == phase) & np.isfinite(err).all(axis=-1)
            if not mask.any():
                continue
            e = err[mask]
            label = names[phase] if 0 <= phase < len(names) else str(phase)
            per_phase[label] = {
                "x_m": float(np.sqrt(np.mean(e[:, 0] ** 2))),
                "y_m": float(np.sqrt(np.mean(e[:, 1] ** 2))),
                "z_m": float(np.sqrt(np.mean(e[:, 2] ** 2))),
                "total_m": float(np.sqrt(np.mean(np.sum(e ** 2, axis=-1)))),
                "duration_s": float(mask.sum() / _rate_hz(run)),
            }
        out[name] = per_phase
    return out


def _rate_hz(run: Run) -> float:
    rate = float(run.metadata.get("record_rate_hz", "nan"))
    return rate if math.isfinite(rate) and rate > 0 else 1.0 / run.dt_s


def series(run: Run, name: str) -> Series:
    """The metric columns of one aircraft of a recorded run (:class:`~jsbsim_wake.metrics.solo.Series`).

    The state, wake and autopilot messages of one aircraft are written at the
    same steps; a cut-off recording is truncated to the rows every topic has.
    The solo topic, when the run flew a solo run, gives the series' solo
    columns row for row (NaN beyond the rows it has); without one (a calm-air
    run, a file written before solo runs) the constant reference applies.
    """
    state = run.topic(name, AircraftTopic.STATE)
    wake = run.topic(name, AircraftTopic.WAKE)
    ap = run.topic(name, AircraftTopic.AUTOPILOT)
    n = min([len(state.get("t_s", ()))] + [len(c["t_s"]) for c in (wake, ap) if c])
    nan = np.full(n, np.nan)
    if ap:
        err = np.linalg.norm(np.stack([ap[f"rel_{a}_m"][:n] - ap[f"cmd_{a}_m"][:n] for a in "xyz"], axis=-1),
                             axis=-1)
        phase = ap["phase"][:n].astype(float)
    else:
        err, phase = nan, np.full(n, -1.0)
    wind = (np.linalg.norm(np.stack([wake[f"wind_{a}_mps"][:n] for a in "ned"], axis=-1), axis=-1)
            if wake else nan)
    out = Series(t_s=state["t_s"][:n] if n else nan, phase=phase, thrust_n=state["thrust_n"][:n],
                 fuel_flow_kg_s=state["fuel_flow_kg_s"][:n], position_error_m=err, wake_wind_mps=wind,
                 p_eff_rad_s=wake["p_eff_rad_s"][:n] if wake else nan)
    solo = run.topic(name, AircraftTopic.SOLO)
    if not solo:
        return out
    k = min(n, solo["t_s"].size)
    if not np.allclose(solo["t_s"][:k], out.t_s[:k], rtol=0.0, atol=1e-6):
        raise InputError(f"{run.path}: /aircraft/{name}/solo does not hold the run's recorded steps")
    return out.with_solo(solo["thrust_n"], solo["fuel_flow_kg_s"])


def phase_tables(run: Run) -> dict[str, tuple[WindowStats, ...]]:
    """Per aircraft, the per-phase statistics of :func:`jsbsim_wake.metrics.solo.phase_table`."""
    dt = 1.0 / _rate_hz(run)
    return {name: phase_table(series(run, name), SoloReference.from_dict(run.solo_reference(name)),
                              run.phase_names(name), dt)
            for name in run.names}


def change_against_solo(run: Run) -> dict[str, Any] | str:
    """Per aircraft with a solo reference, per phase: mean thrust and fuel flow and the change (%) with its ±.

    ``solo``: the constant reference (one step after the trim); ``solo_run``:
    what the changes are measured against (the solo run, or that constant);
    ``phases``: :class:`~jsbsim_wake.metrics.solo.WindowStats` fields.  "n/a"
    when the file holds neither a solo reference nor a solo run.
    """
    out: dict[str, Any] = {}
    for name, table in phase_tables(run).items():
        reference = SoloReference.from_dict(run.solo_reference(name))
        if reference is None and not run.topic(name, AircraftTopic.SOLO):
            continue
        out[name] = {"solo": reference.as_dict() if reference is not None else {},
                     "solo_run": solo_text(run),
                     "phases": [r.as_dict() for r in table]}
    return out or NOT_AVAILABLE


def solo_text(run: Run) -> str:
    """What the file's "against solo" is measured against: the run's own line, or (a file cut off or
    written before solo runs were recorded) what its topics show."""
    if run.solo_run:
        return run.solo_run
    if any(run.topic(name, AircraftTopic.SOLO) for name in run.names):
        return "flown again, wake off, same seed and air (the file's solo topics)"
    return "constant (one step after the trim, wake off)"


def run_metrics(run: Run) -> dict[str, Any]:
    """All metrics of :mod:`inspect <jsbsim_wake.cli.inspect>`, JSON-ready (None for undefined)."""
    separations = separation_m(run)
    mins = [v["min_m"] for v in separations.values() if v["min_m"] is not None]
    maxs = [v["max_m"] for v in separations.values() if v["max_m"] is not None]
    return {
        "min_separation_m": min(mins) if mins else None,
        "max_separation_m": max(maxs) if maxs else None,
        "separation_m": separations,
        "peak_wind_mps": peak_wind_mps(run),
        "peak_p_eff_rad_s": peak_p_eff_rad_s(run),
        "station_keeping_rms_m": station_keeping_rms_m(run),
        "change_against_solo": change_against_solo(run),
    }
