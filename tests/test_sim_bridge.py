"""The wake bridge writes into JSBSim exactly what the coupling core computes."""

from __future__ import annotations


import numpy as np
import pytest

from jsbsim_wake.physics.coupling import (CouplingModel, GeneratorState, ReceiverState,
                                          circulation_from_lift, effective_wake)
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.geodesy import R_ned_from_ecef
from jsbsim_wake.sim.bridge import RAW
from jsbsim_wake.sim.engine import AircraftSetup, CoSimulation
from jsbsim_wake.sim.telemetry import AC, PAIR
from jsbsim_wake.units import FT_PER_M, KG_M3_PER_SLUG_FT3, M_PER_FT, N_PER_LBF

B = 0.8796


def _open_step(sim: CoSimulation) -> None:
    """One uncontrolled coupled step of the engine alone (the controls stay at trim): the bridge's
    inputs and outputs without the autopilots of the step loop."""
    sim.read_states()
    sim.couple()
    sim.write_wake()
    for v in sim.vehicles:
        assert v.run()


def _formation(wake: bool = True) -> CoSimulation:
    sim = CoSimulation([AircraftSetup("lead", "paper_uav", (0.0, 0.0, 0.0), 19.8),
                        AircraftSetup("wing", "paper_uav", (-2 * B, 0.8 * B, 0.05), 19.8,
                                      role="trailer", leader="lead")],
                       CouplingModel.paper_best(), origin_lat_rad=0.52, origin_lon_rad=-1.7,
                       origin_alt_m=150.0, wake=wake)
    sim.initialise()
    return sim


def test_bridge_writes_the_coupling_core_result():
    sim = _formation()
    for _ in range(30):
        _open_step(sim)
    sim.read_states()
    sim.couple()
    raw = sim.raw
    lead, wing = sim.vehicles
    # the same states through the dataclass API, in the trailer's local NED
    ecef = raw[:, RAW.ECEF_X_FT:RAW.ECEF_Z_FT + 1] * M_PER_FT
    R_i = R_ned_from_ecef(raw[1, RAW.LAT_RAD], raw[1, RAW.LON_RAD])
    R_k = R_ned_from_ecef(raw[0, RAW.LAT_RAD], raw[0, RAW.LON_RAD])
    R_bk_ned_i = R_b_from_ned(*raw[0, RAW.PHI_RAD:RAW.PSI_RAD + 1]) @ R_k @ R_i.T
    from jsbsim_wake.physics.frames import euler_from_R_b_from_ned
    V = raw[0, RAW.VT_FPS] * M_PER_FT
    gamma = circulation_from_lift(raw[0, RAW.LIFT_LBF] * N_PER_LBF,
                                  raw[0, RAW.RHO_SLUG_FT3] * KG_M3_PER_SLUG_FT3, V,
                                  lead.geometry.effective_span_m)
    gen = GeneratorState(lead.geometry, R_i @ (ecef[0] - ecef[1]), euler_from_R_b_from_ned(R_bk_ned_i),
                         raw[0, RAW.ALPHA_RAD], raw[0, RAW.BETA_RAD], V, gamma)
    rx = ReceiverState(wing.geometry, [0.0, 0.0, 0.0], raw[1, RAW.PHI_RAD:RAW.PSI_RAD + 1])
    ref = effective_wake(rx, [gen], sim.model)
    tel = sim.telemetry.aircraft[1]
    np.testing.assert_allclose(tel[AC.WIND_BX_MPS:AC.WIND_BZ_MPS + 1], ref.wind_b_mps, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(tel[AC.P_EFF_RAD_S:AC.R_EFF_RAD_S + 1], ref.rates_rad_s, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(sim.rates_eff[1], ref.rates_rad_s, rtol=1e-12, atol=1e-14)
    wind_ned = R_b_from_ned(*raw[1, RAW.PHI_RAD:RAW.PSI_RAD + 1]).T @ ref.wind_b_mps
    np.testing.assert_allclose(sim.gust_ned_fps[1], wind_ned * FT_PER_M, rtol=1e-12, atol=1e-13)
    assert sim.telemetry.pairs[1, 0, PAIR.GAMMA_M2_S] == pytest.approx(gamma, rel=1e-12)
    assert sim.telemetry.pairs[1, 0, PAIR.TAU_S] == pytest.approx(ref.vortex_age_s[0], rel=1e-12)
    # physics: the trailer at 0.8 b sees upwash, the leader (ahead) sees nothing
    assert tel[AC.WIND_BZ_MPS] < -0.1
    np.testing.assert_array_equal(sim.rates_eff[0], 0.0)
    # what was written reached JSBSim's properties
    sim.vehicles[1].write_wake(sim.gust_ned_fps[1], sim.rates_eff[1])
    fdm = wing.fdm
    assert fdm["atmosphere/gust-down-fps"] == sim.gust_ned_fps[1, 2]
    assert fdm["wake/p-eff-rad_sec"] == sim.rates_eff[1, 0]


def test_upwash_raises_the_trailers_alpha_in_the_same_step():
    on, off = _formation(wake=True), _formation(wake=False)
    _open_step(on); _open_step(off)
    on.read_states(); off.read_states()
    w_bz = on.telemetry.aircraft[1, AC.WIND_BZ_MPS]
    V = on.raw[1, RAW.VT_FPS] * M_PER_FT
    assert w_bz < -0.1
    d_alpha = on.raw[1, RAW.ALPHA_RAD] - off.raw[1, RAW.ALPHA_RAD]
    assert d_alpha == pytest.approx(-w_bz / V, rel=0.05)


def test_wake_off_trailer_flies_like_a_solo_aircraft():
    off = _formation(wake=False)
    solo = CoSimulation([AircraftSetup("wing", "paper_uav", (-2 * B, 0.8 * B, 0.05), 19.8),
                         AircraftSetup("far", "paper_uav", (-2 * B, 400.0, 0.05), 19.8)],
                        CouplingModel.paper_best(), origin_lat_rad=0.52, origin_lon_rad=-1.7,
                        origin_alt_m=150.0, wake=False)
    solo.initialise()
    for _ in range(240):
        _open_step(off); _open_step(solo)
    off.read_states(); solo.read_states()
    np.testing.assert_array_equal(off.raw[1], solo.raw[0])
