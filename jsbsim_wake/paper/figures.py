"""The plots of Figs. 10-17 (model predictions only; the paper's tunnel data
are not available as numbers).  matplotlib is imported when called.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from jsbsim_wake.errors import InputError
from jsbsim_wake.paper.buildup import RateUnits
from jsbsim_wake.paper.results import POINTWISE_Y_OVER_B, VERTICAL_HELD_Y_OVER_B, Reproduction
from jsbsim_wake.paper.tables import I_CD, I_CL, I_CM, I_CN, I_CROLL, I_CS
from jsbsim_wake.paper.tunnel import Line, Sweep

LATERAL_LABEL = "lateral spacing y/b (trail right of leader, z = 0, 2b behind)"
VERTICAL_LABEL = f"vertical spacing z/b (trail below leader, y/b = {VERTICAL_HELD_Y_OVER_B})"
COEFF_LABELS = {I_CL: r"$\Delta C_L$", I_CD: r"$\Delta C_D$", I_CS: r"$\Delta C_S$",
                I_CROLL: r"$\Delta C_l$ (roll, + right wing down)",
                I_CM: r"$\Delta C_m$ (pitch, + nose up)", I_CN: r"$\Delta C_n$"}
STYLES = {1: ("C0", "--"), 2: ("C1", "-"), 3: ("C2", "--"), 4: ("C3", "-"),
          5: ("C4", "-."), 6: ("C5", ":")}


def check_pyplot() -> None:
    """InputError unless matplotlib is installed, without importing it (cheap: a check before work)."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        raise InputError("matplotlib: not installed (pip install 'jsbsim-wake[plot]')")


def require_pyplot():
    """matplotlib.pyplot on the Agg backend; InputError (see :func:`check_pyplot`) when it is missing."""
    check_pyplot()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _curves(ax, sweeps: Sequence[Sweep], index: int, label_suffix: str = "") -> None:
    for s in sweeps:
        color, ls = STYLES[s.case.number]
        ax.plot(s.spacing_over_b, s.increments[:, index], color=color, ls=ls, lw=1.6,
                label=s.case.label + label_suffix)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.grid(alpha=0.3)


def _pair_figure(plt, lateral: Sequence[Sweep], vertical: Sequence[Sweep], index: int, title: str):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    _curves(axes[0], lateral, index)
    _curves(axes[1], vertical, index)
    axes[0].set_xlabel(LATERAL_LABEL)
    axes[1].set_xlabel(VERTICAL_LABEL)
    for ax in axes:
        ax.set_ylabel(COEFF_LABELS[index])
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    return fig


def _rates_figure(plt, rep: Reproduction):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    for k, name in enumerate(("p", "q", "r")):
        ax = axes[k]
        for s in rep.lateral[:4]:
            color, ls = STYLES[s.case.number]
            ax.plot(s.spacing_over_b, s.rates_rad_s[:, k], color=color, ls=ls, lw=1.6,
                    label=s.case.label)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.grid(alpha=0.3)
        ax.set_xlabel("lateral spacing y/b (z = 0, 2b behind)")
        ax.set_ylabel(rf"${name}_{{\rm eff}}$ (air's rate), rad/s")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 10: effective body rates, cases 1-4 (modified HVM); "
                 "r: cases 1 = 3 and 2 = 4 by construction")
    return fig


def _pointwise_figure(plt, rep: Reproduction):
    lines = list(Line)
    xlabels = {Line.BODY_X: "body x, m (+ forward)", Line.WING: "wing a axis, m (+ right wing)",
               Line.BODY_Z: "body z, m (+ down)"}
    fig, axes = plt.subplots(3, 3, figsize=(14, 10), constrained_layout=True)
    styles = {"modified HVM": "-", "Burnham": "--", "Kurylowich": ":"}
    for p in rep.pointwise:
        col = lines.index(p.line)
        for comp in range(3):
            axes[comp, col].plot(p.coordinate_m, p.wind_b_mps[:, comp], ls=styles[p.model_name],
                                 lw=1.8, label=p.model_name)
    for col, line in enumerate(lines):
        axes[2, col].set_xlabel(xlabels[line])
        for comp, name in enumerate(("W_x", "W_y", "W_z")):
            ax = axes[comp, col]
            ax.grid(alpha=0.3)
            ax.set_ylabel(f"${name}$, m/s (body axes)")
    axes[0, 0].legend(fontsize=9)
    fig.suptitle(f"Fig. 13: pointwise induced wind on the trail at [2b, {POINTWISE_Y_OVER_B:g}b, 0] "
                 "(W = air velocity, z down: W_z < 0 is upwash)")
    return fig


