"""Reused FDMs (jsbsim_io.pool): a run on a reset FDM equals the run on a freshly loaded one, bit for bit.

Each test flies a run on fresh FDMs, then on the same pool a different run
(other airspeed, altitude, wind, offsets; JSBSim turbulence on) and the first
run again on the reused FDMs, and compares the whole full-rate histories.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from jsbsim_wake.jsbsim_io.pool import FdmPool
from jsbsim_wake.scenario import parse_scenario
from jsbsim_wake.sim.run import Runner
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.tomlfile import read_named_toml


def _scenario(name: str, duration_s: float, **changes):
    doc = copy.deepcopy(read_named_toml(name, "scenarios", "scenario").doc)
    doc["duration_s"] = duration_s
    for key, value in changes.items():
        if key == "airspeed_mps":
            doc["aircraft"][0]["airspeed_mps"] = value
        elif key == "alt_m":
            doc["origin"]["alt_m"] = value
        elif key == "atmosphere":
            doc["atmosphere"] = value
        elif key == "hold":
            doc["aircraft"][1]["script"] = [{"name": "hold", "at_s": 0.0, "to": value}]
        else:
            raise KeyError(key)
    return parse_scenario(doc, name=name)


def _fly(scenario, pool: FdmPool | None) -> tuple[np.ndarray, bool]:
    runner = Runner(scenario, RunOptions(fdm_pool=pool))
    summary = runner.run()
    return runner.history.data.copy(), summary.ok


@pytest.mark.parametrize("name, first, other", [
    ("refueling", {}, {"airspeed_mps": 140.0, "alt_m": 6000.0,
                       "atmosphere": {"wind_ned_mps": [3.0, -2.0, 0.0], "turbulence": "milspec",
                                      "turbulence_severity": 3, "turbulence_wind_20ft_mps": 8.0,
                                      "seed": 7}}),
    ("formation", {"hold": [2.0, 1.0, 0.0]}, {"hold": [2.0, 0.7, 0.1], "airspeed_mps": 21.0}),
])
def test_a_reused_fdm_flies_exactly_like_a_fresh_one(name, first, other):
    fresh, ok = _fly(_scenario(name, 6.0, **first), None)
    assert ok
    pool = FdmPool()
    on_pool, ok = _fly(_scenario(name, 6.0, **first), pool)
    assert ok and np.array_equal(on_pool, fresh, equal_nan=True)
    _, ok = _fly(_scenario(name, 4.0, **other), pool)
    assert ok
    again, ok = _fly(_scenario(name, 6.0, **first), pool)
    assert ok
    # two aircraft loaded once, flown three times; the turbulent run's solo run flies them once more
    assert pool.loaded == 2 and pool.reused == (6 if "atmosphere" in other else 4)
    assert again.shape == fresh.shape
    assert np.array_equal(again, fresh, equal_nan=True), np.nanmax(np.abs(again - fresh))


def test_a_faulted_runs_fdms_are_not_reused():
    pool = FdmPool()
    # a trailer that stalls: far too slow for its model
    bad = _scenario("formation", 4.0, airspeed_mps=6.0)
    _, ok = _fly(bad, pool)
    assert not ok
    assert pool.loaded == 2
    _, ok = _fly(_scenario("formation", 1.0, hold=[2.0, 1.0, 0.0]), pool)
    assert ok and pool.loaded == 4 and pool.reused == 0


def _ic(fdm) -> dict[str, float]:
    names = [line.split(" (")[0].strip() for line in fdm.query_property_catalog("ic/").strip().split("\n")]
    return {n: fdm[n] for n in names if n.startswith("ic/")}


def _winds(fdm) -> dict[str, float]:
    """The atmosphere's state of wind: steady wind, gust and JSBSim's wind direction."""
    out = {f"atmosphere/{kind}-{axis}-fps": fdm[f"atmosphere/{kind}-{axis}-fps"]
           for kind in ("wind", "gust") for axis in ("north", "east", "down")}
    out["atmosphere/psiw-rad"] = fdm["atmosphere/psiw-rad"]
    return out


@pytest.mark.parametrize("wind", [[0.0, 0.0, 0.0], [12.0, -9.0, 1.5]])
def test_a_handed_out_fdm_has_a_fresh_fdms_initial_condition(wind):
    """Also after a run in a wind (issue 20): no wind is left in the initial condition or the atmosphere."""
    from jsbsim_wake.jsbsim_io.loader import load_model

    pool = FdmPool()
    _, ok = _fly(_scenario("refueling", 1.0, airspeed_mps=140.0, alt_m=6000.0,
                           atmosphere={"wind_ned_mps": wind}), pool)
    assert ok
    for name in ("737", "f16"):
        fresh_fdm = load_model(name, dt_s=1.0 / 120.0).fdm
        reused_fdm = pool.acquire(name, dt_s=1.0 / 120.0).fdm
        fresh, reused = _ic(fresh_fdm), _ic(reused_fdm)
        assert len(fresh) > 20
        assert {k: v for k, v in reused.items() if not np.isnan(v)} == \
            {k: v for k, v in fresh.items() if not np.isnan(v)}
        assert _winds(reused_fdm) == _winds(fresh_fdm)
