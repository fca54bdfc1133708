"""The paper reproduction: ``jsbsim-wake paper OUTDIR``.

Checks OUTDIR and the options, computes everything, then writes the CSV
tables and the PNG figures, and prints the analytic check and the key
numbers.  Exit status 0, or 2 with one line on stderr when OUTDIR cannot be
created or an option is bad.
"""

from __future__ import annotations

from pathlib import Path

from jsbsim_wake.errors import InputError
from jsbsim_wake.outputs import check_dir

DEFAULT_POINTS = 501


def check_options(outdir: Path, n_points: int) -> None:
    """Raise InputError for a bad option or an OUTDIR that cannot be written (before any work)."""
    if n_points < 5:
        raise InputError(f"n_points: must be >= 5, got {n_points}")
    if outdir.exists() and not outdir.is_dir():
        raise InputError(f"OUTDIR: '{outdir}' exists and is not a directory")
    check_dir(outdir, "OUTDIR")


def _make_outdir(path: Path) -> None:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"OUTDIR: cannot create '{path}': {exc.strerror or exc}") from None


def run(outdir: Path, n_points: int) -> int:
    from jsbsim_wake.paper.figures import require_pyplot, write_figures
    from jsbsim_wake.paper.results import compute
    from jsbsim_wake.paper.tables import all_tables, key_numbers, write_tables

    require_pyplot()                     # fail on a missing matplotlib before anything is written
    rep = compute(n_points)
    tables = all_tables(rep)
    _make_outdir(outdir)
    written = write_tables(tables, outdir) + write_figures(rep, outdir)
    a = rep.analytic
    print(f"Sec. VI.A: p_eff b^2/Gamma = {a.p_eff_b2_over_gamma:.6f} (Eq. 55: {a.p_eff_exact:.6f}); "
          f"C_l = {a.cl_ours_coefficient:.4f} Gamma CLa/(V b) (paper -0.0153), "
          f"strip theory {a.cl_strip_coefficient:.4f} (paper -0.0157)")
    for name, values in key_numbers(rep):
        print(f"{name:<40}" + "".join(f"{v:>11.4g}" for v in values))
    print(f"wrote {len(written)} files to {outdir}")
    return 0
