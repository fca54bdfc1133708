"""The PPO recipe (examples/train_ppo.py) end to end, in its smoke form: train, save, evaluate on held-back seeds.

Real Stable-Baselines3 PPO on real SubprocVecEnv workers flying JSBSim (a few thousand steps; the full
training is the README's table, not a test).  Skipped without the train extra's packages.
"""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3", reason="the PPO recipe needs the train extra (stable-baselines3, torch)")
pytest.importorskip("torch")
pytest.importorskip("matplotlib")

from jsbsim_wake.rl.evaluate import builtin_results  # noqa: E402

RECIPE = Path(__file__).resolve().parents[1] / "examples" / "train_ppo.py"


def test_the_recipe_trains_saves_and_evaluates_on_held_back_seeds(tmp_path: Path) -> None:
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, str(RECIPE), "--smoke", "--out", str(out), "--hp", "n_epochs=4"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, r.stderr[-3000:]
    for name in ("learning_curve.png", "evaluation.json", "evaluation.csv", "model.zip", "vecnormalize.pkl",
                 "progress.csv"):
        assert (out / name).is_file(), name
    assert (out / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with zipfile.ZipFile(out / "model.zip") as z:          # SB3's saved policy
        assert "policy.pth" in z.namelist()
    report = json.loads((out / "evaluation.json").read_text())
    assert report["timesteps"] >= 3072 and report["n_envs"] == 2 and report["vecnormalize"] is True
    # the absolute mode's settings, with the one override given
    hp = report["hyperparameters"]
    assert hp["n_epochs"] == 4 and hp["use_sde"] is True and hp["sde_sample_freq"] == 4 and hp["gamma"] == 0.98
    assert len(list((out / "monitor").glob("*.monitor.csv"))) == 2
    # the test seeds are held back: neither the training generators' (seed + rank) nor the validation seeds
    test_seeds = report["test_seeds"]
    assert test_seeds == [900_000, 900_001]
    assert not set(test_seeds) & {0, 1} and min(test_seeds) > 500_000 + 10
    assert report["validation"] and report["validation"][-1]["timesteps"] == report["timesteps"]
    # the built-in autopilot's column is the autopilot flying exactly those episodes
    again = builtin_results(test_seeds, **report["env_kwargs"])
    assert [e["builtin"]["rms_error_m"] for e in report["episodes"]] == [a.rms_error_m for a in again]
    for e in report["episodes"]:
        t, b = e["trained"], e["builtin"]
        assert t["seed"] == b["seed"] == e["seed"]
        assert np.isfinite(t["rms_error_m"]) and t["rms_error_m"] >= 0
        assert t["termination"] is not None or t["duration_s"] == pytest.approx(5.0, abs=0.05)
    ratios = [e["trained"]["rms_error_m"] / e["builtin"]["rms_error_m"] for e in report["episodes"]]
    assert report["rms_ratio_to_builtin"]["max"] == pytest.approx(max(ratios))
    assert "steps/s" in r.stdout and "RMS station error trained" in r.stdout
    # the curve drawn again from the run's own files
    (out / "learning_curve.png").unlink()
    r = subprocess.run([sys.executable, str(RECIPE), "--replot", "--out", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert (out / "learning_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_recipe_refuses_bad_arguments_with_status_2(tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, str(RECIPE), "--n-envs", "0", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--n-envs" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()
    for bad, says in (("gamma=fast", "'fast' is not a value for gamma"), ("lr=1", "expected NAME=VALUE")):
        r = subprocess.run([sys.executable, str(RECIPE), "--hp", bad, "--out", str(tmp_path / "x")],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and says in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert not (tmp_path / "x").exists()
    r = subprocess.run([sys.executable, str(RECIPE), "--replot", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "has no evaluation.json" in r.stderr and "Traceback" not in r.stderr
