"""`bench` (the default block): strict JSON, and the path-mode block measures its error (issue 21, item 8).

No timing is asserted: the machines are noisy.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys


def _strict(constant: str) -> float:
    raise AssertionError(f"bench --json printed {constant}, which is not JSON")


def test_bench_json_is_strict_and_the_path_mode_block_measures_its_error() -> None:
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "bench", "--json", "--repeats", "1"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout, parse_constant=_strict)
    path = doc["path_mode"]
    # the compiled path kernel against its brute-force reference (2000 Gauss-Legendre points per line,
    # every segment summed in numpy): merged and unmerged both well below 0.1 %
    for key in ("max_rel_error", "max_rel_error_no_merge"):
        assert math.isfinite(path[key]) and 0.0 <= path[key] < 1e-3, (key, path[key])
    assert path["path_us_per_step"] > 0 and path["nodes_per_generator"] > 0


def test_bench_sweep_limit_times_the_first_runs_and_reports_the_ceiling() -> None:
    """`bench --sweep NAME --limit N`: every command flies the first N runs; the 2-worker speed-up is
    reported against the machine's parallel ceiling, with the load average before each command."""
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "bench", "--sweep", "formation-map", "--limit", "2",
                           "--repeats", "1", "--json"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout, parse_constant=_strict)["sweep"]
    assert d["n_runs"] == 2 and d["limit"] == 2 and d["workers"] == [0, 1, 2]
    assert all(t > 0 for t in d["wall_s"]) and d["pair_wall_s"] > 0
    assert set(d["runs_per_s"]) == {"0", "1", "2"}
    assert d["speedup_2_over_1_of_ceiling"] == d["speedup_2_over_1"] / d["parallel_ceiling"]
    assert len(d["all_load"]) == 3 and all(len(x) == 1 and x[0] >= 0 for x in d["all_load"])


def test_bench_limit_needs_a_sweep_and_a_positive_count() -> None:
    for args in (["--limit", "3"], ["--sweep", "formation-map", "--limit", "0"]):
        proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "bench", *args], capture_output=True,
                              text=True, timeout=300)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and "--limit" in proc.stderr and "Traceback" not in proc.stderr
