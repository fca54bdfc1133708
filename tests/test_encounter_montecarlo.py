"""Encounter Monte Carlo, physically checked, on the local Dask cluster (2 workers, short runs).

B747 -> A320 on approach (the bundled approach-encounter), the follower's path
offset drawn at random and the same draws at every grid point (common random
numbers): the median peak RCR falls with separation, and grows as the eddy
dissipation rate falls (the scenario's decay = "p2p_weather": a low EDR delays
the onset of the rapid decay, so the vortex the follower meets is stronger).

The pairwise table (jsbsim_wake.sweep.pairwise) on a tiny grid, serially:
its crossing rule against hand-made percentiles, and the bundled sweep's design.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.sweep import ExecOptions, load_sweep, read_table, run_sweep
from jsbsim_wake.sweep.pairwise import Status, _crossing, pairwise_separations

MONTE_CARLO = """\
name = "encounter-physics"
scenario = "approach-encounter"
[set]
duration_s = 8.0
dt_s = 0.016666666666666666
[grid]
"aircraft[1].separation_nm" = [2.5, 6.0]
"atmosphere.edr_m2_s3" = [1e-5, 1e-3, 1e-2]     # m^2/s^3: T2* 3.9, 1.4, 0.35 t0 for the B747
[random]
count = 5
seed = 7
  [random.draw]
  "aircraft[1].path_shift_m[0]" = { uniform = [20.0, 150.0] }
  "aircraft[1].path_shift_m[1]" = { uniform = [-150.0, -20.0] }
[[metrics]]
name = "peak_rcr"
kind = "peak_rcr"
aircraft = "follower"
[[metrics]]
name = "peak_bank_rad"
kind = "peak_bank_rad"
aircraft = "follower"
"""


def test_median_severity_falls_with_separation_and_grows_as_the_edr_falls(tmp_path) -> None:
    path = tmp_path / "mc.toml"
    path.write_text(MONTE_CARLO)
    result = run_sweep(load_sweep(str(path)), ExecOptions(out_dir=tmp_path / "out", workers=2))
    assert result.n_workers == 2
    assert result.counts == {"completed": 30}, result.first_error()
    t = read_table(tmp_path / "out" / "results.parquet")
    sep, edr, rcr = (np.asarray(t[k], dtype=float) for k in ("aircraft[1].separation_nm",
                                                               "atmosphere.edr_m2_s3", "peak_rcr"))
    levels = (1e-5, 1e-3, 1e-2)
    median = {(s, e): float(np.median(rcr[(sep == s) & (edr == e)])) for s in (2.5, 6.0) for e in levels}
    for e in levels:
        assert median[2.5, e] > 2.0 * median[6.0, e], median
    # 2.5 NM (the wake about 2 t0 old): the later the rapid decay starts, the harder the encounter
    assert median[2.5, 1e-5] > median[2.5, 1e-3] > median[2.5, 1e-2], median
    assert median[2.5, 1e-5] > 2.0 * median[2.5, 1e-2], median
    # 6 NM (about 4.3 t0): past every onset here, still weaker in the more turbulent air
    assert median[6.0, 1e-5] > median[6.0, 1e-2], median
    # the encounter statistics beside the table: per separation, pooled over the EDR
    stats = (tmp_path / "out" / "encounter_statistics.csv").read_text().splitlines()
    header = stats[0].split(",")
    p50 = [float(row.split(",")[header.index("peak_rcr_p50")]) for row in stats[1:]]
    assert len(p50) == 2 and p50[0] > p50[1]


def test_crossing_rule_known_answers() -> None:
    # falls through 0.2 between 3 and 4 NM: linear between (3, 0.3) and (4, 0.1) -> 3.5
    assert _crossing([2.0, 3.0, 4.0, 5.0], [0.5, 0.3, 0.1, 0.05], 0.2) == (3.5, (3.0, 4.0), Status.FOUND)
    # below at 3 but above again at 4: the rule wants it below from there on
    s, bracket, status = _crossing([2.0, 3.0, 4.0, 5.0], [0.5, 0.1, 0.3, 0.05], 0.2)
    assert (status, bracket) == (Status.FOUND, (4.0, 5.0)) and s == pytest.approx(4.0 + 0.1 / 0.25)
    assert _crossing([2.0, 3.0], [0.1, 0.05], 0.2) == (2.0, (-math.inf, 2.0), Status.BELOW)
    s, bracket, status = _crossing([2.0, 3.0], [0.4, 0.3], 0.2)
    assert math.isnan(s) and (bracket, status) == ((3.0, math.inf), Status.ABOVE)


def test_pairwise_table_from_columns_uses_the_99th_percentile() -> None:
    rcr = list(np.linspace(0.0, 0.3, 101))          # p99 = 0.297 at 2 NM
    columns = {"status": ["completed"] * 202, "generator_type": ["B747"] * 202,
               "follower_type": ["A320"] * 202, "aircraft[1].separation_nm": [2.0] * 101 + [4.0] * 101,
               "peak_rcr": rcr + [x / 3.0 for x in rcr]}          # p99 0.099 at 4 NM
    [row] = pairwise_separations(columns, "aircraft[1].separation_nm", "peak_rcr")
    assert row["percentiles"] == {2.0: pytest.approx(0.297), 4.0: pytest.approx(0.099)}
    assert row["separation"] == pytest.approx(2.0 + 2.0 * (0.297 - 0.2) / (0.297 - 0.099))
    assert row["min_runs"] == 101 and row["status"] == Status.FOUND


TINY_PAIRWISE = """\
name = "pairwise-tiny"
scenario = "approach-encounter"
[set]
duration_s = 4.0
dt_s = 0.016666666666666666
[grid]
generator_type = ["B747", "MD11"]
follower_type = ["A320", "c172p"]
"aircraft[1].separation_nm" = [2.0, 6.0]
[random]
count = 1
seed = 3
  [random.draw]
  "aircraft[1].path_shift_m[0]" = { uniform = [40.0, 100.0] }
[[metrics]]
name = "peak_rcr"
kind = "peak_rcr"
aircraft = "follower"
"""


def test_tiny_pairwise_sweep_writes_the_table(tmp_path) -> None:
    path = tmp_path / "pw.toml"
    path.write_text(TINY_PAIRWISE)
    result = run_sweep(load_sweep(str(path)), ExecOptions(out_dir=tmp_path / "out", workers=0))
    assert result.counts == {"completed": 8}, result.first_error()
    t = read_table(tmp_path / "out" / "results.parquet")
    # each follower flies in its own approach configuration: the c172p at 65 kt
    assert sorted(set(t["follower_type"])) == ["A320", "c172p"]
    md = (tmp_path / "out" / "pairwise_separation.md").read_text()
    assert "| B747 |" in md and "| MD11 |" in md and "not a certified" in md
    table = json.loads((tmp_path / "out" / "pairwise_separation.json").read_text())
    assert table["certified"] is False and len(table["rows"]) == 4
    for row in table["rows"]:
        p = {float(k): v for k, v in row["percentiles"].items()}
        assert p[2.0] > p[6.0]             # every pair: the 2 NM encounter is the harder one


def test_bundled_pairwise_design_and_bad_type(tmp_path) -> None:
    spec = load_sweep("approach-pairwise")
    assert len(spec.runs) == 3 * 4 * 6 * 100
    path = tmp_path / "bad.toml"
    path.write_text(TINY_PAIRWISE.replace('"c172p"]', '"F-22"]'))
    with pytest.raises(InputError, match="F-22.*not a bundled model"):
        load_sweep(str(path))
