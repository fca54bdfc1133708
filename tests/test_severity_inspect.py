"""``inspect`` reports the severity figures of a run that recorded its followers' roll authority."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

import synthetic_run as syn
from jsbsim_wake.metrics.roll_control import RollAuthority
from jsbsim_wake.metrics.severity import SeverityThresholds
from jsbsim_wake.record import Recorder, load_run
from jsbsim_wake.record.severity import recompute_severity, severity_metadata, summary_rows

JSBSIM_WAKE = Path(sys.executable).parent / "jsbsim-wake"
AUTHORITY = RollAuthority(model="f16", altitude_m=7620.0, airspeed_mps=149.19, flaps_norm=0.0, gear_down=False,
                          dynamic_pressure_pa=6115.6, mach=0.482, span_m=9.144, area_m2=27.87, trim_aileron_cmd=0.0,
                          l_da_right_nm=1.175e5, l_da_left_nm=1.175e5, l_max_right_nm=29316.0,
                          l_max_left_nm=-29375.0, l_p_nm_s_rad=-19296.0)
THRESHOLDS = SeverityThresholds(rcr=0.05, settle_s=0.5)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("inspect") / "run.mcap"
    tel = syn.make_telemetry(1)
    meta = replace(syn.make_metadata(tel), extra=severity_metadata({"wing1": AUTHORITY}, THRESHOLDS))
    with Recorder.open(path, telemetry=tel, metadata=meta, dt_s=syn.DT_S) as rec:
        for _ in syn.steps(tel, 6.0):
            rec.record(tel)
    return path


def test_inspect_json_has_the_recomputed_severity(run_file: Path) -> None:
    out = subprocess.run([str(JSBSIM_WAKE), "inspect", str(run_file), "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert list(doc)[-1] == "severity"
    expected = summary_rows(recompute_severity(load_run(run_file), authorities={"wing1": AUTHORITY},
                                               thresholds=THRESHOLDS))
    assert doc["severity"] == json.loads(json.dumps(expected))
    [row] = doc["severity"]
    assert (row["follower"], row["generator"], row["reference"]) == ("wing1", "lead", "command")
    # the synthetic wake: p_eff = 0.08 sin 2t at 100 m/s; the peak RCR is on the negative side (right authority)
    rcr = 19296.0 * 0.08 * (149.19 / 100.0) / 29316.0
    assert row["peak_rcr"] == pytest.approx(rcr, rel=2e-4)
    assert row["vortex_moment_at_peak_rcr_nm"] < 0.0
    assert row["exceeds"]["rcr"] is True and row["thresholds"]["rcr"] == 0.05
    assert row["samples"] == 721 - 60                   # the first 0.5 s not counted


def test_inspect_text_has_one_severity_line_per_pair(run_file: Path) -> None:
    out = subprocess.run([str(JSBSIM_WAKE), "inspect", str(run_file)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    lines = [line.strip() for line in out.stdout.splitlines()]
    i = lines.index("severity (recomputed from the recorded states):")
    assert lines[i + 1].startswith("wing1 behind lead: peak RCR 0.079 at ")
    assert lines[i + 1].endswith("above threshold: rcr")
