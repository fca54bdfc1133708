"""Silence JSBSim's C++ console output at the file-descriptor level.

JSBSim writes its banner, socket and file errors with ``std::cout`` and
``std::cerr``, straight to file descriptors 1 and 2; ``set_debug_level(0)``
removes the model summary but not the banner (printed by the
``FGFDMExec`` constructor) nor the errors.  :func:`captured_fds` points both
descriptors at a temporary file for the duration of a block (and swaps
Python's ``sys.stdout``/``sys.stderr``, through which JSBSim's Python-side
logger prints) and hands back what was written, so a failed load can still
say why.

The redirection is process-wide: do not run it from two threads at once.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import io
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from dataclasses import dataclass, field


@functools.cache
def _libc_fflush():
    """libc's ``fflush``, looked up once (``find_library`` runs ``ldconfig``: 14 ms a call)."""
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or None).fflush
    except (OSError, AttributeError):  # no libc (unusual platform): best effort
        return None


def _flush_c_stdio() -> None:
    """Flush C stdio buffers (std::cout is synced with them by default)."""
    fflush = _libc_fflush()
    if fflush is not None:
        fflush(None)


@dataclass
class Captured:
    """Text JSBSim wrote while captured (filled when the block exits)."""

    text: str = field(default="")

    def last_line(self) -> str:
        """The last non-empty line, for one-line error messages."""
        lines = [ln.strip() for ln in self.text.splitlines() if ln.strip()]
        return lines[-1] if lines else ""


@contextmanager
def captured_fds(verbose: bool = False) -> Iterator[Captured]:
    """Redirect fds 1 and 2 into a buffer for the block, unless ``verbose``.

    Python's own ``sys.stdout``/``sys.stderr`` are flushed first so that
    nothing the caller printed before is swallowed or reordered.
    """
    captured = Captured()
    if verbose:
        yield captured
        return
    sys.stdout.flush()
    sys.stderr.flush()
    _flush_c_stdio()
    saved = (os.dup(1), os.dup(2))
    py_sink = io.StringIO()
    with tempfile.TemporaryFile(mode="w+b") as sink:
        try:
            os.dup2(sink.fileno(), 1)
            os.dup2(sink.fileno(), 2)
            # JSBSim's Python-side logger prints through sys.stdout, which may not
            # be fd 1 (pytest, IDEs) and buffers in any case: swap it as well.
            with redirect_stdout(py_sink), redirect_stderr(py_sink):
                yield captured
        finally:
            _flush_c_stdio()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            sink.seek(0)
            captured.text = (sink.read().decode("utf-8", errors="replace")
                             + py_sink.getvalue())
