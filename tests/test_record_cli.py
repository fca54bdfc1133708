"""The inspect, plot and export subcommands, run as the installed command."""

from __future__ import annotations

import csv
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import synthetic_run as syn
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic

JSBSIM_WAKE = Path(sys.executable).parent / "jsbsim-wake"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(JSBSIM_WAKE), *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "run.mcap"
    syn.record(str(path), 6.0, n_trailers=1)
    return path


def test_inspect_json(run_file: Path) -> None:
    out = cli("inspect", str(run_file), "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert list(doc) == ["scenario", "duration_s", "complete", "aircraft", "topics", "metrics", "user_code",
                         "wake_vortices"]
    assert doc["wake_vortices"] == {}       # a straight-wake run records no vortex centrelines
    assert doc["user_code"] == {}           # flown by the built-in autopilots (the synthetic run names none)
    assert doc["scenario"] == "synthetic" and doc["complete"] is True and doc["duration_s"] == 6.0
    assert doc["aircraft"] == ["lead", "wing1"]
    assert doc["topics"]["/aircraft/wing1/state"] == 721 and doc["topics"]["/events"] == 3
    m = doc["metrics"]
    run = load_run(run_file)
    lead, wing = (run.topic(n, AircraftTopic.STATE) for n in ("lead", "wing1"))
    dist = np.sqrt((lead["n_m"] - wing["n_m"]) ** 2 + (lead["e_m"] - wing["e_m"]) ** 2
                   + (lead["d_m"] - wing["d_m"]) ** 2)
    assert m["min_separation_m"] == pytest.approx(dist.min()) and m["max_separation_m"] == pytest.approx(dist.max())
    # synthetic wake: |W| = sqrt(0.1^2 + 0.3^2 + (2 + 0.5 sin t)^2), peak at sin t = 1 (t = pi/2 is in the run)
    assert m["peak_wind_mps"]["wing1"] == pytest.approx(np.sqrt(0.01 + 0.09 + 2.5 ** 2), abs=1e-4)
    assert m["peak_p_eff_rad_s"]["wing1"] == pytest.approx(0.08, abs=1e-5)
    phases = m["station_keeping_rms_m"]["wing1"]
    assert list(phases) == list(syn.PHASES)
    assert phases["hold"]["duration_s"] == pytest.approx(2.0)
    solo = m["change_against_solo"]["wing1"]
    assert solo["solo"] == {"thrust_n": 4000.0, "fuel_flow_kg_s": 0.1}
    hold = next(p for p in solo["phases"] if p["label"] == "hold")
    # the synthetic thrust is 3850 + 20 sin t N and the fuel flow 0.095 + 0.001 sin t kg/s
    t = np.arange(721) * syn.DT_S
    in_hold = (t >= 2.0) & (t < 4.0)
    assert hold["thrust_change_pct"] == pytest.approx(
        100 * (np.mean(3850.0 + 20.0 * np.sin(t[in_hold])) / 4000.0 - 1), abs=1e-9)
    assert hold["fuel_flow_change_pct"] == pytest.approx(
        100 * (np.mean(0.095 + 0.001 * np.sin(t[in_hold])) / 0.1 - 1), abs=1e-9)
    assert hold["position_rms_m"] == pytest.approx(phases["hold"]["total_m"], rel=1e-12)


def test_inspect_text_says_na_without_solo_reference(tmp_path: Path) -> None:
    path = tmp_path / "nosolo.mcap"
    tel = syn.make_telemetry(1)
    from dataclasses import replace

    from jsbsim_wake.record import Recorder

    meta = replace(syn.make_metadata(tel), solo_reference={})
    with Recorder.open(path, telemetry=tel, metadata=meta, dt_s=syn.DT_S) as rec:
        for _ in syn.steps(tel, 0.5):
            rec.record(tel)
    out = cli("inspect", str(path))
    assert out.returncode == 0
    assert "against solo: n/a" in out.stdout and "complete (completed)" in out.stdout


@pytest.mark.parametrize("content", [b"", b"not an mcap file at all", b"\x89MCAP0\r\n" + bytes(range(256)) * 4])
def test_corrupt_file_is_one_line_exit_2(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    for command in ("inspect", "plot", "export"):
        extra = {"plot": ["-o", str(tmp_path / "x.png")], "export": ["--csv", str(tmp_path / "csv")]}.get(command, [])
        out = cli(command, str(path), *extra)
        assert out.returncode == 2 and out.stdout == ""
        assert len(out.stderr.strip().splitlines()) == 1 and str(path) in out.stderr
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "csv").exists()


