"""Heat maps of a metric over two varied parameters (the ``[[plots]]`` of a sweep).

Cells are the mean of the metric over the completed rows at each (x, y)
pair, annotated with the value.  Rows that diverged or failed are left out of
the mean and marked: a cell with a diverged run gets a red cross, a cell with
a failed run (an exception, not a result) is hatched and says "failed" when
no run of it completed.  So a blank cell never hides a failure.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from jsbsim_wake.paper.figures import check_pyplot, require_pyplot
from jsbsim_wake.sweep.spec import PlotSpec, SweepSpec

__all__ = ["check_pyplot", "require_pyplot", "heatmap_grid", "write_heatmaps"]


def heatmap_grid(plot: PlotSpec, columns: dict[str, list[Any]]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(x values (nx,), y values (ny,), mean value (ny, nx) NaN where none,
    diverged mask (ny, nx), failed mask (ny, nx))."""
    xs = sorted({float(x) for x in columns[plot.x]})
    ys = sorted({float(y) for y in columns[plot.y]})
    total = np.zeros((len(ys), len(xs)))
    count = np.zeros((len(ys), len(xs)))
    diverged = np.zeros((len(ys), len(xs)), dtype=bool)
    failed = np.zeros((len(ys), len(xs)), dtype=bool)
    for x, y, value, status in zip(columns[plot.x], columns[plot.y], columns[plot.value],
                                   columns["status"]):
        i, j = ys.index(float(y)), xs.index(float(x))
        if status == "completed" and value is not None and math.isfinite(value):
            total[i, j] += value
            count[i, j] += 1
        elif status == "diverged":
            diverged[i, j] = True
        elif status == "failed":
            failed[i, j] = True
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return np.array(xs), np.array(ys), mean, diverged, failed


def write_heatmaps(spec: SweepSpec, columns: dict[str, list[Any]], out_dir: Path) -> list[Path]:
    plt = require_pyplot()
    from matplotlib.patches import Rectangle
    written = []
    for plot in spec.plots:
        xs, ys, mean, diverged, failed = heatmap_grid(plot, columns)
        fig, ax = plt.subplots(figsize=(1.0 + 0.75 * max(len(xs), 4), 1.2 + 0.6 * max(len(ys), 3)))
        masked = np.ma.masked_invalid(mean)
        im = ax.pcolormesh(_edges(xs), _edges(ys), masked, cmap="viridis", shading="flat")
        fig.colorbar(im, ax=ax, label=plot.value)
        cx, cy = xs, ys
        finite = mean[np.isfinite(mean)]
        mid = float(np.median(finite)) if finite.size else 0.0
        ex, ey = _edges(xs), _edges(ys)
        for i in range(len(ys)):
            for j in range(len(xs)):
                if failed[i, j]:
                    ax.add_patch(Rectangle((ex[j], ey[i]), ex[j + 1] - ex[j], ey[i + 1] - ey[i],
                                           fill=not math.isfinite(mean[i, j]), facecolor="0.85",
                                           edgecolor="0.3", hatch="///", linewidth=0.0))
                if math.isfinite(mean[i, j]):
                    ax.text(cx[j], cy[i], f"{mean[i, j]:.3g}", ha="center", va="center", fontsize=7,
                            color="white" if mean[i, j] < mid else "black")
                elif failed[i, j]:
                    ax.text(cx[j], cy[i], "failed", ha="center", va="center", fontsize=7,
                            color="black", backgroundcolor="white")
                if diverged[i, j]:
                    ax.text(cx[j], cy[i], "x", ha="center", va="center", color="red",
                            alpha=1.0 if not math.isfinite(mean[i, j]) else 0.6)
        ax.set_xlabel(plot.x)
        ax.set_ylabel(plot.y)
        notes = [n for n, m in (("hatched: failed run", failed), ("x: diverged run", diverged))
                 if m.any()]
        ax.set_title(f"{spec.name}: {plot.title}" + (f"\n({'; '.join(notes)})" if notes else ""),
                     fontsize=10)
        fig.tight_layout()
        path = Path(out_dir) / plot.file
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around the sorted centres ``v`` (midpoints; half a step beyond the ends)."""
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
