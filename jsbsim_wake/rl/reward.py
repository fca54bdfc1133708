"""The station-keeping reward: a bounded cost in [0, 1] per step, its terms named.

Per agent and per environment step (one held action over
``steps_per_action`` simulation steps), with the action ``a`` in [-1, 1]^4
as flown (clipped)::

    r = -( w_position * tanh(|e| / position_scale_m)
         + w_velocity * tanh(|e_dot| / velocity_scale_mps)
         + w_action   * mean_j a_j^2
         + w_smooth   * mean_j ((a_j - a_prev_j) / 2)^2 )

* ``e``: the station error at the end of the step (``OBS.ERR_*``, m), ``|e|``
  its Euclidean norm; ``e_dot`` its rate (``OBS.ERR_V*``, m/s).
* ``a``: the action, i.e. the controls off trim (absolute mode) or off the
  built-in autopilot (residual mode) in units of the authority, so that a
  zero residual costs nothing and the built-in autopilot is never charged
  for its own controls.  ``a_prev``: the previous step's action (0 at reset).
* Every term lies in [0, 1] and the weights sum to at most 1, so
  ``r`` is in [-1, 0]; tanh keeps a slope at every error (no flat region far
  from the station) and is linear near it, which asks for precision.
* A termination (:mod:`~jsbsim_wake.rl.termination`: a fault of the run, the
  station lost, an upset) adds ``-fault_penalty`` once.  The default
  (``None``) charges the remaining n steps of the episode at the worst step
  cost, 1, discounted by ``fault_discount`` (g, default 0.99):
  ``(1 - g^n) / (1 - g)`` (n itself for g = 1).  Ending an episode early then
  never pays a learner whose discount is g or less: flying on costs it at most
  that much.  The default suits the usual discount 0.99; with a larger one,
  set ``fault_discount`` to it (1: every remaining step, whatever the
  discount).  An undiscounted penalty of hundreds, by contrast, swamps the
  shaping terms in a learner's normalised returns and slows learning.

``info["reward_terms"]`` holds the four weighted terms (``position``,
``velocity``, ``action``, ``smooth``, each <= 0) and ``fault`` (the penalty,
0 unless the step terminated); they sum to the reward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import IntEnum

from jsbsim_wake.errors import InputError


class TERM(IntEnum):
    """Columns of the reward terms array (the flight's ``(k, len(TERM))`` buffer)."""

    POSITION = 0
    VELOCITY = 1
    ACTION = 2
    SMOOTH = 3
    FAULT = 4


TERM_NAMES = tuple(t.name.lower() for t in TERM)


@dataclass(frozen=True)
class RewardWeights:
    """Weights and scales of the reward (see the module docstring)."""

    position: float = 0.8                   #: weight of tanh(|e| / position_scale_m)
    velocity: float = 0.1                   #: weight of tanh(|e_dot| / velocity_scale_mps)
    action: float = 0.05                    #: weight of the mean squared action
    smooth: float = 0.05                    #: weight of the mean squared action change (halved)
    position_scale_m: float = 2.0           #: error at which the position term is tanh(1) = 0.76, m
    velocity_scale_mps: float = 1.0         #: error rate at which the velocity term is tanh(1), m/s
    fault_penalty: float | None = None      #: once, on a termination; None: the discounted remaining steps
    fault_discount: float = 0.99            #: the discount of the default penalty (<= 1)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name == "fault_penalty":
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value < 0:
                raise InputError(f"reward.{f.name}: must be a finite number >= 0, got {value!r}")
        if self.fault_discount > 1.0:
            raise InputError(f"reward.fault_discount: must be <= 1, got {self.fault_discount!r}")
        for name in ("position_scale_m", "velocity_scale_mps"):
            if getattr(self, name) <= 0:
                raise InputError(f"reward.{name}: must be > 0, got {getattr(self, name)!r}")
        total = self.position + self.velocity + self.action + self.smooth
        if total > 1.0 + 1e-9:
            raise InputError(f"reward: the weights position + velocity + action + smooth must sum to at most 1 "
                             f"(the step reward stays in [-1, 0]), got {total:g}")

    @classmethod
    def coerce(cls, value: "RewardWeights | dict | None") -> "RewardWeights":
        """A RewardWeights from itself, a mapping of its fields, or None (the defaults)."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            known = {f.name for f in fields(cls)}
            unknown = sorted(set(value) - known)
            if unknown:
                raise InputError(f"reward: unknown key {unknown[0]!r} (keys: {', '.join(sorted(known))})")
            return cls(**value)
        raise InputError(f"reward: must be a RewardWeights or a mapping of its fields, got {type(value).__name__}")

    def fault_cost(self, remaining_steps: int) -> float:
        """The penalty of a termination with ``remaining_steps`` environment steps left in the episode."""
        if self.fault_penalty is not None:
            return float(self.fault_penalty)
        n = max(remaining_steps, 1)
        g = self.fault_discount
        return float(n) if g >= 1.0 else (1.0 - g ** n) / (1.0 - g)
