"""Severity figures (metrics.severity): known answers, the batch against the step accumulator, thresholds."""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.metrics.roll_control import RollAuthority
from jsbsim_wake.metrics.severity import (G0_MPS2, EncounterStates, ReferenceMode, SeverityAccumulator, SeverityThresholds,
                                          exceedances, load_factor_z, pair_figures, severity_figures, wrap_pi)
from jsbsim_wake.telemetry import AC, PAIR

DT_S = 1.0 / 120.0
#: an F-16-like authority (the numbers of the identification at 25 kft, 290 KTAS)
AUTHORITY = RollAuthority(model="f16", altitude_m=7620.0, airspeed_mps=149.19, flaps_norm=0.0, gear_down=False,
                          dynamic_pressure_pa=6115.6, mach=0.482, span_m=9.144, area_m2=27.87, trim_aileron_cmd=0.0,
                          l_da_right_nm=1.175e5, l_da_left_nm=1.175e5, l_max_right_nm=29316.0,
                          l_max_left_nm=-29375.0, l_p_nm_s_rad=-19296.0)


#: the definitions' own tests count every sample (the start-up allowance has a test of its own)
ALL = SeverityThresholds(settle_s=0.0)


def _turn(bank_rad: float, airspeed_mps: float, n: int, dt_s: float = DT_S):
    """A steady level coordinated turn: ground velocity rotating at g tan(phi) / V."""
    t = np.arange(n) * dt_s
    omega = G0_MPS2 * math.tan(bank_rad) / airspeed_mps
    psi = omega * t
    v = airspeed_mps * np.stack((np.cos(psi), np.sin(psi), np.zeros(n)), axis=-1)
    return t, v, np.full(n, bank_rad), np.zeros(n), psi


def test_load_factor_of_a_steady_turn_is_one_over_cos_bank() -> None:
    t, v, phi, theta, psi = _turn(math.radians(30.0), 150.0, 600)
    n_z = load_factor_z(t, v, phi, theta, psi)
    assert math.isnan(n_z[0])
    np.testing.assert_allclose(n_z[1:], 1.0 / math.cos(math.radians(30.0)), rtol=1e-7)
    # straight and level at any pitch: the unaccelerated value cos(theta) cos(phi), and no increment
    n = 50
    t2 = np.arange(n) * DT_S
    v2 = np.tile([150.0, 0.0, 0.0], (n, 1))
    n_z2 = load_factor_z(t2, v2, np.zeros(n), np.full(n, 0.12), np.zeros(n))
    np.testing.assert_allclose(n_z2[1:], math.cos(0.12), rtol=1e-15)
    f = severity_figures(EncounterStates(t2, np.zeros(n), np.full(n, 0.12), np.zeros(n), np.zeros(n), v2, np.zeros(n),
                         np.zeros(n), np.full(n, 150.0)), AUTHORITY, ALL, DT_S)
    assert f.peak_delta_n_z == 0.0


def test_pull_up_of_half_a_g() -> None:
    """Accelerating upwards at 0.45 g (v_down falling by 0.45 g0 per second), wings level, nose level."""
    n = 240
    t = np.arange(n) * DT_S
    v = np.stack((np.full(n, 150.0), np.zeros(n), -0.45 * G0_MPS2 * t), axis=-1)
    f = severity_figures(EncounterStates(t, np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), v, np.zeros(n), np.zeros(n),
                         np.full(n, 150.0)), AUTHORITY, ALL, DT_S)
    assert f.peak_delta_n_z == pytest.approx(0.45, rel=1e-12)
    np.testing.assert_allclose(load_factor_z(t, v, np.zeros(n), np.zeros(n), np.zeros(n))[1:], 1.45, rtol=1e-12)
    assert exceedances(f, ALL)["delta_n_z"] is False
    assert exceedances(f, SeverityThresholds(delta_n_z_g=0.4, settle_s=0.0))["delta_n_z"] is True


