"""What a run is asked to do: :class:`RunOptions`.

What it reports is :class:`~jsbsim_wake.sim.summary.RunSummary`, built from
the run's full-rate history by :func:`~jsbsim_wake.sim.summary.summarise`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from jsbsim_wake.record.process import WriterFactory
from jsbsim_wake.scenario import Scenario
from jsbsim_wake.telemetry import AC


@dataclass(frozen=True)
class RunOptions:
    duration_s: float | None = None     #: None: the scenario's
    wake: bool = True
    out_path: Path | None = None        #: None: no recording
    record_rate_hz: float | None = None
    #: extra telemetry columns the run's full-rate history keeps (a sweep's metrics ask for them)
    history_columns: tuple[AC, ...] = ()
    visual_rate_hz: float | None = None  #: rate of /tf, /scene, fix; None: the recorder's default (30 Hz)
    writer_factory: WriterFactory | None = None  #: gives the recorder's writer process (e.g. EarlyWriter); None: start one
    stream: object | None = None        #: jsbsim_wake.cli.mavlink_args.MavlinkConfig
    speed: float | None = None          #: wall-clock pacing factor; None: as fast as possible
    live: object | None = None          #: jsbsim_wake.live.LiveConfig: serve the run live in Foxglove
    verbose: bool = False
    #: jsbsim_wake.jsbsim_io.pool.FdmPool: take the FDMs from it and give them back after a clean run
    fdm_pool: object | None = None
    #: called by the first start() once every input is checked (the scenario controllers' factories,
    #: which need the trim, included), before the kernels compile (the command line's first-run notice:
    #: bad input is then still one line)
    before_build: Callable[[], None] | None = None
    #: time the loop's sensed half (StepLoop.sense_seconds): for benchmarks; off, it costs nothing
    profile: bool = False


def model_text(sc: Scenario, opts: RunOptions) -> str:
    m = sc.coupling
    parts = [f"vortex={m.vortex.model.value}", f"weighting={m.weighting.value}",
             f"rate_terms={m.rate_terms}", f"wake={'on' if opts.wake else 'off'}",
             f"wake_mode={sc.wake.value}"]
    if m.vortex.core_coefficient_m_per_sqrt_s is not None:
        parts.append(f"core_coefficient={m.vortex.core_coefficient_m_per_sqrt_s}")
    if m.vortex.viscosity_m2_s is not None:
        parts.append(f"viscosity_m2_s={m.vortex.viscosity_m2_s}")
    return ", ".join(parts)
