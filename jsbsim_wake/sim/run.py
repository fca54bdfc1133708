"""A scripted run: ``jsbsim-wake run`` and the library's :class:`Runner`.

A thin user of the one step loop (:class:`~jsbsim_wake.sim.loop.StepLoop`):
the loop owns the co-simulation, the autopilots, the outputs and the fault
handling; a run starts it and acts until it is done.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

from jsbsim_wake.scenario import Scenario
from jsbsim_wake.sim.loop import CHECK_EVERY_STEPS, StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.sim.summary import RunSummary

__all__ = ["CHECK_EVERY_STEPS", "RunOptions", "RunSummary", "Runner", "default_out_path"]


def default_out_path(scenario: Scenario, now: datetime | None = None) -> Path:
    now = now or datetime.now(timezone.utc)
    return Path("runs") / f"{scenario.name}-{now.strftime('%Y%m%dT%H%M%SZ')}.mcap"


class Runner:
    """One scripted run of a scenario with the built-in autopilots (and the scenario's controllers).

    Everything bad input can break is checked here, before anything runs or
    is written.  ``writer``: a recorder process started earlier
    (:class:`~jsbsim_wake.record.WriterProcess`), so that its start-up
    overlaps the caller's.
    """

    def __init__(self, scenario: Scenario, options: RunOptions = RunOptions(), *, writer=None) -> None:
        self.loop = StepLoop(scenario, options, writer=writer)
        self.scenario = scenario
        self.options = options
        self.duration_s = self.loop.duration_s

    @property
    def sim(self):
        """The co-simulation (its FDMs and telemetry)."""
        return self.loop.sim

    @property
    def trailer_scripts(self):
        return self.loop.trailer_scripts

    @property
    def live_url(self) -> str | None:
        """The address of the live Foxglove server, if the run is served live."""
        return self.loop.live_url

    @property
    def history(self):
        """The run's full-rate history (:class:`~jsbsim_wake.metrics.history.History`)."""
        return self.loop.history

    @property
    def solo(self):
        """Every aircraft's solo reference, by name (after the trim)."""
        return self.loop.solo

    @property
    def solo_history(self):
        """The solo run's full-rate history once flown (:mod:`jsbsim_wake.sim.solo`), else None."""
        return self.loop.solo_history

    def run(self, progress: Callable[[float, float], None] | None = None) -> RunSummary:
        """Fly to the end; ``progress(t_s, duration_s)`` is called every few steps."""
        return self.loop.run(progress)
