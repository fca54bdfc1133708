"""Reinforcement learning in the wake: Gymnasium and PettingZoo environments (the ``rl`` extra).

::

    import gymnasium
    import jsbsim_wake.rl                          # registers the ids
    env = gymnasium.make("jsbsim_wake/StationKeeping-v0")                    # formation, calm
    env = gymnasium.make("jsbsim_wake/RefuelingContact-v0", residual=True)   # contact, turbulence

    from jsbsim_wake.rl import station_keeping_v0  # PettingZoo, one agent per trailer
    par = station_keeping_v0.parallel_env()        # the echelon task: wing1, wing2
    aec = station_keeping_v0.env()                 # the same through PettingZoo's parallel_to_aec

Modules: :mod:`~.tasks` (the tasks), :mod:`~.layout` (the observation
columns :class:`OBS`, their scales, the action modes and the spaces),
:mod:`~.reward`, :mod:`~.termination`, :mod:`~.info` (the info dicts), :mod:`~.flight` (the core the
environments share), :mod:`~.gym_env`, :mod:`~.parallel_env`,
:mod:`~.station_keeping_v0`, :mod:`~.render`, :mod:`~.evaluate`,
:mod:`~.registration`, :mod:`~.bench` (throughput).
"""

from __future__ import annotations

import importlib
from typing import Any

try:
    import gymnasium  # noqa: F401
except ModuleNotFoundError as exc:          # the optional extra is missing
    raise ModuleNotFoundError(f"jsbsim_wake.rl needs the rl extra: pip install 'jsbsim-wake[rl]' ({exc})") from None

from jsbsim_wake.rl.registration import ENV_ID, ENV_IDS, MODULE_ENV_ID, REFUELING_ENV_ID, register_envs

register_envs()

_API = {
    "StationKeepingEnv": "jsbsim_wake.rl.gym_env",
    "StationKeepingParallelEnv": "jsbsim_wake.rl.parallel_env",
    "station_keeping_v0": None,
    "Task": "jsbsim_wake.rl.tasks",
    "TASKS": "jsbsim_wake.rl.tasks",
    "OBS": "jsbsim_wake.rl.layout",
    "N_OBS": "jsbsim_wake.rl.layout",
    "OBS_SCALE": "jsbsim_wake.rl.layout",
    "OBS_BOUND": "jsbsim_wake.rl.layout",
    "ActionMode": "jsbsim_wake.rl.layout",
    "CTL": "jsbsim_wake.sim.observation",
    "RewardWeights": "jsbsim_wake.rl.reward",
    "Termination": "jsbsim_wake.rl.termination",
    "InfoLevel": "jsbsim_wake.rl.info",
    "EpisodeLimits": "jsbsim_wake.rl.termination",
    "evaluate": "jsbsim_wake.rl.evaluate",
    "env_steps_per_s": "jsbsim_wake.rl.bench",
}

__all__ = ["ENV_ID", "ENV_IDS", "MODULE_ENV_ID", "REFUELING_ENV_ID", "register_envs", *_API]


def __getattr__(name: str) -> Any:
    # lazy: PettingZoo and the simulation load only when used
    if name in _API:
        module = _API[name]
        if module is None:                  # a submodule (PettingZoo's convention: module.env(), .parallel_env())
            return importlib.import_module(f"jsbsim_wake.rl.{name}")
        return getattr(importlib.import_module(module), name)
    raise AttributeError(f"module 'jsbsim_wake.rl' has no attribute {name!r}")
