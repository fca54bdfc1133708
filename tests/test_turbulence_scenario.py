"""``[atmosphere]`` keys of the shared turbulence field: defaults, validation, exit status 2."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import pytest

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.turbulence.milspec import Spectrum
from jsbsim_wake.physics.turbulence.shared import SharedTurbulenceConfig, TurbulenceFieldMode
from jsbsim_wake.scenario import Turbulence, bundled_scenarios, parse_scenario

REFUELING = bundled_scenarios()["refueling"].read_text()
ATM = '[atmosphere]\nwind_ned_mps = [0.0, 0.0, 0.0]\nturbulence = "none"\n'


def with_atmosphere(text: str) -> str:
    assert ATM in REFUELING
    return REFUELING.replace(ATM, "[atmosphere]\nwind_ned_mps = [0.0, 0.0, 0.0]\n" + text)


def parse(text: str):
    return parse_scenario(tomllib.loads(text), name="t")


def test_default_is_jsbsims_own_turbulence_and_nothing_shared():
    atm = parse(REFUELING).atmosphere
    assert atm.turbulence_field is TurbulenceFieldMode.JSBSIM
    assert atm.shared_turbulence() is None
    assert atm.jsbsim_turbulence is Turbulence.NONE
    atm = parse(with_atmosphere('turbulence = "milspec"\nturbulence_severity = 3\n')).atmosphere
    assert atm.jsbsim_turbulence is Turbulence.MILSPEC and atm.shared_turbulence() is None


def test_shared_field_reuses_severity_wind_and_seed_and_switches_jsbsims_model_off():
    atm = parse(with_atmosphere('turbulence = "milspec"\nturbulence_field = "shared"\n'
                                'turbulence_severity = 4\nturbulence_wind_20ft_mps = 12.5\nseed = 9\n'
                                'turbulence_spectrum = "dryden"\nturbulence_resolution_m = 2.0\n')).atmosphere
    assert atm.jsbsim_turbulence is Turbulence.NONE
    assert atm.shared_turbulence() == SharedTurbulenceConfig(Spectrum.DRYDEN, 4, 12.5, 9, 2.0)
    atm = parse(with_atmosphere('turbulence_field = "shared"\nturbulence_severity = 2\n')).atmosphere
    assert atm.shared_turbulence() == SharedTurbulenceConfig(Spectrum.VON_KARMAN, 2, 0.0, None, None)


@pytest.mark.parametrize("text,needle", [
    ('turbulence_field = "global"\n', "atmosphere.turbulence_field: unknown value 'global'"),
    ('turbulence_field = "shared"\n', "atmosphere.turbulence_severity: turbulence_field = \"shared\" needs"),
    ('turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_spectrum = "kolmogorov"\n',
     "atmosphere.turbulence_spectrum: unknown value 'kolmogorov'"),
    ('turbulence_spectrum = "dryden"\n', "atmosphere.turbulence_spectrum: applies only with turbulence_field"),
    ('turbulence_resolution_m = 2.0\n', "atmosphere.turbulence_resolution_m: applies only with"),
    ('turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_resolution_m = 0.0\n',
     "atmosphere.turbulence_resolution_m: must be > 0"),
    ('turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_resolution_m = "fine"\n',
     "atmosphere.turbulence_resolution_m: must be a number"),
    ('turbulence_field = "shared"\nturbulence_severity = 3\nturbulence = "culp"\n',
     "atmosphere.turbulence: 'culp' is one of JSBSim's per-aircraft models"),
    ('turbulence_field = "shared"\nturbulence_severity = 9\n', "atmosphere.turbulence_severity: must be one of"),
    ('turbulence_field = "shared"\nturbulence_severity = 3\nturbulence_wind_20ft_mps = -1.0\n',
     "atmosphere.turbulence_wind_20ft_mps: must be >= 0"),
    ('turbulence_feld = "shared"\n', "atmosphere.turbulence_feld: unknown field"),
])
def test_bad_values_name_the_key(text, needle):
    with pytest.raises(InputError) as exc:
        parse(with_atmosphere(text))
    assert needle in str(exc.value)
    assert "\n" not in str(exc.value)


def test_bad_value_on_the_command_line_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(with_atmosphere('turbulence_field = "shared"\n'))
    out = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", str(bad), "--out", str(tmp_path / "x.mcap")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "atmosphere.turbulence_severity" in lines[0] and "Traceback" not in out.stderr
    assert not (tmp_path / "x.mcap").exists()

