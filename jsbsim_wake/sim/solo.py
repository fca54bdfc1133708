"""The solo reference of a run: every aircraft's thrust and fuel flow flying alone.

Right after the trim JSBSim's fuel flow is stale: during the trim
``FGPropulsion::ConsumeFuel`` returns early, so ``fuel-flow-rate-pps`` still
holds the value of the last ``run()`` before it (README, Conventions; the 737
reads 0.195 kg/s there against 0.777 kg/s one step later).  The reference is
therefore taken from a settled solo state: one step after the trim, flown
with every wake input at zero, at the trimmed controls.  The FDM clocks are
set back afterwards, so the run's t = 0 is unchanged.
"""

from __future__ import annotations

from jsbsim_wake.metrics.solo import SoloReference
from jsbsim_wake.telemetry import AC


def measure_solo_reference(sim) -> dict[str, SoloReference]:
    """Step every FDM of ``sim`` (a trimmed :class:`~jsbsim_wake.sim.engine.CoSimulation`) once
    with the wake off (:meth:`~jsbsim_wake.sim.engine.CoSimulation.probe_solo`) and return each
    aircraft's thrust and fuel flow, by name.

    Leaves the telemetry filled for that state (the wake computed for the next step).
    """
    sim.probe_solo()
    rows = sim.telemetry.aircraft
    return {v.name: SoloReference(float(rows[i, AC.THRUST_N]), float(rows[i, AC.FUEL_FLOW_KG_S]))
            for i, v in enumerate(sim.vehicles)}
