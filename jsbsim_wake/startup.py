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
(``__pycache__/*.nbi``, ``*.nbc``), or in ``NUMBA_CACHE_DIR`` when that is
set (numba then uses it alone); on a fresh install the first run compiles
them, about 15 s, and the first *recorded* run also waits for the recorder's
writer process to compile its own kernel.  :func:`kernel_cache_is_cold` lets
the command line say so.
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
_RUN_KERNELS: tuple[tuple[str, str], ...] = (("sim/step_kernel.py", "sense"),
                                             ("physics/coupling.py", "evaluate_frames"))
#: The kernel the recorder's writer process compiles (record/blockfmt.load_kernel) before its first block.
_WRITER_KERNELS: tuple[tuple[str, str], ...] = (("record/blockfmt.py", "format_block"),)

COLD_CACHE_MESSAGE = "jsbsim-wake: compiling the kernels once, about 15 s (they are cached for later runs)"
#: When only the recorder's writer has its kernel to compile (the first recorded run after runs without one).
COLD_WRITER_MESSAGE = ("jsbsim-wake: compiling the recorder's kernel once, a few seconds "
                       "(it is cached for later runs)")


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
    # numba's first cache locator is NUMBA_CACHE_DIR when it is set, and then the only one it uses:
    # an index beside the source is not what this process will load
    custom = os.environ.get("NUMBA_CACHE_DIR")
    return [Path(custom)] if custom else [source.parent / "__pycache__"]


def cold_cache_message(recording: bool) -> str | None:
    """The first-run notice for a run (``recording``: that records), None when every kernel is cached."""
    if kernel_cache_is_cold():
        return COLD_CACHE_MESSAGE
    if recording and _cold(_WRITER_KERNELS):
        return COLD_WRITER_MESSAGE
    return None


def kernel_cache_is_cold(recording: bool = False) -> bool:
    """True when a kernel a run needs has no cache index (numba will compile it).

    ``recording``: the run records, so the writer process's kernel counts too.
    """
    return _cold(_RUN_KERNELS + (_WRITER_KERNELS if recording else ()))


def _cold(kernels: tuple[tuple[str, str], ...]) -> bool:
    package = Path(__file__).resolve().parent
    for relative, function in kernels:
        source = package / relative
        stem = f"{source.stem}.{function}-"
        found = any(any(p.name.startswith(stem) and p.suffix == ".nbi" for p in d.rglob(f"{source.stem}.*"))
                    for d in _cache_dirs(source) if d.is_dir())
        if not found:
            return True
    return False
