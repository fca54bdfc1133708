"""The end-of-run summary: what a run did, per aircraft and script phase.

Built from the run's full-rate :class:`~jsbsim_wake.metrics.history.History`
and its solo references with :func:`jsbsim_wake.metrics.solo.phase_table`, the
same function ``inspect``, ``export`` and the sweeps use.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path


from jsbsim_wake.metrics.history import History
from jsbsim_wake.record.handoff import BackPressure
from jsbsim_wake.metrics.solo import SoloReference, WindowStats, format_table, phase_table


@dataclass
class RunSummary:
    scenario: str
    reason: str
    ok: bool
    sim_time_s: float
    wall_time_s: float
    steps: int
    min_separation_m: float
    peak_wake_wind_mps: float           #: max |W_eff| (NED norm) over every aircraft, m/s
    peak_p_eff_rad_s: float             #: max |p_eff| over every aircraft, rad/s
    phases: dict[str, tuple[WindowStats, ...]] = field(default_factory=dict)
    out_path: Path | None = None        #: the recording, only when it was written
    backpressure: BackPressure | None = None  #: waits for the recorder's writer; None: not recorded
    live: object | None = None          #: jsbsim_wake.live.LiveStats of a run served live
    #: the aircraft flown by user code: name -> {"controller": scenario reference or None,
    #: "controller_steps": steps its controller flew, "caller_steps": steps the caller flew (Session.step)}
    user_code: dict[str, dict[str, object]] = field(default_factory=dict)
    traceback: str | None = None        #: of the exception that stopped the run (a controller's), if any
    #: what "against solo" is measured against (the solo run, or the constant reference), one line
    solo: str = ""
    #: ``[encounter]``: the follower's severity figures, one per generator (metrics.severity.EncounterSeverity)
    severity: list = field(default_factory=list)

    def _value(self, x: float, fmt: str, unit: str) -> str:
        if math.isfinite(x):
            return f"{x:{fmt}} {unit}"
        return "n/a (no steps)" if self.steps == 0 else "n/a"

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def text(self) -> str:
        lines = [f"scenario        {self.scenario}",
                 f"stopped         {self.reason}",
                 f"simulated       {self.sim_time_s:.2f} s in {self.wall_time_s:.2f} s wall "
                 f"({self.realtime_factor:.0f}x real time, {self.steps} steps)",
                 f"min separation  {self._value(self.min_separation_m, '.2f', 'm')}",
                 f"peak |W_eff|    {self._value(self.peak_wake_wind_mps, '.3f', 'm/s')}",
                 f"peak |p_eff|    {self._value(self.peak_p_eff_rad_s, '.3f', 'rad/s')}"]
        lines += [f"flown by user   {line}" for line in user_code_lines(self.user_code, self.steps)]
        if self.solo:
            lines.append(f"solo            {self.solo}")
        if self.phases:
            lines.append("per phase (thrust and fuel flow: change of the mean against solo, ± one standard error)")
            lines += ["  " + line for line in format_table(self.phases)]
        if self.severity:
            from jsbsim_wake.record.severity import text_lines
            lines.append("severity (the encounter's figures; thresholds in the README, \"Severity figures\")")
            lines += ["  " + line for line in text_lines(self.severity)]
        if self.out_path is not None:
            lines.append(f"recorded        {self.out_path}")
        if self.backpressure is not None:
            lines.append(f"writer waits    {self.backpressure.waits} ({self.backpressure.seconds:.3f} s)")
        if self.live is not None:
            lines.append(f"foxglove        {self.live.text()}")
        return "\n".join(lines)


def user_code_lines(user_code: Mapping[str, Mapping[str, object]], steps: int | None) -> list[str]:
    """One line per aircraft flown by user code (the run summary's and ``inspect``'s).

    ``user_code`` as :attr:`RunSummary.user_code` (step counts None when not
    known: a recording that was cut off); ``steps``: the run's steps, if known.
    """
    lines = []
    for name, u in user_code.items():
        parts = []
        controller, by_controller, by_caller = u.get("controller"), u.get("controller_steps"), u.get("caller_steps")
        if controller is not None:
            parts.append(f"controller {controller}" if by_controller is None
                         else f"{by_controller} steps by controller {controller}")
        if by_caller:
            parts.append(f"{by_caller} steps by the caller's controls (Session.step)")
        text = ", ".join(parts) if parts else "user code"
        if steps is not None:
            text += f" (of {steps})"
        elif by_controller is None:
            text += " (steps not recorded: the file was cut off)"
        lines.append(f"{name}: {text}")
    return lines


def _finite_max(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) if finite else math.nan


@dataclass(frozen=True)
class RunEnd:
    """How a run ended and what it produced, as the step loop knows it when it stops."""

    scenario: str
    reason: str
    ok: bool
    wall_time_s: float                  #: the run's own (its stepping and outputs, not its solo run), s
    out_path: Path | None = None        #: the recording, only when it was written
    backpressure: BackPressure | None = None
    live: object | None = None          #: jsbsim_wake.live.LiveStats of a run served live
    user_code: Mapping[str, Mapping[str, object]] | None = None
    traceback: str | None = None
    #: ``[encounter]``: the follower's severity figures, one per generator (metrics.severity.EncounterSeverity)
    severity: tuple = ()


@dataclass(frozen=True)
class SoloReferences:
    """What "against solo" compares with: the constant references by aircraft name, and the solo
    run's history when one was flown (then the reference, sample for sample); text says which."""

    constant: Mapping[str, SoloReference]
    history: History | None = None
    text: str = ""


def summarise(end: RunEnd, history: History, names: Sequence[str], phase_names: Mapping[str, Sequence[str]],
              dt_s: float, solo: SoloReferences) -> RunSummary:
    """The :class:`RunSummary` of a run whose steps are in ``history`` (one entry per step, dt_s apart)."""
    phases = {name: phase_table(history.series(i, solo.history), solo.constant.get(name),
                                phase_names.get(name, ()), dt_s)
              for i, name in enumerate(names)} if history.n else {}
    rows = [r for table in phases.values() for r in table]
    return RunSummary(
        scenario=end.scenario, reason=end.reason, ok=end.ok,
        sim_time_s=max(0, history.n - 1) * dt_s, wall_time_s=end.wall_time_s, steps=history.n,
        min_separation_m=history.min_separation_m(),
        peak_wake_wind_mps=_finite_max([r.peak_wind_mps for r in rows]),
        peak_p_eff_rad_s=_finite_max([r.peak_p_eff_rad_s for r in rows]),
        phases=phases, out_path=end.out_path, backpressure=end.backpressure, live=end.live,
        user_code={k: dict(v) for k, v in (end.user_code or {}).items()}, traceback=end.traceback,
        solo=solo.text, severity=list(end.severity))


__all__ = ["RunEnd", "RunSummary", "SoloReferences", "summarise"]
