"""Without the `plot` extra (no matplotlib) the commands that draw say so in one line, exit 2, write nothing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

# The real CLI in a process whose import machinery cannot find matplotlib (as on a plain wheel install).
_WITHOUT_MATPLOTLIB = """
import sys
class _Hide:
    def __init__(self, finders):
        self._finders = finders
    def find_spec(self, name, path=None, target=None):
        if name == "matplotlib" or name.startswith("matplotlib."):
            return None
        for f in self._finders:
            spec = f.find_spec(name, path, target) if hasattr(f, "find_spec") else None
            if spec is not None:
                return spec
        return None
sys.meta_path[:] = [_Hide(list(sys.meta_path))]
from jsbsim_wake.cli import main
sys.exit(main(sys.argv[1:]))
"""
MESSAGE = "matplotlib: not installed (pip install 'jsbsim-wake[plot]')"


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", _WITHOUT_MATPLOTLIB, *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_sweep_with_plots_is_one_line_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "map"
    r = _cli("sweep", "formation-map", "--workers", "0", "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [f"jsbsim-wake sweep: {MESSAGE}"]
    assert not out.exists()


def test_plot_is_one_line_and_writes_nothing(tmp_path: Path) -> None:
    png = tmp_path / "x.png"
    r = _cli("plot", str(tmp_path / "run.mcap"), "-o", str(png), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [f"jsbsim-wake plot: {MESSAGE}"]
    assert not png.exists()
