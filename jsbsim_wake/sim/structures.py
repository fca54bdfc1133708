"""The named structures of a step, and the one handle (:class:`Step`) the compiled step takes.

The step (:func:`~jsbsim_wake.sim.step_kernel.sense`) takes a handful of
named structures instead of long positional lists.  Each is a
:class:`typing.NamedTuple` of arrays (numba passes those inside compiled
code at no cost), and they travel from Python to the compiled step in one
``structref`` (:class:`Step`), called through its compiled entry point.
Measured here (numba 0.6x, a 2-core VM), one call that hands the step its
arrays costs:

=====================================================  ===========
how the arrays are passed                               per call
=====================================================  ===========
46 loose arguments (the step before this layout)        2.8 us
5 NamedTuples of 9 arrays, through the dispatcher       7.5 us
one structref of NamedTuples, through the dispatcher    0.9 us
the same, through the compiled overload's entry point   0.43 us
=====================================================  ===========

(a ``jitclass`` is as cheap but cannot be cached, so every run would compile it).

Every array is allocated once, when the run is built, and overwritten in
place by every step; n is the number of aircraft, in the scenario's order.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from numba import njit, types
from numba.experimental import structref

from jsbsim_wake.physics.coupling import Model

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


class Io(NamedTuple):
    """The flat property buffers (:mod:`~jsbsim_wake.sim.io_layout`).

    reads (n_reads,), JSBSim units, as read; read_map (n, len(READ_MAP)) int64;
    writes (n_writes,), JSBSim units, as written; write_map (n, len(WRITE_MAP)) int64.
    """

    reads: FloatArray
    read_map: IntArray
    writes: FloatArray
    write_map: IntArray


class Tel(NamedTuple):
    """The telemetry arrays (:class:`~jsbsim_wake.telemetry.Telemetry`): aircraft (n, len(AC)),
    pairs (n, n, len(PAIR)), filaments_ned_m (n, 2, 2, 3)."""

    aircraft: FloatArray
    pairs: FloatArray
    filaments_ned_m: FloatArray


class Frames(NamedTuple):
    """Every aircraft's position and rotations at the sensed step, computed once by the read stage.

    ecef_m (n, 3): c.m., ECEF, m; R_ned_from_ecef (n, 3, 3): its local NED from ECEF;
    R_b_from_ned (n, 3, 3): body from local NED (3-2-1 Euler); R_b_from_ecef (n, 3, 3);
    R_w_from_b (n, 3, 3): wind axes from body (row 0: the air-relative velocity's direction).
    """

    ecef_m: FloatArray
    R_ned_from_ecef: FloatArray
    R_b_from_ned: FloatArray
    R_b_from_ecef: FloatArray
    R_w_from_b: FloatArray


class SWITCH(IntEnum):
    """Entries of :attr:`Run.switches` (int64; Python may change them between steps)."""

    WAKE = 0          #: 1: the wake couples (0: a solo-equivalent run, every wake input zero)
    PATH = 1          #: 1: the path wake (:mod:`jsbsim_wake.physics.path_wake`), 0: straight filaments
    TURBULENCE = 2    #: 1: the shared turbulence field is added


class Run(NamedTuple):
    """What a run fixes: the VL origin, who leads whom, each aircraft's wake geometry.

    origin_ecef_m (3,): the run's VL origin, ECEF, m; R_ned0_from_ecef (3, 3): its NED;
    leader_index (n,) int64: each aircraft's leader (-1: none); span_eff_m (n,): b', m;
    tips_b (n, 2, 3): effective right and left tips, body axes, m (Eq. 5);
    filament_length_m (1,): drawn length of each filament in the telemetry, m;
    switches (len(SWITCH),) int64.
    """

    origin_ecef_m: FloatArray
    R_ned0_from_ecef: FloatArray
    leader_index: IntArray
    span_eff_m: FloatArray
    tips_b: FloatArray
    filament_length_m: FloatArray
    switches: IntArray


class WakeOut(NamedTuple):
    """What the step writes into JSBSim's wake inputs: gust_ned_fps (n, 3), local NED, ft/s, for
    ``atmosphere/gust-*-fps``; rates_eff (n, 3), rad/s, for ``wake/{p,q,r}-eff-rad_sec``."""

    gust_ned_fps: FloatArray
    rates_eff: FloatArray


class Receivers(NamedTuple):
    """Every aircraft as a receiver: its six half-lines and their weights, stacked (Fig. 7, Sec. V).

    segments_b (n, 6, 2, 3), w_alpha, w_beta (n, 6, 3), lengths_m (n, 3): row i is aircraft
    i's :class:`~jsbsim_wake.physics.coupling.Lines`; model: the
    :class:`~jsbsim_wake.physics.coupling.Model`.
    """

    segments_b: FloatArray
    w_alpha: FloatArray
    w_beta: FloatArray
    lengths_m: FloatArray
    model: Model


def _unliteral_fields(fields):
    return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class StepType(types.StructRef):
    def preprocess_fields(self, fields):
        return _unliteral_fields(fields)


class Step(structref.StructRefProxy):
    """The handle of one run's step: every structure :func:`~jsbsim_wake.sim.step_kernel.sense` takes.

    io: :class:`Io`; tel: :class:`Tel`; frames: :class:`Frames`; run: :class:`Run`;
    wake: :class:`WakeOut`; receivers: :class:`Receivers`; path: the path wake's
    :class:`~jsbsim_wake.sim.couple.PathWake`; turbulence: the shared field's
    :class:`~jsbsim_wake.sim.turbulence_stage.TurbulenceStage`; script: the
    :class:`~jsbsim_wake.sim.script.ScriptArrays`; pilot: the
    :class:`~jsbsim_wake.control.pack.Pilot`.  Stages that are off hold empty arrays.
    """

    def __new__(cls, io, tel, frames, run, wake, receivers, path, turbulence, script, pilot):
        # numba's own StructRefProxy.__new__ compiles a constructor without the disk cache, in
        # every process: 4-9 s per worker and per command (measured on the encounter sweep's
        # warm-up, 2-core VM under load); _new_step is compiled once per signature and cached
        return _new_step(io, tel, frames, run, wake, receivers, path, turbulence, script, pilot)


class StepParts(NamedTuple):
    """The structures of a :class:`Step`, as Python holds them (the same arrays): what a benchmark
    or a test hands to one stage's compiled function (:mod:`~jsbsim_wake.sim.step_kernel`)."""

    io: Io
    tel: Tel
    frames: Frames
    run: Run
    wake: WakeOut
    receivers: Receivers
    path: object
    turbulence: object
    script: object
    pilot: object


structref.define_proxy(Step, StepType, list(StepParts._fields))


@njit(cache=True)
def _new_step(io, tel, frames, run, wake, receivers, path, turbulence, script, pilot):
    """A :class:`Step` of these structures, built in compiled code (:meth:`Step.__new__`)."""
    return Step(io, tel, frames, run, wake, receivers, path, turbulence, script, pilot)


def new_frames(n: int) -> Frames:
    """Frames of ``n`` aircraft (filled by the read stage)."""
    return Frames(np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)),
                  np.zeros((n, 3, 3)))


def new_wake_out(n: int) -> WakeOut:
    """Zero wake inputs of ``n`` aircraft."""
    return WakeOut(np.zeros((n, 3)), np.zeros((n, 3)))
