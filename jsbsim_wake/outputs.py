"""Output paths checked before any work starts.

Every command that writes (``run --out``, ``plot -o``, ``export``, ``sweep
--out``, ``paper``) calls :func:`check_file` or :func:`check_dir` first, so a
path that cannot be written is one line and exit status 2 (an
:class:`~jsbsim_wake.errors.InputError`) instead of a failure after the work.

Permission bits are not enough (root passes every ``os.access`` check, and
``/proc`` refuses files whatever its bits say), so the check creates and
removes a temporary file in the nearest existing directory.  Nothing is left
behind: directories that do not exist yet are not created here.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from jsbsim_wake.errors import InputError


def _nearest_existing(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path.cwd()


def _probe(directory: Path, label: str) -> None:
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise InputError(f"{label}: cannot write in {directory}: {exc.strerror or exc}") from None


def check_file(path: str | os.PathLike[str], what: str = "output") -> Path:
    """Raise InputError unless ``path`` can be created (or overwritten) as a file; returns it."""
    path = Path(path)
    label = f"{what} {path}"
    if path.is_dir():
        raise InputError(f"{label}: is a directory")
    if path.exists():
        try:
            with path.open("ab"):
                pass
        except OSError as exc:
            raise InputError(f"{label}: not writable: {exc.strerror or exc}") from None
        return path
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise InputError(f"{label}: {base} is not a directory")
    _probe(base, label)
    return path


def check_dir(path: str | os.PathLike[str], what: str = "output directory") -> Path:
    """Raise InputError unless ``path`` is, or can be created as, a writable directory; returns it."""
    path = Path(path)
    label = f"{what} {path}"
    base = _nearest_existing(path)
    if not base.is_dir():
        raise InputError(f"{label}: {base} exists and is not a directory")
    _probe(base, label)
    return path
