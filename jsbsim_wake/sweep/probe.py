"""What a worker has: the identity of its jsbsim_wake, asked before any task is sent.

:func:`identity` is sent to the workers *by value* (see
:func:`jsbsim_wake.sweep.cluster.check_workers`), so that a worker without
the package can still run it and say so, instead of crashing on the first
task it cannot unpickle.  Hence this module imports nothing of jsbsim_wake at
module level, and the function imports only the standard library before it
tries the package.
"""

from __future__ import annotations

from typing import Any


def identity() -> dict[str, Any]:
    """This process's jsbsim_wake and JSBSim: version, source digest, folder; or the import error.

    The source digest is the SHA-256 over the relative paths and contents of
    every ``.py`` file of the package, so two copies of one version that differ
    in code are told apart.
    """
    import hashlib
    import platform
    from pathlib import Path

    try:
        import jsbsim
        import jsbsim_wake
    except Exception as exc:  # noqa: BLE001 - any import failure is the answer
        return {"error": f"{type(exc).__name__}: {exc}".replace("\n", " "),
                "python": platform.python_version()}
    root = Path(jsbsim_wake.__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if "/." in f"/{rel}":
            continue
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return {"version": jsbsim_wake.__version__, "source": h.hexdigest(), "folder": str(root),
            "jsbsim": getattr(jsbsim, "__version__", "?"), "python": platform.python_version()}


def mismatch(client: dict[str, Any], worker: dict[str, Any]) -> str | None:
    """Why ``worker`` cannot run this client's sweep (one phrase), or None."""
    if "error" in worker:
        return f"cannot import jsbsim_wake ({worker['error']})"
    if worker["version"] != client["version"]:
        return f"has jsbsim_wake {worker['version']}, this client {client['version']}"
    if worker["source"] != client["source"]:
        return (f"has jsbsim_wake {worker['version']} with other source files than this client's "
                f"(worker {worker['folder']}, client {client['folder']})")
    if worker["jsbsim"] != client["jsbsim"]:
        return f"has JSBSim {worker['jsbsim']}, this client {client['jsbsim']}"
    return None
