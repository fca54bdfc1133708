"""The package's public API and its layering, checked statically and by import.

* every name ``jsbsim_wake`` exports resolves, and nothing else does;
* the library never imports the command line (``jsbsim_wake.cli``);
* the physics never imports jsbsim, nor anything outside the physics but the errors, units and
  configuration checks;
* no function in the package takes more than 12 parameters;
* the package ships ``py.typed``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import jsbsim_wake as jw

PACKAGE = Path(jw.__file__).resolve().parent
MAX_PARAMETERS = 12
#: what the physics may import from the rest of the package: the errors, the units and the
#: configuration checks (none of them imports anything but the standard library and numpy)
_NEUTRAL = {"jsbsim_wake", "jsbsim_wake.errors", "jsbsim_wake.units", "jsbsim_wake.validation"}


def _modules(under: Path = PACKAGE):
    for path in sorted(under.rglob("*.py")):
        yield path, ast.parse(path.read_text(), filename=str(path))


def _imported(tree: ast.AST) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_every_exported_name_resolves():
    assert "Session" in jw.__all__ and "load_run" in jw.__all__ and "evaluate_case" in jw.__all__
    for name in jw.__all__:
        assert getattr(jw, name) is not None, name
    # the drivers behind Session are not the public API
    for internal in ("StepLoop", "Runner", "RunOptions"):
        assert internal not in jw.__all__
        with pytest.raises(AttributeError):
            getattr(jw, internal)


def test_the_library_never_imports_the_command_line():
    offenders = []
    for path, tree in _modules():
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "cli" or rel.name == "__main__.py":
            continue
        offenders += [f"{rel}: {m}" for m in _imported(tree) if m == "jsbsim_wake.cli" or
                      m.startswith("jsbsim_wake.cli.")]
    assert offenders == []


def test_the_physics_is_pure():
    offenders = []
    for path, tree in _modules(PACKAGE / "physics"):
        for m in _imported(tree):
            top = m.split(".")[0]
            if top == "jsbsim" or (top == "jsbsim_wake" and not (m.startswith("jsbsim_wake.physics")
                                                                  or m in _NEUTRAL)):
                offenders.append(f"{path.relative_to(PACKAGE)}: {m}")
    assert offenders == []


def test_no_function_takes_more_than_twelve_parameters():
    offenders = []
    for path, tree in _modules():
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
                if a.args and a.args[0].arg in {"self", "cls"}:
                    n -= 1
                if n > MAX_PARAMETERS:
                    offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name} ({n})")
    assert offenders == []


def test_the_package_is_typed():
    assert (PACKAGE / "py.typed").is_file()
