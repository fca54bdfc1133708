"""String stability of predecessor-following chains (issue 15), real JSBSim, wake off unless stated.

Known answers: with the original law (reference = "predecessor") an eight-ship
chain amplifies its own numerical noise by more than 20x over five links and
diverges in still air; with leader-and-predecessor information (reference = "blend") a
0.3 m side-step of wing1 must not grow down the string, and the measured
transfer of a predecessor's formation error to its follower must have a gain
<= 1 (Swaroop & Hedrick 1996).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.bench.string_chain import chain, disturbance_transfer, fly
from jsbsim_wake.control.gains import load_gains
from jsbsim_wake.errors import InputError
from jsbsim_wake.scenario import Reference, Scenario, load_scenario, parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.telemetry import AC

PAPER_UAV_SPAN_M = 0.8796   # aircraft/paper_uav metrics (the loop's spans_m)


def test_the_original_law_is_string_unstable() -> None:
    # today's law with today's gains (paper_uav.toml), as in the issue
    run = fly(chain(8, Reference.PREDECESSOR, duration_s=30.0, gains=None))
    assert not run.ok and run.reason.startswith("diverged"), run.reason
    assert run.sim_time_s < 30.0
    rms = run.rms(5.0, 10.0)
    assert rms[7] > 20.0 * rms[2]       # wing7 vs wing2 (the leader's row is NaN)


def test_blend_chain_side_step_does_not_grow_down_the_string() -> None:
    run = fly(chain(8, Reference.BLEND, duration_s=60.0, step_m=0.3, span_m=PAPER_UAV_SPAN_M))
    assert run.ok, run.reason
    assert run.sim_time_s == pytest.approx(60.0, abs=0.02)
    peak = run.peak()
    print("peak spacing error per wing, m:", np.round(peak[1:], 4))
    assert peak[7] <= 1.5 * peak[2]
    # the side-step itself: wing1 followed it (its peak error is the ramp's lag, not 0.3 m)
    assert 0.02 < peak[1] < 0.3
    # and every wing settled: 1 cm RMS over the last 20 s
    assert np.all(run.rms(40.0)[1:] < 0.01)


@pytest.mark.parametrize("axis, amplitude", [(1, 0.05), (2, 0.02)], ids=["lateral", "vertical"])
def test_blend_error_transfer_gain_is_at_most_one(axis: int, amplitude: float) -> None:
    tr = disturbance_transfer(Reference.BLEND, axis, amplitude=amplitude, f1_hz=4.0, chirp_s=60.0)
    # bands where the chirp drives a linear response; elsewhere the ratio is noise over noise
    good = tr.coherence >= 0.5
    assert good.sum() >= 8
    assert tr.f_hz[good].min() < 0.2 and tr.f_hz[good].max() > 1.0
    print("f Hz", np.round(tr.f_hz[good], 2), "\n|H|", np.round(tr.gain[good], 3))
    assert np.all(tr.gain[good] <= 1.0)


def test_blend_chain_in_the_wake_holds_120_s() -> None:
    run = fly(chain(8, Reference.BLEND, duration_s=120.0, spacing_span=(2.0, 0.85)), wake=True)
    assert run.ok, run.reason
    assert run.sim_time_s == pytest.approx(120.0, abs=0.02)
    rms = run.rms(20.0)
    print("in-wake spacing RMS after 20 s per wing, m:", np.round(rms[1:], 4))
    # in the wakes of every aircraft ahead, each wing holds its spacing to 2 cm
    assert np.all(rms[1:] < 0.02)


def test_v_formation_is_symmetric_and_the_trailing_positions_benefit_most() -> None:
    # the literature's shape (e.g. Lissaman & Shollenberger, Science 168, 1970; Hummel, J. Theor.
    # Biol. 104, 1983): every wing saves, and a wing saves more the more wakes lie ahead of it
    sc = load_scenario("v-formation")
    assert len(sc.aircraft) == 9
    assert all(a.reference is Reference.BLEND for a in sc.aircraft[1:])
    loop = StepLoop(sc, RunOptions(duration_s=40.0))
    tel = loop.sim.telemetry
    thrust = []
    assert loop.start()
    while not loop.done:
        if loop.t_s >= 30.0:
            thrust.append(tel.aircraft[:, AC.THRUST_N].copy())
        loop.act()
    s = loop.finish()
    assert s.ok, s.reason
    mean = np.mean(thrust, axis=0)
    change = {n: 100.0 * (mean[i] / loop.solo_reference[n]["thrust_n"] - 1.0) for i, n in enumerate(tel.names)}
    print({k: round(v, 1) for k, v in change.items()})
    for k in range(1, 5):
        assert change[f"right{k}"] == pytest.approx(change[f"left{k}"], abs=0.5)
    for side in ("right", "left"):
        saving = [-change[f"{side}{k}"] for k in range(1, 5)]
        assert saving[0] > 8.0
        assert all(b > a for a, b in zip(saving, saving[1:])), saving


def _doc(**wing):
    return {"name": "x", "duration_s": 1.0, "origin": {"lat_deg": 0.0, "lon_deg": 0.0, "alt_m": 100.0},
            "coupling": {"vortex": "modified_hvm", "weighting": "scaled_1", "rate_terms": 1},
            "aircraft": [{"name": "a", "model": "paper_uav", "role": "leader", "airspeed_mps": 20.0},
                         {"name": "b", "model": "paper_uav", "role": "trailer", "leader": "a",
                          "start": [2, 1, 0], **wing}]}


def test_reference_key_is_validated() -> None:
    assert parse_scenario(_doc(), name="x").aircraft[1].reference is Reference.PREDECESSOR
    assert parse_scenario(_doc(reference="blend"), name="x").aircraft[1].reference is Reference.BLEND
    with pytest.raises(InputError, match=r"aircraft\[1\]\.reference"):
        parse_scenario(_doc(reference="root"), name="x")
    doc = _doc()
    doc["aircraft"][0]["reference"] = "leader"
    with pytest.raises(InputError, match=r"aircraft\[0\]\.reference: only trailers"):
        parse_scenario(doc, name="x")


def test_predecessor_weight_is_validated(tmp_path) -> None:
    assert load_gains("paper_uav").trailer.predecessor_weight == pytest.approx(0.15)
    text = (load_gains("paper_uav").source.read_text()
            .replace("predecessor_weight = 0.15", "predecessor_weight = 1.0"))
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match="predecessor_weight"):
        load_gains(path)
    assert load_gains("paper_uav_formation").trailer.predecessor_weight == pytest.approx(0.15)
    assert math.isfinite(load_gains("f16").trailer.predecessor_weight)


# ---------------------------------------------------------------- the default reference (issue 21, item 7)

_GEOMETRY = """
  [aircraft.geometry]
  sweep_deg = 30.0
  body_aft_m = 0.25
  body_fwd_m = 0.75
  body_half_height_m = 0.06
