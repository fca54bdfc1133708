"""jsbsim-wake: JSBSim aircraft that feel each other's wake.

The physics (``jsbsim_wake.physics``) implements the effective-wind method of
Dogan, Venkataramanan & Blake, "Modeling of Aerodynamic Coupling Between
Aircraft in Close Proximity", J. Aircraft 42(4), 2005.  It is pure, SI and
never imports jsbsim.

The library API, loaded on first use::

    from jsbsim_wake import effective_wake, GeneratorState, ReceiverState, Geometry
    from jsbsim_wake import CouplingModel, VortexSpec, VortexModel, Weighting
    from jsbsim_wake import evaluate_case            # the `coupling` JSON contract, dict in, dict out
    from jsbsim_wake import load_scenario, Runner, RunOptions, load_run
    from jsbsim_wake import SoloMode                          # RunOptions.solo: when a run flies its solo run
    from jsbsim_wake import Session, Controls, Observation   # fly your own controller in the wake
    from jsbsim_wake import TrimPoint                        # Session.trim: each aircraft's trim point
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_API: dict[str, str] = {
    "effective_wake": "jsbsim_wake.physics.coupling",
    "CouplingModel": "jsbsim_wake.physics.coupling",
    "GeneratorState": "jsbsim_wake.physics.coupling",
    "ReceiverState": "jsbsim_wake.physics.coupling",
    "WakeResult": "jsbsim_wake.physics.coupling",
    "circulation_from_lift": "jsbsim_wake.physics.coupling",
    "circulation_from_lift_coefficient": "jsbsim_wake.physics.coupling",
    "Geometry": "jsbsim_wake.physics.geometry",
    "VortexModel": "jsbsim_wake.physics.vortex",
    "VortexSpec": "jsbsim_wake.physics.vortex",
    "Weighting": "jsbsim_wake.physics.averaging",
    "evaluate_case": "jsbsim_wake.coupling_case",
    "evaluate_cases": "jsbsim_wake.coupling_case",
    "load_scenario": "jsbsim_wake.scenario",
    "Runner": "jsbsim_wake.sim.run",
    "RunOptions": "jsbsim_wake.sim.run",
    "SoloMode": "jsbsim_wake.sim.solo",
    "load_run": "jsbsim_wake.record",
    "Session": "jsbsim_wake.session",
    "Controls": "jsbsim_wake.control.signals",
    "TrimPoint": "jsbsim_wake.control.signals",
    "Observation": "jsbsim_wake.sim.observation",
    "ControllerContext": "jsbsim_wake.sim.controllers",
    "StepLoop": "jsbsim_wake.sim.loop",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    # lazy: the command line must not pay for numba and JSBSim on `--help`
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'jsbsim_wake' has no attribute {name!r}")
