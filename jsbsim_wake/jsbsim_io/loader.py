"""Find a JSBSim model by name and load it quietly, optionally wake-aware.

Search order for ``<name>/<name>.xml``: the user's aircraft folder (if given),
the project's ``aircraft/`` folder (package data when installed from a wheel,
the repository's top-level folder in a checkout), then the aircraft of
the installed JSBSim data.  Engines and systems resolve as JSBSim does: the
model folder (and its ``Engines/``, ``Systems/``) first, then the installed
JSBSim ``engine/`` and ``systems/`` folders.

Every load goes through a staged copy in a temporary folder: the model's top
file is parsed, its ``<input>`` and ``<output>`` elements are dropped (they
open sockets and write CSV files into the working directory), optionally made
wake-aware (:mod:`.wake_aware`), and written beside symlinks to the rest of the
model folder.  The temporary folder is removed as soon as JSBSim has read it
(JSBSim reads every file at load time).  All JSBSim console output during
construction and loading is captured (:mod:`.quiet`) unless ``verbose``; a
failed load raises :class:`ModelError` quoting JSBSim's last message.
"""

from __future__ import annotations

import atexit

import enum
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import jsbsim

import jsbsim_wake
from jsbsim_wake.errors import InputError, ModelError
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.jsbsim_io.wake_aware import WakeReport, make_wake_aware

_XSI = "http://www.w3.org/2001/XMLSchema-instance"
ET.register_namespace("xsi", _XSI)
#: Top-level elements that talk to the outside world at run time.
_IO_TAGS = ("input", "output")


class ModelSource(enum.Enum):
    """Where a model was found."""

    USER = "user aircraft folder"
    PROJECT = "project aircraft folder"
    JSBSIM = "JSBSim data"


@dataclass(frozen=True)
class ModelLocation:
    """A model found on disk."""

    name: str
    xml_path: Path
    source: ModelSource

    @property
    def model_dir(self) -> Path:
        """The model's own folder (holds ``<name>.xml``)."""
        return self.xml_path.parent


@dataclass(frozen=True)
class LoadedModel:
    """A loaded FDM and how it was made."""

    fdm: jsbsim.FGFDMExec
    location: ModelLocation
    wake: WakeReport | None   #: None when loaded without the wake transformation
    removed_io: tuple[str, ...]  #: top-level <input>/<output> elements dropped


def project_aircraft_dir() -> Path:
    """The project's own ``aircraft/`` folder.

    Installed from a wheel it is package data, ``jsbsim_wake/aircraft/`` (see
    setup.py); in a checkout (and an editable install) it is the top-level
    ``aircraft/`` of the repository.
    """
    package = Path(jsbsim_wake.__file__).resolve().parent
    installed = package / "aircraft"
    return installed if installed.is_dir() else package.parent / "aircraft"


def jsbsim_root_dir() -> Path:
    """Root of the installed JSBSim data (holds aircraft/, engine/, systems/)."""
    return Path(jsbsim.get_default_root_dir())


def search_dirs(user_dir: Path | None = None) -> tuple[tuple[Path, ModelSource], ...]:
    """Aircraft folders in search order."""
    dirs: list[tuple[Path, ModelSource]] = []
    if user_dir is not None:
        dirs.append((Path(user_dir), ModelSource.USER))
    dirs.append((project_aircraft_dir(), ModelSource.PROJECT))
    dirs.append((jsbsim_root_dir() / "aircraft", ModelSource.JSBSIM))
    return tuple(dirs)


def _check_name(name: str) -> None:
    bad = (not name or name != name.strip() or "/" in name or "\\" in name
           or name in (".", "..") or name.startswith("."))
    if bad:
        raise InputError(f"aircraft {name!r}: not a model name (a folder name, no path)")


def find_model(name: str, user_dir: Path | None = None) -> ModelLocation:
    """Locate ``<name>/<name>.xml``; raise :class:`InputError` naming it if absent."""
    _check_name(name)
    if user_dir is not None and not Path(user_dir).is_dir():
        raise InputError(f"aircraft folder {str(user_dir)!r}: not a directory")
    dirs = search_dirs(user_dir)
    for folder, source in dirs:
        xml = folder / name / f"{name}.xml"
        if xml.is_file():
            return ModelLocation(name, xml, source)
    where = ", ".join(str(d) for d, _ in dirs)
    raise InputError(f"aircraft {name!r}: not found in {where}")


def new_fdm(verbose: bool = False) -> jsbsim.FGFDMExec:
    """An ``FGFDMExec`` on the installed JSBSim data, banner hidden unless verbose."""
    with captured_fds(verbose):
        fdm = jsbsim.FGFDMExec(str(jsbsim_root_dir()))
        # JSBSim's debug level is one static for the whole process: set it each time
        fdm.set_debug_level(1 if verbose else 0)
    return fdm