def test_bank_roll_rate_altitude_rcr_and_encounter_time_known_answers() -> None:
    n = 1200
    t = np.arange(n) * DT_S
    phi = 0.6 * np.sin(2 * math.pi * t / 10.0)               # peak 0.6 rad at t = 2.5 s
    p = np.gradient(phi, t)
    h = 7620.0 - 3.0 * np.exp(-((t - 6.0) / 0.5) ** 2)       # 3 m below the path at 6 s
    p_eff = np.where((t >= 2.0) & (t < 4.0), 0.4, 0.0)         # 2 s of a steady vortex roll rate
    v = np.tile([149.19, 0.0, 0.0], (n, 1))
    f = severity_figures(EncounterStates(t, phi, np.zeros(n), np.zeros(n), p, v, h, p_eff, np.full(n, 149.19)), AUTHORITY,
                         ALL, DT_S, reference_height_m=7620.0)
    assert f.peak_bank_rad == pytest.approx(0.6, rel=1e-6) and f.t_peak_bank_s == pytest.approx(2.5, abs=DT_S)
    assert f.peak_roll_rate_rad_s == pytest.approx(0.6 * 2 * math.pi / 10.0, rel=1e-3)
    assert f.altitude_loss_m == pytest.approx(3.0, rel=1e-9) and f.t_altitude_loss_s == pytest.approx(6.0)
    # p_eff > 0: L_vortex = -L_p p_eff > 0, countered by the left authority
    rcr = -AUTHORITY.l_p_nm_s_rad * 0.4 / -AUTHORITY.l_max_left_nm
    assert f.peak_rcr == pytest.approx(rcr, rel=1e-12)
    assert f.vortex_moment_at_peak_rcr_nm == pytest.approx(-AUTHORITY.l_p_nm_s_rad * 0.4, rel=1e-12)
    assert f.t_peak_rcr_s == pytest.approx(2.0)
    assert f.time_in_encounter_s == pytest.approx(240 * DT_S)
    assert (f.encounter_start_s, f.encounter_end_s) == (pytest.approx(2.0), pytest.approx(4.0 - DT_S))
    assert f.samples == n and f.start_s == 0.0 and f.end_s == pytest.approx(t[-1])
    flags = exceedances(f, SeverityThresholds(roll_rate_rad_s=0.3, settle_s=0.0))
    assert flags == {"bank": False, "rcr": True, "delta_n_z": False, "roll_rate": True, "altitude_loss": None}
    # always above the path: no loss, and no time for it
    g = severity_figures(EncounterStates(t, phi, np.zeros(n), np.zeros(n), p, v, h + 10.0, p_eff, np.full(n, 149.19)), AUTHORITY,
                         ALL, DT_S, reference_height_m=7620.0)
    assert g.altitude_loss_m == 0.0 and math.isnan(g.t_altitude_loss_s)
    # no reference: undefined, and so is its flag
    u = severity_figures(EncounterStates(t, phi, np.zeros(n), np.zeros(n), p, v, h, p_eff, np.full(n, 149.19)), AUTHORITY,
                         SeverityThresholds(altitude_loss_m=1.0, settle_s=0.0), DT_S)
    assert math.isnan(u.altitude_loss_m)
    assert exceedances(u, SeverityThresholds(altitude_loss_m=1.0, settle_s=0.0))["altitude_loss"] is None


def test_bank_wraps_at_pi() -> None:
    assert wrap_pi(3.2) == pytest.approx(3.2 - 2 * math.pi)
    assert wrap_pi(-math.pi) == pytest.approx(-math.pi)
    n = 3
    f = severity_figures(EncounterStates(np.arange(n) * DT_S, np.array([0.1, 3.2, -3.0]), np.zeros(n), np.zeros(n), np.zeros(n),
                         np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.ones(n)), AUTHORITY, ALL, DT_S)
    assert f.peak_bank_rad == pytest.approx(2 * math.pi - 3.2)


def test_pair_figures() -> None:
    t = np.arange(10) * DT_S
    d = np.array([np.nan, np.nan, 30.0, 12.0, 8.0, 5.0, 5.0, 9.0, 20.0, np.nan])
    pf = pair_figures(t, d, 9.144, ALL, DT_S)
    assert pf.min_distance_m == 5.0 and pf.t_min_distance_s == pytest.approx(5 * DT_S)
    assert pf.time_within_s == pytest.approx(4 * DT_S)          # 8, 5, 5, 9 are within one span
    never = pair_figures(t, np.full(10, np.nan), 9.144, ALL, DT_S)
    assert math.isnan(never.min_distance_m) and never.time_within_s == 0.0


