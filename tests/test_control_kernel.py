"""The compiled autopilot and script tables against the recorded Python autopilots.

``tests/data/autopilot_reference.npz`` holds windows of real runs flown by the
Python autopilots this kernel replaced (see ``tests/data/README.md``): the
telemetry columns they read, the commands and phases of the Python scripts,
and the controls the Python autopilots gave.  Each window is replayed through
:func:`autopilot_step` from the state saved at its start, on rows that hold
NaN in every column the autopilots should not read (the relative rates, which the read
stage computes from the recorded columns, are filled the same way); the controls must agree
to 1e-12 (they were exactly equal when recorded).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from jsbsim_wake.control.gains import load_gains
from jsbsim_wake.control.kernel import autopilot_step, fill_relative_rates
from jsbsim_wake.control.guidance_pack import no_guidance
from jsbsim_wake.control.layout import CMD, CTL, G, REF, S, TR, RoleCode
from jsbsim_wake.control.pack import Pilot, new_commands, pack_gains
from jsbsim_wake.control.signals import TrimPoint
from jsbsim_wake.scenario import parse_scenario
from jsbsim_wake.sim.script import ScriptTables
from jsbsim_wake.telemetry import AC

DATA = Path(__file__).resolve().parent / "data" / "autopilot_reference.npz"
TOLERANCE = 1e-12
LEADER_COLUMNS = [CMD.AIRSPEED_MPS, CMD.ALTITUDE_M, CMD.LATERAL_MODE, CMD.HEADING_RAD,
                  CMD.TURN_RATE_RAD_S, CMD.BANK_RAD]
TRAILER_COLUMNS = [CMD.X_M, CMD.Y_M, CMD.Z_M, CMD.X_RATE_MPS, CMD.Y_RATE_MPS, CMD.Z_RATE_MPS]


@pytest.fixture(scope="module")
def ref() -> dict[str, np.ndarray]:
    with np.load(DATA) as f:
        return {k: f[k] for k in f.files}


def _cases() -> list[str]:
    with np.load(DATA) as f:
        return [str(c) for c in f["cases"]]


def test_the_layouts_are_those_recorded(ref) -> None:
    # a renamed or moved column would make the replay meaningless
    for key, enum in (("gain_columns", G), ("state_columns", S),
                      ("command_columns", CMD), ("control_columns", CTL)):
        assert list(ref[key]) == [m.name for m in enum], key
    # the trim columns were recorded elevator-first; they are read by name (_trim)
    assert sorted(ref["trim_columns"]) == sorted(m.name for m in TR)


def _trim(ref, case: str) -> np.ndarray:
    """The case's recorded trim rows in today's column order (TR), by column name."""
    recorded = [str(c) for c in ref["trim_columns"]]
    return ref[f"{case}__trim"][:, [recorded.index(c.name) for c in TR]]


def _windows(ref, case: str) -> list[str]:
    return [f"{case}__w{k}__" for k in range(len(ref[f"{case}__windows"]))]


@pytest.mark.parametrize("case", _cases())
def test_kernel_replays_the_python_autopilots(ref, case: str) -> None:
    roles, leader_index = ref[f"{case}__roles"], ref[f"{case}__leader_index"]
    gains, trim, dt = ref[f"{case}__gains"], _trim(ref, case), float(ref[f"{case}__dt_s"])
    read = [AC[c] for c in ref["read_columns"]]
    n = roles.shape[0]
    worst, steps, exact = 0.0, 0, 0
    reference = np.zeros((n, len(REF)))       # every trailer on the predecessor law, as recorded
    leader_index = leader_index.astype(np.int64)
    for pre in _windows(ref, case):
        pilot = Pilot(roles.astype(np.int64), leader_index, reference, np.full((3, 3), np.nan),
                      np.zeros((n, 3, 3)), gains, trim, ref[pre + "state"].copy(), new_commands(n),
                      np.full((n, len(CTL)), np.nan), no_guidance(n))
        rows = np.full((n, len(AC)), np.nan)    # only the columns the autopilots read are set
        controls = pilot.controls
        commands = ref[pre + "commands"]
        expected = ref[pre + "controls"]
        for k, recorded in enumerate(ref[pre + "rows"]):
            rows[:, read] = recorded
            fill_relative_rates(rows, leader_index)   # the read stage's columns, from the recorded ones
            pilot.commands[:] = commands[k]
            autopilot_step(rows, pilot, dt)
            err = float(np.max(np.abs(controls - expected[k])))
            assert err <= TOLERANCE, f"{case} at {ref[pre + 't_s'][k]} s: {controls} != {expected[k]}"
            worst = max(worst, err)
            exact += int(np.array_equal(controls, expected[k]))
            steps += 1
    print(f"{case}: {steps} steps x {n} aircraft, max |kernel - python| = {worst:.3g}, "
          f"{exact} steps exactly equal")
    assert steps > 200


@pytest.mark.parametrize("case", _cases())
def test_script_tables_give_the_python_scripts_commands_and_phases(ref, case: str) -> None:
    sc = parse_scenario(json.loads(str(ref[f"{case}__scenario_json"])), name=case)
    spans = ref[f"{case}__leader_span_m"]
    airspeed, altitude = ref[f"{case}__leader_start"]
    tables = ScriptTables.build(sc.aircraft, {a.name: float(spans[i]) for i, a in enumerate(sc.aircraft)
                                              if not np.isnan(spans[i])}, float(airspeed), float(altitude))
    np.testing.assert_array_equal(tables.role_code, ref[f"{case}__roles"])
    n = tables.n_aircraft
    commands, phases = new_commands(n), np.zeros(n, np.int64)
    for pre in _windows(ref, case):
        for k, t in enumerate(ref[pre + "t_s"]):
            tables.evaluate(float(t), commands, phases)
            np.testing.assert_array_equal(phases, ref[pre + "phases"][k], err_msg=f"{case} {t} s")
            for i in range(n):
                cols = TRAILER_COLUMNS if tables.role_code[i] == RoleCode.TRAILER else LEADER_COLUMNS
                np.testing.assert_array_equal(commands[i, cols], ref[pre + "commands"][k, i, cols],
                                              err_msg=f"{case} aircraft {i} at {t} s")


@pytest.mark.parametrize("case", _cases())
def test_pack_gains_gives_the_gains_the_python_loops_used(ref, case: str, tmp_path: Path) -> None:
    trims = [TrimPoint(**{c.name.lower(): float(row[c]) for c in TR}) for row in _trim(ref, case)]
    sets = []
    for i, (text, role) in enumerate(zip(ref[f"{case}__gain_toml"], ref[f"{case}__roles"])):
        path = tmp_path / f"aircraft{i}.toml"
        path.write_text(str(text))
        g = load_gains(path)
        sets.append(g.leader if role == RoleCode.LEADER else g.trailer)
    np.testing.assert_array_equal(pack_gains(sets, trims), ref[f"{case}__gains"])


def test_the_reference_exercises_saturation_mode_switches_and_three_aircraft(ref) -> None:
    cases = _cases()
    assert {"formation", "refueling", "echelon", "refueling-racetrack", "formation-steps"} <= set(cases)
    # the racetrack window holds the tanker's switch from heading hold to turn rate
    modes = ref["refueling-racetrack__w0__commands"][:, 0, CMD.LATERAL_MODE]
    assert len(set(modes.tolist())) == 2
    # the steps saturate: surface commands at their limits
    c = ref["formation-steps__w0__controls"][:, :, [CTL.AILERON, CTL.ELEVATOR, CTL.RUDDER]]
    assert np.any(np.abs(c) == 1.0)
    assert ref["echelon__roles"].shape == (3,)
    assert ref["echelon__leader_index"].tolist() == [-1, 0, 1]


def test_the_reference_scenarios_name_the_law_they_were_flown_with(ref) -> None:
    """The windows were flown by the predecessor law (``reference = "predecessor"``): every stored scenario
    parses to it, also since a trailer of a trailer defaults to ``blend`` (issue 21)."""
    from jsbsim_wake.scenario import Reference
    for case in _cases():
        sc = parse_scenario(json.loads(str(ref[f"{case}__scenario_json"])), name=case)
        assert all(a.reference is Reference.PREDECESSOR for a in sc.aircraft if a.leader), case
