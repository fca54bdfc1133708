"""jsbsim-wake: JSBSim aircraft that feel each other's wake.

The physics (``jsbsim_wake.physics``) implements the effective-wind method of
Dogan, Venkataramanan & Blake, "Modeling of Aerodynamic Coupling Between
Aircraft in Close Proximity", J. Aircraft 42(4), 2005.  It is pure, SI and
never imports jsbsim.

The library API (the names below; everything else is internal and may change),
loaded on first use::

    from jsbsim_wake import Session, Controls, Observation, TrimPoint   # fly your own controller in the wake
    from jsbsim_wake import ControllerContext, SoloMode                 # a scenario's controller factory; Session(solo=)
    from jsbsim_wake import load_scenario, Scenario                     # scenario files, validated on load
    from jsbsim_wake import effective_wake, GeneratorState, ReceiverState, Geometry, WakeResult
    from jsbsim_wake import CouplingModel, VortexSpec, VortexModel, Weighting, circulation_from_lift
    from jsbsim_wake import evaluate_case, evaluate_cases               # the `coupling` JSON contract
    from jsbsim_wake import load_run, Run                               # read a recorded run (MCAP)
    from jsbsim_wake import WakeError, InputError, RunFault             # the exception hierarchy

The command line (``jsbsim-wake``) is a user of this API; :mod:`jsbsim_wake.cli`
is never imported by the library.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_API: dict[str, str] = {
    # flying
    "Session": "jsbsim_wake.session",
    "Controls": "jsbsim_wake.control.signals",
    "TrimPoint": "jsbsim_wake.control.signals",
    "Observation": "jsbsim_wake.sim.observation",
    "ControllerContext": "jsbsim_wake.sim.controllers",
    "SoloMode": "jsbsim_wake.sim.solo",
    # scenarios
    "load_scenario": "jsbsim_wake.scenario",
    "Scenario": "jsbsim_wake.scenario",
    # the coupling evaluation (pure physics)
    "effective_wake": "jsbsim_wake.physics.coupling",
    "CouplingModel": "jsbsim_wake.physics.coupling",
    "GeneratorState": "jsbsim_wake.physics.coupling",
    "ReceiverState": "jsbsim_wake.physics.coupling",
    "WakeResult": "jsbsim_wake.physics.coupling",
    "circulation_from_lift": "jsbsim_wake.physics.coupling",
    "Geometry": "jsbsim_wake.physics.geometry",
    "VortexModel": "jsbsim_wake.physics.vortex",
    "VortexSpec": "jsbsim_wake.physics.vortex",
    "Weighting": "jsbsim_wake.physics.averaging",
    "evaluate_case": "jsbsim_wake.coupling_case",
    "evaluate_cases": "jsbsim_wake.coupling_case",
    # reading a run
    "load_run": "jsbsim_wake.record",
    "Run": "jsbsim_wake.record",
    # errors
    "WakeError": "jsbsim_wake.errors",
    "InputError": "jsbsim_wake.errors",
    "RunFault": "jsbsim_wake.errors",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    # lazy: the command line must not pay for numba and JSBSim on `--help`
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'jsbsim_wake' has no attribute {name!r}")
