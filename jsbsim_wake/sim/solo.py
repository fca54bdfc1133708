"""The solo reference of a run: every aircraft's thrust and fuel flow flying alone.

Two forms (:class:`~jsbsim_wake.metrics.solo.SoloKind`), chosen by
:class:`SoloMode` (``RunOptions.solo``):

* the *constant* reference, :func:`measure_solo_reference`.  Right after the
  trim JSBSim's fuel flow is stale: during the trim
  ``FGPropulsion::ConsumeFuel`` returns early, so ``fuel-flow-rate-pps`` still
  holds the value of the last ``run()`` before it (README, Conventions; the
  737 reads 0.195 kg/s there against 0.777 kg/s one step later).  The
  reference is therefore taken from a settled solo state: one step after the
  trim, flown with every wake input at zero, at the trimmed controls.  The
  FDM clocks are set back afterwards, so the run's t = 0 is unchanged.  Every
  run measures it (that one step is part of every run's trajectory).
* the *solo run*, :func:`fly_solo_run`: after the run, the same scenario is
  flown again for the steps the run flew, with the wake off and no outputs
  (no recording, MAVLink or live view), through the same air: the same seed,
  so the same JSBSim turbulence (seed + i per aircraft) or the very same
  shared field (its generated values reused, its filters started afresh).
  Every aircraft flies the same autopilots and scripts; a scenario
  ``controller`` is made again by its factory; an aircraft that the caller
  flew (``Session.step`` overrides) flies the built-in autopilot; the
  ground station's parameter changes are replayed at the steps they arrived.
  Its per-step thrust and fuel flow are the reference, sample for sample.
  It steps through the same :class:`~jsbsim_wake.sim.loop.StepLoop` on FDMs
  reused from the run's :class:`~jsbsim_wake.jsbsim_io.pool.FdmPool`, and
  costs about as much as the run's own stepping.

A run in calm air is deterministic, so :attr:`SoloMode.AUTO` flies the solo
run only in turbulence; there the constant reference is biased (a gust field
changes the mean thrust of an aircraft that feels no wake by percent).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from enum import Enum

from jsbsim_wake.metrics.history import History
from jsbsim_wake.metrics.solo import SoloReference
from jsbsim_wake.scenario import Scenario, Turbulence
from jsbsim_wake.telemetry import AC


class SoloMode(str, Enum):
    """When a run flies its solo run (``RunOptions.solo``, ``run --solo``, ``Session(solo=)``, sweeps' ``solo``)."""

    AUTO = "auto"           #: in turbulence (JSBSim's own or the shared field); in calm air the constant
    FLOWN = "flown"         #: always, calm air too (the exact reference, also for the fuel burnt)
    CONSTANT = "constant"   #: never: the constant reference after the trim (biased in turbulence)


def turbulent(scenario: Scenario) -> bool:
    """Whether ``scenario`` flies in turbulence: JSBSim's own model or the shared field."""
    atm = scenario.atmosphere
    return atm.jsbsim_turbulence is not Turbulence.NONE or atm.shared_turbulence() is not None


def flies_solo_run(mode: SoloMode, scenario: Scenario) -> bool:
    """Whether a run of ``scenario`` under ``mode`` flies its solo run."""
    mode = SoloMode(mode)
    return mode is SoloMode.FLOWN or (mode is SoloMode.AUTO and turbulent(scenario))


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


@dataclass(frozen=True, eq=False)
class SoloRun:
    """What a run's solo run left: its full-rate history (one entry per step flown) and how it ended.

    requested: the steps it was to fly (the run's); wall_time_s: its cost, s;
    same_run: True when the run itself was its solo run (wake off, nothing
    flown by the caller), so nothing was flown again.
    """

    history: History
    requested: int
    reason: str
    ok: bool
    wall_time_s: float
    same_run: bool = False

    @property
    def steps(self) -> int:
        return self.history.n

    @property
    def complete(self) -> bool:
        return self.steps >= self.requested

    def text(self) -> str:
        """One line for the run summary and the recording's status."""
        if self.same_run:
            return f"the run itself (wake off): {self.steps} steps"
        if self.complete:
            return (f"flown again, wake off, same seed and air: {self.steps} steps in "
                    f"{self.wall_time_s:.2f} s wall")
        return (f"flown again, wake off, same seed and air: stopped after {self.steps} of {self.requested} "
                f"steps ({self.reason}); against solo over those steps only")


def fly_solo_run(scenario: Scenario, options, steps: int, *, turbulence=None,
                 changes: Mapping[int, Sequence[object]] | None = None) -> SoloRun:
    """Fly ``scenario`` (with the run's seed) for ``steps`` steps with the wake off and no outputs.

    options: the run's :class:`~jsbsim_wake.sim.run_summary.RunOptions` (its
    FDM pool and verbosity are kept, every output and the pacing dropped);
    turbulence: the run's :class:`~jsbsim_wake.physics.turbulence.shared.SharedTurbulence`,
    whose field is flown again (None: none, or JSBSim's own from the seed);
    changes: the ground station's parameter changes by step
    (:class:`~jsbsim_wake.mavlink.params.ParamChange`), replayed.  Never raises
    for a fault of its own: the run it leaves says why it stopped.
    """
    from jsbsim_wake.sim.loop import StepLoop

    solo_options = replace(options, duration_s=steps * scenario.dt_s, wake=False, out_path=None,
                           record_rate_hz=None, visual_rate_hz=None, writer_factory=None, stream=None,
                           speed=None, live=None, before_build=None, history_columns=(),
                           solo=SoloMode.CONSTANT)
    t0 = time.perf_counter()
    loop = None
    try:
        loop = StepLoop(scenario, solo_options, shared_turbulence=turbulence, replay=changes)
        loop.run()
        reason, ok = loop.reason, loop.ok
    except KeyboardInterrupt:     # while it was set up: the run keeps what it has
        reason, ok = "interrupted", False
    except Exception as exc:  # noqa: BLE001 - e.g. a factory that fails the second time: the run keeps its result
        reason, ok = f"error: {type(exc).__name__}: {exc}", False
    history = loop.history if loop is not None else History(len(scenario.aircraft), 1)
    return SoloRun(history, steps, reason, ok, time.perf_counter() - t0)
