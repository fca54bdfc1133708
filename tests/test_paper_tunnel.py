"""The paper's wind-tunnel comparison (Dogan et al. 2005, Sec. VI, Appendix)."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from jsbsim_wake.paper.aircraft import MOUNT_PITCH_DEG, TUNNEL_AIRSPEED_MPS, paper_pair
from jsbsim_wake.paper.analytic import analytic_check
from jsbsim_wake.paper.buildup import FlowState, RateUnits, build_up
from jsbsim_wake.paper.tables import I_CD, I_CL, I_CROLL, I_CS, I_CN, first_crossing
from jsbsim_wake.paper.tunnel import (TABLE_1, Spacing, baseline_state, paper_case, sweep,
                                      tunnel_flow_state, zero_crossings)
from jsbsim_wake.physics.coupling import effective_wake

PAPER = [sys.executable, "-m", "jsbsim_wake", "paper"]   # the CLI command, as a user runs it


def test_baseline_build_up_matches_appendix_check():
    """README, Conventions: per-degree derivatives give C_D(8) = 0.0533 and C_L(8) = 0.354."""
    c = build_up(FlowState(TUNNEL_AIRSPEED_MPS, 8.0))
    assert c.CD == pytest.approx(0.013091 + 0.0006289 * 64, abs=1e-12)
    assert round(c.CD, 4) == 0.0533
    assert round(c.CL, 3) == 0.354
    assert c.CS == c.Cl == c.Cn == 0.0


def test_rate_reading_scales_rate_terms_by_57_3():
    state = FlowState(TUNNEL_AIRSPEED_MPS, 8.0, p_rad_s=1.0)
    base = build_up(FlowState(TUNNEL_AIRSPEED_MPS, 8.0))
    per_deg = build_up(state, RateUnits.PER_DEGREE).Cl - base.Cl
    per_rad = build_up(state, RateUnits.PER_RADIAN).Cl - base.Cl
    assert per_rad == pytest.approx(-0.002844 * 0.8796 / (2 * TUNNEL_AIRSPEED_MPS))
    assert per_deg == pytest.approx(per_rad * 180 / np.pi)


@pytest.mark.parametrize("x_behind_spans", [0.0, -1.0])
def test_no_increment_abreast_or_ahead(x_behind_spans):
    """tau <= 0: the trail feels nothing, so formation = baseline exactly."""
    rx, gen = paper_pair(0.5, 0.0, x_behind_spans=x_behind_spans)
    wake = effective_wake(rx, [gen], paper_case(4).model)
    inc = build_up(tunnel_flow_state(rx, wake)) - build_up(baseline_state())
    assert np.all(np.abs(inc.as_array()) < 1e-15)


def test_increments_vanish_far_away_like_a_vortex_pair():
    """Far to the side the pair's upwash is a 2-D dipole, ~1/y^2."""
    s = sweep(paper_case(4), Spacing.LATERAL, [25.0, 50.0], 0.0)
    assert np.all(np.abs(s.increments[1]) < 2e-5)
    assert s.increments[0, I_CL] / s.increments[1, I_CL] == pytest.approx(4.0, rel=0.05)


def test_flow_state_of_the_static_model():
    """Eq. 64-66: an updraft raises alpha; the model sees minus the air's rates."""
    rx, gen = paper_pair(0.8, 0.0)
    wake = effective_wake(rx, [gen], paper_case(4).model)
    state = tunnel_flow_state(rx, wake)
    assert wake.wind_b_mps[2] < 0.0 and state.alpha_deg > MOUNT_PITCH_DEG
    assert (state.p_rad_s, state.q_rad_s, state.r_rad_s) == tuple(-wake.rates_rad_s)


@pytest.fixture(scope="module")
def lateral():
    y = np.linspace(-1.0, 1.0, 41)           # symmetric grid, 0.05 b steps
    return {c.number: sweep(c, Spacing.LATERAL, y, 0.0) for c in TABLE_1}


@pytest.mark.parametrize("number", range(1, 7))
def test_lift_sign_upwash_at_formation_downwash_behind(lateral, number):
    s = lateral[number]
    y = s.spacing_over_b
    assert s.increments[np.isclose(y, 0.8), I_CL][0] > 0.0       # upwash outboard of the tip vortex
    assert s.increments[np.isclose(y, 0.0), I_CL][0] < 0.0       # downwash directly behind
    assert s.increments[np.isclose(y, 0.0), I_CD][0] < 0.0       # Eq. 58: lower alpha, lower drag


