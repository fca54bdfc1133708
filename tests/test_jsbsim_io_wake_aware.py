"""Wake-aware JSBSim models against their stock selves (real JSBSim).

(a) With zero wake input a wake-aware model flies bit-identically to the
    stock model (state histories over 10 s after trim, with control doublets
    so that the rate terms are exercised).
(b, c) A written effective rate changes the aerodynamics exactly as the
    opposite body rate does in the *stock* model.  The reference is
    independent of the transformation: the stock model, evaluated by
    ``run_ic`` at the same state with the inertial rate set to ``-delta``
    (no turbulence, so p_aero = p), gives the rate derivatives from the
    model's own tables; the wake-aware model at zero rate with
    ``X_eff = delta`` must produce the same change in all three moments and
    the three wind-axis forces (direct terms C_lp, C_mq, C_nr and cross
    terms C_np, C_lr, C_Yp, C_Yr, C_Lq) to within 1 %.
(d) the catalogue refuses a misspelt and a read-only property.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import jsbsim
import numpy as np
import pytest

from jsbsim_wake.errors import ModelError
from jsbsim_wake.jsbsim_io import properties as props
from jsbsim_wake.jsbsim_io.loader import find_model, load_model
from jsbsim_wake.sim.io_layout import DIRECT_READS
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.jsbsim_io.wake_aware import RateSource

DT_S = 1.0 / 120.0
#: model -> (altitude ft, true airspeed kt) of a straight-and-level trim
TRIM = {"c172x": (3000.0, 100.0), "pa28": (3000.0, 90.0),
        "f16": (25000.0, 290.0), "737": (25000.0, 290.0)}
STATE = ("position/lat-geod-rad", "position/long-gc-rad", "position/h-sl-ft",
         "velocities/u-fps", "velocities/v-fps", "velocities/w-fps",
         "velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec",
         "attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad",
         "moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft",
         "forces/fbx-aero-lbs", "forces/fby-aero-lbs", "forces/fbz-aero-lbs")
EFFECTS = ("moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft",
           "forces/fwx-aero-lbs", "forces/fwy-aero-lbs", "forces/fwz-aero-lbs")


def _trimmed(name: str, wake_aware: bool) -> jsbsim.FGFDMExec:
    fdm = load_model(name, wake_aware=wake_aware, dt_s=DT_S).fdm
    alt_ft, vt_kt = TRIM[name]
    fdm["ic/h-sl-ft"] = alt_ft
    fdm["ic/vt-kts"] = vt_kt
    fdm["ic/psi-true-deg"] = 30.0
    with captured_fds():
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        if name == "pa28":  # its piston engine needs magnetos and mixture to trim
            fdm["propulsion/magneto_cmd"] = 3
            fdm["fcs/mixture-cmd-norm[0]"] = 1.0
            fdm["fcs/throttle-cmd-norm[0]"] = 0.7
        fdm["simulation/do_simple_trim"] = 1
    return fdm


def _history(fdm: jsbsim.FGFDMExec, seconds: float) -> np.ndarray:
    n = int(round(seconds / DT_S))
    out = np.empty((n, len(STATE)))
    for k in range(n):
        t = k * DT_S
        # doublets on all three axes so that p, q and r are far from zero
        fdm["fcs/aileron-cmd-norm"] = 0.3 if 1.0 <= t < 2.0 else (-0.3 if 2.0 <= t < 3.0 else 0.0)
        fdm["fcs/elevator-cmd-norm"] = 0.1 if 4.0 <= t < 5.0 else 0.0
        fdm["fcs/rudder-cmd-norm"] = 0.3 if 6.0 <= t < 7.0 else 0.0
        fdm.run()
        out[k] = [fdm[s] for s in STATE]
    return out


@pytest.mark.parametrize("name", sorted(TRIM))
def test_zero_wake_is_bit_identical_to_stock(name: str) -> None:
    stock = _history(_trimmed(name, wake_aware=False), 10.0)
    wake = _history(_trimmed(name, wake_aware=True), 10.0)
    assert np.all(np.isfinite(stock))
    assert np.ptp(stock[:, 6]) > 1e-3, "the doublet should make the roll rate move"
    np.testing.assert_array_equal(wake, stock)


#: axis of a JSBSim <aerodynamics> function -> (effect property, sign of its share);
#: JSBSim reports fwx as drag and fwz as lift, both positive as the axis functions
_AXIS_EFFECT = {"LIFT": ("forces/fwz-aero-lbs", 1.0), "DRAG": ("forces/fwx-aero-lbs", 1.0),
                "SIDE": ("forces/fwy-aero-lbs", 1.0), "ROLL": ("moments/l-aero-lbsft", 1.0),
                "PITCH": ("moments/m-aero-lbsft", 1.0), "YAW": ("moments/n-aero-lbsft", 1.0)}
_RATE_OF_ANGLE = ("aero/alphadot-rad_sec", "aero/betadot-rad_sec")


def _angle_rate_terms(name: str) -> list[tuple[str, str, float]]:
    """(function, effect, sign) of the stock model's alpha-dot/beta-dot terms."""
    root = ET.parse(find_model(name).xml_path).getroot()
    terms = []
    for axis in root.find("aerodynamics").findall("axis"):
        effect, sign = _AXIS_EFFECT[axis.get("name")]
        for fn in axis.findall("function"):
            texts = {(e.text or "").strip() for e in fn.iter()}
            if texts.intersection(_RATE_OF_ANGLE):
                terms.append((fn.get("name"), effect, sign))
    return terms


