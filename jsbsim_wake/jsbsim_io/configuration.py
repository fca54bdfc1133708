"""An aircraft's configuration for its trim: flaps, landing gear and mass; and starting its engines.

What the models JSBSim ships need (measured with jsbsim 1.3.3 through
:func:`~jsbsim_wake.jsbsim_io.trim.trim_aircraft`, README "Approach and
departure"): the airliners do not trim at approach speeds with the flaps up
("wdot doesn't appear to be trimmable": the wing cannot make the lift), and
the A320 trims at approach speeds only light and fast (its elevator runs out
of nose-up authority), so a scenario can set the flap lever, the gear and the
mass of each aircraft (:class:`AircraftConfiguration`).

* **Flaps**: ``fcs/flap-cmd-norm``, the flap lever 0 (up) .. 1 (full).  Each
  model maps it to its own detents (B747, MD11, global5000: 0.5 = 15 deg,
  1 = 30 deg; 787-8: 35 deg x lever; A320: 40 deg x lever; 737: 0.125 per
  detent, 1 = flaps 40; c172p: 30 deg x lever).  JSBSim's trim moves the flap
  actuator to the commanded position at once (its FCS runs in trim mode), so
  the aircraft is trimmed in the final configuration.
* **Gear**: ``gear/gear-cmd-norm`` 0 (up) or 1 (down); a model without the lever (fixed
  gear, or none) is left as it is.
* **Mass**: the fuel is scaled so that the aircraft weighs ``mass_kg``: every
  tank that holds fuel in the model's file keeps its share of the total, none
  beyond its capacity.  The dry mass (empty weight plus point masses) is the
  model's own.

Engines: turbines start with ``propulsion/engine[i]/set-running`` (as before);
piston engines (models with magnetos) need JSBSim's own start-up,
``propulsion/set-running = -1`` (``FGPropulsion::InitRunning``: magnetos on,
the propeller spun up to a steady state).  Setting ``set-running`` on a piston
engine alone leaves it stopped: the c172p then reads 0 rpm and its trim fails
("udot doesn't appear to be trimmable").
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.units import KG_PER_LB

#: Throttle every engine is set to before the trim (the trim finds its own).
INITIAL_THROTTLE = 0.6
#: More tanks, point masses than any model has.
_MAX_ITEMS = 64


class Gear(str, enum.Enum):
    """Landing-gear lever."""

    UP = "up"
    DOWN = "down"

    @property
    def command(self) -> float:
        """``gear/gear-cmd-norm``."""
        return 1.0 if self is Gear.DOWN else 0.0


@dataclass(frozen=True)
class AircraftConfiguration:
    """Flaps, gear and mass of one aircraft for its trim (and the whole run).

    The default is the cruise configuration the project always flew: flaps
    up, gear up, the model's own fuel.
    """

    flaps: float = 0.0              #: flap lever ``fcs/flap-cmd-norm``, 0 (up) .. 1 (full)
    gear: Gear = Gear.UP
    mass_kg: float | None = None    #: total mass, kg (the fuel is scaled to it); None: the model's own

    def __post_init__(self) -> None:
        if not (isinstance(self.flaps, (int, float)) and 0.0 <= self.flaps <= 1.0):
            raise InputError(f"flaps: must be in [0, 1], got {self.flaps!r}")
        if self.mass_kg is not None and not (math.isfinite(self.mass_kg) and self.mass_kg > 0.0):
            raise InputError(f"mass_kg: must be > 0, got {self.mass_kg!r}")

    @property
    def is_default(self) -> bool:
        return self == AircraftConfiguration()


@dataclass(frozen=True)
class MassBudget:
    """What a loaded model weighs: dry (empty + point masses) and its fuel, kg."""

    dry_kg: float
    fuel_kg: tuple[float, ...]          #: per tank, as the model's file loads it
    capacity_kg: tuple[float, ...]      #: per tank (0 where the file loads it empty: unknown)

    @property
    def default_kg(self) -> float:
        return self.dry_kg + sum(self.fuel_kg)

    @property
    def max_kg(self) -> float:
        """Heaviest reachable by scaling the fuel (tanks the file loads empty stay empty)."""
        return self.dry_kg + sum(c for c, f in zip(self.capacity_kg, self.fuel_kg) if f > 0.0)


def _count(pm, template: str) -> int:
    n = 0
    while n < _MAX_ITEMS and pm.hasNode(template.format(i=n)):
        n += 1
    return n


def mass_budget(fdm) -> MassBudget:
    """The model's dry mass and fuel load, from a freshly loaded (or reset) FDM.

    The capacity of a tank is its contents over its fill fraction
    (``pct-full``); JSBSim has no capacity property.
    """
    pm = fdm.get_property_manager()
    dry_lb = fdm[P.EMPTY_WEIGHT_LB.name]
    for i in range(_count(pm, P.POINTMASS_WEIGHT_LB.name)):
        dry_lb += fdm[P.POINTMASS_WEIGHT_LB.at(i).name]
    fuel, capacity = [], []
    for i in range(_count(pm, P.TANK_CONTENTS_LB.name)):
        contents = fdm[P.TANK_CONTENTS_LB.at(i).name]
        pct = fdm[P.TANK_PCT_FULL.at(i).name]
        fuel.append(contents * KG_PER_LB)
        capacity.append(contents * 100.0 / pct * KG_PER_LB if pct > 0.0 else 0.0)
    return MassBudget(dry_lb * KG_PER_LB, tuple(fuel), tuple(capacity))


def check_configuration(fdm, name: str, config: AircraftConfiguration) -> None:
    """InputError naming the aircraft if ``config`` cannot be flown by this model.

    Called right after loading, before anything runs.
    """
    pm = fdm.get_property_manager()
    if config.flaps != 0.0 and not pm.hasNode(P.FLAP_CMD.name):
        raise InputError(f"aircraft {name!r}: flaps: the model {fdm.get_model_name()!r} has no flaps "
                         f"({P.FLAP_CMD.name})")
    if config.mass_kg is not None:
        budget = mass_budget(fdm)
        if not any(f > 0.0 for f in budget.fuel_kg):
            raise InputError(f"aircraft {name!r}: mass_kg: the model {fdm.get_model_name()!r} carries no "
                             f"fuel, its mass is fixed at {budget.default_kg:.0f} kg")
        if not budget.dry_kg < config.mass_kg <= budget.max_kg:
            raise InputError(f"aircraft {name!r}: mass_kg: {fdm.get_model_name()!r} weighs "
                             f"{budget.dry_kg:.0f} kg without fuel and at most {budget.max_kg:.0f} kg "
                             f"with its tanks full, got {config.mass_kg:g}")


def set_mass(fdm, mass_kg: float) -> None:
    """Scale the fuel so that the aircraft weighs ``mass_kg`` (before ``run_ic``; checked by
    :func:`check_configuration`).  Each fuelled tank keeps its share of the file's load."""
    budget = mass_budget(fdm)
    scale = (mass_kg - budget.dry_kg) / sum(budget.fuel_kg)
    for i, fuel in enumerate(budget.fuel_kg):
        if fuel > 0.0:
            contents = min(fuel * scale, budget.capacity_kg[i])
            fdm[P.TANK_CONTENTS_LB.at(i).name] = contents / KG_PER_LB


