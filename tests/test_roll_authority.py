"""Roll damping and aileron power identified from JSBSim (jsbsim_io.roll_authority), and the RCR's sign.

The hand checks read the rolling-moment terms straight from the model's own
XML in the installed JSBSim aircraft folder (an independent read: ElementTree,
not JSBSim) and evaluate L = q S b C_l at the trimmed q, Mach and b/(2V).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.jsbsim_io.loader import jsbsim_root_dir
from jsbsim_wake.jsbsim_io.properties import P
from jsbsim_wake.jsbsim_io.roll_authority import FlightCondition, identify_roll_authority, trimmed_fdm
from jsbsim_wake.metrics.roll_control import RollAuthority, roll_control_ratio, vortex_rolling_moment_nm
from jsbsim_wake.physics.coupling import CouplingModel, GeneratorState, ReceiverState, effective_wake
from jsbsim_wake.physics.geometry import Geometry
from jsbsim_wake.physics.vortex import VortexModel, VortexSpec
from jsbsim_wake.units import MPS_PER_KT, NM_PER_LBFFT

CRUISE_25KFT = FlightCondition(7620.0, 149.19)            # the refuelling scenario's 290 KTAS
APPROACH_2000FT = FlightCondition(609.6, 160.0 * MPS_PER_KT, flaps_norm=0.5)
#: model -> the condition of the README's table (airliners on approach at 2000 ft; A320 needs 180 kt there)
CONDITIONS = {
    "c172p": FlightCondition(609.6, 90.0 * MPS_PER_KT),
    "737": CRUISE_25KFT,
    "A320": FlightCondition(609.6, 180.0 * MPS_PER_KT, flaps_norm=0.5),
    "global5000": FlightCondition(609.6, 130.0 * MPS_PER_KT, flaps_norm=0.5),
    "B747": APPROACH_2000FT,
    "MD11": APPROACH_2000FT,
    "787-8": APPROACH_2000FT,
    "f16": CRUISE_25KFT,
}
#: relative tolerance of the hand checks: both sides are the same linear products in float64
HAND_RTOL = 1e-9


@pytest.fixture(scope="module")
def identified():
    return {m: identify_roll_authority(m, c) for m, c in CONDITIONS.items()}


# ------------------------------------------------------------------ the model's own XML
def _roll_functions(model: str) -> dict[str, ET.Element]:
    root = ET.parse(jsbsim_root_dir() / "aircraft" / model / f"{model}.xml").getroot()
    axis = next(a for a in root.iter("axis") if a.get("name") == "ROLL")
    return {f.get("name"): f for f in axis.iter("function")}


def _aileron_scale(model: str) -> tuple[float, float, float]:
    """(gain, range min, range max) of the FCS element that writes fcs/left-aileron-pos-rad."""
    root = ET.parse(jsbsim_root_dir() / "aircraft" / model / f"{model}.xml").getroot()
    for el in root.iter("aerosurface_scale"):
        if (el.findtext("output") or "").strip() == "fcs/left-aileron-pos-rad":
            gain = float(el.findtext("gain") or 1.0)
            return gain, float(el.find("range").findtext("min")), float(el.find("range").findtext("max"))
    raise AssertionError(f"{model}: no aileron scale")


def _value(function: ET.Element) -> float:
    return float(function.find("product").findtext("value"))


def _table_1d(function: ET.Element, x: float) -> float:
    rows = np.array([[float(v) for v in line.split()]
                     for line in function.find("product/table/tableData").text.strip().splitlines()])
    return float(np.interp(x, rows[:, 0], rows[:, 1]))


def test_737_matches_its_xml_by_hand(identified) -> None:
    """737 at 25 kft, 290 KTAS: Cl_da(M) from its Mach table x 0.35 rad of aileron; Clp = -0.4."""
    a = identified["737"].authority
    functions = _roll_functions("737")
    qsb = a.dynamic_pressure_pa * a.area_m2 * a.span_m
    cl_da_per_rad = _table_1d(functions["aero/coefficient/Clda"], a.mach)
    gain, low, high = _aileron_scale("737")
    assert (gain, low, high) == (1.0, -0.35, 0.35)
    assert a.trim_aileron_cmd == pytest.approx(0.0, abs=1e-6)
    l_da = qsb * cl_da_per_rad * high                       # N m per unit command
    assert a.l_da_right_nm == pytest.approx(l_da, rel=HAND_RTOL)
    assert a.l_da_left_nm == pytest.approx(l_da, rel=HAND_RTOL)
    assert a.l_max_right_nm == pytest.approx(l_da * (1.0 - a.trim_aileron_cmd), rel=HAND_RTOL)
    assert a.l_max_left_nm == pytest.approx(-l_da * (1.0 + a.trim_aileron_cmd), rel=HAND_RTOL)
    clp = _value(functions["aero/coefficient/Clp"])
    assert clp == -0.4
    assert a.l_p_nm_s_rad == pytest.approx(qsb * a.span_m / (2.0 * a.airspeed_mps) * clp, rel=HAND_RTOL)
    # the numbers of the README's table (q = 6115.6 Pa at M 0.482): 5.637e5 N m, -7.431e5 N m s/rad
    assert a.l_max_nm == pytest.approx(5.637e5, rel=1e-3)
    assert a.l_p_nm_s_rad == pytest.approx(-7.431e5, rel=1e-3)


def test_c172p_matches_its_xml_by_hand_with_its_uneven_aileron_scale(identified) -> None:
    """c172p at 2000 ft, 90 KTAS: the aileron scale gives +15 deg right and -20 deg left (zero-centred)."""
    a = identified["c172p"].authority
    functions = _roll_functions("c172p")
    qsb = a.dynamic_pressure_pa * a.area_m2 * a.span_m
    cl_da = _value(functions["aero/coefficient/ClDa"])
    gain, low, high = _aileron_scale("c172p")
    assert (gain, low, high) == (0.01745, -20.0, 15.0)
    trim = a.trim_aileron_cmd
    assert 0.02 < trim < 0.1          # the propeller's torque is trimmed out with right aileron
    per_cmd_right, per_cmd_left = gain * high, gain * -low            # rad of aileron per unit command
    # both one-sided steps (+-0.02) stay on the right-hand side of the scale
    assert a.l_da_right_nm == pytest.approx(qsb * cl_da * per_cmd_right, rel=HAND_RTOL)
    assert a.l_da_left_nm == pytest.approx(qsb * cl_da * per_cmd_right, rel=HAND_RTOL)
    assert a.l_max_right_nm == pytest.approx(qsb * cl_da * per_cmd_right * (1.0 - trim), rel=HAND_RTOL)
    assert a.l_max_left_nm == pytest.approx(-qsb * cl_da * (per_cmd_right * trim + per_cmd_left), rel=HAND_RTOL)
    assert a.aileron_right_rad == pytest.approx(per_cmd_right, rel=1e-12)
    assert a.aileron_left_rad == pytest.approx(-per_cmd_left, rel=1e-12)
    # roll damping: C_lp, and the side force due to p (C_Yp, a table in alpha and flaps) acting at the
    # aerodynamic reference point, which lies above the c.g. (structural z up), so it rolls the aircraft too
    clp = _value(functions["aero/coefficient/Clp"])
    side = {f.get("name"): f for a_ in ET.parse(jsbsim_root_dir() / "aircraft" / "c172p" / "c172p.xml").getroot()
            .iter("axis") if a_.get("name") == "SIDE" for f in a_.iter("function")}
    rows = np.array([[float(v) for v in line.split()] for line in
                     side["aero/coefficient/CYp"].find("product/table/tableData").text.strip().splitlines()[1:]])
    fdm = trimmed_fdm("c172p", CONDITIONS["c172p"])          # the same trim: its alpha and c.g.
    alpha = fdm[P.ALPHA_RAD.name]
    assert fdm[P.BETA_RAD.name] == pytest.approx(0.0, abs=1e-3)
    cyp = float(np.interp(alpha, rows[:, 0], rows[:, 1]))   # the flaps-up column
    arm_m = (fdm[P.AERO_RP_Z_IN.name] - fdm[P.CG_Z_IN.name]) * P.CG_Z_IN.unit.si_per_unit
    assert 0.5 < arm_m < 0.7
    b_over_2v = a.span_m / (2.0 * a.airspeed_mps)
    l_p = qsb * b_over_2v * clp + arm_m * a.dynamic_pressure_pa * a.area_m2 * b_over_2v * cyp
    assert a.l_p_nm_s_rad == pytest.approx(l_p, rel=1e-6)
    assert a.l_p_nm_s_rad != pytest.approx(qsb * b_over_2v * clp, rel=5e-3)       # the arm is 1 % of it


@pytest.mark.parametrize("model", list(CONDITIONS))
def test_method_checks_hold(identified, model: str) -> None:
    r = identified[model]
    a, c = r.authority, r.checks
    qsb = a.dynamic_pressure_pa * a.area_m2 * a.span_m
    assert a.l_p_nm_s_rad < 0.0 and a.l_max_right_nm > 0.0 > a.l_max_left_nm
    assert a.l_da_right_nm > 0.0 and a.l_da_left_nm > 0.0
    # small perturbations are in the linear range, and the frozen evaluations leave no trace
    assert c.linearity_da_right < 1e-6 and c.linearity_da_left < 1e-6 and c.linearity_p < 1e-6
    assert c.settle_residual_nm < 1e-8 * qsb
    assert c.restore_l_nm == pytest.approx(c.trimmed_l_nm, abs=1e-8 * qsb)
    if model == "f16":
        # a rate-command FCS: static gain 4 at p = 0, so full deflection at a quarter of the command
        assert a.l_max_right_nm / a.l_da_right_nm == pytest.approx(0.25, abs=0.003)
        # its roll channel feeds p back: the kinematic (run_ic) rate meets the augmented damping
        assert c.l_p_initial_rate_nm_s_rad < 2.0 * a.l_p_nm_s_rad
        assert c.symmetry_p < 1e-2
    else:
        # the FCS ignores p: both ways of putting in the rate agree
        assert c.l_p_initial_rate_nm_s_rad == pytest.approx(a.l_p_nm_s_rad, rel=1e-6)
        assert c.symmetry_p < 1e-9
        # no FCS gain: a unit command from the trim is the full command
        assert a.l_max_right_nm == pytest.approx(a.l_da_right_nm * (1.0 - a.trim_aileron_cmd), rel=1e-6)


def test_a320_rolls_left_harder_than_right(identified) -> None:
    """Its aileron scale is +15/-20 x 0.02: 0.30 rad right, 0.40 rad left (and the slopes follow)."""
    a = identified["A320"].authority
    assert a.aileron_right_rad == pytest.approx(0.30) and a.aileron_left_rad == pytest.approx(-0.40)
    assert -a.l_max_left_nm / a.l_max_right_nm == pytest.approx(0.40 / 0.30, rel=1e-9)
    assert a.l_max_nm == a.l_max_right_nm


def test_roll_authority_document_round_trip(identified) -> None:
    a = identified["B747"].authority
    assert RollAuthority.from_dict(a.as_dict()) == a
    with pytest.raises(InputError, match=r"roll_authority\.l_p: unknown field"):
        RollAuthority.from_dict({**a.as_dict(), "l_p": 1.0})
    with pytest.raises(InputError, match=r"roll_authority\.span_m: missing"):
        RollAuthority.from_dict({k: v for k, v in a.as_dict().items() if k != "span_m"})
    with pytest.raises(InputError, match="roll damping"):
        RollAuthority.from_dict({**a.as_dict(), "l_p_nm_s_rad": 1.0})


def test_bad_input_and_trim_failure() -> None:
    with pytest.raises(InputError, match="flaps_norm"):
        FlightCondition(600.0, 80.0, flaps_norm=1.5)
    with pytest.raises(InputError, match="airspeed_mps"):
        FlightCondition(600.0, -1.0)
    with pytest.raises(InputError, match="'no-such-plane'"):
        identify_roll_authority("no-such-plane", CRUISE_25KFT)
    with pytest.raises(InputError, match="aileron_step"):
        identify_roll_authority("737", CRUISE_25KFT, aileron_step=0.5)
    # the notes: the A320 does not trim at 2000 ft on approach speeds, flaps 0.5 or not
    with pytest.raises(RunFault, match="trim failed for 'A320'"):
        identify_roll_authority("A320", FlightCondition(609.6, 140.0 * MPS_PER_KT, flaps_norm=0.5))


# ------------------------------------------------------------------ the sign of the vortex's moment
def _p_eff_near_left_vortex(follower_span_m: float, right_of_vortex_m: float, model: CouplingModel,
                            generator_span_m: float = 28.9) -> tuple[float, float]:
    """(one-term p_eff, Gamma) on an unbanked follower 2 follower spans behind a generator flying north,
    ``right_of_vortex_m`` to the right of the generator's left tip filament (y = -b'/2)."""
    gamma = 300.0
    gen_geo = Geometry(span_m=generator_span_m, mean_chord_m=3.7, span_factor=1.0)
    gen = GeneratorState(gen_geo, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, 0.0, 149.19, gamma)
    rx = ReceiverState(Geometry(span_m=follower_span_m, mean_chord_m=0.2 * follower_span_m),
                       [-2.0 * follower_span_m, -0.5 * generator_span_m + right_of_vortex_m, 0.0], [0.0, 0.0, 0.0])
    return float(effective_wake(rx, [gen], model).rates_rad_s[0]), gamma


def test_outside_the_core_the_left_vortex_rolls_a_follower_on_its_right_to_the_left(identified) -> None:
    """README, Conventions: the left-tip vortex turns clockwise seen from behind and pushes the air down
    inboard of it, most strongly close to it.  A follower one span to its right (the mirror image of the
    paper's Sec. VI.A check, Helmholtz vortex, the other filament 1e6 spans away) has more downwash on its
    left wing: p_eff = dW_z/dy = -0.183144 Gamma/b^2 (Eq. 55 mirrored), L_vortex < 0: it rolls left."""
    a = identified["f16"].authority
    b = a.span_m
    p_eff, gamma = _p_eff_near_left_vortex(b, b, CouplingModel(VortexSpec(VortexModel.HVM), rate_terms=1),
                                           generator_span_m=1e6 * b)
    assert p_eff * b * b / gamma == pytest.approx(-2.0 / math.pi * (2.0 * math.log(2.0) - math.log(3.0)), rel=1e-3)
    l_vortex = float(a.vortex_moment_nm(p_eff))
    assert l_vortex < 0.0
    assert l_vortex == pytest.approx(-a.l_p_nm_s_rad * p_eff, rel=1e-15)
    # against a left-rolling moment the pilot needs right aileron: the right authority is the denominator
    assert float(a.rcr(p_eff)) == pytest.approx(-l_vortex / a.l_max_right_nm, rel=1e-15)
    # JSBSim at the same frozen state: its rolling moment moves by L_vortex when that p_eff is written
    assert _jsbsim_moment_change_nm("f16", p_eff) == pytest.approx(l_vortex, rel=0.01)


def test_on_the_left_vortex_a_follower_is_rolled_with_its_rotation(identified) -> None:
    """Centred on the left vortex (the paper's best model, Case 4: a modified HVM with its core) the follower
    sits in the core's clockwise (right-wing-down) rotation: p_eff > 0, L_vortex > 0, RCR against the left
    authority; flown free with its controls held, the F-16 rolls right."""
    a = identified["f16"].authority
    p_eff, _ = _p_eff_near_left_vortex(a.span_m, 0.0, CouplingModel.paper_best())
    assert p_eff > 0.1
    l_vortex = float(a.vortex_moment_nm(p_eff))
    assert l_vortex > 0.0
    assert float(a.rcr(p_eff)) == pytest.approx(l_vortex / -a.l_max_left_nm, rel=1e-15)
    assert float(a.rcr(p_eff)) > 1.0          # a core encounter: beyond what full aileron can hold
    fdm = trimmed_fdm("f16", CONDITIONS["f16"])
    fdm[P.WAKE_P_EFF_RAD_S.name] = p_eff
    for _ in range(60):                       # 0.5 s
        fdm.run()
    assert fdm[P.P_RAD_S.name] > 0.05 and fdm[P.PHI_RAD.name] > 0.0


def _jsbsim_moment_change_nm(model: str, p_eff_rad_s: float) -> float:
    fdm = trimmed_fdm(model, CONDITIONS[model])
    fdm.set_trim_status(True)
    fdm.suspend_integration()
    fdm.run()
    fdm.run()
    l0 = fdm[P.L_AERO_LBFFT.name]
    fdm[P.WAKE_P_EFF_RAD_S.name] = p_eff_rad_s
    fdm.run()
    fdm.run()
    return (fdm[P.L_AERO_LBFFT.name] - l0) * NM_PER_LBFFT


def test_vortex_moment_and_rcr_kernels_broadcast_and_scale_with_airspeed(identified) -> None:
    a = identified["737"].authority
    p_eff = np.array([[-0.2], [0.0], [0.3]])                 # (3, 1)
    v = np.array([a.airspeed_mps, 2.0 * a.airspeed_mps])     # (2,)
    m = vortex_rolling_moment_nm(p_eff, v, a.l_p_nm_s_rad, a.airspeed_mps)
    r = roll_control_ratio(p_eff, v, a.l_p_nm_s_rad, a.l_max_right_nm, a.l_max_left_nm, a.airspeed_mps)
    assert m.shape == r.shape == (3, 2)
    np.testing.assert_allclose(m[:, 1], 2.0 * m[:, 0], rtol=1e-15)       # L_p ~ V
    np.testing.assert_allclose(r[:, 1], 0.5 * r[:, 0], rtol=1e-15)       # RCR ~ 1/V
    assert r[1, 0] == 0.0 and math.isnan(float(a.rcr(math.nan)))
    # coefficient form: RCR = |C_lp| b |p_eff| / (2 V C_l_max)
    assert r[2, 0] == pytest.approx(abs(a.cl_p) * a.span_m * 0.3 / (2 * a.airspeed_mps * -a.cl_max_left), rel=1e-12)