def _parse(path: Path, what: str) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{what} {str(path)!r}: cannot read XML ({exc})") from exc


def _resolver(loc: ModelLocation):
    """Resolve ``file=`` includes the way JSBSim looks for them (best effort)."""
    def candidates(rel: str, kind: str) -> list[Path]:
        names = [rel] if rel.endswith(".xml") else [rel, rel + ".xml"]
        bases = [loc.model_dir]
        if kind == "systems":
            bases = [loc.model_dir / "Systems", loc.model_dir, jsbsim_root_dir() / "systems"]
        return [b / n for b in bases for n in names]

    def resolve(rel: str, kind: str) -> tuple[ET.Element, str] | None:
        for path in candidates(rel, kind):
            if path.is_file():
                label = (str(path.relative_to(loc.model_dir))
                         if path.is_relative_to(loc.model_dir) else str(path))
                return _parse(path, "include"), label
        return None
    return resolve


def _stage(loc: ModelLocation, root: ET.Element, tmp: Path) -> Path:
    """Write the model into ``tmp/<name>/`` beside links to its other files."""
    staged = tmp / loc.name
    staged.mkdir()
    for entry in loc.model_dir.iterdir():
        if entry.name == loc.xml_path.name:
            continue
        link = staged / entry.name
        try:
            os.symlink(entry.resolve(), link, target_is_directory=entry.is_dir())
        except OSError:  # no symlinks (e.g. Windows without privilege): copy
            if entry.is_dir():
                shutil.copytree(entry, link)
            else:
                shutil.copy2(entry, link)
    ET.ElementTree(root).write(staged / loc.xml_path.name, encoding="utf-8",
                               xml_declaration=True)
    return staged


class _StagingArea:
    """One folder per process for the staged (wake-aware) models, removed at exit.

    Parsing, transforming and writing a model costs tens of milliseconds; a
    sweep or an RL environment loads the same models again for every run, so
    each model is staged once per process (keyed by its file and modification
    time) and JSBSim loads every later instance from there.
    """

    def __init__(self) -> None:
        self._root: Path | None = None
        self._staged: dict[tuple, tuple[Path, object, tuple[str, ...]]] = {}

    def get(self, loc: ModelLocation, wake_aware: bool):
        key = (str(loc.xml_path.resolve()), loc.xml_path.stat().st_mtime_ns, wake_aware)
        hit = self._staged.get(key)
        if hit is not None and hit[0].is_dir():
            return hit
        if self._root is None or not self._root.is_dir():
            self._root = Path(tempfile.mkdtemp(prefix="jsbsim_wake_"))
            atexit.register(shutil.rmtree, self._root, True)
        root = _parse(loc.xml_path, f"aircraft {loc.name!r}:")
        removed = []
        for tag in _IO_TAGS:
            for el in root.findall(tag):
                root.remove(el)
                removed.append(tag)
        report = make_wake_aware(root, loc.name, loc.xml_path.name, _resolver(loc)) if wake_aware else None
        folder = Path(tempfile.mkdtemp(dir=self._root))
        _stage(loc, root, folder)
        self._staged[key] = hit = (folder, report, tuple(removed))
        return hit


_STAGING = _StagingArea()


def _staged(loc: ModelLocation, wake_aware: bool):
    """(aircraft folder holding the staged model, wake-aware report, removed I/O tags)."""
    return _STAGING.get(loc, wake_aware)


def load_model(name: str, *, user_dir: Path | None = None, wake_aware: bool = True,
               verbose: bool = False, dt_s: float | None = None) -> LoadedModel:
    """Find and load a model; return the FDM (not yet initialised: call run_ic).

    ``wake_aware`` applies :func:`~.wake_aware.make_wake_aware`.  ``dt_s`` sets
    the integration step.  Raises :class:`InputError` for an unknown name or bad
    argument, :class:`ModelError` when JSBSim rejects the model.
    """
    if dt_s is not None and not (dt_s > 0.0):
        raise InputError(f"dt_s: must be > 0, got {dt_s}")
    loc = find_model(name, user_dir)
    staged_dir, report, removed = _staged(loc, wake_aware)
    fdm = new_fdm(verbose)
    with captured_fds(verbose) as out:
        fdm.set_aircraft_path(str(staged_dir))
        ok = fdm.load_model(name)
    if not ok:
        why = out.last_line() or "no message"
        raise ModelError(f"aircraft {name!r}: JSBSim could not load {loc.xml_path} ({why})")
    if dt_s is not None:
        fdm.set_dt(dt_s)
    return LoadedModel(fdm, loc, report, removed)
