"""String stability of predecessor-following chains: the experiments behind issue 15's tests.

:func:`chain` builds an echelon of paper UAVs in which every trailer follows
the one ahead of it (``leader`` = its predecessor), 2 b behind and 1.5 b (or
any) outboard, each with the scenario's ``reference``.  :func:`fly` runs it
with :class:`~jsbsim_wake.sim.loop.StepLoop` exactly as ``run`` does and
returns every trailer's errors per step:

* spacing error: its position relative to its leader minus the commanded
  offset (``AC.REL_* - AC.CMD_*``), leader heading frame, m;
* formation error: its position relative to the formation leader minus the
  chain's summed commanded offset, in the formation leader's heading frame, m
  (the deviation delta_k of Swaroop & Hedrick's string-stability analysis).

:func:`disturbance_transfer` estimates, from a chirp added to one
trailer's control surface, the transfer from that trailer's formation error
to its follower's, per frequency band (the H(jw) whose peak must stay <= 1).
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.control.kernel import relative_position_about
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.control.layout import CTL
from jsbsim_wake.scenario import Reference, Scenario, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import AC
from jsbsim_wake.tomlfile import read_named_toml


def chain(n: int, reference: Reference | str = Reference.BLEND, *, spacing_span: tuple[float, float] = (2.0, 1.5),
          duration_s: float = 60.0, step_m: float = 0.0, step_at_s: float = 5.0, step_ramp_s: float = 1.0,
          span_m: float | None = None, gains: str | None = "paper_uav_formation") -> Scenario:
    """An echelon of ``n`` paper UAVs, each trailer following its predecessor.

    ``spacing_span``: (behind, right) offset of every trailer from its leader,
    spans.  ``step_m`` (m, to the right) is a side-step of wing1 at
    ``step_at_s`` over ``step_ramp_s``; it needs the leader's span
    ``span_m`` (m) to express it in spans.  ``reference`` and ``gains`` (a gain
    file's name or path; None: the model's own) apply to every trailer.
    """
    src = read_named_toml("echelon", "scenarios", "scenario")
    doc = copy.deepcopy(src.doc)
    lead, wing = doc["aircraft"][0], doc["aircraft"][1]
    aircraft = [lead]
    dx, dy = spacing_span
    for k in range(1, n):
        w = copy.deepcopy(wing)
        w.pop("script", None)
        w.update(name=f"wing{k}", leader="lead" if k == 1 else f"wing{k - 1}", start=[dx, dy, 0.0],
                 reference=Reference(reference).value)
        if gains is not None:
            w["gains"] = gains
        if k == 1 and step_m:
            if span_m is None:
                raise ValueError("chain: a side-step needs span_m")
            w["script"] = [{"name": "hold", "at_s": 0.0, "to": [dx, dy, 0.0]},
                           {"name": "side-step", "at_s": step_at_s, "to": [dx, dy + step_m / span_m, 0.0],
                            "ramp_s": step_ramp_s}]
        aircraft.append(w)
    doc.update(aircraft=aircraft, name=f"chain-{n}", duration_s=duration_s,
               description=f"{n} paper UAVs, each following its predecessor ({Reference(reference).value})")
    doc.setdefault("limits", {})["max_separation_m"] = 200.0
    return parse_scenario(doc, name=f"chain-{n}")


def _formation_errors(rows: np.ndarray, leader_index: tuple[int, ...], R_vl_from_ecef: np.ndarray,
                      out: np.ndarray) -> None:
    """Each aircraft's formation error (position relative to the root minus the summed CMD), (n, 3)."""
    for i in range(rows.shape[0]):
        station = np.zeros(3)
        j = i
        while leader_index[j] >= 0:
            station += rows[j, AC.CMD_X_M:AC.CMD_Z_M + 1]
            j = leader_index[j]
        R_ned_from_ecef_root = R_ned_from_ecef(rows[j, AC.LAT_RAD], rows[j, AC.LON_RAD])
        out[i] = np.array(relative_position_about(rows, i, j, R_ned_from_ecef_root, R_vl_from_ecef)) - station


@dataclass
class ChainRun:
    """Per-step errors of one chain run (rows: steps; axis 1: aircraft; axis 2: x, y, z)."""

    names: tuple[str, ...]
    t_s: np.ndarray                 #: (steps,)
    spacing_error_m: np.ndarray     #: (steps, n, 3), REL - CMD; NaN for the leader
    formation_error_m: np.ndarray   #: (steps, n, 3), relative to the formation leader
    ok: bool
    reason: str
    sim_time_s: float

    def peak(self, after_s: float = 0.0, kind: str = "spacing") -> np.ndarray:
        """Peak |error| (3-D norm) of every aircraft after ``after_s``, m, (n,)."""
        e = self.spacing_error_m if kind == "spacing" else self.formation_error_m
        sel = self.t_s >= after_s
        if not sel.any():
            return np.full(len(self.names), np.nan)
        with warnings.catch_warnings():     # the leader's spacing error is NaN throughout
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanmax(np.linalg.norm(e[sel], axis=2), axis=0)

    def rms(self, after_s: float, until_s: float | None = None) -> np.ndarray:
        """RMS of the spacing error's norm between the times, m, (n,)."""
        sel = (self.t_s >= after_s) & (self.t_s <= (until_s if until_s is not None else math.inf))
        if not sel.any():
            return np.full(len(self.names), np.nan)
        with warnings.catch_warnings():     # the leader's spacing error is NaN throughout
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.sqrt(np.nanmean(np.sum(self.spacing_error_m[sel] ** 2, axis=2), axis=0))


