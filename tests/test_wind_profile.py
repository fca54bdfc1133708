"""The mean wind against height (constant, power, log, table) and the long-lived wake's
``[atmosphere]`` keys: values against numbers computed by hand, one-line errors for bad input."""

from __future__ import annotations

import copy
import math
import tomllib
from importlib.resources import files

import numpy as np
import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.edr import edr_from_intensity
from jsbsim_wake.physics.path_wake import DecayLaw
from jsbsim_wake.physics.wind_profile import (WindProfileConfig, WindProfileKind, wind_ned_at_height,
                                              wind_ned_at_heights, wind_shear_ned_per_s)
from jsbsim_wake.scenario import parse_scenario

TOL = 1e-9   # m/s and 1/s: the kernels evaluate closed forms


def _profile(**kw) -> WindProfileConfig:
    return WindProfileConfig(**kw)


def test_constant_profile_is_the_same_wind_at_every_height():
    p = _profile(wind_ned_mps=(3.0, -4.0, 0.5)).kernel()
    for h in (-10.0, 0.0, 15.0, 3000.0):
        assert wind_ned_at_height(p, h) == (3.0, -4.0, 0.5)
        assert wind_shear_ned_per_s(p, h) == (0.0, 0.0, 0.0)


def test_power_law_against_hand_values():
    """W_ref = (3, 4, 0) m/s at 10 m, alpha = 0.2: at 40 m the factor is 4^0.2 = 1.31950791;
    dW/dh = alpha W / h = 0.2 * 1.31950791 * (3, 4) / 40."""
    p = _profile(kind=WindProfileKind.POWER, wind_ned_mps=(3.0, 4.0, 0.0), exponent=0.2).kernel()
    n, e, d = wind_ned_at_height(p, 40.0)
    assert (n, e, d) == pytest.approx((3.0 * 1.31950791, 4.0 * 1.31950791, 0.0), abs=1e-7)
    assert wind_ned_at_height(p, 10.0) == pytest.approx((3.0, 4.0, 0.0), abs=TOL)
    sn, se, _ = wind_shear_ned_per_s(p, 40.0)
    assert (sn, se) == pytest.approx((0.2 * 1.31950791 * 3.0 / 40.0, 0.2 * 1.31950791 * 4.0 / 40.0), abs=1e-8)
    assert wind_ned_at_height(p, 0.0) == (0.0, 0.0, 0.0)
    assert wind_ned_at_height(p, -3.0) == (0.0, 0.0, 0.0)


def test_log_law_against_hand_values():
    """z0 = 0.1 m, h_ref = 10 m: at 50 m the factor is ln(500)/ln(100) = 6.2146081/4.6051702 = 1.3494850;
    dW/dh = W_ref / (h ln(h_ref/z0)) = 8 / (50 * 4.6051702); zero at and below z0."""
    p = _profile(kind=WindProfileKind.LOG, wind_ned_mps=(0.0, 8.0, 0.0), roughness_length_m=0.1).kernel()
    assert wind_ned_at_height(p, 50.0)[1] == pytest.approx(8.0 * 1.3494850, abs=1e-6)
    assert wind_shear_ned_per_s(p, 50.0)[1] == pytest.approx(8.0 / (50.0 * 4.6051702), abs=1e-8)
    assert wind_ned_at_height(p, 10.0)[1] == pytest.approx(8.0, abs=TOL)
    assert wind_ned_at_height(p, 0.1) == (0.0, 0.0, 0.0)
    assert wind_ned_at_height(p, 0.05) == (0.0, 0.0, 0.0)


