"""The wake bridge writes into JSBSim exactly what the coupling core computes."""

from __future__ import annotations


import numpy as np
import pytest

from jsbsim_wake.physics.coupling import CouplingModel, GeneratorState, ReceiverState, effective_wake
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geodesy import GeodeticPoint, R_ned_from_ecef
from jsbsim_wake.sim.engine import AircraftSetup, CoSimulation
from jsbsim_wake.sim.step_kernel import STAGE
from jsbsim_wake.telemetry import AC, PAIR
from jsbsim_wake.units import FT_PER_M, KG_M3_PER_SLUG_FT3, N_PER_LBF

B = 0.8796


def _open_step(sim: CoSimulation) -> None:
    """One uncontrolled coupled step of the engine alone (the controls stay at trim): the coupling's
    inputs and outputs without the autopilots of the step loop."""
    t = sim.telemetry.t_s
    sim.sense(t, STAGE.COUPLE)
    sim.act(t, controls=False)


def _formation(wake: bool = True) -> CoSimulation:
    sim = CoSimulation([AircraftSetup("lead", "paper_uav", (0.0, 0.0, 0.0), 19.8),
                        AircraftSetup("wing", "paper_uav", (-2 * B, 0.8 * B, 0.05), 19.8,
                                      role="trailer", leader="lead")],
                       CouplingModel.paper_best(), GeodeticPoint(0.52, -1.7, 150.0), wake=wake)
    sim.initialise()
    return sim


def test_bridge_writes_the_coupling_core_result():
    sim = _formation()
    for _ in range(30):
        _open_step(sim)
    sim.sense(sim.telemetry.t_s, STAGE.COUPLE)
    rows = sim.telemetry.aircraft
    lead, wing = sim.vehicles
    # the same states through the dataclass API, in the trailer's local NED
    ecef = rows[:, AC.ECEF_X_M:AC.ECEF_Z_M + 1]
    R_i = R_ned_from_ecef(rows[1, AC.LAT_RAD], rows[1, AC.LON_RAD])
    R_k = R_ned_from_ecef(rows[0, AC.LAT_RAD], rows[0, AC.LON_RAD])
    R_bk_ned_i = R_b_from_ned(*rows[0, AC.PHI_RAD:AC.PSI_RAD + 1]) @ R_k @ R_i.T
    from jsbsim_wake.physics.frames import euler_from_R_b_from_ned
    V = rows[0, AC.VTAS_MPS]
    # Gamma = L / (rho V b'), by hand from the lift and density JSBSim reports
    gamma = (lead.fdm["forces/fwz-aero-lbs"] * N_PER_LBF
             / (lead.fdm["atmosphere/rho-slugs_ft3"] * KG_M3_PER_SLUG_FT3 * V * lead.geometry.effective_span_m))
    assert rows[0, AC.GAMMA_M2_S] == pytest.approx(gamma, rel=1e-12)
    gen = GeneratorState(lead.geometry, R_i @ (ecef[0] - ecef[1]), euler_from_R_b_from_ned(R_bk_ned_i),
                         rows[0, AC.ALPHA_RAD], rows[0, AC.BETA_RAD], V, gamma)
    rx = ReceiverState(wing.geometry, [0.0, 0.0, 0.0], rows[1, AC.PHI_RAD:AC.PSI_RAD + 1])
    ref = effective_wake(rx, [gen], sim.model)
    tel = sim.telemetry.aircraft[1]
    np.testing.assert_allclose(tel[AC.WIND_BX_MPS:AC.WIND_BZ_MPS + 1], ref.wind_b_mps, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(tel[AC.P_EFF_RAD_S:AC.R_EFF_RAD_S + 1], ref.rates_rad_s, rtol=1e-12, atol=1e-14)
    wake = sim.wake_out
    np.testing.assert_allclose(wake.rates_eff[1], ref.rates_rad_s, rtol=1e-12, atol=1e-14)
    wind_ned = R_b_from_ned(*rows[1, AC.PHI_RAD:AC.PSI_RAD + 1]).T @ ref.wind_b_mps
    np.testing.assert_allclose(wake.gust_ned_fps[1], wind_ned * FT_PER_M, rtol=1e-12, atol=1e-13)
    assert sim.telemetry.pairs[1, 0, PAIR.GAMMA_M2_S] == pytest.approx(gamma, rel=1e-12)
    assert sim.telemetry.pairs[1, 0, PAIR.TAU_S] == pytest.approx(ref.vortex_age_s[0], rel=1e-12)
    # physics: the trailer at 0.8 b sees upwash, the leader (ahead) sees nothing
    assert tel[AC.WIND_BZ_MPS] < -0.1
    np.testing.assert_array_equal(wake.rates_eff[0], 0.0)
    # what was written reached JSBSim's properties (act writes, then runs: JSBSim keeps the inputs)
    gust, p_eff = wake.gust_ned_fps[1, 2], wake.rates_eff[1, 0]
    sim.act(sim.telemetry.t_s, controls=False)
    fdm = wing.fdm
    assert fdm["atmosphere/gust-down-fps"] == gust
    assert fdm["wake/p-eff-rad_sec"] == p_eff


def test_upwash_raises_the_trailers_alpha_in_the_same_step():
    on, off = _formation(wake=True), _formation(wake=False)
    _open_step(on); _open_step(off)
    on.sense(on.telemetry.t_s, 0); off.sense(off.telemetry.t_s, 0)
    w_bz = on.telemetry.aircraft[1, AC.WIND_BZ_MPS]
    V = on.telemetry.aircraft[1, AC.VTAS_MPS]
    assert w_bz < -0.1
    d_alpha = on.telemetry.aircraft[1, AC.ALPHA_RAD] - off.telemetry.aircraft[1, AC.ALPHA_RAD]
    assert d_alpha == pytest.approx(-w_bz / V, rel=0.05)


def test_wake_off_trailer_flies_like_a_solo_aircraft():
    off = _formation(wake=False)
    solo = CoSimulation([AircraftSetup("wing", "paper_uav", (-2 * B, 0.8 * B, 0.05), 19.8),
                         AircraftSetup("far", "paper_uav", (-2 * B, 400.0, 0.05), 19.8)],
                        CouplingModel.paper_best(), GeodeticPoint(0.52, -1.7, 150.0), wake=False)
    solo.initialise()
    for _ in range(240):
        _open_step(off); _open_step(solo)
    off.sense(0.0, 0); solo.sense(0.0, 0)
    np.testing.assert_array_equal(off.io.arrays.reads[off.io.arrays.read_map[1, 0]:],
                                  solo.io.arrays.reads[:solo.io.arrays.read_map[1, 0]])
