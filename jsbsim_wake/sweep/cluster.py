"""Connect to a Dask cluster and check it before a sweep sends it anything.

Every check ends in one line (an :class:`~jsbsim_wake.errors.InputError`,
exit status 2) naming the address and the problem, well within 30 s:

* :func:`check_scheduler`: a raw TCP connect (:data:`CONNECT_TIMEOUT_S`),
  then Dask's handshake and an ``identity`` call (:data:`HANDSHAKE_TIMEOUT_S`):
  refused, unreachable, silent (accepts but never answers, e.g. a dashboard
  or another service's port), another protocol (an HTTP server, ...), or a
  Dask *worker's* port instead of the scheduler's.  Dask's own ``Client``
  waits for the handshake without a time limit, hence this check first.
* :func:`check_workers`: at least one worker within the wait, and every
  worker imports the same jsbsim_wake (version and source digest) and
  JSBSim as this client (:mod:`.probe`, sent by value).
* :func:`warm_workers`: one short run on every worker before the first task.
"""

from __future__ import annotations

import asyncio
import socket
import time
from typing import Any

from jsbsim_wake.errors import InputError

CONNECT_TIMEOUT_S = 5.0        #: TCP connect
HANDSHAKE_TIMEOUT_S = 8.0      #: Dask handshake and identity reply
DEFAULT_WORKER_WAIT_S = 15.0   #: how long a sweep waits for the first worker (also in cli/sweep.py)
WARM_UP_TIMEOUT_S = 120.0      #: a warm-up may compile every kernel; past this the sweep goes on


def normalise_address(address: str) -> str:
    """``HOST:PORT`` or ``tcp://HOST:PORT`` -> ``tcp://HOST:PORT`` (other schemes as given)."""
    from distributed.comm.addressing import parse_address
    try:
        scheme, loc = parse_address(address if "://" in address else f"tcp://{address}")
    except ValueError as exc:
        raise InputError(f"scheduler {address!r}: not an address ({exc})") from None
    return f"{scheme}://{loc}"


def _tcp_reachable(address: str, loc: str) -> None:
    from distributed.comm.addressing import parse_host_port
    try:
        host, port = parse_host_port(loc)
    except ValueError as exc:
        raise InputError(f"scheduler {address}: not HOST:PORT ({exc})") from None
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S):
            pass
    except TimeoutError:
        raise InputError(f"scheduler {address}: no connection within {CONNECT_TIMEOUT_S:.0f} s "
                         "(host unreachable or a firewall drops the packets)") from None
    except ConnectionRefusedError:
        raise InputError(f"scheduler {address}: connection refused (nothing listens on that "
                         "port)") from None
    except OSError as exc:
        raise InputError(f"scheduler {address}: cannot connect ({exc.strerror or exc})") from None


async def _identity(address: str, connection_args: dict[str, Any]) -> Any:
    from distributed.comm import connect
    comm = await connect(address, timeout=HANDSHAKE_TIMEOUT_S, **connection_args)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def check_scheduler(address: str) -> str:
    """The normalised address of a Dask scheduler that answers; else one-line InputError."""
    from distributed.security import Security

    address = normalise_address(address)
    scheme, loc = address.split("://", 1)
    if scheme in ("tcp", "tls"):
        _tcp_reachable(address, loc)
    args = Security().get_connection_args("client")

    async def bounded() -> Any:
        return await asyncio.wait_for(_identity(address, args), HANDSHAKE_TIMEOUT_S)

    try:
        reply = asyncio.run(bounded())
    except (TimeoutError, asyncio.TimeoutError):
        raise InputError(f"scheduler {address}: accepted the connection but did not answer Dask's "
                         f"handshake within {HANDSHAKE_TIMEOUT_S:.0f} s (not a Dask scheduler port? "
                         "the scheduler listens on 8786 by default, its dashboard on 8787)") from None
    except OSError as exc:
        raise InputError(f"scheduler {address}: the connection failed during Dask's handshake "
                         f"({type(exc).__name__}: {exc})".replace("\n", " ")) from None
    except Exception as exc:  # noqa: BLE001 - whatever another protocol's bytes make of Dask's reader
        # e.g. "HTTP/1.1 400" read as the length of a Dask frame: an allocation of exbibytes
        text = ("its reply does not start with a Dask frame header" if isinstance(exc, MemoryError)
                else f"{type(exc).__name__}: {str(exc).replace(chr(10), ' ')[:120]}")
        raise InputError(f"scheduler {address}: answered in another protocol, not Dask's "
                         f"({text})") from None
    kind = reply.get("type") if isinstance(reply, dict) else None
    if kind != "Scheduler":
        what = f"a Dask {kind}" if isinstance(kind, str) else f"something else ({str(reply)[:60]!r})"
        raise InputError(f"scheduler {address}: is {what}, not a Dask scheduler")
    return address


