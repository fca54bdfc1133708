"""The compiled autopilot against the Python autopilots, live, on real Runner runs.

Every step of each case of ``scripts/make_autopilot_reference.py`` feeds the
same telemetry rows to both; the controls must agree to 1e-12, the script
commands and phases exactly.  (Lives only as long as the Python autopilots;
afterwards ``test_control_kernel.py`` replays the recorded reference.)
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

_SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "make_autopilot_reference.py"
_spec = importlib.util.spec_from_file_location("make_autopilot_reference", _SCRIPT)
ref = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = ref   # dataclasses look their module up
_spec.loader.exec_module(ref)


@pytest.mark.parametrize("case", ref.CASES, ids=[c.scenario for c in ref.CASES])
def test_kernel_flies_exactly_like_the_python_autopilots(case) -> None:
    probe = ref.fly(case)
    assert probe.step == round(case.duration_s / probe.runner.scenario.dt_s)
    assert probe.max_err <= ref.TOLERANCE
    print(f"{case.scenario}: max |kernel - python| = {probe.max_err:.3g} over {probe.step} steps")
