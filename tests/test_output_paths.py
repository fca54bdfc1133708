"""Every command that writes checks its output path before any work starts.

``/proc`` refuses new files even to root (CI runs as root, where permission
bits prove nothing), so it stands for any path that cannot be written.  Each
command must answer with one line and exit status 2, fast, with no traceback
and no claim of a file.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

import synthetic_run as syn
from jsbsim_wake.errors import InputError
from jsbsim_wake.outputs import check_dir, check_file

JSBSIM_WAKE = Path(sys.executable).with_name("jsbsim-wake")


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("out") / "run.mcap"
    syn.record(str(path), 1.0, n_trailers=1)
    return path


def _commands(run_file: Path) -> list[list[str]]:
    return [["run", "formation", "--out", "/proc/x.mcap"],
            ["plot", str(run_file), "-o", "/proc/x.png"],
            ["export", str(run_file), "--csv", "/proc/x"],
            ["export", str(run_file), "--parquet", "/proc/x/y"],
            ["sweep", "formation-map", "--out", "/proc/x", "--workers", "0"],
            ["paper", "/proc/x"]]


@pytest.mark.parametrize("index", range(6))
def test_unwritable_output_is_one_line_and_exit_2(run_file: Path, index: int) -> None:
    cmd = _commands(run_file)[index]
    t0 = time.perf_counter()
    out = subprocess.run([str(JSBSIM_WAKE), *cmd], capture_output=True, text=True, timeout=300)
    elapsed = time.perf_counter() - t0
    assert out.returncode == 2, (cmd, out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "/proc" in lines[0] and "Traceback" not in out.stderr, out.stderr
    assert "recorded" not in out.stdout and "wrote" not in out.stdout
    # before any work: no simulated flight, no sweep, no figures (a generous bound on a loaded machine)
    assert elapsed < 60.0


def test_check_file_and_dir(tmp_path: Path) -> None:
    assert check_file(tmp_path / "new" / "deeper" / "x.mcap") == tmp_path / "new" / "deeper" / "x.mcap"
    assert not (tmp_path / "new").exists()                       # nothing created by the check
    (tmp_path / "d").mkdir()
    with pytest.raises(InputError, match="is a directory"):
        check_file(tmp_path / "d")
    (tmp_path / "f").write_text("keep")
    check_file(tmp_path / "f")
    assert (tmp_path / "f").read_text() == "keep"                # an existing file is not truncated
    with pytest.raises(InputError, match="not a directory"):
        check_dir(tmp_path / "f" / "sub")
    assert check_dir(tmp_path / "fresh") == tmp_path / "fresh" and not (tmp_path / "fresh").exists()
    with pytest.raises(InputError, match="cannot write in /proc"):
        check_dir("/proc/x")
    assert sorted(tmp_path.iterdir()) == [tmp_path / "d", tmp_path / "f"]
