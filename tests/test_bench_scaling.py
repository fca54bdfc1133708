"""`bench --scaling`'s pair count against an independent count; what the bench reports.

The bench's ``pairs`` column counts the generator-receiver pairs the coupling
evaluates per step (a generator that is not ahead of the receiver is skipped).
Here that selection is checked against the geometry, computed independently
from the state the run reads (positions, Euler angles, alpha, beta): every
generator whose wind axis has the receiver behind it is evaluated, with the
vortex age the separation along that axis over its airspeed, and no other.
No timing is asserted: the machines are noisy.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import jsbsim_wake as jw
from jsbsim_wake.telemetry import AC, PAIR

#: pairs closer to abreast than this along the generator's wind axis are left out of the comparison (the
#: run measures the separation in the receiver's local NED, the test in the run's NED: they differ by
#: the tilt between the two, ~1e-5 rad here)
ABREAST_M = 1e-3


def _x_wind_ned(row: np.ndarray) -> np.ndarray:
    """The wind x axis (along the air velocity) of an aircraft in NED, from its Euler angles, alpha, beta."""
    phi, theta, psi = row[AC.PHI_RAD], row[AC.THETA_RAD], row[AC.PSI_RAD]
    a, b = row[AC.ALPHA_RAD], row[AC.BETA_RAD]
    x_b = np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    R_ned_from_b = np.array([[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                             [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                             [-st, sf * ct, cf * ct]])
    return R_ned_from_b @ x_b


def _along_m(rows: np.ndarray) -> np.ndarray:
    """(receiver, generator) c.m. separation along the generator's wind axis, m (> 0: generator ahead)."""
    pos = rows[:, AC.N_M:AC.D_M + 1]
    x_w = np.array([_x_wind_ned(r) for r in rows])
    sep = pos[None, :, :] - pos[:, None, :]                  # [i, k] = generator k minus receiver i
    along = np.einsum("ikj,kj->ik", sep, x_w)
    np.fill_diagonal(along, np.nan)
    return along


def test_the_v_formation_evaluates_exactly_the_generators_ahead() -> None:
    """Nine ships: each arm's k-th wing has the lead and both arms' wings 1..k-1 ahead, 2k - 1
    generators, 32 pairs in all; the four pairs of twins (abreast, 1.5 b out on either side) are
    evaluated in whichever direction their wind axes tilt; and no other pair."""
    with jw.Session("v-formation", duration_s=1.0) as s:
        s.reset()
        tel = s.loop.sim.telemetry
        names = list(tel.names)
        arm = {n: (n.rstrip("1234"), int(n[-1])) for n in names if n != "lead"}
        twins = np.zeros((len(names), len(names)), dtype=bool)
        for i, a in enumerate(names):
            for k, b in enumerate(names):
                twins[i, k] = a in arm and b in arm and a != b and arm[a][1] == arm[b][1]
        steps = 0
        while not s.done:
            rows, tau = tel.aircraft, tel.pairs[:, :, PAIR.TAU_S]
            along = _along_m(rows)
            evaluated = np.isfinite(tau)
            assert not evaluated.diagonal().any()
            clear = np.abs(np.nan_to_num(along)) > ABREAST_M
            np.testing.assert_array_equal(evaluated[clear], along[clear] > 0.0)
            # the vortex age: that separation over the generator's airspeed
            np.testing.assert_allclose(tau[evaluated], (along / rows[None, :, AC.VTAS_MPS])[evaluated],
                                       rtol=0, atol=1e-5)
            assert evaluated[~twins].sum() == 32
            assert 0 <= evaluated[twins].sum() <= 8
            s.step()
            steps += 1
        assert s.reason == "completed" and steps == 120


def test_the_cli_reports_the_v_formation_beside_the_echelons() -> None:
    """The whole `bench --scaling --json`.  In an echelon, wing k at k (2 b behind, 0.85 b right) of the
    lead, every wing has the lead and the wings before it ahead: N (N - 1) / 2 evaluated pairs; the V has
    the 32 to 40 of the test above."""
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "bench", "--scaling", "--json", "--repeats", "1"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)["scaling"]
    rows = doc["formations"]
    assert [(f["name"], f["n_aircraft"]) for f in rows] == [
        ("echelon-2", 2), ("echelon-4", 4), ("echelon-8", 8), ("v-formation", 9)]
    assert [f["pairs"] for f in rows[:3]] == [1, 6, 28]
    assert 32 <= rows[3]["pairs"] <= 40        # the count of the V test above, twins included
    for f in rows:
        assert all(math.isfinite(f[k]) and f[k] > 0 for k in ("loop_us", "sense_us", "floor_us", "bare_us"))
        assert f["sense_us"] < f["loop_us"]        # a part of the same steps, timed inside them
    assert all(math.isfinite(doc[k]) for k in ("marginal_us_per_aircraft", "marginal_floor_us_per_aircraft"))