def test_table_interpolates_linearly_and_holds_the_ends():
    rows = ((0.0, 0.0, 0.0, 0.0), (100.0, 10.0, 0.0, 0.0), (300.0, 10.0, -6.0, 1.0))
    p = _profile(kind=WindProfileKind.TABLE, table=rows).kernel()
    assert wind_ned_at_height(p, 50.0) == pytest.approx((5.0, 0.0, 0.0), abs=TOL)
    assert wind_ned_at_height(p, 200.0) == pytest.approx((10.0, -3.0, 0.5), abs=TOL)
    assert wind_ned_at_height(p, 400.0) == pytest.approx((10.0, -6.0, 1.0), abs=TOL)
    assert wind_ned_at_height(p, -5.0) == pytest.approx((0.0, 0.0, 0.0), abs=TOL)
    assert wind_shear_ned_per_s(p, 50.0) == pytest.approx((0.1, 0.0, 0.0), abs=TOL)
    assert wind_shear_ned_per_s(p, 200.0) == pytest.approx((0.0, -0.03, 0.005), abs=TOL)
    assert wind_shear_ned_per_s(p, 300.0) == (0.0, 0.0, 0.0)
    assert wind_shear_ned_per_s(p, -1.0) == (0.0, 0.0, 0.0)
    # a long table (the bisection) against numpy's interpolation
    h = np.linspace(0.0, 2000.0, 57)
    long_rows = tuple((float(x), math.sin(x / 300.0), math.cos(x / 170.0), 0.01 * x) for x in h)
    q = _profile(kind=WindProfileKind.TABLE, table=long_rows).kernel()
    probe = np.linspace(-20.0, 2100.0, 301)
    got = np.empty((probe.size, 3))
    wind_ned_at_heights(q, probe, got)
    tab = np.array(long_rows)
    for c in range(3):
        assert np.allclose(got[:, c], np.interp(probe, tab[:, 0], tab[:, c + 1]), atol=1e-12)


@pytest.mark.parametrize("kind,kw", [(WindProfileKind.POWER, dict(exponent=0.143)),
                                     (WindProfileKind.LOG, dict(roughness_length_m=0.03))])
def test_shear_is_the_derivative_of_the_wind(kind, kw):
    p = _profile(kind=kind, wind_ned_mps=(-2.0, 7.0, 0.0), reference_height_m=20.0, **kw).kernel()
    for h in (5.0, 30.0, 400.0):
        dh = 1e-4 * h
        fd = (np.array(wind_ned_at_height(p, h + dh)) - np.array(wind_ned_at_height(p, h - dh))) / (2 * dh)
        assert np.allclose(wind_shear_ned_per_s(p, h), fd, rtol=1e-6, atol=1e-12)


# ----------------------------------------------------------------------------- scenario keys

def _doc() -> dict:
    text = (files("jsbsim_wake") / "scenarios" / "formation.toml").read_text()
    return tomllib.loads(text)


def _with_atmosphere(**atm) -> dict:
    """The bundled formation with its [atmosphere] table replaced by ``atm``."""
    doc = copy.deepcopy(_doc())
    doc["atmosphere"] = dict(atm)
    return doc


def test_scenario_reads_the_profile_and_the_weather():
    doc = _with_atmosphere(wind_ned_mps=[0.0, 6.0, 0.0], edr_m2_s3=1e-4, brunt_vaisala_per_s=0.012,
                           ground_height_m=120.0,
                           wind_profile={"kind": "log", "roughness_length_m": 0.05, "reference_height_m": 20.0})
    doc["wake"] = "path"
    doc["wake_path"] = {"decay": "p2p_weather", "ground": True}
    sc = parse_scenario(doc, name="t")
    atm = sc.atmosphere
    assert atm.edr_m2_s3 == 1e-4 and atm.brunt_vaisala_per_s == 0.012 and atm.ground_height_m == 120.0
    prof = atm.mean_wind_profile()
    assert prof.kind is WindProfileKind.LOG and prof.wind_ned_mps == (0.0, 6.0, 0.0)
    assert prof.wind_ned_mps_at(20.0) == pytest.approx([0.0, 6.0, 0.0])
    assert sc.wake_path.decay is DecayLaw.P2P_WEATHER and sc.wake_path.ground is True
    assert atm.wake_edr_m2_s3(500.0) == 1e-4


def test_defaults_keep_todays_behaviour():
    """No new key: a constant profile of wind_ned_mps, no ground, the fixed-parameter decay."""
    sc = parse_scenario(_with_atmosphere(wind_ned_mps=[1.0, 2.0, 0.0]), name="t")
    atm = sc.atmosphere
    assert atm.wind_profile is None and atm.edr_m2_s3 is None and atm.brunt_vaisala_per_s == 0.0
    prof = atm.mean_wind_profile()
    assert prof.kind is WindProfileKind.CONSTANT and prof.wind_ned_mps_at(1234.0) == pytest.approx([1, 2, 0])
    assert sc.wake_path.ground is False and sc.wake_path.decay is DecayLaw.P2P
    assert atm.wake_edr_m2_s3(3000.0) == 0.0


