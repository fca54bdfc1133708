"""Test-session set-up: a warm numba cache, keyed by the package's sources.

Numba's on-disk cache is keyed by the source file of each compiled function
only (its path, size and modification time), so a kernel that inlines an
edited function from another module could be served stale.  The tests
therefore compile into a cache directory named by a SHA-256 of every source
of the package (``jsbsim_wake/**/*.py``: relative paths and contents) and of
the numba and Python versions: any edit anywhere in the package gives a
fresh, empty cache, and a repeated run on the same sources loads the kernels
the last one compiled.  The directory,
``$XDG_CACHE_HOME/jsbsim-wake-tests/numba-<sha256>`` (``~/.cache`` when
``XDG_CACHE_HOME`` is unset), becomes ``NUMBA_CACHE_DIR`` before anything
imports numba, so the subprocesses the tests start share it.  A
``NUMBA_CACHE_DIR`` set by the caller is used as it is.  Cache directories
not used for a week are removed.

The cold-cache path (the first-run notices and the compile) has one test of
its own, on an empty directory: ``tests/test_startup.py``, marked slow.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import shutil
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "jsbsim_wake"
#: a cache directory untouched for this long is removed at the start of a session
STALE_S = 7 * 24 * 3600.0


def sources_key(package: Path = PACKAGE) -> str:
    """SHA-256 (hex) of the package's sources and the numba and Python versions."""
    h = hashlib.sha256()
    h.update(f"numba {importlib.metadata.version('numba')}; python {sys.version}\0".encode())
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def _cache_root() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "jsbsim-wake-tests"


def _warm_cache_dir() -> Path:
    root = _cache_root()
    mine = root / f"numba-{sources_key()}"
    mine.mkdir(parents=True, exist_ok=True)
    os.utime(mine)                                   # in use: not stale
    now = time.time()
    for old in root.glob("numba-*"):
        try:
            if old != mine and now - old.stat().st_mtime > STALE_S:
                shutil.rmtree(old, ignore_errors=True)
        except FileNotFoundError:                    # another session removed it first
            pass
    return mine


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = str(_warm_cache_dir())

sys.path.insert(0, str(Path(__file__).resolve().parent))
