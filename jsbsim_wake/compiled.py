"""Compiling a kernel ahead of its first call, so that no stepping loop pays for a compile.

A numba dispatcher compiles (or loads from its on-disk cache) the first time
it is called with a new combination of argument types.  Kernels that a run
calls only from inside its stepping loop (the severity accumulator, the
history copy) would then compile inside the loop, and the run's real-time
factor would count seconds of compiling on a cold cache.  :func:`compile_for`
does that work up front, without running the kernel.
"""

from __future__ import annotations

from typing import Any

from numba import typeof


def compile_for(dispatcher: Any, *args: Any) -> None:
    """Compile ``dispatcher`` (a numba ``@njit`` function) for the types of ``args``, without calling it.

    Loads the cached machine code where the cache has it; a no-op when that
    signature is already compiled.
    """
    dispatcher.compile(tuple(typeof(a) for a in args))
