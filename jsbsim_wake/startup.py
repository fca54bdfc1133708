"""Start-up costs of the command line: scipy.linalg deferred, a word when kernels compile.

**scipy.linalg.**  When scipy is installed, numba's ``numba.np.arraymath``
probes for BLAS at import time (``_HAVE_BLAS = _check_blas()``, which imports
``scipy.linalg.cython_blas``), and that pulls in all of ``scipy.linalg``:
about 0.23 s on every run, for a probe whose only effect is the inner product
that compiled ``np.correlate`` / ``np.convolve`` use (a BLAS call or a plain
loop).  No kernel of this package calls BLAS (the 3x3 algebra of
:mod:`jsbsim_wake.physics.frames` is written out), so
:func:`defer_scipy_linalg` makes that one probe fail: while numba executes
``numba.np.arraymath``, ``scipy.linalg`` cannot be imported.  Compiled
``np.correlate`` then uses the loop; ``np.dot`` and ``@`` still compile with
BLAS (numba imports scipy.linalg when it compiles one), and ``import
scipy.linalg`` works as usual outside that one module's import.

**Cold kernel cache.**  The compiled kernels are cached beside their sources
(``__pycache__/*.nbi``, ``*.nbc``); on a fresh install the first run compiles
them, about 15 s.  :func:`kernel_cache_is_cold` lets the command line say so.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
from pathlib import Path

_PROBING_MODULE = "numba.np.arraymath"
_DEFERRED = "scipy.linalg"

#: One kernel of each compiled module a run needs: (source relative to the package, function).
_RUN_KERNELS: tuple[tuple[str, str], ...] = (("sim/bridge.py", "bridge_step"),
                                             ("physics/coupling.py", "evaluate_frames"))

COLD_CACHE_MESSAGE = "jsbsim-wake: compiling the kernels once, about 15 s (they are cached for later runs)"


class _DeferringLoader(importlib.abc.Loader):
    def __init__(self, loader: importlib.abc.Loader) -> None:
        self._loader = loader

    def create_module(self, spec):  # type: ignore[no-untyped-def]
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:  # type: ignore[no-untyped-def]
        if _DEFERRED in sys.modules:          # already imported by someone: nothing to save
            self._loader.exec_module(module)
            return
        sys.modules[_DEFERRED] = None         # type: ignore[assignment]  # "import scipy.linalg" fails
        try:
            self._loader.exec_module(module)
        finally:
            if sys.modules.get(_DEFERRED, 0) is None:
                del sys.modules[_DEFERRED]


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):  # type: ignore[no-untyped-def]
        if fullname != _PROBING_MODULE:
            return None
        sys.meta_path.remove(self)            # once
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is not None and spec.loader is not None:
            spec.loader = _DeferringLoader(spec.loader)
        return spec


def defer_scipy_linalg() -> None:
    """Keep numba's BLAS probe from importing scipy.linalg (see the module docstring).

    Call before numba compiles or loads a kernel; a no-op once numba's
    ``arraymath`` is imported or when scipy is not installed.
    """
    if _PROBING_MODULE in sys.modules or any(isinstance(f, _Finder) for f in sys.meta_path):
        return
    if importlib.util.find_spec("scipy") is None:
        return
    sys.meta_path.insert(0, _Finder())


def _cache_dirs(source: Path) -> list[Path]:
    dirs = [source.parent / "__pycache__"]
    custom = os.environ.get("NUMBA_CACHE_DIR")
    if custom:
        dirs.append(Path(custom))
    return dirs


def kernel_cache_is_cold() -> bool:
    """True when a kernel a run needs has no cache index (numba will compile it)."""
    package = Path(__file__).resolve().parent
    for relative, function in _RUN_KERNELS:
        source = package / relative
        stem = f"{source.stem}.{function}-"
        found = any(any(p.name.startswith(stem) and p.suffix == ".nbi" for p in d.rglob(f"{source.stem}.*"))
                    for d in _cache_dirs(source) if d.is_dir())
        if not found:
            return True
    return False
