"""Kernels compiled ahead of their first call, and called without the dispatcher in a hot loop.

A numba dispatcher compiles (or loads from its on-disk cache) the first time
it is called with a new combination of argument types.  Kernels that a run
calls only from inside its stepping loop (the severity accumulator, the
history copy) would then compile inside the loop, and the run's real-time
factor would count seconds of compiling on a cold cache.  :func:`compile_for`
does that work up front, without running the kernel.

A call through the dispatcher also types every argument, every call (about
0.1 us per array, microseconds for a kernel of a dozen arrays).  A loop whose
arguments never change type calls the compiled entry point directly:
:func:`entry_for` (as :meth:`~jsbsim_wake.sim.engine.CoSimulation.sense` does).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import typeof


def compile_for(dispatcher: Any, *args: Any) -> None:
    """Compile ``dispatcher`` (a numba ``@njit`` function) for the types of ``args``, without calling it.

    Loads the cached machine code where the cache has it; a no-op when that
    signature is already compiled.
    """
    dispatcher.compile(tuple(typeof(a) for a in args))


def entry_for(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """The compiled entry point of ``dispatcher`` for the types of ``args`` (compiled or loaded now).

    Calling it skips the dispatcher's typing of the arguments; it must then only
    be called with arguments of exactly these types (same dtypes, dimensions and
    layouts), as a hot loop over fixed buffers does.
    """
    sig = tuple(typeof(a) for a in args)
    dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point