def test_the_first_second_is_not_counted() -> None:
    """settle_s: a start-up jolt in the first second is left out, the samples after it are all in."""
    n = 360
    t = np.arange(n) * DT_S
    phi = np.where(t < 0.5, 0.3, 0.01)
    v = np.tile([150.0, 0.0, 0.0], (n, 1))
    v[5:] += [0.0, 0.0, 2.0]                 # a 2 m/s step in v_down at 5 steps: 24 g for one sample
    d = np.where(t < 0.5, 1.0, 20.0)
    args = (t, phi, np.zeros(n), np.zeros(n), np.zeros(n), v, np.zeros(n), np.zeros(n), np.full(n, 150.0), AUTHORITY)
    f = severity_figures(EncounterStates(*args[:9]), args[9], SeverityThresholds(), DT_S)
    assert f.peak_bank_rad == pytest.approx(0.01) and f.peak_delta_n_z == 0.0
    assert f.samples == n - 120 and f.start_s == pytest.approx(1.0) and f.end_s == pytest.approx(t[-1])
    assert pair_figures(t, d, 9.0, SeverityThresholds(), DT_S).min_distance_m == 20.0
    f0 = severity_figures(EncounterStates(*args[:9]), args[9], ALL, DT_S)
    assert f0.peak_bank_rad == pytest.approx(0.3)
    assert f0.peak_delta_n_z == pytest.approx(2.0 / DT_S / G0_MPS2 * math.cos(0.3))
    assert f0.samples == n


