"""Severity statistics of an encounter Monte Carlo: percentiles and exceedance against separation.

From a dynamic sweep whose metrics include severity kinds
(:data:`~jsbsim_wake.sweep.metrics.SEVERITY_KINDS`) and one of whose varied
parameters is a separation (a name ending ``separation_nm`` or
``separation_s``), :func:`encounter_statistics` groups the completed runs by
separation and gives, per separation and per figure, the 50th, 95th and 99th
percentiles (numpy's linear interpolation between order statistics) and,
for the figures that have a threshold (:class:`~jsbsim_wake.metrics.severity.SeverityThresholds`
defaults: RCR 0.2, bank 45 deg, incremental load factor 0.5 g), the
probability of exceeding it: the fraction of the group's runs above it, with
its binomial standard error sqrt(p (1 - p) / n).  :func:`write_encounter_statistics`
writes ``encounter_statistics.csv`` and ``.json`` (and the percentile and
exceedance plots when matplotlib is there) beside the results table.

The percentiles of a few dozen runs per separation are rough, the 99th above
all: it needs about a hundred runs per group before it is an order statistic
at all.  These are the model's numbers, not a certified separation standard.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jsbsim_wake.metrics.severity import SeverityThresholds
from jsbsim_wake.sweep.metrics import SEVERITY_KINDS

PERCENTILES = (50, 95, 99)


def separation_parameter(parameters: Sequence[str]) -> str | None:
    """The varied parameter that is a separation, or None."""
    found = [p for p in parameters if p.endswith("separation_nm") or p.endswith("separation_s")]
    return found[0] if found else None


def _thresholds(t: SeverityThresholds) -> dict[str, float]:
    out = {"peak_rcr": t.rcr, "peak_bank_rad": t.bank_rad, "peak_delta_n_z": t.delta_n_z_g}
    if t.roll_rate_rad_s is not None:
        out["peak_roll_rate_rad_s"] = t.roll_rate_rad_s
    if t.altitude_loss_m is not None:
        out["altitude_loss_m"] = t.altitude_loss_m
    return out


def encounter_statistics(columns: Mapping[str, Sequence[Any]], separation: str, figures: Mapping[str, str],
                         thresholds: SeverityThresholds = SeverityThresholds(),
                         by: Sequence[str] = ()) -> list[dict[str, Any]]:
    """One row per separation value (ascending) within each group of the ``by`` columns (e.g. the
    aircraft types of a pairwise sweep; first-seen order): the ``by`` values, ``separation``, ``runs``,
    and per metric column ``<name>_p50/_p95/_p99`` and, where it has a threshold, ``<name>_p_exceed``
    and ``<name>_p_exceed_se``.

    ``figures``: metric column name -> its severity kind.  Only completed runs count.
    """
    status = np.asarray(columns["status"], dtype=object)
    sep = np.asarray(columns[separation], dtype=float)
    ok = status == "completed"
    limits = _thresholds(thresholds)
    keys = [np.asarray(columns[b], dtype=object) for b in by]
    groups = list(dict.fromkeys(zip(*(k[ok].tolist() for k in keys)))) if by else [()]
    rows = []
    for group, s in ((g, s) for g in groups for s in sorted(set(sep[ok].tolist()))):
        mask = ok & (sep == s)
        for k, value in zip(keys, group):
            mask &= k == value
        if not mask.any():
            continue
        row: dict[str, Any] = {**dict(zip(by, group)), "separation": s, "runs": int(mask.sum())}
        for name, kind in figures.items():
            x = np.asarray(columns[name], dtype=float)[mask]
            x = x[np.isfinite(x)]
            for q in PERCENTILES:
                row[f"{name}_p{q}"] = float(np.percentile(x, q)) if x.size else math.nan
            if kind in limits and x.size:
                p = float(np.mean(x > limits[kind]))
                row[f"{name}_p_exceed"] = p
                row[f"{name}_p_exceed_se"] = math.sqrt(p * (1.0 - p) / x.size)
        rows.append(row)
    return rows


def write_encounter_statistics(spec, columns: Mapping[str, Sequence[Any]], out_dir: Path) -> list[Path]:
    """The statistics files of a sweep (none when it is not an encounter Monte Carlo)."""
    separation = separation_parameter(spec.parameters)
    figures = {m.name: m.kind.value for m in getattr(spec, "metrics", ()) if m.kind.value in SEVERITY_KINDS}
    if separation is None or not figures:
        return []
    from jsbsim_wake.sweep.pairwise import FOLLOWER, GENERATOR

    by = [p for p in (GENERATOR, FOLLOWER) if p in spec.parameters]
    rows = encounter_statistics(columns, separation, figures, by=by)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    csv_path, json_path = out_dir / "encounter_statistics.csv", out_dir / "encounter_statistics.json"
    lines = [",".join(keys)] + [",".join(r[k] if isinstance(r.get(k), str) else
                                         "" if not isinstance(r.get(k), (int, float)) or
                                         (isinstance(r.get(k), float) and math.isnan(r[k]))
                                         else repr(r[k]) for k in keys) for r in rows]
    csv_path.write_text("\n".join(lines) + "\n")
    json_path.write_text(json.dumps({"separation_parameter": separation, "groups": by, "percentiles": list(PERCENTILES),
                                     "thresholds": SeverityThresholds().as_dict(), "rows": rows},
                                    indent=1, allow_nan=False, default=lambda x: None).replace("NaN", "null"))
    files = [csv_path, json_path]
    if by:       # a pairwise sweep: its figures are the table's (jsbsim_wake.sweep.pairwise), no plots per pair
        return files
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return files
    sep = [r["separation"] for r in rows]
    for name in figures:
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        for q in PERCENTILES:
            a.plot(sep, [r[f"{name}_p{q}"] for r in rows], marker="o", label=f"p{q}")
        a.set_xlabel(separation)
        a.set_ylabel(name)
        a.legend()
        if f"{name}_p_exceed" in rows[0]:
            b.errorbar(sep, [r[f"{name}_p_exceed"] for r in rows], yerr=[r[f"{name}_p_exceed_se"] for r in rows],
                       marker="o")
            b.set_xlabel(separation)
            b.set_ylabel(f"P({name} > threshold)")
        else:
            b.set_visible(False)
        fig.tight_layout()
        path = out_dir / f"encounter_{name}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        files.append(path)
    return files


__all__ = ["PERCENTILES", "encounter_statistics", "separation_parameter", "write_encounter_statistics"]
