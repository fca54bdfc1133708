"""Starting the recorder's writer process, early and cheaply (standard library only).

The writer (:mod:`jsbsim_wake.record.writer`) needs about 0.5-0.9 s to start
(interpreter, numpy, numba, loading its compiled kernel).  A command that will
record therefore starts it before it imports anything heavy itself, so that
the start-up overlaps the command's own (numba, jsbsim, loading and trimming
the FDMs).  This module imports nothing but the standard library, so the CLI
can use it first thing; it is also the writer's entry point
(:func:`writer_main`, ``python -m jsbsim_wake.record.process``).

:class:`WriterProcess` is one started process, handed to
:meth:`~jsbsim_wake.record.recorder.Recorder.open` once.
:class:`EarlyWriter` is a writer factory (a callable returning a
:class:`WriterProcess`) that starts its process when it is created and hands
that one out on the first call; a run takes its writer from such a factory
(``RunOptions.writer_factory``), or starts one itself when it has none.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable

#: A writer factory: returns a started writer process for one recording.
WriterFactory = Callable[[], "WriterProcess"]


def start_writer() -> subprocess.Popen:
    """Start the writer process (see :func:`start_child`)."""
    return start_child("jsbsim_wake.record.process")


def start_child(module: str) -> subprocess.Popen:
    """Start ``python -m module`` fed through pipes (the writer, the live server) with SIGINT ignored
    from its first instruction.

    The parent decides how a run ends (a Ctrl-C becomes the finish reason
    "interrupted"), so the writer must survive the SIGINT a terminal sends to
    the whole process group, also while it is still importing.  An ignored
    disposition survives exec and Python keeps it, so it is set around the
    spawn (only the main thread may set handlers; elsewhere the writer sets it
    itself as soon as it runs).
    """
    argv = [sys.executable, "-m", module]
    if threading.current_thread() is not threading.main_thread():
        return subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0, close_fds=True)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0, close_fds=True)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)


def stop_unused(process: subprocess.Popen) -> None:
    """Stop a writer that was never told to write anything (it may still be importing: do not wait for that)."""
    close_pipes(process)
    process.kill()
    process.wait()


def close_pipes(process: subprocess.Popen) -> None:
    for stream in (process.stdin, process.stdout):
        try:
            stream.close()  # type: ignore[union-attr]
        except OSError:
            pass


class WriterProcess:
    """A writer process started ahead of :meth:`Recorder.open`.

    Its start-up then overlaps whatever the engine does before it can open
    the recorder (imports, loading and trimming the FDMs).  Hand it to
    :meth:`Recorder.open` once; :meth:`close` stops it unused (idempotent).

    ``process``: an idle writer that served a recording before (from a
    :class:`WriterPool`) instead of a new one.  ``give_back``: where the
    recorder returns the process once the writer has confirmed the file;
    the writer then waits for the next recording instead of exiting.
    """

    def __init__(self, process: subprocess.Popen | None = None,
                 give_back: Callable[[subprocess.Popen], None] | None = None) -> None:
        self._process: subprocess.Popen | None = start_writer() if process is None else process
        self.give_back = give_back

    @property
    def pid(self) -> int | None:
        """Process id, while not taken or closed."""
        return None if self._process is None else self._process.pid

    def take(self) -> subprocess.Popen:
        """The process, once (the recorder then owns it)."""
        process, self._process = self._process, None
        if process is None:
            raise ValueError("writer process already used or closed")
        return process

    def close(self) -> None:
        """Stop the process if it was not used (a pool's goes back to the pool, still unused)."""
        if self._process is not None:
            process = self.take()
            if self.give_back is not None and process.poll() is None:
                self.give_back(process)
            else:
                stop_unused(process)

    def __enter__(self) -> "WriterProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class EarlyWriter:
    """A writer factory whose first process is started at construction.

    Calling it returns that process the first time, and a freshly started one
    after that (a second recording in the same command).  :meth:`close`
    stops the first process if nobody took it (idempotent), so the creator
    closes it whatever happened in between (bad input, an error)::

        with EarlyWriter() as writers:          # first thing in the command
            ...                                  # imports, validation, trim
            recorder = Recorder.open(..., writer=writers())
    """

    def __init__(self) -> None:
        self._first: WriterProcess | None = WriterProcess()

    def __call__(self) -> WriterProcess:
        first, self._first = self._first, None
        return first if first is not None else WriterProcess()

    def close(self) -> None:
        if self._first is not None:
            self._first.close()
            self._first = None

    def __enter__(self) -> "EarlyWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class WriterPool:
    """A writer factory that keeps the writer process of every confirmed recording for the next one.

    For a process that records many runs one after the other (a sweep
    worker with ``keep = "mcap"``): a writer starts once (0.5-0.9 s) instead
    of once per run.  A writer that failed or died is not kept.  Not
    thread-safe; :meth:`close` ends the idle writers (they exit at the end
    of their input, as they do when this process ends).
    """

    def __init__(self) -> None:
        self._idle: list[subprocess.Popen] = []
        self.started = 0      #: writer processes started
        self.reused = 0       #: recordings served by a writer that served one before

    def __call__(self) -> WriterProcess:
        while self._idle:
            process = self._idle.pop()
            if process.poll() is None:
                self.reused += 1
                return WriterProcess(process, give_back=self._idle.append)
            close_pipes(process)
        self.started += 1
        return WriterProcess(give_back=self._idle.append)

    def close(self) -> None:
        while self._idle:
            process = self._idle.pop()
            close_pipes(process)
            try:
                process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def writer_main() -> None:
    """Entry point of the writer process: set it up, serve one run, end without teardown.

    numba, when it loads the writer's kernel, probes for SciPy's BLAS, and
    importing SciPy costs about 0.2 s of the writer's 0.5-0.9 s start-up; the
    writer's kernels call no BLAS, so SciPy is made unimportable here (an
    ImportError is what numba expects when SciPy is absent).  After the run
    the process ends with ``os._exit``: the file is closed and confirmed by
    then, and tearing down numba and the interpreter would only delay a
    parent that waits for the writer to exit.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.modules.setdefault("scipy", None)  # type: ignore[assignment]
    from jsbsim_wake.record.writer import main

    status = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


if __name__ == "__main__":
    writer_main()
