"""The physical signs of the wake in flight (real JSBSim, real autopilots).

* in formation at y ~ 0.9-1.0 b the trailer needs less thrust than solo;
* at y ~ 0.5 b the trailer is rolled towards the leader (the paper's sign);
* the refuelling receiver at contact sees downwash and needs more nose-up
  trim (elevator) than solo.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from jsbsim_wake.scenario import bundled_scenarios, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run import RunOptions
from jsbsim_wake.telemetry import AC

B = 0.8796
PAPER_GEOMETRY = {"sweep_rad": math.radians(30.0), "body_aft_m": 0.25, "body_fwd_m": 0.75,
                  "body_half_height_m": 0.06}


def _hold_scenario(base: str, start: list[float], duration_s: float, unit: str | None = None):
    doc = tomllib.loads(bundled_scenarios()[base].read_text())
    doc["duration_s"] = duration_s
    trailer = doc["aircraft"][1]
    trailer["start"] = start
    trailer["script"] = []
    if unit:
        trailer["unit"] = unit
    return parse_scenario(doc, name=f"{base}-hold")


def _fly(scenario, wake: bool, after_s: float) -> np.ndarray:
    """The trailer's telemetry rows from ``after_s`` on, stepping the run's own loop."""
    loop = StepLoop(scenario, RunOptions(wake=wake))
    assert loop.start(), loop.reason
    rows = []
    while not loop.done:
        row = loop.sim.telemetry.aircraft[1]
        if row[AC.T_S] >= after_s:
            rows.append(row.copy())
        loop.act()
    assert loop.ok, loop.reason
    return np.array(rows)


@pytest.mark.parametrize("y_over_b", [0.9, 1.0])
def test_formation_beside_the_tip_needs_less_thrust_than_solo(record_property, y_over_b):
    sc = _hold_scenario("formation", [2.0, y_over_b, 0.0], 40.0)
    wake = _fly(sc, True, 25.0)
    solo = _fly(sc, False, 25.0)
    t_wake, t_solo = wake[:, AC.THRUST_N].mean(), solo[:, AC.THRUST_N].mean()
    reduction = 100 * (1 - t_wake / t_solo)
    record_property("thrust_reduction_pct", float(reduction))   # a plain float: xdist sends it between processes
    print(f"formation at {y_over_b}b: thrust {t_wake:.3f} N vs solo {t_solo:.3f} N: {reduction:.1f}% less")
    assert reduction > 2.0
    assert np.mean(wake[:, AC.WIND_BZ_MPS]) < 0      # upwash


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_at_half_span_the_trailer_rolls_towards_the_leader(side):
    """Open loop from a trimmed state: the wake alone rolls the trailer towards the leader.

    The trailer holds its trimmed controls (the caller's controls in the loop), the leader
    flies its autopilot.
    """
    sc = _hold_scenario("formation", [2.0, side * 0.5, 0.0], 1.0)
    loop = StepLoop(sc, RunOptions())
    assert loop.start(), loop.reason
    trim = loop.trims["wing"]
    held = {1: (trim.aileron, trim.elevator, trim.rudder, trim.throttle)}
    for _ in range(36):                               # 0.3 s
        loop.act(held)
    row = loop.sim.telemetry.aircraft[1]
    phi, p_eff = row[AC.PHI_RAD], row[AC.P_EFF_RAD_S]
    # leader on the left (side = +1): roll left (phi < 0); mirrored on the right
    assert side * phi < -math.radians(2.0)
    assert side * p_eff < 0


def test_refuelling_receiver_at_contact_sees_downwash_and_needs_nose_up_trim():
    sc = _hold_scenario("refueling", [28.0, 0.0, 10.0], 40.0, unit="m")
    wake = _fly(sc, True, 25.0)
    solo = _fly(sc, False, 25.0)
    assert np.mean(wake[:, AC.WIND_BZ_MPS]) > 0.2                 # downwash, m/s
    # elevator > 0 pitches nose down (JSBSim): nose-up trim is a more negative command
    d_elevator = np.mean(wake[:, AC.ELEVATOR_CMD]) - np.mean(solo[:, AC.ELEVATOR_CMD])
    d_theta = np.mean(wake[:, AC.THETA_RAD]) - np.mean(solo[:, AC.THETA_RAD])
    w_over_v = np.mean(wake[:, AC.WIND_BZ_MPS] / wake[:, AC.VTAS_MPS])
    d_thrust = np.mean(wake[:, AC.THRUST_N]) / np.mean(solo[:, AC.THRUST_N]) - 1
    print(f"contact: downwash {np.mean(wake[:, AC.WIND_BZ_MPS]):.2f} m/s (W/V {math.degrees(w_over_v):.2f} deg), "
          f"pitch {math.degrees(d_theta):+.2f} deg and elevator {d_elevator:+.4f} against solo, "
          f"thrust {100 * d_thrust:+.1f}%")
    # the air comes from above: the receiver pitches nose up (by a good part of W/V) ...
    assert d_theta > 0.4 * w_over_v > 0
    # ... with more nose-up elevator, and its lift tilted back costs thrust
    assert d_elevator < 0
    assert d_thrust > 0.02
