"""The flight conditions the bundled models' gains are found and checked in (one place for the script and tests).

Each model has an approach configuration (flaps, gear down, on a 3 deg glide
path at 2000 ft), a departure (take-off flaps, gear up, climbing at 6 deg)
and a cruise (clean).  The configurations are the ones that trim with
margin (README, "Approach and departure"; ``tests/test_trim_configurations.py``):

======== ==================================== ================================ ======================
model    approach                             departure                        cruise
======== ==================================== ================================ ======================
B747     160 kt, flaps 0.5 (15 deg), 250 t    180 kt, flaps 0.25, +6 deg       FL300, 245 m/s
MD11     160 kt, flaps 0.5 (15 deg), 181 t    180 kt, flaps 0.25, +6 deg       FL300, 240 m/s
787-8    160 kt, flaps 1.0 (35 deg), 191 t    180 kt, flaps 0.5, +6 deg        FL350, 250 m/s
A320     160 kt, flaps 1.0 (40 deg), 55 t     180 kt, flaps 0.5, +6 deg        FL300, 230 m/s
737      140 kt, flaps 1.0 (flaps 40), 49 t   170 kt, flaps 0.5, +6 deg        FL250, 290 KTAS (737.toml as shipped)
global5000 130 kt, flaps 0.75 (22.5 deg), 36 t 150 kt, flaps 0.5, +6 deg       FL300, 220 m/s
c172p    65 kt, flaps 0.333 (10 deg), 853 kg  75 kt, flaps 0, +6 deg           5000 ft, 57 m/s
======== ==================================== ================================ ======================

The A320 is flown light (55 t, the fuel scaled to it) and fast on approach:
at its file's 64 t it trims on a 3 deg path only at 160 kt with full flap and
its pitch trim at -0.93 (7 % of the nose-up elevator left); below 145 kt it
does not trim at any weight or flap setting (its elevator runs out: README).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, Gear
from jsbsim_wake.tuning.design import Limits
from jsbsim_wake.tuning.solo import FlightCondition
from jsbsim_wake.units import MPS_PER_KT

GLIDE_SLOPE_RAD = math.radians(-3.0)
CLIMB_RAD = math.radians(6.0)
APPROACH_HEIGHT_M = 610.0        #: 2000 ft
DEPARTURE_HEIGHT_M = 450.0       #: about 1500 ft


@dataclass(frozen=True)
class ModelConditions:
    """A bundled model's approach, departure and cruise conditions and its autopilot limits."""

    model: str
    approach: FlightCondition
    departure: FlightCondition
    cruise: FlightCondition
    limits: Limits = Limits()
    tune_cruise: bool = True      #: False: the cruise file ships already (737.toml) and is left alone

    @property
    def approach_gains(self) -> str:
        return f"{self.model}_approach"


def _conditions(model: str, approach_kt: float, approach_cfg: AircraftConfiguration, departure_kt: float,
                departure_cfg: AircraftConfiguration, cruise_m: float, cruise_mps: float,
                limits: Limits = Limits(), tune_cruise: bool = True) -> ModelConditions:
    return ModelConditions(
        model=model,
        approach=FlightCondition(model, approach_kt * MPS_PER_KT, APPROACH_HEIGHT_M, GLIDE_SLOPE_RAD, approach_cfg),
        departure=FlightCondition(model, departure_kt * MPS_PER_KT, DEPARTURE_HEIGHT_M, CLIMB_RAD, departure_cfg),
        cruise=FlightCondition(model, cruise_mps, cruise_m, 0.0, AircraftConfiguration()),
        limits=limits, tune_cruise=tune_cruise)


_DOWN, _UP = Gear.DOWN, Gear.UP
BUNDLED: dict[str, ModelConditions] = {c.model: c for c in (
    _conditions("B747", 160.0, AircraftConfiguration(0.5, _DOWN), 180.0, AircraftConfiguration(0.25, _UP),
                9144.0, 245.0),
    _conditions("MD11", 160.0, AircraftConfiguration(0.5, _DOWN), 180.0, AircraftConfiguration(0.25, _UP),
                9144.0, 240.0),
    _conditions("787-8", 160.0, AircraftConfiguration(1.0, _DOWN), 180.0, AircraftConfiguration(0.5, _UP),
                10668.0, 250.0),
    _conditions("A320", 160.0, AircraftConfiguration(1.0, _DOWN, 55000.0), 180.0, AircraftConfiguration(0.5, _UP),
                9144.0, 230.0),
    _conditions("737", 140.0, AircraftConfiguration(1.0, _DOWN), 170.0, AircraftConfiguration(0.5, _UP),
                7620.0, 290.0 * MPS_PER_KT, tune_cruise=False),
    _conditions("global5000", 130.0, AircraftConfiguration(0.75, _DOWN), 150.0, AircraftConfiguration(0.5, _UP),
                9144.0, 220.0),
    _conditions("c172p", 65.0, AircraftConfiguration(1.0 / 3.0, _DOWN), 75.0, AircraftConfiguration(0.0, _DOWN),
                1524.0, 57.0, Limits(bank_limit_rad=math.radians(30.0), pitch_limit_rad=math.radians(10.0))),
)}

__all__ = ["APPROACH_HEIGHT_M", "BUNDLED", "CLIMB_RAD", "DEPARTURE_HEIGHT_M", "GLIDE_SLOPE_RAD", "ModelConditions"]