def _at_state(name: str, wake_aware: bool, rates_rad_s: dict[str, float],
              eff_rad_s: dict[str, float]) -> dict[str, float]:
    """Aerodynamics at a fixed state by run_ic (no integration).

    The alpha-dot and beta-dot terms are taken out of the totals: they are
    not rate terms, and they respond to an inertial rate through the
    kinematics (w-dot contains q u) and to any force change through the
    accelerations, so they would blur the comparison.
    """
    fdm = load_model(name, wake_aware=wake_aware).fdm
    alt_ft, vt_kt = TRIM[name]
    fdm["ic/h-sl-ft"] = alt_ft
    fdm["ic/vt-kts"] = vt_kt
    fdm["ic/alpha-deg"] = 4.0
    fdm["ic/beta-deg"] = 1.0
    for axis, value in rates_rad_s.items():
        fdm[f"ic/{axis}-rad_sec"] = value
    for axis, value in eff_rad_s.items():
        fdm[f"wake/{axis}-eff-rad_sec"] = value
    fdm.run_ic()
    # Put the aerodynamic reference point on the c.g. so that force changes
    # (e.g. the alpha-dot lift) add no lever-arm moment to the totals.
    for ax in "xyz":
        fdm[f"metrics/aero-rp-{ax}-in"] = fdm[f"inertia/cg-{ax}-in"]
    fdm.run_ic()
    out = {k: fdm[k] for k in EFFECTS}
    for fn, effect, sign in _angle_rate_terms(name):
        out[effect] -= sign * fdm[fn]
    out["bi2vel"] = fdm["aero/bi2vel"]
    out["p_seen"] = fdm["wake/p-aero-rad_sec"] if wake_aware else math.nan
    return out


