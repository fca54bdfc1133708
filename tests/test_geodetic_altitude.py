"""Aircraft are placed, and ``alt_m`` recorded, at the WGS-84 geodetic height.

The reference is an independent closed-form ECEF -> geodetic conversion
(Vermeille 2002, J. Geodesy 76: 451-454), not the package's Bowring
iteration, applied to the ECEF position JSBSim reports.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.run import Runner, RunOptions
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import M_PER_FT

A_M = 6378137.0                     # WGS-84 semi-major axis
F = 1.0 / 298.257223563             # WGS-84 flattening
E2 = F * (2.0 - F)


def vermeille_height_m(x: float, y: float, z: float) -> float:
    """Geodetic height (m) of an ECEF point, Vermeille's closed form."""
    p = (x * x + y * y) / (A_M * A_M)
    q = (1.0 - E2) * z * z / (A_M * A_M)
    r = (p + q - E2 * E2) / 6.0
    s = E2 * E2 * p * q / (4.0 * r ** 3)
    t = (1.0 + s + math.sqrt(s * (2.0 + s))) ** (1.0 / 3.0)
    u = r * (1.0 + t + 1.0 / t)
    v = math.sqrt(u * u + E2 * E2 * q)
    w = E2 * (u + v - q) / (2.0 * v)
    k = math.sqrt(u + v + w * w) - w
    d = k * math.hypot(x, y) / (k + E2)
    return (k + E2 - 1.0) / k * math.hypot(d, z)


def test_vermeille_reference_on_known_points() -> None:
    # a point h above the ellipsoid at latitude phi: closed-form forward conversion
    for lat_deg, h in ((0.0, 0.0), (36.0, 7620.0), (-60.0, 150.0), (80.0, 12000.0)):
        phi = math.radians(lat_deg)
        n = A_M / math.sqrt(1.0 - E2 * math.sin(phi) ** 2)
        x, z = (n + h) * math.cos(phi), (n * (1.0 - E2) + h) * math.sin(phi)
        assert vermeille_height_m(x, 0.0, z) == pytest.approx(h, abs=1e-6)


@pytest.mark.parametrize("scenario", ["refueling", "formation"])
def test_aircraft_are_placed_and_recorded_at_the_geodetic_height(scenario: str) -> None:
    sc = load_scenario(scenario)
    runner = Runner(sc, RunOptions(duration_s=1.0))
    sim = runner.sim
    sim.initialise(sc.atmosphere.wind_ned_mps)      # ends with the states read
    tel = sim.telemetry.aircraft
    for i, setup in enumerate(sim.setups):
        ecef_m = tel[i, AC.ECEF_X_M:AC.ECEF_Z_M + 1]
        h_true = vermeille_height_m(*ecef_m)
        # placed where the scenario says: origin height minus the NED down offset (to 1 mm;
        # the offsets are metres, so the ellipsoid's curvature over them is below 1 mm too)
        expected = sc.origin_alt_m - setup.position_ned_m[2]
        assert h_true == pytest.approx(expected, abs=1e-3), setup.name
        # and the recorded alt_m is that geodetic height
        assert tel[i, AC.ALT_M] == pytest.approx(h_true, abs=1e-3), setup.name


def test_the_old_sea_level_height_is_not_geodetic() -> None:
    """The property the engine no longer uses differs by centimetres at 7.6 km (README, Conventions)."""
    sc = load_scenario("refueling")
    runner = Runner(sc, RunOptions(duration_s=1.0))
    sim = runner.sim
    sim.initialise(sc.atmosphere.wind_ned_mps)
    fdm = sim.vehicles[0].fdm
    h_sl = fdm["position/h-sl-ft"] * M_PER_FT
    h_geod = vermeille_height_m(*sim.telemetry.aircraft[0, AC.ECEF_X_M:AC.ECEF_Z_M + 1])
    assert 0.01 < abs(h_sl - h_geod) < 0.1
    assert np.isfinite(h_geod)
