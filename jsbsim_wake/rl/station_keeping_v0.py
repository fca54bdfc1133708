"""PettingZoo's module convention for :class:`~jsbsim_wake.rl.parallel_env.StationKeepingParallelEnv`.

As PettingZoo's bundled environments are used::

    from jsbsim_wake.rl import station_keeping_v0

    par = station_keeping_v0.parallel_env()          # ParallelEnv: every agent acts at once
    aec = station_keeping_v0.env()                   # AECEnv: agents act in turn (PettingZoo's conversion)

Keyword arguments are those of
:class:`~jsbsim_wake.rl.parallel_env.StationKeepingParallelEnv` (default task
``echelon``: agents ``wing1`` and ``wing2``).  The AEC form is PettingZoo's
own :func:`pettingzoo.utils.conversions.parallel_to_aec`: each agent's action
is collected in turn, and the flight steps once the last agent of the cycle
has acted, so both forms fly the same episode from the same actions.  The
suffix ``_v0`` versions the observation, action, reward and tasks.
"""

from __future__ import annotations

from pettingzoo.utils.conversions import parallel_to_aec

from jsbsim_wake.rl.parallel_env import StationKeepingParallelEnv


def parallel_env(**kwargs) -> StationKeepingParallelEnv:
    """The parallel environment (keywords of :class:`StationKeepingParallelEnv`)."""
    return StationKeepingParallelEnv(**kwargs)


def env(**kwargs):
    """The AEC environment: :func:`parallel_env` through PettingZoo's ``parallel_to_aec``."""
    return parallel_to_aec(parallel_env(**kwargs))


raw_env = StationKeepingParallelEnv

__all__ = ["env", "parallel_env", "raw_env"]
