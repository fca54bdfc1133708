"""Start-up: numba's BLAS probe does not import scipy.linalg; the cold-cache check and the one cold-cache run."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PROBE = r"""
import sys
from jsbsim_wake.startup import defer_scipy_linalg
defer_scipy_linalg()
import numpy as np
from numba import njit

@njit
def norm(a):
    s = 0.0
    for v in a:
        s += v * v
    return np.sqrt(s)

@njit
def corr(a, b):
    return np.correlate(a, b)     # the one place the probe matters: a plain loop now

@njit
def dot2(a, b):
    return a @ b

x = np.arange(3.0)
assert norm(np.array([3.0, 4.0])) == 5.0 and corr(x, x)[0] == 5.0
print("after the kernels:", "scipy.linalg" in sys.modules)
m = np.arange(4.0).reshape(2, 2)
assert np.allclose(dot2(m, m), m @ m)      # matrix products still compile (with BLAS)
import scipy.linalg
print("scipy.linalg usable:", scipy.linalg.det(np.eye(2)) == 1.0)
"""


def test_numba_kernels_run_without_importing_scipy_linalg() -> None:
    pytest.importorskip("scipy")
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "after the kernels: False" in out.stdout
    assert "scipy.linalg usable: True" in out.stdout


def test_a_run_leaves_scipy_linalg_unimported() -> None:
    pytest.importorskip("scipy")
    code = ("import sys; from jsbsim_wake.cli import main; "
            "code = main(['run', 'formation', '--duration', '0.5', '--no-record', '--quiet']); "
            "print('scipy.linalg' in sys.modules); sys.exit(code)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False"


def test_cold_cache_check_sees_the_cached_kernels() -> None:
    from jsbsim_wake.startup import kernel_cache_is_cold

    # the run above (or any earlier one) compiled and cached the kernels a run needs
    subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", "formation", "--duration", "0.1",
                    "--no-record", "--quiet"], check=True, capture_output=True, timeout=600)
    assert kernel_cache_is_cold() is False


#: The refuelling scenario with its receiver flown by ``ctl:<factory>`` (a module beside it).
CONTROLLERS = """
def raising_factory(ctx):
    raise RuntimeError("no gains for " + ctx.aircraft)
"""


def _refueling_flown_by(folder: Path, controller: str) -> Path:
    from jsbsim_wake.scenario import bundled_scenarios

    (folder / "ctl.py").write_text(CONTROLLERS)
    text = bundled_scenarios()["refueling"].read_text()
    text = text.replace('name = "receiver"', f'name = "receiver"\ncontroller = "{controller}"', 1)
    assert controller in text
    path = folder / f"{controller.replace(':', '_')}.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_a_cold_cache_says_it_compiles_once_and_never_before_an_error(tmp_path: Path) -> None:
    """The one test of the cold-cache path (the rest of the suite shares a warm cache, tests/conftest.py).

    On an empty cache: bad input is one line, with no first-run notice before it; the first run compiles
    the run's kernels and says so; the first *recorded* run after runs without a recording waits for the
    writer process's compile, and says that too; then nothing.  A factory that fails (bad input found
    only after the trim) on a cache where the writer's kernel is still cold is one line too.
    """
    from jsbsim_wake.startup import COLD_CACHE_MESSAGE, COLD_WRITER_MESSAGE

    cache = tmp_path / "fresh-numba-cache"
    work = tmp_path / "work"
    work.mkdir()

    def run(*args: str, status: int = 0, numba_cache: Path = cache) -> list[str]:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(numba_cache)}
        out = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", *args, "--quiet"], capture_output=True,
                             text=True, timeout=900, env=env, cwd=work)
        assert out.returncode == status, out.stderr
        return out.stderr.strip().splitlines()

    # bad input found while loading the scenario: one line, nothing compiled, nothing written
    missing = _refueling_flown_by(tmp_path, "nosuchmodule_xyz:make")
    assert run(str(missing), "--duration", "1", "--no-record", status=2) == [
        "jsbsim-wake run: aircraft[1].controller: cannot import 'nosuchmodule_xyz' "
        "(No module named 'nosuchmodule_xyz')"]
    assert run("formation", "--duration", "0.5", "--no-record") == [COLD_CACHE_MESSAGE]
    # a copy of the cache as it is now: the run's kernels compiled, the writer's not
    writer_cold = tmp_path / "writer-cold-numba-cache"
    shutil.copytree(cache, writer_cold)
    failing = _refueling_flown_by(tmp_path, "ctl:raising_factory")
    lines = run(str(failing), "--duration", "2", "--out", "run.mcap", status=2, numba_cache=writer_cold)
    assert len(lines) == 1 and "the factory raised RuntimeError: no gains for receiver" in lines[0], lines
    assert list(work.iterdir()) == []               # no recording, not even an empty runs/ folder
    assert run("formation", "--duration", "0.5", "--out", "first.mcap") == [COLD_WRITER_MESSAGE]
    assert run("formation", "--duration", "0.5", "--out", "second.mcap") == []
