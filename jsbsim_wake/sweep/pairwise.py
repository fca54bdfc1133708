"""Pairwise separation table of an encounter Monte Carlo: generators x followers, in the spirit of RECAT.

From a dynamic sweep that varies ``generator_type``, ``follower_type`` (the
shortcuts of :mod:`jsbsim_wake.sweep.params`) and a separation, and measures a
``peak_rcr`` metric, :func:`pairwise_separations` gives per (generator, follower)
the separation beyond which the ``percentile``-th percentile of the peak RCR
stays below its threshold (:class:`~jsbsim_wake.metrics.severity.SeverityThresholds`
``rcr``, default 0.2):

* the percentile is taken over the completed runs of each (pair, separation)
  cell (numpy's linear interpolation between order statistics: with fewer
  than 100 runs a cell's 99th percentile is an interpolation towards its
  largest value, not an order statistic of its own);
* the answer is the smallest grid separation s* at which the percentile is
  below the threshold *and stays below at every larger grid separation*,
  refined by linear interpolation between s* and the grid separation before
  it (where the percentile was at or above the threshold): ``separation``;
  ``bracket`` is that pair of grid separations;
* ``status``: ``"found"``, ``"below everywhere"`` (already below at the
  smallest separation flown: ``separation`` is that one, an upper bound) or
  ``"above everywhere"`` (never below: ``separation`` NaN, more than the
  largest flown).

This is the model's answer (JSBSim's stock models, the paper's coupling, the
path wake's transport and decay, one set of draws); it is **not a certified
separation standard**, and no RECAT category is derived from it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jsbsim_wake.metrics.severity import SeverityThresholds

GENERATOR, FOLLOWER = "generator_type", "follower_type"


class Status:
    FOUND = "found"
    BELOW = "below everywhere"
    ABOVE = "above everywhere"


def _crossing(seps: list[float], values: list[float], threshold: float) -> tuple[float, tuple[float, float], str]:
    """(separation, bracket, status) of one pair from its percentile per grid separation (ascending)."""
    below = [v < threshold for v in values]
    k = len(seps)
    while k > 0 and below[k - 1]:
        k -= 1                   # seps[k:] are all below; seps[k - 1] (if any) is not
    if k == len(seps):
        return math.nan, (seps[-1], math.inf), Status.ABOVE
    if k == 0:
        return seps[0], (-math.inf, seps[0]), Status.BELOW
    s0, s1, v0, v1 = seps[k - 1], seps[k], values[k - 1], values[k]
    s = s1 if v0 == v1 else s0 + (v0 - threshold) / (v0 - v1) * (s1 - s0)
    return float(s), (s0, s1), Status.FOUND


def pairwise_separations(columns: Mapping[str, Sequence[Any]], separation: str, rcr_column: str,
                         threshold: float = SeverityThresholds().rcr, percentile: float = 99.0
                         ) -> list[dict[str, Any]]:
    """One row per (generator, follower) in first-seen order: the module docstring's separation,
    ``bracket``, ``status``, the fewest runs of any of its cells (``min_runs``), and per grid
    separation the percentile (``percentiles``: separation -> value)."""
    status = np.asarray(columns["status"], dtype=object)
    ok = status == "completed"
    gen = np.asarray(columns[GENERATOR], dtype=object)
    fol = np.asarray(columns[FOLLOWER], dtype=object)
    sep = np.asarray(columns[separation], dtype=float)
    rcr = np.asarray(columns[rcr_column], dtype=float)
    rows = []
    for g, f in dict.fromkeys(zip(gen.tolist(), fol.tolist())):
        pair = (gen == g) & (fol == f)
        seps, values, counts = [], [], []
        for s in sorted(set(sep[pair].tolist())):
            x = rcr[pair & ok & (sep == s)]
            x = x[np.isfinite(x)]
            counts.append(int(x.size))
            if x.size:
                seps.append(s)
                values.append(float(np.percentile(x, percentile)))
        if not seps:
            continue
        s, bracket, st = _crossing(seps, values, threshold)
        rows.append({"generator": g, "follower": f, "separation": s, "bracket": list(bracket), "status": st,
                     "min_runs": min(counts), "percentiles": dict(zip(seps, values))})
    return rows


def _cell(row: dict[str, Any]) -> str:
    if row["status"] == Status.ABOVE:
        return f"> {row['bracket'][0]:g}"
    if row["status"] == Status.BELOW:
        return f"<= {row['separation']:g}"
    return f"{row['separation']:.2f}"


def table_text(rows: Sequence[dict[str, Any]], unit: str) -> str:
    """A Markdown table, generators as rows and followers as columns."""
    gens = list(dict.fromkeys(r["generator"] for r in rows))
    fols = list(dict.fromkeys(r["follower"] for r in rows))
    by = {(r["generator"], r["follower"]): r for r in rows}
    lines = ["| generator \\ follower | " + " | ".join(fols) + " |", "|---" * (len(fols) + 1) + "|"]
    for g in gens:
        lines.append(f"| {g} | " + " | ".join(_cell(by[g, f]) if (g, f) in by else "" for f in fols) + " |")
    return "\n".join(lines) + f"\n\n(separation in {unit}; not a certified separation standard)\n"


def write_pairwise_separations(spec, columns: Mapping[str, Sequence[Any]], out_dir: Path) -> list[Path]:
    """``pairwise_separation.json``, ``.csv`` and ``.md`` beside the results (none unless the sweep
    varies both aircraft types and a separation and measures a ``peak_rcr`` metric)."""
    from jsbsim_wake.sweep.encounter_stats import separation_parameter

    parameters = list(spec.parameters)
    separation = separation_parameter(parameters)
    rcr = [m.name for m in getattr(spec, "metrics", ()) if m.kind.value == "peak_rcr"]
    if separation is None or not rcr or GENERATOR not in parameters or FOLLOWER not in parameters:
        return []
    threshold = SeverityThresholds().rcr
    rows = pairwise_separations(columns, separation, rcr[0], threshold)
    unit = "NM" if separation.endswith("separation_nm") else "s"
    json_path, csv_path, md_path = (out_dir / f"pairwise_separation.{x}" for x in ("json", "csv", "md"))
    clean = lambda x: None if isinstance(x, float) and not math.isfinite(x) else x  # noqa: E731
    json_path.write_text(json.dumps({
        "separation_parameter": separation, "unit": unit, "percentile": 99.0, "rcr_threshold": threshold,
        "metric": rcr[0], "certified": False,
        "rows": [{**r, "separation": clean(r["separation"]), "bracket": [clean(b) for b in r["bracket"]],
                  "percentiles": {repr(k): v for k, v in r["percentiles"].items()}} for r in rows]}, indent=1))
    lines = ["generator,follower,separation,bracket_lo,bracket_hi,status,min_runs"]
    lines += [",".join((r["generator"], r["follower"], "" if math.isnan(r["separation"]) else repr(r["separation"]),
                        *("" if not math.isfinite(b) else repr(b) for b in r["bracket"]), r["status"],
                        str(r["min_runs"]))) for r in rows]
    csv_path.write_text("\n".join(lines) + "\n")
    md_path.write_text(table_text(rows, unit))
    return [json_path, csv_path, md_path]


__all__ = ["FOLLOWER", "GENERATOR", "Status", "pairwise_separations", "table_text", "write_pairwise_separations"]