"""


def _held_out_chain(duration_s: float, reference: str | None = None) -> str:
    """A user's file that names no reference: eight paper UAVs in *left* echelon flying east, each
    2.5 b behind and 1.2 b left of the one ahead, and wing3 (mid-chain) side-stepping 0.4 m
    further out at 5 s.  Unlike :func:`chain` (right echelon, 2 b x 1.5 b, wing1 steps, the
    formation gains), it is flown with the model's own gains."""
    behind, right, step = 2.5, -1.2, -0.4 / PAPER_UAV_SPAN_M
    lines = ['name = "held-out-chain"', f"duration_s = {duration_s}",
             "[origin]", "lat_deg = 47.0", "lon_deg = 8.0", "alt_m = 300.0",
             "[coupling]", 'vortex = "modified_hvm"', 'weighting = "scaled_1"', "rate_terms = 1",
             "[limits]", "max_separation_m = 200.0",
             "[[aircraft]]", 'name = "lead"', 'model = "paper_uav"', 'role = "leader"',
             "airspeed_mps = 19.8171", "heading_deg = 90.0", _GEOMETRY]
    for k in range(1, 8):
        lines += ["[[aircraft]]", f'name = "wing{k}"', 'model = "paper_uav"', 'role = "trailer"',
                  f'leader = "{"lead" if k == 1 else f"wing{k - 1}"}"', f"start = [{behind}, {right}, 0.0]"]
        if reference is not None:
            lines.append(f'reference = "{reference}"')
        lines.append(_GEOMETRY)
        if k == 3:
            lines += ["  [[aircraft.script]]", '  name = "hold"', "  at_s = 0.0", f"  to = [{behind}, {right}, 0.0]",
                      "  [[aircraft.script]]", '  name = "side-step"', "  at_s = 5.0",
                      f"  to = [{behind}, {right + step}, 0.0]", "  ramp_s = 2.0"]
    return "\n".join(lines) + "\n"


def _load(text: str, tmp_path) -> Scenario:
    path = tmp_path / "chain.toml"
    path.write_text(text)
    return load_scenario(str(path))


def test_a_trailer_of_a_trailer_defaults_to_the_string_stable_reference(tmp_path) -> None:
    sc = _load(_held_out_chain(40.0), tmp_path)
    # behind the formation leader: today's law; behind another trailer: blend
    assert [a.reference for a in sc.aircraft[1:]] == [Reference.PREDECESSOR] + [Reference.BLEND] * 6
    explicit = _load(_held_out_chain(40.0, "predecessor"), tmp_path)
    assert all(a.reference is Reference.PREDECESSOR for a in explicit.aircraft[1:])
    # the bundled scenarios: only echelon has a trailer of a trailer without a reference of its own
    assert load_scenario("echelon").aircraft[2].reference is Reference.BLEND
    for name in ("formation", "refueling", "refueling-racetrack"):
        assert all(a.reference is Reference.PREDECESSOR for a in load_scenario(name).aircraft[1:]), name


def test_a_held_out_chain_with_a_side_step_holds_with_the_default(tmp_path) -> None:
    still = fly(_load(_held_out_chain(40.0), tmp_path))
    assert still.ok, still.reason
    assert still.sim_time_s == pytest.approx(40.0, abs=0.02)
    peak = still.peak()
    print("held-out chain, still air, peak spacing error per wing, m:", np.round(peak[1:], 4))
    # the side-step is wing3's; behind it the disturbance does not grow down the string
    assert 0.02 < peak[3] < 0.4
    assert np.all(peak[4:] <= peak[3])
    assert np.all(still.rms(25.0)[1:] < 0.01)
    # the same file with the original law asked for explicitly: honoured, and string-unstable
    original = fly(_load(_held_out_chain(40.0, "predecessor"), tmp_path))
    assert not original.ok and original.reason.startswith("diverged"), original.reason
    assert original.sim_time_s < 40.0
    # and in the wakes of everything ahead, 60 s
    wake = fly(_load(_held_out_chain(60.0), tmp_path), wake=True)
    assert wake.ok, wake.reason
    assert wake.sim_time_s == pytest.approx(60.0, abs=0.02)
    peak = wake.peak()
    print("held-out chain, in the wake, peak spacing error per wing, m:", np.round(peak[1:], 4),
          "wing7 / wing2", round(peak[7] / peak[2], 2))
    assert peak[7] <= 1.5 * peak[2]
    assert np.all(wake.rms(20.0)[1:] < 0.02)
