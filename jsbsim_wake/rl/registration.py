"""The Gymnasium id of the station-keeping environment, and its registration.

``register_envs`` is the target of the package's ``gymnasium.envs`` entry
point (``pyproject.toml``) and is also called by ``import jsbsim_wake.rl``.
It imports nothing heavy: the environment class is named by string and loaded
by :func:`gymnasium.make`.

Gymnasium 1.x no longer reads the ``gymnasium.envs`` entry points (its plugin
loader was removed in 1.0; 0.26-0.29 called them on ``import gymnasium``).
With 1.x, a script that has not imported us names the module in the id,
which Gymnasium imports before it looks the id up::

    gymnasium.make("jsbsim_wake.rl:jsbsim_wake/StationKeeping-v0", scenario="refueling")
"""

from __future__ import annotations

#: the namespaced Gymnasium id (namespace = the entry point's name)
ENV_ID = "jsbsim_wake/StationKeeping-v0"
#: the same id with the module that registers it, for ``gymnasium.make`` with no import of ours first
MODULE_ENV_ID = f"jsbsim_wake.rl:{ENV_ID}"
ENTRY_POINT = "jsbsim_wake.rl.gym_env:StationKeepingEnv"


def register_envs() -> None:
    """Register :data:`ENV_ID` with Gymnasium (idempotent: a second call changes nothing)."""
    import gymnasium
    from gymnasium.envs.registration import registry

    if ENV_ID in registry:
        return
    # truncation is the scenario's duration, handled by the environment: no TimeLimit wrapper
    gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT)
