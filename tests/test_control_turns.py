"""Coordinated leader turns and station keeping through them, on real Runner runs.

The shipped ``refueling-racetrack`` scenario, shortened to its first turn
(737 tanker rolls into a 1.5 deg/s right turn at 45 s; f16 receiver in
contact 28 m behind and 10 m below), and a paper-UAV pair built from the
``formation`` scenario with a 6 deg/s leader turn added.  Telemetry is
sampled through the Runner's progress callback (every 12 steps = 0.1 s).
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from jsbsim_wake.scenario import bundled_scenarios, load_scenario, parse_scenario
from jsbsim_wake.sim.run import Runner, RunOptions
from jsbsim_wake.telemetry import AC


def _fly(scenario, duration_s: float) -> np.ndarray:
    """Rows of every aircraft at 10 Hz, shape (n_samples, n_aircraft, len(AC))."""
    runner = Runner(scenario, RunOptions(duration_s=duration_s))
    samples: list[np.ndarray] = []
    summary = runner.run(lambda t, d: samples.append(runner.sim.telemetry.aircraft.copy()))
    assert summary.ok, summary.reason
    return np.array(samples)


@pytest.fixture(scope="module")
def racetrack() -> np.ndarray:
    return _fly(load_scenario("refueling-racetrack"), 78.0)


@pytest.fixture(scope="module")
def paper_turn() -> np.ndarray:
    doc = tomllib.loads(_formation_text())
    doc["aircraft"][0]["script"] = [
        {"name": "straight", "at_s": 0.0, "heading_deg": 0.0},
        {"name": "turn", "at_s": 10.0, "turn_rate_deg_s": 6.0}]
    doc["aircraft"][1]["script"] = [{"name": "hold 1.5b", "at_s": 0.0, "to": [2.0, 1.5, 0.0]}]
    return _fly(parse_scenario(doc, name="paper-turn"), 40.0)


def _formation_text() -> str:
    return bundled_scenarios()["formation"].read_text()


def _window(rows: np.ndarray, t0_s: float, t1_s: float) -> np.ndarray:
    t = rows[:, 0, AC.T_S]
    return rows[(t >= t0_s) & (t < t1_s)]


def _station_error_m(rows: np.ndarray, i: int) -> np.ndarray:
    return np.linalg.norm(rows[:, i, AC.REL_X_M:AC.REL_Z_M + 1]
                          - rows[:, i, AC.CMD_X_M:AC.CMD_Z_M + 1], axis=1)


def test_tanker_flies_a_coordinated_steady_turn(racetrack: np.ndarray) -> None:
    steady = _window(racetrack, 60.0, 78.0)
    rate_deg_s = np.degrees(steady[:, 0, AC.R_RAD_S] / np.cos(steady[:, 0, AC.PHI_RAD]))
    assert abs(np.mean(rate_deg_s) - 1.5) < 0.1          # it is turning as commanded
    assert np.max(np.abs(np.degrees(steady[:, 0, AC.BETA_RAD]))) < 0.5
    straight = _window(racetrack, 20.0, 45.0)
    assert np.max(np.abs(np.degrees(straight[:, 0, AC.BETA_RAD]))) < 0.1


def test_receiver_holds_contact_in_the_steady_turn(racetrack: np.ndarray) -> None:
    err = _station_error_m(_window(racetrack, 62.0, 78.0), 1)
    assert math.sqrt(np.mean(err**2)) < 0.3
    assert np.max(err) < 1.0


def test_receiver_turn_entry_error_stays_bounded(racetrack: np.ndarray) -> None:
    # known gap: the f16 flies the entry with ~2 deg of sideslip, whose side
    # force the bank feed-forward does not see (2.2 m peak; 2.7 m before)
    err = _station_error_m(_window(racetrack, 45.0, 62.0), 1)
    assert np.max(err) < 2.5


def test_paper_uav_leader_turn_is_coordinated_and_held(paper_turn: np.ndarray) -> None:
    steady = _window(paper_turn, 25.0, 40.0)
    rate_deg_s = np.degrees(steady[:, 0, AC.R_RAD_S] / np.cos(steady[:, 0, AC.PHI_RAD]))
    assert abs(np.mean(rate_deg_s) - 6.0) < 0.5
    assert np.max(np.abs(np.degrees(steady[:, 0, AC.BETA_RAD]))) < 0.5
    err = _station_error_m(steady, 1)
    assert math.sqrt(np.mean(err**2)) < 0.1             # metres; the span is 0.88 m