def start_engines(fdm, n_engines: int) -> None:
    """Every engine running at :data:`INITIAL_THROTTLE`, piston engines started JSBSim's way.

    Call after ``run_ic``.  Turbines: ``set-running`` per engine.  Piston
    engines (the model has magnetos): also ``propulsion/set-running = -1``.
    """
    pm = fdm.get_property_manager()
    for i in range(n_engines):
        fdm[P.ENGINE_SET_RUNNING.at(i).name] = 1
        fdm[P.THROTTLE_CMD.at(i).name] = INITIAL_THROTTLE
    if pm.hasNode(P.MAGNETO_CMD.name):
        fdm[P.MAGNETO_CMD.name] = 3
        for i in range(n_engines):
            if pm.hasNode(P.MIXTURE_CMD.at(i).name):
                fdm[P.MIXTURE_CMD.at(i).name] = 1.0
        fdm[P.PROPULSION_SET_RUNNING.name] = -1


def set_levers(fdm, config: AircraftConfiguration) -> None:
    """Flap lever and gear lever (after ``run_ic``, before the trim)."""
    pm = fdm.get_property_manager()
    if pm.hasNode(P.GEAR_CMD.name):
        fdm[P.GEAR_CMD.name] = config.gear.command
    if pm.hasNode(P.FLAP_CMD.name):
        fdm[P.FLAP_CMD.name] = config.flaps


__all__ = ["AircraftConfiguration", "Gear", "INITIAL_THROTTLE", "MassBudget", "check_configuration",
           "mass_budget", "set_levers", "set_mass", "start_engines"]