def _synthetic(n: int, seed: int):
    """A wobbling follower in a varying wake: smooth but irregular series of every input."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT_S

    def wobble(scale: float) -> np.ndarray:
        k = rng.uniform(0.2, 2.0, 4)
        phase = rng.uniform(0, 2 * math.pi, 4)
        return scale * sum(np.sin(2 * math.pi * ki * t + ph) for ki, ph in zip(k, phase)) / 4

    phi, theta, psi = wobble(0.5), 0.05 + wobble(0.05), 1.0 + wobble(0.2)
    v = np.stack((150.0 + wobble(2.0), wobble(3.0), wobble(2.0)), axis=-1)
    h = 7600.0 + wobble(4.0)
    rel_z, cmd_z = 10.0 + wobble(1.0), np.full(n, 10.0)
    p_eff, vtas, p = wobble(0.4), 149.0 + wobble(1.0), wobble(0.3)
    dist = 15.0 + wobble(14.0)
    dist[: n // 10] = np.nan
    return t, phi, theta, psi, p, v, h, rel_z, cmd_z, p_eff, vtas, dist


def _rows(names, series, k):
    t, phi, theta, psi, p, v, h, rel_z, cmd_z, p_eff, vtas, dist = series
    rows = np.full((len(names), len(AC)), np.nan)
    pairs = np.full((len(names), len(names), len(PAIR)), np.nan)
    r = rows[1]
    r[AC.T_S], r[AC.PHI_RAD], r[AC.THETA_RAD], r[AC.PSI_RAD], r[AC.P_RAD_S] = t[k], phi[k], theta[k], psi[k], p[k]
    r[AC.VN_MPS], r[AC.VE_MPS], r[AC.VD_MPS] = v[k]
    r[AC.ALT_M], r[AC.REL_Z_M], r[AC.CMD_Z_M] = h[k], rel_z[k], cmd_z[k]
    r[AC.P_EFF_RAD_S], r[AC.VTAS_MPS] = p_eff[k], vtas[k]
    rows[0, AC.T_S] = t[k]
    pairs[1, 0, PAIR.FILAMENT_DIST_M] = dist[k]
    return rows, pairs


@pytest.mark.parametrize("reference", [ReferenceMode.COMMAND, ReferenceMode.PATH])
def test_accumulator_equals_the_batch(reference: ReferenceMode) -> None:
    names = ("lead", "wing")
    series = _synthetic(3000, seed=7)
    t, phi, theta, psi, p, v, h, rel_z, cmd_z, p_eff, vtas, dist = series
    thresholds = SeverityThresholds(encounter_rcr=0.15, encounter_distance_spans=1.2)
    acc = SeverityAccumulator(names, ["wing"], {"wing": AUTHORITY}, {"wing": 9.144}, thresholds, DT_S, reference)
    h_path = 7600.0 + 0.0 * t
    n_z_ref = 1.0 + 0.01 * np.sin(t)
    for k in range(t.size):
        rows, pairs = _rows(names, series, k)
        if reference is ReferenceMode.PATH:
            acc.update(rows, pairs, reference_height_m=h_path[k:k + 1], phi_ref_rad=np.array([0.1]),
                       p_ref_rad_s=p[k:k + 1] * 0.5, n_z_ref=n_z_ref[k:k + 1])
        else:
            acc.update(rows, pairs)
    live = acc.figures()["wing"]
    if reference is ReferenceMode.PATH:
        batch = severity_figures(EncounterStates(t, phi, theta, psi, p, v, h, p_eff, vtas), AUTHORITY, thresholds, DT_S,
                                 reference_height_m=h_path, phi_ref_rad=0.1, p_ref_rad_s=p * 0.5, n_z_ref=n_z_ref)
    else:
        batch = severity_figures(EncounterStates(t, phi, theta, psi, p, v, h, p_eff, vtas), AUTHORITY, thresholds, DT_S,
                                 reference_height_m=h + (rel_z - cmd_z))
    for f in fields(live):
        a, b = getattr(live, f.name), float(getattr(batch, f.name))
        assert a == pytest.approx(b, rel=1e-12, abs=1e-15, nan_ok=True), f.name
    assert live.peak_rcr > thresholds.encounter_rcr and live.time_in_encounter_s > 0.0
    pair = acc.pair_figures()[("wing", "lead")]
    bp = pair_figures(t, dist, 9.144, thresholds, DT_S)
    assert (pair.min_distance_m, pair.t_min_distance_s, pair.time_within_s) == (
        float(bp.min_distance_m), float(bp.t_min_distance_s), pytest.approx(float(bp.time_within_s)))
    [encounter] = acc.encounters()
    assert (encounter.follower, encounter.generator, encounter.t_s) == ("wing", "lead", t[-1])


def test_batch_broadcasts_over_encounters() -> None:
    one, two = _synthetic(500, seed=1), _synthetic(500, seed=2)
    stacked = [np.stack((a, b)) for a, b in zip(one, two)]
    t, phi, theta, psi, p, v, h, rel_z, cmd_z, p_eff, vtas, _ = stacked
    both = severity_figures(EncounterStates(t[0], phi, theta, psi, p, v, h, p_eff, vtas), AUTHORITY, SeverityThresholds(), DT_S,
                            reference_height_m=h + (rel_z - cmd_z))
    for k, s in enumerate((one, two)):
        t1, phi1, th1, ps1, p1, v1, h1, rz1, cz1, pe1, va1, _ = s
        single = severity_figures(EncounterStates(t1, phi1, th1, ps1, p1, v1, h1, pe1, va1), AUTHORITY, SeverityThresholds(), DT_S,
                                  reference_height_m=h1 + (rz1 - cz1))
        for f in fields(single):
            assert np.asarray(getattr(both, f.name))[k] == pytest.approx(float(getattr(single, f.name)), nan_ok=True)


def test_thresholds_from_toml(tmp_path) -> None:
    path = tmp_path / "severity.toml"
    path.write_text("[severity]\nbank_deg = 30.0\nrcr = 0.3\nroll_rate_deg_s = 20\naltitude_loss_m = 15.0\n")
    th = SeverityThresholds.load(path)
    assert th.bank_rad == pytest.approx(math.radians(30.0)) and th.rcr == 0.3
    assert th.roll_rate_rad_s == pytest.approx(math.radians(20.0)) and th.altitude_loss_m == 15.0
    assert th.delta_n_z_g == 0.5 and SeverityThresholds.from_dict(th.as_dict()) == th
    path.write_text("[severity]\nbank = 30.0\n")
    with pytest.raises(InputError, match=r"severity\.bank: unknown field"):
        SeverityThresholds.load(path)
    path.write_text("[severity]\nrcr = -0.1\n")
    with pytest.raises(InputError, match=r"severity\.rcr: must be > 0"):
        SeverityThresholds.load(path)
    path.write_text("rcr = true\n")
    with pytest.raises(InputError, match="rcr: must be a number"):
        SeverityThresholds.load(path)
    with pytest.raises(InputError, match="no such file"):
        SeverityThresholds.load(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="bank_rad"):
        SeverityThresholds(bank_rad=4.0)


def test_accumulator_refuses_bad_set_up() -> None:
    with pytest.raises(InputError, match="'ghost'"):
        SeverityAccumulator(("lead", "wing"), ["ghost"], {}, {}, SeverityThresholds(), DT_S)
    with pytest.raises(InputError, match="no roll authority"):
        SeverityAccumulator(("lead", "wing"), ["wing"], {}, {"wing": 9.0}, SeverityThresholds(), DT_S)
    acc = SeverityAccumulator(("lead", "wing"), ["wing"], {"wing": AUTHORITY}, {"wing": 9.0}, SeverityThresholds(),
                              DT_S, ReferenceMode.PATH)
    rows, pairs = _rows(("lead", "wing"), _synthetic(10, 3), 0)
    with pytest.raises(InputError, match="reference_height_m"):
        acc.update(rows, pairs)