@pytest.mark.parametrize("name", ["c172x", "pa28"])
@pytest.mark.parametrize("axis", ["p", "q", "r"])
def test_effective_rate_acts_as_minus_body_rate(name: str, axis: str) -> None:
    """p: C_lp, C_np, C_Yp; q: C_mq, C_Lq; r: C_nr, C_lr, C_Yr (and the rest ~0)."""
    delta = 0.05  # rad/s
    stock0 = _at_state(name, False, {}, {})
    stock1 = _at_state(name, False, {axis: -delta}, {})
    wake0 = _at_state(name, True, {}, {})
    wake1 = _at_state(name, True, {}, {axis: delta})
    expected = {k: stock1[k] - stock0[k] for k in EFFECTS}
    got = {k: wake1[k] - wake0[k] for k in EFFECTS}
    primary = {"p": "moments/l-aero-lbsft", "q": "moments/m-aero-lbsft",
               "r": "moments/n-aero-lbsft"}[axis]
    assert abs(expected[primary]) > 1.0, expected
    scale = max(abs(v) for v in expected.values())
    for k in EFFECTS:
        assert got[k] == pytest.approx(expected[k], rel=0.01, abs=0.01 * scale), k
    # zero wake input leaves the wake-aware model at the stock value exactly
    assert {k: wake0[k] for k in EFFECTS} == {k: stock0[k] for k in EFFECTS}


def test_roll_damping_matches_clp_formula_c172x() -> None:
    """dL = C_lp * (-p_eff) * b/(2V) * qbar*S*b with C_lp from the stock model.

    C_lp is measured on the stock c172x with a small inertial roll rate
    (C_lp = dL / (dp * b/(2V) * qbar S b)); a larger p_eff must then give the
    linear prediction to within 1 %.
    """
    eps = 1e-3
    fdm = load_model("c172x", wake_aware=False).fdm
    fdm["ic/h-sl-ft"], fdm["ic/vt-kts"], fdm["ic/alpha-deg"] = 3000.0, 100.0, 4.0
    fdm.run_ic()
    l0 = fdm["moments/l-aero-lbsft"]
    qsb = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/bw-ft"]
    b2v = fdm["aero/bi2vel"]
    fdm["ic/p-rad_sec"] = eps
    fdm.run_ic()
    clp = (fdm["moments/l-aero-lbsft"] - l0) / (eps * b2v * qsb)
    assert -1.0 < clp < -0.1   # a roll-damping derivative, per radian
    p_eff = 0.08
    wake = _at_state("c172x", True, {}, {"p": p_eff})
    wake0 = _at_state("c172x", True, {}, {})
    dl = wake["moments/l-aero-lbsft"] - wake0["moments/l-aero-lbsft"]
    assert wake["p_seen"] == pytest.approx(-p_eff, abs=1e-12)
    assert dl == pytest.approx(clp * (-p_eff) * b2v * qsb, rel=0.01)


def test_report_lists_rewrites() -> None:
    c172 = load_model("c172x").wake
    pa28 = load_model("pa28").wake
    assert c172 is not None and pa28 is not None
    assert {r.old for r in c172.rewrites} == {
        f"velocities/{a}-aero-rad_sec" for a in "pqr"}
    assert all(r.new.startswith("wake/") for r in c172.rewrites)
    # c172x's wing-tip alpha function is an aerodynamic term too
    assert "aero/angle/right_wing_tip_alpha" in {r.context for r in c172.rewrites}
    assert pa28.sources == {a: RateSource.INERTIAL for a in "pqr"}
    assert {r.new for r in pa28.rewrites} == {f"wake/{a}-aero-rad_sec" for a in "pqr"}


def test_catalogue_binds_the_per_step_set_on_a_wake_aware_model() -> None:
    lm = load_model("c172x")
    nodes = props.bind(lm.fdm, tuple(DIRECT_READS.values()) + props.GEOMETRY
                       + props.WAKE_GUST_WRITE + props.wake_inputs_required()
                       + props.per_engine(props.PER_ENGINE, 1))
    assert all(n is not None for p, n in nodes.items() if p.required)
    lm.fdm.run_ic()
    span = props.read_si(nodes, props.P.SPAN_FT)
    assert span == pytest.approx(35.8 * 0.3048, rel=0.01)   # c172x span 35.8 ft
    node = nodes[props.wake_inputs_required()[0]]
    assert node.set_double_value(0.02)
    assert lm.fdm["wake/p-eff-rad_sec"] == 0.02