def fly(sc: Scenario, *, wake: bool = False, disturb=None) -> ChainRun:
    """Run ``sc`` and collect the errors.  ``disturb(t_s, controls)`` may edit a copy of the
    built-in controls (n, len(CTL)) before they are written (a chirp on a surface)."""
    loop = StepLoop(sc, RunOptions(wake=wake))
    tel = loop.sim.telemetry
    n = tel.n_aircraft
    t, spacing, formation = [], [], []
    fe = np.empty((n, 3))
    controls = np.empty((n, len(CTL)))
    if loop.start():
        while not loop.done:
            rows = tel.aircraft
            t.append(loop.t_s)
            sp = rows[:, AC.REL_X_M:AC.REL_Z_M + 1] - rows[:, AC.CMD_X_M:AC.CMD_Z_M + 1]
            sp[np.asarray(tel.leader_index) < 0] = np.nan
            spacing.append(sp)
            _formation_errors(rows, tel.leader_index, loop.autopilots.pilot.R_vl_from_ecef, fe)
            formation.append(fe.copy())
            if disturb is None:
                loop.act()
            else:
                controls[:] = loop.builtin_controls
                disturb(loop.t_s, controls)
                loop.act({i: controls[i] for i in range(n)})
    s = loop.finish()
    return ChainRun(names=tuple(tel.names), t_s=np.array(t), spacing_error_m=np.array(spacing).reshape(-1, n, 3),
                    formation_error_m=np.array(formation).reshape(-1, n, 3), ok=s.ok, reason=s.reason,
                    sim_time_s=s.sim_time_s)


def log_chirp(t_s: float, f0_hz: float, f1_hz: float, duration_s: float) -> float:
    """sin of a logarithmic sweep from ``f0_hz`` to ``f1_hz`` over ``duration_s`` (0 outside)."""
    if not 0.0 <= t_s <= duration_s:
        return 0.0
    k = math.log(f1_hz / f0_hz) / duration_s
    return math.sin(2.0 * math.pi * f0_hz * (math.exp(k * t_s) - 1.0) / k)


@dataclass(frozen=True)
class Transfer:
    """Band-averaged estimate H = sum(Y X*) / sum(|X|^2) of a follower's error over its predecessor's."""

    f_hz: np.ndarray         #: band centres, Hz
    gain: np.ndarray         #: |H| per band
    coherence: np.ndarray    #: magnitude-squared coherence per band (1: a clean linear relation)


def transfer(x: np.ndarray, y: np.ndarray, dt_s: float, f_lo_hz: float, f_hi_hz: float,
             bands: int = 24) -> Transfer:
    """Transfer from ``x`` to ``y`` (same sampling ``dt_s``) in log-spaced bands, Hann window."""
    w = np.hanning(len(x))
    X = np.fft.rfft((x - x.mean()) * w)
    Y = np.fft.rfft((y - y.mean()) * w)
    f = np.fft.rfftfreq(len(x), dt_s)
    edges = np.geomspace(f_lo_hz, f_hi_hz, bands + 1)
    fc, gain, coh = [], [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (f >= lo) & (f < hi)
        if sel.sum() < 2:
            continue
        sxy = np.sum(Y[sel] * np.conj(X[sel]))
        sxx = np.sum(np.abs(X[sel]) ** 2)
        syy = np.sum(np.abs(Y[sel]) ** 2)
        fc.append(math.sqrt(lo * hi))
        gain.append(abs(sxy) / sxx)
        coh.append(abs(sxy) ** 2 / (sxx * syy))
    return Transfer(np.array(fc), np.array(gain), np.array(coh))


def disturbance_transfer(reference: Reference | str, axis: int = 1, *, amplitude: float = 0.05,
                         f0_hz: float = 0.02, f1_hz: float = 1.0, chirp_s: float = 80.0,
                         settle_s: float = 5.0) -> Transfer:
    """Transfer from wing1's formation error to wing2's in a 3-ship predecessor chain.

    A log chirp of ``amplitude`` is added to wing1's aileron (``axis`` 1,
    lateral), throttle (0, longitudinal) or elevator (2, vertical) from
    ``settle_s`` on; the commands stay constant, so wing2's formation error
    is what its law makes of wing1's.  Wake off.
    """
    sc = chain(3, reference, duration_s=settle_s + chirp_s + 2.0)
    surface = {0: CTL.THROTTLE, 1: CTL.AILERON, 2: CTL.ELEVATOR}[axis]

    def disturb(t_s: float, controls: np.ndarray) -> None:
        controls[1, surface] += amplitude * log_chirp(t_s - settle_s, f0_hz, f1_hz, chirp_s)

    run = fly(sc, disturb=disturb)
    if not run.ok:
        raise RuntimeError(f"disturbance_transfer: the run stopped: {run.reason}")
    sel = (run.t_s >= settle_s) & (run.t_s <= settle_s + chirp_s)
    dt = float(run.t_s[1] - run.t_s[0])
    return transfer(run.formation_error_m[sel, 1, axis], run.formation_error_m[sel, 2, axis], dt,
                    f0_hz * 1.5, f1_hz / 1.2)


__all__ = ["ChainRun", "Transfer", "chain", "disturbance_transfer", "fly", "log_chirp", "transfer"]
