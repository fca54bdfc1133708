"""Sweep files: validation on load (exit 2, one line naming the key), designs, static points."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.paper.tunnel import TABLE_1, Spacing, sweep
from jsbsim_wake.sweep import ExecOptions, bundled_sweeps, load_sweep, read_table, run_sweep
from jsbsim_wake.sweep.static import STATIC_METRICS

GOOD = """\
name = "t"
scenario = "formation"
[set]
duration_s = 2.0
[grid]
trailer_y_span = [1.0, 1.5]
[[metrics]]
kind = "thrust_change_pct"
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(textwrap.dedent(text))
    return p


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", "import sys; from jsbsim_wake.cli import main; "
                           "sys.exit(main(sys.argv[1:]))", *args],
                          capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("edit, named", [
    (lambda t: t + "colour = 1\n", "colour"),
    (lambda t: t + "[[metrics]]\nkind = \"thrust_change_pct\"\nwindow = 3\n", "metrics[1].window"),
    (lambda t: t.replace("trailer_y_span", "aircraft.nobody.start"), "nobody"),
    (lambda t: t.replace("trailer_y_span = [1.0, 1.5]", '"aircraft.wing.script[9].to[1]" = [1.0]'),
     "[9]"),
    (lambda t: t.replace("trailer_y_span = [1.0, 1.5]", '"atmosphere.sed" = [1]'), "atmosphere.sed"),
    (lambda t: t.replace("trailer_y_span = [1.0, 1.5]", 'vortex = ["hvm", "nonsense"]'),
     "grid.vortex[1]"),
    (lambda t: t.replace('kind = "thrust_change_pct"', 'kind = "thrust"'), "metrics[0].kind"),
    (lambda t: t + '[[metrics]]\nkind = "exceeds"\nname = "e"\n', "metrics[1].threshold_m"),
    (lambda t: t + '[[metrics]]\nkind = "mean"\nname = "m"\ncolumn = "nope"\n', "metrics[1].column"),
    (lambda t: t.replace("[[metrics]]", '[[metrics]]\nphase = "nope"'), "metrics[0].phase"),
    (lambda t: 'solo = "sometimes"\n' + t, "solo"),
    (lambda t: t.replace('kind = "thrust_change_pct"', 'kind = "thrust_change_pct"\nname = "thrust_change_pct_pm"')
     + '[[metrics]]\nkind = "fuel_flow_change_pct"\nname = "thrust_change_pct"\n', "metrics[1].name"),
])
def test_bad_sweep_file_is_one_line_naming_the_key(tmp_path, edit, named):
    path = _write(tmp_path, edit(GOOD))
    with pytest.raises(InputError) as exc:
        load_sweep(str(path))
    assert named in str(exc.value) and "\n" not in str(exc.value)


def test_cli_exit_status_2_one_line_nothing_written(tmp_path):
    path = _write(tmp_path, GOOD + "colour = 1\n")
    out = tmp_path / "out"
    r = _cli("sweep", str(path), "--out", str(out), "--workers", "0")
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "colour" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_parameters_reach_the_scenario_and_keys_are_stable(tmp_path):
    spec = load_sweep(str(_write(tmp_path, GOOD)))
    assert [r.param_dict() for r in spec.runs] == [{"trailer_y_span": 1.0}, {"trailer_y_span": 1.5}]
    wing = next(a for a in spec.runs[1].payload.scenario_doc["aircraft"] if a["name"] == "wing")
    assert wing["start"][1] == 1.5 and all(ph["to"][1] == 1.5 for ph in wing["script"])
    assert spec.runs[0].payload.duration_s == 2.0
    again = load_sweep(str(_write(tmp_path, GOOD)))
    assert [r.key for r in spec.runs] == [r.key for r in again.runs]
    changed = load_sweep(str(_write(tmp_path, GOOD.replace("2.0", "3.0"))))
    assert not {r.key for r in spec.runs} & {r.key for r in changed.runs}


def test_random_design_is_reproducible_and_in_range(tmp_path):
    text = GOOD.replace("[grid]\ntrailer_y_span = [1.0, 1.5]\n", textwrap.dedent("""\
        [random]
        count = 50
        seed = 3
        [random.draw]
        turbulence_seed = { integers = [10, 20] }
        trailer_y_span = { uniform = [1.0, 1.5] }
        """))
    a = load_sweep(str(_write(tmp_path, text)))
    b = load_sweep(str(_write(tmp_path, text)))
    assert [r.params for r in a.runs] == [r.params for r in b.runs]
    seeds = [r.param_dict()["turbulence_seed"] for r in a.runs]
    ys = [r.param_dict()["trailer_y_span"] for r in a.runs]
    assert all(10 <= s < 20 for s in seeds) and len(set(seeds)) > 3
    assert all(1.0 <= y <= 1.5 for y in ys)
    assert a.runs[0].payload.scenario_doc["atmosphere"]["seed"] == seeds[0]