def _wind_figure(plt, rep: Reproduction):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), constrained_layout=True)
    for k, name in enumerate(("W_x", "W_y", "W_z")):
        ax = axes[k]
        for s in rep.lateral[3:]:
            color, ls = STYLES[s.case.number]
            ax.plot(s.spacing_over_b, s.wind_b_mps[:, k], color=color, ls=ls, lw=1.6,
                    label=s.case.label)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.grid(alpha=0.3)
        ax.set_xlabel("lateral spacing y/b (z = 0, 2b behind)")
        ax.set_ylabel(rf"effective ${name}$, m/s (body axes)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 14: effective (unweighted) wind against lateral spacing, cases 4-6")
    return fig


def _overview_figure(plt, sweeps: Sequence[Sweep], xlabel: str, title: str):
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5), constrained_layout=True)
    for ax, index in zip(axes.flat, (I_CL, I_CD, I_CS, I_CROLL, I_CM, I_CN)):
        _curves(ax, sweeps, index)
        ax.set_ylabel(COEFF_LABELS[index])
        ax.set_xlabel(xlabel)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    return fig


def _units_figure(plt, rep: Reproduction):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    for ax, index in zip(axes, (I_CROLL, I_CM)):
        _curves(ax, rep.lateral[:4], index, " (per degree)")
        for s in rep.lateral_per_radian:
            color, _ = STYLES[s.case.number]
            ax.plot(s.spacing_over_b, s.increments[:, index], color=color, ls=(0, (1, 1)), lw=2.4,
                    alpha=0.6, label=f"case {s.case.number} (per radian)")
        ax.set_ylabel(COEFF_LABELS[index])
        ax.set_xlabel(LATERAL_LABEL)
    axes[0].legend(fontsize=7, ncol=2, loc="lower left")
    fig.suptitle("Reading of the Appendix's rate derivatives: per degree (solid/dashed) vs "
                 "per radian (dotted), cases 1-4")
    return fig


def write_figures(rep: Reproduction, outdir: Path) -> list[Path]:
    """Render every figure into ``outdir`` as PNG; returns the paths written."""
    plt = require_pyplot()
    lat, ver = rep.lateral, rep.vertical
    if lat[0].rate_units is not RateUnits.PER_DEGREE:
        raise InputError("rate_units: the figures expect the per-degree sweeps first")
    figs = {
        "fig10_effective_rates.png": _rates_figure(plt, rep),
        "fig11_rolling_moment_cases1-4.png": _pair_figure(
            plt, lat[:4], ver[:4], I_CROLL, "Fig. 11: averaging schemes, wake-induced rolling moment"),
        "fig12_pitching_moment_cases1-4.png": _pair_figure(
            plt, lat[:4], ver[:4], I_CM, "Fig. 12: averaging schemes, wake-induced pitching moment"),
        "fig13_pointwise.png": _pointwise_figure(plt, rep),
        "fig14_effective_wind.png": _wind_figure(plt, rep),
        "fig15_lift_cases4-6.png": _pair_figure(
            plt, lat[3:], ver[3:], I_CL, "Fig. 15: vortex models, wake-induced lift"),
        "fig16_rolling_moment_cases4-6.png": _pair_figure(
            plt, lat[3:], ver[3:], I_CROLL, "Fig. 16: vortex models, wake-induced rolling moment"),
        "fig17_drag_cases4-6.png": _pair_figure(
            plt, lat[3:], ver[3:], I_CD, "Fig. 17: vortex models, wake-induced drag (Eq. 58, induced only)"),
        "increments_lateral_all_cases.png": _overview_figure(
            plt, lat, LATERAL_LABEL, "Incremental coefficients against lateral spacing, Table 1 cases 1-6"),
        "increments_vertical_all_cases.png": _overview_figure(
            plt, ver, VERTICAL_LABEL, "Incremental coefficients against vertical spacing, Table 1 cases 1-6"),
        "rate_units_reading.png": _units_figure(plt, rep),
    }
    paths = []
    for name, fig in figs.items():
        path = outdir / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