@pytest.mark.parametrize("number", range(1, 7))
def test_mirror_symmetry_in_lateral_spacing(lateral, number):
    inc = lateral[number].increments
    flipped = inc[::-1]
    odd = [I_CS, I_CROLL, I_CN]
    even = [I_CL, I_CD, 4]
    np.testing.assert_allclose(inc[:, odd], -flipped[:, odd], atol=1e-9)
    np.testing.assert_allclose(inc[:, even], flipped[:, even], atol=1e-9)


@pytest.mark.parametrize("number", [2, 3, 4, 5, 6])
def test_roll_changes_sign_between_behind_and_one_span(lateral, number):
    """Vortex between the trail's c.m. and the leader: roll away from it (left,
    dC_l < 0); further out the whole wing is in upwash and the sign flips before
    one span (case 2 at 0.97 b, cases 3-6 at 0.71-0.79 b)."""
    s = lateral[number]
    y, dcl = s.spacing_over_b, s.increments[:, I_CROLL]
    assert dcl[np.isclose(y, 0.35)][0] < 0.0
    crossing = first_crossing(s, I_CROLL)
    assert 0.6 < crossing < 1.0
    assert dcl[np.isclose(y, 1.0)][0] > 0.0


def test_weighting_magnifies_the_roll_curve(lateral):
    """Sec. VI.B.4: case 2 (weighted) magnifies case 1, case 4 magnifies case 3."""
    for weighted, plain in ((2, 1), (4, 3)):
        a = np.abs(lateral[weighted].increments[:, I_CROLL]).max()
        b = np.abs(lateral[plain].increments[:, I_CROLL]).max()
        assert a > 1.2 * b


def test_r_eff_identical_for_one_and_two_terms(lateral):
    np.testing.assert_array_equal(lateral[1].rates_rad_s[:, 2], lateral[3].rates_rad_s[:, 2])
    np.testing.assert_array_equal(lateral[2].rates_rad_s[:, 2], lateral[4].rates_rad_s[:, 2])


def test_zero_crossings_interpolates():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    assert zero_crossings(x, np.array([-1.0, 1.0, 3.0, -1.0])) == [0.5, 2.75]
    assert zero_crossings(x, np.array([-1.0, 0.0, 1.0, 2.0])) == [1.0]


def test_analytic_check_sec_6a():
    a = analytic_check()
    assert a.p_eff_b2_over_gamma == pytest.approx(0.183144, abs=1e-6)
    assert a.p_eff_b2_over_gamma == pytest.approx(a.p_eff_exact, rel=1e-9)
    assert round(a.cl_ours_coefficient, 4) == -0.0153
    assert round(a.cl_strip_coefficient, 4) == -0.0157


EXPECTED_FILES = {
    "lateral_spacing.csv", "vertical_spacing.csv", "lateral_spacing_per_radian_reading.csv",
    "fig13_pointwise.csv", "analytic_check.csv", "key_numbers.csv",
    "fig10_effective_rates.png", "fig11_rolling_moment_cases1-4.png",
    "fig12_pitching_moment_cases1-4.png", "fig13_pointwise.png", "fig14_effective_wind.png",
    "fig15_lift_cases4-6.png", "fig16_rolling_moment_cases4-6.png", "fig17_drag_cases4-6.png",
    "increments_lateral_all_cases.png", "increments_vertical_all_cases.png",
    "rate_units_reading.png",
}


def test_script_end_to_end(tmp_path):
    out = tmp_path / "nested" / "out"
    proc = subprocess.run([*PAPER, str(out), "--points", "11"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "0.183144" in proc.stdout
    assert {p.name for p in out.iterdir()} == EXPECTED_FILES
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with (out / "lateral_spacing.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {r["case"] for r in rows} == {str(i) for i in range(1, 7)}
    assert len(rows) == 6 * 11
    behind = [r for r in rows if r["case"] == "4" and float(r["y_over_b"]) == 0.0]
    assert len(behind) == 1 and float(behind[0]["dCL"]) < 0.0
    with (out / "fig13_pointwise.csv").open() as fh:
        models = {r["model"] for r in csv.DictReader(fh)}
    assert models == {"modified HVM", "Burnham", "Kurylowich"}


def test_script_exit_2_when_outdir_cannot_be_created(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = subprocess.run([*PAPER, str(blocker / "sub"), "--points", "5"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "OUTDIR" in proc.stderr
    assert blocker.read_text() == "x"
