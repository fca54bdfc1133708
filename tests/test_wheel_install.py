"""A normal (non-editable) install works: the wheel carries the aircraft.

Builds the wheel (``pip wheel --no-deps``) from a copy of the sources,
installs it with its dependencies into a fresh virtual environment (no
system site packages; pip's cache makes the dependencies quick), and from an
empty temporary folder, with no PYTHONPATH, runs the installed command:
``scenarios``, ``run formation --duration 5`` and ``paper OUTDIR``.  It takes
a minute or two, most of it pip and the first compile of the kernels.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: What the wheel is built from (the rest of the repository is not packaged).
SOURCES = ("pyproject.toml", "setup.py", "README.md", "jsbsim_wake", "aircraft")

pytestmark = [pytest.mark.wheel, pytest.mark.slow]


def _run(cmd: list[str], cwd: Path, timeout_s: float, env: dict[str, str]) -> subprocess.CompletedProcess:
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout_s, env=env)
    assert out.returncode == 0, f"{' '.join(cmd)}: exit {out.returncode}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    return out


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    src.mkdir()
    for name in SOURCES:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(path, src / name)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    dist = base / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(src), "-w", str(dist)], base, 300, env)
    wheels = list(dist.glob("jsbsim_wake-*.whl"))
    assert len(wheels) == 1
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], base, 120, env)
    _run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", f"{wheels[0]}[plot]"], base, 600, env)
    return venv, env


def test_the_wheel_carries_the_aircraft(installed: tuple[Path, dict[str, str]], tmp_path: Path) -> None:
    venv, env = installed
    code = ("import jsbsim_wake; from jsbsim_wake.jsbsim_io.loader import find_model; "
            "print(jsbsim_wake.__file__); print(find_model('paper_uav').xml_path)")
    out = _run([str(venv / "bin" / "python"), "-c", code], tmp_path, 120, env)
    package, xml = (Path(line) for line in out.stdout.split())
    assert venv in package.parents, "imported the checkout, not the installed wheel"
    assert xml == package.parent / "aircraft" / "paper_uav" / "paper_uav.xml" and xml.is_file()


def test_installed_command_runs_from_an_empty_folder(installed: tuple[Path, dict[str, str]],
                                                     tmp_path: Path) -> None:
    venv, env = installed
    cmd = str(venv / "bin" / "jsbsim-wake")
    listed = _run([cmd, "scenarios"], tmp_path, 120, env).stdout
    assert {line.split()[0] for line in listed.splitlines()} >= {"formation", "refueling"}
    ran = _run([cmd, "run", "formation", "--duration", "5"], tmp_path, 600, env).stdout
    assert "stopped         completed" in ran and "hold 1.5b" in ran
    recorded = list((tmp_path / "runs").glob("formation-*.mcap"))
    assert len(recorded) == 1 and f"recorded        {Path('runs') / recorded[0].name}" in ran
    inspected = _run([cmd, "inspect", str(recorded[0])], tmp_path, 120, env).stdout
    assert "complete (completed)" in inspected


def test_installed_paper_reproduction(installed: tuple[Path, dict[str, str]], tmp_path: Path) -> None:
    venv, env = installed
    out = _run([str(venv / "bin" / "jsbsim-wake"), "paper", "paper-out", "--points", "21"],
               tmp_path, 300, env).stdout
    written = sorted(p.suffix for p in (tmp_path / "paper-out").iterdir())
    assert f"wrote {len(written)} files" in out and ".csv" in written and ".png" in written
    assert "Sec. VI.A: p_eff b^2/Gamma = 0.1831" in out
