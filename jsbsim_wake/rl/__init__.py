"""Reinforcement learning in the wake: Gymnasium and PettingZoo environments (the ``rl`` extra).

::

    import gymnasium
    import jsbsim_wake.rl                          # registers jsbsim_wake/StationKeeping-v0
    env = gymnasium.make("jsbsim_wake/StationKeeping-v0", scenario="refueling")

    from jsbsim_wake.rl import StationKeepingParallelEnv
    par = StationKeepingParallelEnv("echelon")     # one agent per trailer

Modules: :mod:`~.layout` (the observation columns :class:`OBS` and the
spaces), :mod:`~.reward`, :mod:`~.flight` (the core both environments
share), :mod:`~.gym_env`, :mod:`~.parallel_env`, :mod:`~.registration`,
:mod:`~.bench` (``env_steps_per_s``).
"""

from __future__ import annotations

import importlib
from typing import Any

try:
    import gymnasium  # noqa: F401
except ModuleNotFoundError as exc:          # the optional extra is missing
    raise ModuleNotFoundError(f"jsbsim_wake.rl needs the rl extra: pip install 'jsbsim-wake[rl]' ({exc})") from None

from jsbsim_wake.rl.registration import ENV_ID, MODULE_ENV_ID, register_envs

register_envs()

_API = {
    "StationKeepingEnv": "jsbsim_wake.rl.gym_env",
    "StationKeepingParallelEnv": "jsbsim_wake.rl.parallel_env",
    "OBS": "jsbsim_wake.rl.layout",
    "N_OBS": "jsbsim_wake.rl.layout",
    "CTL": "jsbsim_wake.sim.observation",
    "RewardWeights": "jsbsim_wake.rl.reward",
    "env_steps_per_s": "jsbsim_wake.rl.bench",
}

__all__ = ["ENV_ID", "MODULE_ENV_ID", "register_envs", *_API]


def __getattr__(name: str) -> Any:
    # lazy: PettingZoo and the simulation load only when used
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'jsbsim_wake.rl' has no attribute {name!r}")
