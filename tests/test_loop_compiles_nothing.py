"""No kernel compiles inside the stepping loop: every one is compiled (or loaded) before it starts.

A kernel first called from inside the loop compiles there, on a cold cache for
seconds, and the run's real-time factor counts that compile (seen: a fresh
install's first ``run refueling`` printed 23x real time against 117x warm,
because the severity accumulator and the history copy compiled in its first
step).  Here every numba dispatcher of the package is listed with the
signatures it holds after :meth:`Session.reset` (the loop's start); stepping
must add none.
"""

from __future__ import annotations

import sys

from numba.core.registry import CPUDispatcher

import jsbsim_wake as jw


def _signatures() -> dict[str, int]:
    out = {}
    for name, module in list(sys.modules.items()):
        if not name.startswith("jsbsim_wake") or module is None:
            continue
        for attr, value in list(vars(module).items()):
            if isinstance(value, CPUDispatcher):
                out[f"{name}.{attr}"] = len(value.signatures)
    return out


def test_refueling_with_its_encounter_figures_compiles_nothing_in_its_loop() -> None:
    with jw.Session("refueling", duration_s=2.0) as s:   # [encounter]: the severity accumulator is on
        s.reset()
        assert s.loop.severity is not None
        before = _signatures()
        for _ in range(50):
            s.step()
        after = _signatures()
    compiled_in_loop = {k: (before.get(k, 0), n) for k, n in after.items() if n != before.get(k, 0)}
    assert not compiled_in_loop, compiled_in_loop


def test_the_path_wake_compiles_nothing_in_its_loop() -> None:
    with jw.Session("approach-encounter", duration_s=2.0) as s:
        s.reset()
        before = _signatures()
        for _ in range(50):
            s.step()
        after = _signatures()
    compiled_in_loop = {k: (before.get(k, 0), n) for k, n in after.items() if n != before.get(k, 0)}
    assert not compiled_in_loop, compiled_in_loop
