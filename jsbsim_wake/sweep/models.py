"""The model folders a dynamic run needs, carried with its task.

A sweep's workers may be other machines that have the package but not the
user's aircraft folder (nor the project's ``aircraft/`` beside a checkout).
So the client reads, once per distinct set of models, every file of each
model folder that a scenario's aircraft resolve to in the user's
``aircraft_dir`` or the project's ``aircraft/`` (``<name>/<name>.xml`` and
everything beside it: ``Engines/``, ``Systems/``, included XML).  Models
found in the installed JSBSim data are not carried: every worker has JSBSim.

On the worker, :class:`ModelFolders` writes the files into a temporary folder
(once per distinct set, kept until the process exits) that the run uses as
its ``aircraft_dir``.  JSBSim
resolves engines and systems from the model folder first and then from its
own data, so the folder is all a run can refer to (see
:mod:`jsbsim_wake.jsbsim_io.loader`).

Limits: a run carries at most :data:`MAX_BUNDLE_BYTES` of model files in at
most :data:`MAX_BUNDLE_FILES` files; larger folders are refused on load.
Hidden entries (names starting with ``.``) are skipped.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from jsbsim_wake.errors import InputError
from jsbsim_wake.jsbsim_io.loader import ModelSource, find_model
from jsbsim_wake.scenario import Scenario

MAX_BUNDLE_BYTES = 16 * 1024 * 1024
MAX_BUNDLE_FILES = 2000
_CARRIED = (ModelSource.USER, ModelSource.PROJECT)


@dataclass(frozen=True)
class ModelFiles:
    """Files of model folders: (``<model>/<relative path>`` in POSIX form, bytes)."""

    files: tuple[tuple[str, bytes], ...]
    digest: str          #: SHA-256 of names and contents (part of the runs' keys)


def _folder_files(name: str, folder: Path) -> list[tuple[str, bytes]]:
    out: list[tuple[str, bytes]] = []
    total = 0
    # followlinks: a model may link shared Engines/ from elsewhere; the limits stop a loop
    for root, dirs, files in os.walk(folder, followlinks=True):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for f in sorted(files):
            if f.startswith("."):
                continue
            path = Path(root) / f
            try:
                data = path.read_bytes()
            except OSError as exc:
                raise InputError(f"aircraft {name!r}: cannot read {str(path)!r} "
                                 f"({exc.strerror or exc})") from None
            total += len(data)
            out.append((str(PurePosixPath(name, *path.relative_to(folder).parts)), data))
            if total > MAX_BUNDLE_BYTES or len(out) > MAX_BUNDLE_FILES:
                raise InputError(
                    f"aircraft {name!r}: the model folder {str(folder)!r} holds more than "
                    f"{MAX_BUNDLE_BYTES // (1024 * 1024)} MiB or {MAX_BUNDLE_FILES} files, the most "
                    "a sweep carries with each run (keep only the model's own files in it)")
    return out


class ModelCollector:
    """Builds the :class:`ModelFiles` of scenarios, reading each model folder once."""

    def __init__(self) -> None:
        self._folders: dict[tuple[str, Path], list[tuple[str, bytes]]] = {}
        self._bundles: dict[tuple[tuple[str, Path], ...], ModelFiles | None] = {}

    def collect(self, scenario: Scenario) -> ModelFiles | None:
        """The carried model files of ``scenario``; None when all its models are JSBSim's own."""
        user_dir = Path(scenario.aircraft_dir) if scenario.aircraft_dir else None
        needed: dict[str, Path] = {}
        for a in scenario.aircraft:
            loc = find_model(a.model, user_dir)
            if loc.source in _CARRIED:
                needed[a.model] = loc.model_dir.resolve()
        key = tuple(sorted(needed.items()))
        if key not in self._bundles:
            files: list[tuple[str, bytes]] = []
            for name, folder in key:
                if (name, folder) not in self._folders:
                    self._folders[(name, folder)] = _folder_files(name, folder)
                files.extend(self._folders[(name, folder)])
            if sum(len(b) for _, b in files) > MAX_BUNDLE_BYTES:
                raise InputError(f"aircraft: the model folders of one run hold more than "
                                 f"{MAX_BUNDLE_BYTES // (1024 * 1024)} MiB, the most a sweep carries")
            self._bundles[key] = _bundle(files) if files else None
        return self._bundles[key]


def _bundle(files: list[tuple[str, bytes]]) -> ModelFiles:
    h = hashlib.sha256()
    for name, data in files:
        h.update(name.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    return ModelFiles(tuple(files), h.hexdigest())


class ModelFolders:
    """The carried models on this process's disk: one folder per distinct set (by digest).

    A folder is written the first time its set arrives and kept, unchanged,
    for the life of the process (removed at exit), so that every later run of
    the set loads the same files: the loader's staged copies and the FDM pool
    (:mod:`jsbsim_wake.jsbsim_io.pool`) then serve it without reading the
    files again.
    """

    def __init__(self) -> None:
        self._root: Path | None = None
        self._folders: dict[str, Path] = {}

    def folder(self, models: ModelFiles) -> Path:
        """The aircraft folder holding ``models``."""
        hit = self._folders.get(models.digest)
        if hit is not None and hit.is_dir():
            return hit
        if self._root is None or not self._root.is_dir():
            self._root = Path(tempfile.mkdtemp(prefix="jsbsim_wake_models_"))
            atexit.register(shutil.rmtree, self._root, True)
        root = Path(tempfile.mkdtemp(dir=self._root))
        try:
            for name, data in models.files:
                rel = PurePosixPath(name)
                if rel.is_absolute() or ".." in rel.parts:   # never write outside the folder
                    raise InputError(f"model file {name!r}: not a relative path inside a model folder")
                path = root.joinpath(*rel.parts)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(data)
        except BaseException:
            shutil.rmtree(root, ignore_errors=True)
            raise
        self._folders[models.digest] = root
        return root