def test_shared_field_sets_eps_unless_the_scenario_gives_it():
    doc = _with_atmosphere(turbulence="milspec", turbulence_severity=3, turbulence_wind_20ft_mps=8.0,
                           turbulence_field="shared", seed=3)
    atm = parse_scenario(doc, name="t").atmosphere
    for alt in (100.0, 600.0, 3000.0):
        assert atm.wake_edr_m2_s3(alt) == pytest.approx(edr_from_intensity(atm.shared_turbulence().intensity(alt)))
        assert atm.wake_edr_m2_s3(alt) > 0.0
    doc["atmosphere"]["edr_m2_s3"] = 2e-3
    assert parse_scenario(doc, name="t").atmosphere.wake_edr_m2_s3(600.0) == 2e-3


@pytest.mark.parametrize("atm,key", [
    (dict(edr_m2_s3=-1e-4), "atmosphere.edr_m2_s3"),
    (dict(edr_m2_s3="strong"), "atmosphere.edr_m2_s3"),
    (dict(edr_m2_s3=5.0), "atmosphere.edr_m2_s3"),
    (dict(brunt_vaisala_per_s=-0.01), "atmosphere.brunt_vaisala_per_s"),
    (dict(brunt_vaisala_per_s=0.5), "atmosphere.brunt_vaisala_per_s"),
    (dict(ground_height_m=True), "atmosphere.ground_height_m"),
    (dict(wind_profile={"kind": "spiral"}), "atmosphere.wind_profile.kind"),
    (dict(wind_profile={"exponent": 0.2}), "atmosphere.wind_profile.kind"),
    (dict(wind_profile="power"), "atmosphere.wind_profile"),
    (dict(wind_profile={"kind": "power"}), "atmosphere.wind_profile.exponent"),
    (dict(wind_profile={"kind": "power", "exponent": 1.5}), "atmosphere.wind_profile.exponent"),
    (dict(wind_profile={"kind": "power", "exponent": 0.2, "reference_height_m": 0}),
     "atmosphere.wind_profile.reference_height_m"),
    (dict(wind_profile={"kind": "power", "exponent": 0.2, "roughness_length_m": 0.1}),
     "atmosphere.wind_profile.roughness_length_m"),
    (dict(wind_profile={"kind": "log"}), "atmosphere.wind_profile.roughness_length_m"),
    (dict(wind_profile={"kind": "log", "roughness_length_m": 15.0}), "atmosphere.wind_profile.roughness_length_m"),
    (dict(wind_profile={"kind": "log", "roughness_length_m": 0.1, "gust": 3}), "atmosphere.wind_profile.gust"),
    (dict(wind_profile={"kind": "constant", "exponent": 0.2}), "atmosphere.wind_profile.exponent"),
    (dict(wind_profile={"kind": "table"}), "atmosphere.wind_profile.rows"),
    (dict(wind_profile={"kind": "table", "rows": [[0, 1, 0, 0]]}), "atmosphere.wind_profile.rows"),
    (dict(wind_profile={"kind": "table", "rows": [[0, 1, 0], [10, 2, 0]]}), "atmosphere.wind_profile.rows[0]"),
    (dict(wind_profile={"kind": "table", "rows": [[0, 1, 0, 0], [0, 2, 0, 0]]}), "atmosphere.wind_profile.rows[1]"),
    (dict(wind_profile={"kind": "table", "rows": [[-1, 1, 0, 0], [5, 2, 0, 0]]}), "atmosphere.wind_profile.rows[0]"),
    (dict(wind_profile={"kind": "table", "rows": [[0, 1, 0, 0], [5, "x", 0, 0]]}), "atmosphere.wind_profile.rows[1][1]"),
    (dict(wind_ned_mps=[0, 3, 0], wind_profile={"kind": "table", "rows": [[0, 1, 0, 0], [5, 2, 0, 0]]}),
     "atmosphere.wind_ned_mps"),
    (dict(wind_shear=0.1), "atmosphere.wind_shear"),
])
def test_bad_keys_and_values_are_one_line_errors_naming_the_key(atm, key):
    with pytest.raises(InputError) as err:
        parse_scenario(_with_atmosphere(**atm), name="t")
    msg = str(err.value)
    assert msg.startswith(key + ":"), msg
    assert "\n" not in msg


def test_bad_ground_switch_is_a_one_line_error():
    doc = _doc()
    doc["wake_path"] = {"ground": "yes"}
    with pytest.raises(InputError, match=r"^wake_path\.ground: must be true or false"):
        parse_scenario(doc, name="t")
    doc["wake_path"] = {"decay": "p2p_storm"}
    with pytest.raises(InputError, match=r"^wake_path\.decay: unknown value 'p2p_storm'"):
        parse_scenario(doc, name="t")