def connect(address: str):
    """A :class:`~dask.distributed.Client` of the checked scheduler at ``address``."""
    from dask.distributed import Client

    address = check_scheduler(address)
    try:
        return Client(address, timeout=HANDSHAKE_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"scheduler {address}: cannot connect ({type(exc).__name__}: "
                         f"{exc})".replace("\n", " ")) from None


def check_workers(client, where: str, wait_s: float = DEFAULT_WORKER_WAIT_S) -> int:
    """The number of workers, once at least one is there and all can run this sweep.

    ``where`` names the cluster in messages (the address, or "local cluster").
    """
    import cloudpickle

    from jsbsim_wake.sweep import probe

    t0 = time.monotonic()
    try:
        client.wait_for_workers(1, timeout=wait_s)
    except (TimeoutError, asyncio.TimeoutError):
        raise InputError(f"{where}: no workers after {wait_s:.0f} s (start `dask worker "
                         f"{where}` on the machines, or use --workers N for a local cluster)") from None
    # by value: a worker without jsbsim_wake can run it (and say so) instead of failing to unpickle
    cloudpickle.register_pickle_by_value(probe)
    try:
        answers = client.run(probe.identity, on_error="return",
                             callback_timeout=max(5.0, wait_s - (time.monotonic() - t0)))
    except (TimeoutError, asyncio.TimeoutError):
        raise InputError(f"{where}: the workers did not answer the version check in time") from None
    finally:
        cloudpickle.unregister_pickle_by_value(probe)
    mine = probe.identity()
    bad: dict[str, str] = {}
    for worker, answer in sorted(answers.items()):
        if isinstance(answer, BaseException):
            bad[worker] = f"failed the version check ({type(answer).__name__}: {answer})"
        else:
            why = probe.mismatch(mine, answer)
            if why is not None:
                bad[worker] = why
    if bad:
        first, why = next(iter(bad.items()))
        raise InputError(f"{where}: {len(bad)} of {len(answers)} workers cannot run this sweep; "
                         f"{first} {why}".replace("\n", " "))
    return len(answers)


def warm_workers(client, batch) -> dict[str, float]:
    """Run :func:`~jsbsim_wake.sweep.tasks.warm_up` of ``batch`` once on every worker, at once.

    Each worker then has its numba kernels loaded (or compiled), JSBSim imported
    and the models read before its first task.  Best effort: a worker lost
    meanwhile is skipped.  Returns worker address -> warm-up wall time (s).
    """
    from dask.distributed import wait

    from jsbsim_wake.sweep.tasks import warm_up

    workers = list(client.scheduler_info(n_workers=-1)["workers"])
    futures = {w: client.submit(warm_up, batch, workers=[w], allow_other_workers=False, pure=False,
                                key=f"jsbsim-wake-warm-up-{i}-{time.time_ns()}")
               for i, w in enumerate(workers)}
    try:
        wait(list(futures.values()), timeout=WARM_UP_TIMEOUT_S)
    except (TimeoutError, asyncio.TimeoutError):
        pass   # e.g. its worker was lost: the task is pinned to it and would wait for ever
    times = {w: f.result() for w, f in futures.items() if f.status == "finished"}
    client.cancel([f for f in futures.values() if f.status != "finished"])
    for f in futures.values():
        f.release()
    return times