def test_missing_file_is_one_line_exit_2(tmp_path: Path) -> None:
    out = cli("inspect", str(tmp_path / "nope.mcap"))
    assert out.returncode == 2 and "no such file" in out.stderr and len(out.stderr.splitlines()) == 1


def test_plot_writes_a_png(run_file: Path, tmp_path: Path) -> None:
    png = tmp_path / "fig.png"
    out = cli("plot", str(run_file), "-o", str(png))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_export_csv_matches_the_reader(run_file: Path, tmp_path: Path) -> None:
    out = cli("export", str(run_file), "--csv", str(tmp_path / "csv"))
    assert out.returncode == 0, out.stderr
    with (tmp_path / "csv" / "aircraft_wing1_state.csv").open() as f:
        rows = list(csv.DictReader(f))
    state = load_run(run_file).topic("wing1", AircraftTopic.STATE)
    assert len(rows) == state["t_s"].size
    np.testing.assert_array_equal([float(r["n_m"]) for r in rows], state["n_m"])
    meta = json.loads((tmp_path / "csv" / "metadata.json").read_text())
    assert meta["complete"] is True and meta["metadata"]["scenario_name"] == "synthetic"
    # the per-phase table is the one inspect reports (one definition of "against solo")
    with (tmp_path / "csv" / "phases.csv").open() as f:
        phases = list(csv.DictReader(f))
    doc = json.loads(cli("inspect", str(run_file), "--json").stdout)
    expected = doc["metrics"]["change_against_solo"]["wing1"]["phases"]
    mine = [r for r in phases if r["aircraft"] == "wing1"]
    assert [r["label"] for r in mine] == [p["label"] for p in expected]
    for r, p in zip(mine, expected):
        assert float(r["thrust_change_pct"]) == pytest.approx(p["thrust_change_pct"], rel=1e-12)
        assert float(r["position_rms_m"]) == pytest.approx(p["position_rms_m"], rel=1e-12)
    assert {r["aircraft"] for r in phases} == {"lead", "wing1"}


@pytest.mark.skipif(importlib.util.find_spec("pyarrow") is not None, reason="pyarrow is installed")
def test_export_parquet_without_pyarrow_is_a_clear_error(run_file: Path, tmp_path: Path) -> None:
    out = cli("export", str(run_file), "--parquet", str(tmp_path / "pq"))
    assert out.returncode == 2 and "pyarrow is not installed" in out.stderr
    assert not (tmp_path / "pq").exists()


def test_the_side_view_is_along_the_track_of_an_eastbound_run(tmp_path: Path) -> None:
    """issue 21: the side view put north on its x axis, so an eastbound run was seen end-on."""
    from jsbsim_wake.cli.plot import along_track
    from jsbsim_wake.scenario import bundled_scenarios

    text = bundled_scenarios()["formation"].read_text()
    assert "heading_deg = 0.0" in text
    scenario = tmp_path / "east.toml"
    scenario.write_text(text.replace("heading_deg = 0.0", "heading_deg = 90.0", 1))
    path = tmp_path / "east.mcap"
    r = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", str(scenario), "--duration", "3",
                        "--out", str(path), "--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    run = load_run(path)
    course_rad, along_m = along_track(run)
    assert np.degrees(course_rad) == pytest.approx(90.0, abs=0.5)
    lead, wing = run.topic("lead", AircraftTopic.STATE), run.topic("wing", AircraftTopic.STATE)
    assert np.ptp(lead["n_m"]) < 1.0                          # north: end-on, what the plot showed before
    # along the track: the leader covers its 19.8 m/s for 3 s, and the wing is 2 b (1.76 m) behind it
    assert np.ptp(along_m["lead"]) == pytest.approx(19.8171 * 3.0, rel=0.02)
    assert along_m["lead"][0] - along_m["wing"][0] == pytest.approx(2 * run.span_m("lead"), abs=0.05)
    np.testing.assert_allclose(along_m["wing"], wing["e_m"], atol=0.05 * np.ptp(wing["e_m"]))
    png = tmp_path / "east.png"
    assert cli("plot", str(path), "-o", str(png)).returncode == 0 and png.stat().st_size > 10_000
