"""Station keeping IN the wake: the bundled scenarios flown by the real Runner.

Each test runs a whole scenario (wake on, no recording) and samples the
trailers' telemetry rows through the runner's progress callback (every 12th
step, 0.1 s), then checks completion and per-phase station-keeping RMS over
each phase after its first 5 s.  The bounds are the measured values with a
margin (see the task report): the hold at 1.5 b is millimetres, the hold at
0.5 b -- the trailer's c.g. 0.1 m outboard of the leader's tip vortex, inside
its 0.25 m core -- is tenths of a metre.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np
import pytest

from jsbsim_wake.scenario import load_scenario
from jsbsim_wake.sim.run import Runner, RunOptions, RunSummary
from jsbsim_wake.telemetry import AC

#: A phase's first seconds are transition, not hold.
SETTLE_IN_PHASE_S = 5.0


@dataclass
class Flown:
    """A finished run and its sampled trailer rows."""

    summary: RunSummary
    phase_names: dict[str, list[str]]
    samples: dict[str, np.ndarray]   #: per trailer, (n, 1 + len(AC)) rows: t_s then the row

    def phase_rms_m(self, trailer: str, phase_name: str) -> float:
        """3-D station-keeping RMS over the phase after its first 5 s, m."""
        rows = self.samples[trailer]
        k = self.phase_names[trailer].index(phase_name)
        in_phase = rows[:, 1 + AC.PHASE] == k
        t = rows[in_phase, 0]
        assert t.size > 0, f"phase {phase_name!r} was never flown"
        sel = rows[in_phase & (rows[:, 0] >= t[0] + SETTLE_IN_PHASE_S)]
        e = sel[:, 1 + AC.REL_X_M:1 + AC.REL_Z_M + 1] - sel[:, 1 + AC.CMD_X_M:1 + AC.CMD_Z_M + 1]
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))

    def phase_mean(self, trailer: str, phase_name: str, column: AC) -> float:
        """Mean of one telemetry column over the phase after its first 5 s."""
        rows = self.samples[trailer]
        k = self.phase_names[trailer].index(phase_name)
        in_phase = rows[:, 1 + AC.PHASE] == k
        t0 = rows[in_phase, 0][0]
        sel = rows[in_phase & (rows[:, 0] >= t0 + SETTLE_IN_PHASE_S)]
        return float(np.mean(sel[:, 1 + column]))


def fly(name: str, duration_s: float | None = None) -> Flown:
    runner = Runner(load_scenario(name), RunOptions(duration_s=duration_s, out_path=None))
    rows = runner.sim.telemetry.aircraft
    trailers = {i: n for i, n in enumerate(runner.sim.telemetry.names)
                if runner.sim.telemetry.leader_index[i] >= 0}
    collected: dict[str, list[np.ndarray]] = defaultdict(list)

    def sample(t_s: float, _total_s: float) -> None:
        for i, n in trailers.items():
            collected[n].append(np.concatenate(([t_s], rows[i])))

    summary = runner.run(progress=sample)
    return Flown(summary, {n: list(s.phase_names) for n, s in runner.trailer_scripts.items()},
                 {n: np.array(v) for n, v in collected.items()})


@pytest.fixture(scope="module")
def formation() -> Flown:
    return fly("formation")


def test_formation_sweep_completes_without_divergence(formation: Flown) -> None:
    s = formation.summary
    assert s.ok, s.reason
    assert s.sim_time_s > 149.0
    # the trailer really flew through the vortex region (peak p b / 2V ~ 0.15)
    assert s.peak_p_eff_rad_s > 3.0
    assert s.min_separation_m > 1.0


@pytest.mark.parametrize("phase, bound_m", [("hold 1.5b", 0.05), ("hold 1.5b again", 0.05),
                                            ("sweep in", 0.25), ("sweep out", 0.45),
                                            ("hold 0.5b", 0.5)])
def test_formation_rms_per_phase(formation: Flown, phase: str, bound_m: float) -> None:
    assert formation.phase_rms_m("wing", phase) < bound_m


def test_the_summary_shows_the_saving_at_the_best_spot(formation: Flown) -> None:
    """At 0.9 b (the formation-map sweep's best spot) the trailer needs about 10 % less thrust."""
    rows = {r.label: r for r in formation.summary.phases["wing"]}
    assert rows["hold 0.9b"].thrust_change_pct < -7.0
    assert rows["hold 0.9b"].thrust_change_pct < rows["hold 1.5b"].thrust_change_pct < 0.0
    assert rows["hold 0.5b"].thrust_change_pct > 5.0          # inside the core it fights the roll
    (lead,) = formation.summary.phases["lead"]
    assert abs(lead.thrust_change_pct) < 1.0                   # no wake reaches the leader


def test_at_half_span_the_wake_rolls_the_trailer_towards_the_leader(formation: Flown) -> None:
    # the trailer is right of the leader: the wake's rolling moment is to the
    # left (p_eff < 0), and holding station takes right aileron (> 0)
    assert formation.phase_mean("wing", "hold 0.5b", AC.P_EFF_RAD_S) < -2.0
    assert formation.phase_mean("wing", "hold 0.5b", AC.AILERON_CMD) > 0.15
    # at 1.5 b the trailer is outboard of the vortex: rolled away, left aileron
    assert formation.phase_mean("wing", "hold 1.5b", AC.P_EFF_RAD_S) > 0.2
    assert formation.phase_mean("wing", "hold 1.5b", AC.AILERON_CMD) < 0.0


def test_refueling_reaches_contact_and_holds_it() -> None:
    flown = fly("refueling", duration_s=125.0)
    assert flown.summary.ok, flown.summary.reason
    assert flown.phase_rms_m("receiver", "contact") < 0.4
    assert flown.phase_rms_m("receiver", "pre-contact") < 0.8


def test_echelon_completes() -> None:
    flown = fly("echelon")
    assert flown.summary.ok, flown.summary.reason
    assert flown.phase_rms_m("wing1", "close in") < 0.5
    assert flown.phase_rms_m("wing2", "close in") < 3.0