def test_optional_wake_inputs_are_none_on_a_stock_model() -> None:
    lm = load_model("c172x", wake_aware=False)
    nodes = props.bind(lm.fdm, (props.P.WAKE_P_EFF_RAD_S,))
    assert nodes[props.P.WAKE_P_EFF_RAD_S] is None
    with pytest.raises(ModelError, match="wake/p-eff-rad_sec.*c172x"):
        props.bind(lm.fdm, props.wake_inputs_required())


def test_catalogue_catches_misspelt_property() -> None:
    lm = load_model("c172x")
    typo = props.Prop("velocities/p-rad_sex", props.Unit.RAD_S, props.Access.READ, "typo")
    with pytest.raises(ModelError, match=r"velocities/p-rad_sex.*not found.*c172x"):
        props.bind(lm.fdm, [typo])
    assert not lm.fdm.get_property_manager().hasNode("velocities/p-rad_sex")


def test_catalogue_refuses_write_to_read_only() -> None:
    lm = load_model("c172x")
    ro = props.P.P_TURB_RAD_S.as_access(props.Access.READ_WRITE)
    with pytest.raises(ModelError, match=r"atmosphere/p-turb-rad_sec.*read-only"):
        props.bind(lm.fdm, [ro])
    # reading it is fine
    assert props.bind(lm.fdm, [props.P.P_TURB_RAD_S])[props.P.P_TURB_RAD_S] is not None


def test_every_catalogue_entry_exists_on_c172x() -> None:
    """The catalogue itself is spelt right: every required entry binds."""
    lm = load_model("c172x")
    entries = [p.at(0) if "{i}" in p.name else p for p in props.catalogue()]
    nodes = props.bind(lm.fdm, entries)
    missing = [p.name for p, n in nodes.items() if n is None and p.required]
    assert missing == []
    # with the wake-aware model the optional wake entries exist too
    assert all(nodes[p] is not None for p in entries if p.name.startswith("wake/"))


def test_outside_function_used_by_aerodynamics_is_cloned(tmp_path) -> None:
    """A <system> function of a rate, used by the aerodynamics, sees the wake too."""
    import shutil

    from jsbsim_wake.jsbsim_io.loader import jsbsim_root_dir

    src = jsbsim_root_dir() / "aircraft" / "c172x"
    shutil.copytree(src, tmp_path / "c172x")
    xml = tmp_path / "c172x" / "c172x.xml"
    text = xml.read_text()
    system = ('<system name="test-rate-system">\n'
              '  <function name="aero/test/p-term"><product>\n'
              '    <property>velocities/p-aero-rad_sec</property><value>1.0</value>\n'
              '  </product></function>\n</system>\n')
    roll_term = ('<function name="aero/test/roll"><product>\n'
                 '  <property>aero/test/p-term</property><value>-100.0</value>\n'
                 '</product></function>\n')
    text = text.replace("<aerodynamics>", system + "<aerodynamics>", 1)
    text = text.replace('<axis name="ROLL">', '<axis name="ROLL">\n' + roll_term, 1)
    xml.write_text(text)

    lm = load_model("c172x", user_dir=tmp_path)
    assert lm.wake is not None and lm.wake.cloned_functions == ("aero/test/p-term",)
    assert any(r.new == "wake/fn/aero/test/p-term" for r in lm.wake.rewrites)
    fdm = lm.fdm
    fdm["ic/h-sl-ft"], fdm["ic/vt-kts"] = 3000.0, 100.0
    fdm["wake/p-eff-rad_sec"] = 0.2
    fdm.run_ic()
    assert fdm["wake/fn/aero/test/p-term"] == pytest.approx(-0.2, abs=1e-12)
    assert fdm["aero/test/roll"] == pytest.approx(20.0, abs=1e-9)
    assert fdm["aero/test/p-term"] == 0.0   # the original system function is untouched
