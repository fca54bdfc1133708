"""The Gymnasium ids of the tasks, and their registration.

======================================  ======================================  =========================
id                                      task (:mod:`~jsbsim_wake.rl.tasks`)     default agent rate
======================================  ======================================  =========================
``jsbsim_wake/StationKeeping-v0``       ``station-keeping`` (formation, calm)   20 Hz
``jsbsim_wake/RefuelingContact-v0``     ``refueling-contact`` (turbulence)      10 Hz
======================================  ======================================  =========================

``register_envs`` is called by ``import jsbsim_wake.rl``.  It imports nothing heavy: the environment class is named by string and loaded
by :func:`gymnasium.make`.  Keyword arguments of ``gymnasium.make`` go to
:class:`~jsbsim_wake.rl.gym_env.StationKeepingEnv` (``residual=True``,
``scenario="refueling"`` to fly a scenario as written on the first id, ...).

Gymnasium >= 1.0 (the version this package requires) reads no plugin entry
points, so the package declares none: a script that has not imported us names
the module in the id, which Gymnasium imports before it looks the id up::

    gymnasium.make("jsbsim_wake.rl:jsbsim_wake/StationKeeping-v0")
"""

from __future__ import annotations

#: the namespaced Gymnasium ids (namespace ``jsbsim_wake``)
ENV_ID = "jsbsim_wake/StationKeeping-v0"
REFUELING_ENV_ID = "jsbsim_wake/RefuelingContact-v0"
#: the first id with the module that registers it, for ``gymnasium.make`` with no import of ours first
MODULE_ENV_ID = f"jsbsim_wake.rl:{ENV_ID}"
ENTRY_POINT = "jsbsim_wake.rl.gym_env:StationKeepingEnv"

#: id -> the keyword arguments it adds (the task)
ENV_IDS: dict[str, dict[str, str]] = {ENV_ID: {}, REFUELING_ENV_ID: {"task": "refueling-contact"}}


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` with Gymnasium (idempotent: a second call changes nothing)."""
    import gymnasium
    from gymnasium.envs.registration import registry

    for env_id, kwargs in ENV_IDS.items():
        if env_id in registry:
            continue
        # truncation is the task's duration, handled by the environment: no TimeLimit wrapper
        gymnasium.register(id=env_id, entry_point=ENTRY_POINT, kwargs=dict(kwargs))
