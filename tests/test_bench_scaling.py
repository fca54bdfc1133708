"""`bench --scaling`: what it counts and reports (no timing is asserted: the machines are noisy)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

from jsbsim_wake.bench import scaling


def test_echelon_pairs_are_every_generator_ahead():
    """In an echelon every wing is behind the lead and every wing before it: N(N-1)/2 evaluated pairs."""
    r = scaling.run(sizes=(2, 3), steps=12, repeats=1, v_formation=False)
    assert [f.n_aircraft for f in r.formations] == [2, 3]
    assert [f.pairs for f in r.formations] == [1, 3]
    for f in r.formations:
        assert all(math.isfinite(x) and x > 0 for x in (f.loop_us, f.sense_us, f.floor_us, f.bare_us))
        assert f.sense_us < f.loop_us          # a part of the same steps, timed inside them
        assert math.isclose(f.realtime_factor * f.loop_us * 1e-6, f.dt_s)
    assert math.isclose(r.marginal_us_per_aircraft, r.formations[1].loop_us - r.formations[0].loop_us)


def test_the_cli_reports_the_v_formation_beside_the_echelons():
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "bench", "--scaling", "--json", "--repeats", "1"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)["scaling"]["formations"]
    assert [(f["name"], f["n_aircraft"]) for f in rows] == [
        ("echelon-2", 2), ("echelon-4", 4), ("echelon-8", 8), ("v-formation", 9)]
    # the V: each arm's k-th wing is behind the lead and both arms' wings 1..k-1 (32 pairs); the four
    # abreast twins, side by side, count as ahead of each other where their wind axes tilt that way
    assert 32 <= rows[3]["pairs"] <= 40
    for f in rows:
        assert f["floor_realtime_factor"] > f["realtime_factor"] > 0