def test_loguniform_draws_are_uniform_in_the_logarithm_and_bad_bounds_name_the_key(tmp_path):
    text = GOOD.replace("[grid]\ntrailer_y_span = [1.0, 1.5]\n", textwrap.dedent("""\
        [random]
        count = 1000
        seed = 5
        [random.draw]
        "atmosphere.edr_m2_s3" = { loguniform = [1e-6, 1e-2] }
        """))
    spec = load_sweep(str(_write(tmp_path, text)))
    eps = np.array([r.param_dict()["atmosphere.edr_m2_s3"] for r in spec.runs])
    assert eps.min() >= 1e-6 and eps.max() <= 1e-2
    # ln eps uniform over 4 decades: a quarter per decade (binomial sd 0.014 at n = 1000), median 1e-4
    per_decade = np.histogram(np.log10(eps), bins=[-6, -5, -4, -3, -2])[0] / eps.size
    assert np.allclose(per_decade, 0.25, atol=0.05), per_decade
    assert abs(np.log10(np.median(eps)) + 4.0) < 0.2
    assert spec.runs[0].payload.scenario_doc["atmosphere"]["edr_m2_s3"] == eps[0]
    for bad, key in (("[0.0, 1e-2]", "loguniform[0]"), ("[1e-2, 1e-6]", "loguniform")):
        path = _write(tmp_path, text.replace("[1e-6, 1e-2]", bad))
        with pytest.raises(InputError, match=key.replace("[", r"\[").replace("]", r"\]")):
            load_sweep(str(path))


def test_bundled_sweeps_load():
    names = set(bundled_sweeps())
    assert {"paper-static", "formation-map", "refueling-montecarlo"} <= names
    static = load_sweep("paper-static")
    assert len(static.runs) == 6 * (251 + 201)


def test_static_sweep_matches_the_paper_module(tmp_path):
    """Case 4 lateral sweep through the sweep machinery equals jsbsim_wake.paper.tunnel.sweep."""
    text = """\
        kind = "static"
        [grid]
        case = [4]
        y_over_b = { linspace = [-0.5, 2.0, 11] }
        """
    spec = load_sweep(str(_write(tmp_path, text)))
    result = run_sweep(spec, ExecOptions(out_dir=tmp_path / "out", workers=0))
    cols = read_table(tmp_path / "out" / "results.parquet")
    ref = sweep(TABLE_1[3], Spacing.LATERAL, np.linspace(-0.5, 2.0, 11), 0.0)
    for k, name in enumerate(STATIC_METRICS[:6]):
        assert np.allclose(cols[name], ref.increments[:, k], rtol=0, atol=1e-12)
    assert result.counts == {"completed": 11}
    # the symmetric configuration (y = 0) rolls nothing
    assert abs(cols["dCl"][cols["y_over_b"].index(0.0)]) < 1e-12
    assert set(cols) >= {"run", "key", "case", "y_over_b", "status", "error"}
    csv_lines = (tmp_path / "out" / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 12


def test_static_bad_parameter_names_the_key(tmp_path):
    path = _write(tmp_path, 'kind = "static"\n[grid]\ncase = [4]\nw_over_b = [1.0]\n')
    with pytest.raises(InputError, match="grid.w_over_b"):
        load_sweep(str(path))
    path = _write(tmp_path, 'kind = "static"\n[grid]\ncase = [4, 7]\n')
    with pytest.raises(InputError, match="case"):
        load_sweep(str(path))


def test_solo_runs_are_flown_only_for_what_reads_them(tmp_path):
    """``solo = "auto"``: a run flies its solo run (in turbulence) for a change-against-solo metric or a
    kept recording, not for metrics that never look at it; the resolved mode is part of the key."""
    from jsbsim_wake.sim.solo import SoloMode
    with_change = load_sweep(str(_write(tmp_path, GOOD)))
    assert with_change.metric_names == ("thrust_change_pct", "thrust_change_pct_pm")
    assert {r.payload.solo for r in with_change.runs} == {SoloMode.AUTO}
    roll_only = GOOD.replace('kind = "thrust_change_pct"', 'kind = "max_abs_roll_rad"')
    spec = load_sweep(str(_write(tmp_path, roll_only)))
    assert spec.metric_names == ("max_abs_roll_rad",) and {r.payload.solo for r in spec.runs} == {SoloMode.CONSTANT}
    kept = load_sweep(str(_write(tmp_path, 'keep = "mcap"\n' + roll_only)))
    assert {r.payload.solo for r in kept.runs} == {SoloMode.AUTO}
    forced = load_sweep(str(_write(tmp_path, 'solo = "flown"\n' + roll_only)))
    assert {r.payload.solo for r in forced.runs} == {SoloMode.FLOWN}
    assert forced.runs[0].key != spec.runs[0].key
    with pytest.raises(InputError, match="solo: only for a dynamic sweep"):
        load_sweep(str(_write(tmp_path, 'kind = "static"\nsolo = "flown"\n[grid]\nalpha_deg = [1.0]\n')))
