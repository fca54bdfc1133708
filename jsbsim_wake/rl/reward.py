"""The station-keeping reward: negative weighted position error and control effort.

Per agent and per environment step (one held action, ``steps_per_action``
simulation steps)::

    r = -( position_weight_per_m * |e|  +  control_weight * mean_k sum_j (u_kj - u_trim_j)^2 )

* ``e``: the station error at the end of the step (``OBS.ERR_X_M .. ERR_Z_M``),
  m; ``|e|`` its Euclidean norm.
* ``u_kj``: control j (aileron, elevator, rudder, throttle, normalised) flown
  at simulation step k of the environment step; the mean runs over those
  steps.  ``u_trim``: the aircraft's trimmed controls of this episode.  The
  controls are those that flew, whoever chose them: in residual mode the sum
  of the built-in autopilot's controls and the action, so that a zero
  residual scores exactly the built-in autopilot.
* A fault (the episode terminates: divergence, a crashed FDM) adds
  ``-fault_penalty`` once.  ``fault_penalty=None`` charges the cost of flying
  every remaining step of the episode at the scenario's separation limit,
  ``position_weight_per_m * limits.max_separation_m * remaining_steps``, so
  that ending an episode early never pays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jsbsim_wake.errors import InputError


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward (see the module docstring)."""

    position_weight_per_m: float = 0.1      #: per metre of station error
    control_weight: float = 1.0             #: per unit of squared normalised control off trim
    fault_penalty: float | None = None      #: once, on a fault; None: the separation-limit rule

    def __post_init__(self) -> None:
        for name in ("position_weight_per_m", "control_weight", "fault_penalty"):
            value = getattr(self, name)
            if value is None and name == "fault_penalty":
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value < 0:
                raise InputError(f"{name}: must be a finite number >= 0, got {value!r}")

    def fault_cost(self, max_separation_m: float, remaining_steps: int) -> float:
        """The penalty of a fault with ``remaining_steps`` environment steps left in the episode."""
        if self.fault_penalty is not None:
            return float(self.fault_penalty)
        return self.position_weight_per_m * max_separation_m * max(remaining_steps, 1)
