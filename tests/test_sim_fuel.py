"""The fuel gauge (what ground stations see as the battery) against the model files and the fuel burnt.

Known answers: a freshly loaded model holds what its XML's ``<tank>``
elements say (contents over the capacity of the tanks that hold fuel; the
F-16's two empty drop tanks count for nothing); over a run, the fuel mass
falls by the integral of the fuel flow JSBSim reports.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.jsbsim_io.loader import load_model
from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.fuel import FuelGauge
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import AC
from model_tanks import initial_fuel, tanks_in_xml

class _Vehicle:
    def __init__(self, fdm):
        self.fdm = fdm


@pytest.mark.parametrize("model", ["f16", "737"])
def test_a_loaded_model_holds_what_its_tanks_say(model):
    loaded = load_model(model)
    loaded.fdm.run_ic()
    assert tanks_in_xml(model)
    fraction, mass_kg = initial_fuel(model)
    (fuel,) = FuelGauge([_Vehicle(loaded.fdm)]).fuel()
    assert fuel.fraction == pytest.approx(fraction, rel=1e-9)
    assert fuel.mass_kg == pytest.approx(mass_kg, rel=1e-9)


def test_a_model_without_tanks_has_an_unknown_fuel():
    loaded = load_model("paper_uav")
    loaded.fdm.run_ic()
    (fuel,) = FuelGauge([_Vehicle(loaded.fdm)]).fuel()
    assert math.isnan(fuel.fraction) and math.isnan(fuel.mass_kg)


def test_over_a_run_the_fuel_falls_by_the_fuel_burnt():
    loop = StepLoop(load_scenario("refueling"), RunOptions(duration_s=5.0, out_path=None))
    gauge = FuelGauge(loop.sim.vehicles)
    assert loop.start()
    before = gauge.fuel()
    flows = []
    while not loop.done:
        loop.act()
        if not loop.done:
            flows.append(loop.sim.telemetry.aircraft[:, AC.FUEL_FLOW_KG_S].copy())
    after = gauge.fuel()
    assert loop.ok, loop.reason
    burnt_kg = np.sum(flows, axis=0) * loop.scenario.dt_s     # each step burns its flow over one step
    for b, a, burnt in zip(before, after, burnt_kg):
        assert burnt > 0.1                                   # both engines run: a kilogram or so in 5 s
        assert b.mass_kg - a.mass_kg == pytest.approx(burnt, rel=0.02)
        assert a.fraction < b.fraction
        assert (b.fraction - a.fraction) == pytest.approx((b.mass_kg - a.mass_kg) * b.fraction / b.mass_kg,
                                                          rel=1e-6)
