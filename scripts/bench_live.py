#!/usr/bin/env python3
"""Benchmark: does a Foxglove client slow the run?  Measured side by side, interleaved.

Usage: ``python scripts/bench_live.py [--scenario refueling] [--duration S] [--repeats N]
[--paced-duration S] [--end-duration S] [--end-speed X] [--end-only] [--json]``

Conditions, each a real ``Runner`` in this process and, where there is one,
a real client in a process of its own (the ``websockets`` package, from the
protocol's specification; see tests/foxglove_ws_client.py):

``off``      no --foxglove;
``idle``     the server, no client;
``stalled``  a client that subscribes to every channel and then never reads
             (its receive queue holds one message and its socket buffer
             4 KiB, so it stops reading and TCP fills up);
``reading``  a client that subscribes to everything and reads it all.

First the engine's side alone: ``LiveSink.update`` per step with a
stalled client and with the server process stopped (SIGSTOP), against
an empty loop, interleaved.  Then two
modes of whole runs.  *Unpaced* (as fast as possible): the stepping loop's wall time
per step; any CPU the live view takes from the engine shows here.
*Paced* at --speed 1 (what ``--foxglove`` does by default): the loop's wall
time against simulated time, the engine process's CPU time per step, and the
messages per second the reading client received.  The loop time is taken from the progress callback (the first to
the last step), so the start-up and shutdown of the sinks are not in it.
On a shared machine the numbers are noisy: compare the ratios of
interleaved repeats (medians), not single runs.

Last, the *end of a run* as a user gets it: ``jsbsim-wake run SCENARIO
--foxglove`` as a subprocess (``--end-duration`` s at ``--end-speed``, 1 by
default; output captured), without a client and with a client that subscribes and never
reads (no keepalive either, so it never gives up by itself): the wall time
until the run process exits and until its captured output ends (the server
process holds it), at most :data:`END_WAIT_S` after the exit.
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

CONDITIONS = ("off", "idle", "stalled", "reading")
#: How long the end-of-run measurement waits for the output to close after the run process exits, s.
END_WAIT_S = 60.0


def client_main(url: str, mode: str) -> int:
    """The client process: subscribe to everything, then read it all or never read; report on stdout."""
    from foxglove_ws_client import Session, connect_when_up, handshake, receive_until_closed, subscribe_all

    deadline = time.monotonic() + 600
    session = Session()
    kwargs: dict = {}
    if mode in ("stalled", "never"):
        # a receive queue of one message and a tiny socket buffer: once they are full, nothing is read
        host, port = url.removeprefix("ws://").rsplit(":", 1)
        sock = _connected(host, int(port), time.monotonic() + 120)
        kwargs = {"sock": sock, "max_queue": 1}
        if mode == "never":
            kwargs["ping_interval"] = None      # nor does it ever time the server out
    with connect_when_up(url, time.monotonic() + 60, **kwargs) as ws:
        handshake(ws, session, {"/tf", "/scene"}, deadline)
        subscriptions = subscribe_all(ws, session)
        print("subscribed", flush=True)
        if mode == "never":
            sys.stdin.readline()          # until the measurement is over
            ws.close_socket()
            return 0
        if mode == "stalled":
            sys.stdin.readline()          # never read until the run is over
            t0 = time.monotonic()
            receive_until_closed(ws, session, subscriptions, time.monotonic() + 30)
            print(json.dumps({"received": session.received, "drain_s": time.monotonic() - t0}), flush=True)
            return 0
        receive_until_closed(ws, session, subscriptions, deadline)
    span = session.last_s - session.first_s
    print(json.dumps({"received": session.received, "span_s": span,
                      "per_s": session.received / span if span > 0 else float("nan")}), flush=True)
    return 0


def _connected(host: str, port: int, deadline_s: float) -> socket.socket:
    """A TCP connection with a 4 KiB receive buffer, retried until the server listens."""
    while True:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        try:
            sock.connect((host, port))
            return sock
        except OSError:
            sock.close()
            if time.monotonic() > deadline_s:
                raise
            time.sleep(0.05)


def end_of_run(scenario: str, duration_s: float, speed: float, condition: str) -> dict:
    """``jsbsim-wake run`` as a subprocess, served live, with no client or one that never reads (see above)."""
    import threading

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    t0 = time.monotonic()
    run = subprocess.Popen([sys.executable, "-m", "jsbsim_wake", "run", scenario, "--duration", str(duration_s),
                            "--speed", str(speed), "--no-record", "--foxglove", f"127.0.0.1:{port}"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    ended: dict[str, float] = {}

    def drain(name: str, stream) -> None:
        stream.read()
        ended[name] = time.monotonic()

    readers = [threading.Thread(target=drain, args=(n, getattr(run, n)), daemon=True) for n in ("stdout", "stderr")]
    for reader in readers:
        reader.start()
    client = None
    if condition == "stalled":
        client = subprocess.Popen([sys.executable, __file__, "--client", f"ws://127.0.0.1:{port}", "--mode", "never"],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        assert client.stdout.readline().strip() == "subscribed"
    code = run.wait()
    exited_s = time.monotonic()
    for reader in readers:
        reader.join(max(0.0, exited_s + END_WAIT_S - time.monotonic()))
    closed_s = max(ended.values()) if len(ended) == 2 else None
    if client is not None:
        client.stdin.write("\n")
        client.stdin.flush()
        client.wait(timeout=60)
    for reader in readers:
        reader.join(60)
    return {"condition": condition, "exit_status": code, "run_exit_s": exited_s - t0,
            "output_closed_s": None if closed_s is None else closed_s - t0,
            "output_after_exit_s": None if closed_s is None else closed_s - exited_s,
            "output_closed_when_client_closed_s": max(ended.values()) - t0 if closed_s is None else None}


def one_run(scenario, duration_s: float, condition: str, speed: float | None) -> dict:
    from jsbsim_wake.live.config import parse_live
    from jsbsim_wake.sim.run import Runner, RunOptions

    live = None if condition == "off" else parse_live("127.0.0.1:0")
    runner = Runner(scenario, RunOptions(duration_s=duration_s, out_path=None, speed=speed, live=live))
    client = None
    if condition in ("stalled", "reading"):
        client = subprocess.Popen([sys.executable, __file__, "--client", runner.live_url, "--mode", condition],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        assert client.stdout.readline().strip() == "subscribed"
    marks: list[tuple[float, float, float]] = []
    summary = runner.run(progress=lambda t, total: marks.append((time.perf_counter(), time.process_time(), t)))
    assert summary.ok, summary.reason
    (w0, c0, t0), (w1, c1, t1) = marks[0], marks[-1]
    steps = round((t1 - t0) / scenario.dt_s)
    out = {"condition": condition, "loop_s": w1 - w0, "sim_s": t1 - t0, "us_per_step": 1e6 * (w1 - w0) / steps,
           "cpu_us_per_step": 1e6 * (c1 - c0) / steps, "live": summary.live.text() if summary.live else None}
    if client is not None:
        if condition == "stalled":
            client.stdin.write("\n")
            client.stdin.flush()
        out["client"] = json.loads(client.stdout.readline())
        client.wait(timeout=60)
    return out


def sink_costs(repeats: int, updates: int = 12000) -> dict:
    """Engine-side cost of ``LiveSink.update`` (us per step), interleaved: with a stalled client and with the
    server process stopped; the telemetry shape of the refueling scenario.  (The steps come far faster than
    real time, so most blocks take the drop path: the pipe is full.)"""
    import os
    import signal

    from jsbsim_wake.live.config import parse_live
    from jsbsim_wake.live.sink import LiveSink
    from jsbsim_wake.record import RunMetadata
    from jsbsim_wake.telemetry import Telemetry

    tel = Telemetry(("tanker", "receiver"), ("leader", "trailer"), (-1, 0), 0.63, -2.0, 7620.0, 300.0)
    tel.aircraft[:] = 0.5
    tel.pairs[:] = 0.5
    tel.filaments_ned_m[:] = 1.0
    meta = RunMetadata("bench", "", "", spans_m={"tanker": 28.9, "receiver": 9.96})
    sink = LiveSink.open(parse_live("127.0.0.1:0"), telemetry=tel, metadata=meta, dt_s=1 / 120)
    client = subprocess.Popen([sys.executable, __file__, "--client", sink.url, "--mode", "stalled"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert client.stdout.readline().strip() == "subscribed"
    step = [0]

    def loop(update) -> float:
        t0 = time.perf_counter()
        for _ in range(updates):
            tel.aircraft[:, 0] = step[0] / 120
            step[0] += 1
            update(tel)
        return 1e6 * (time.perf_counter() - t0) / updates

    def stopped(t) -> None:
        sink.update(t)

    results: dict[str, list[float]] = {"live, stalled client": [], "live, server stopped": [], "nothing": []}
    for _ in range(repeats):
        results["live, stalled client"].append(loop(sink.update))
        os.kill(sink._process.pid, signal.SIGSTOP)
        try:
            results["live, server stopped"].append(loop(stopped))
        finally:
            os.kill(sink._process.pid, signal.SIGCONT)
        results["nothing"].append(loop(lambda t: None))
    stats = sink.close()
    client.stdin.write("\n")
    client.stdin.flush()
    client.wait(timeout=60)
    return {"updates_per_repeat": updates, "repeats": repeats,
            "median_us_per_step": {k: statistics.median(v) for k, v in results.items()},
            "min_us_per_step": {k: min(v) for k, v in results.items()}, "stats": stats.text()}


def end_of_runs(args: argparse.Namespace) -> dict:
    runs = ([end_of_run(args.scenario, args.end_duration, args.end_speed, c) for c in ("idle", "stalled")]
            if args.end_duration else [])
    return {"duration_s": args.end_duration, "speed": args.end_speed, "runs": runs}


def run(args: argparse.Namespace) -> dict:
    from jsbsim_wake.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    sink = sink_costs(args.repeats)
    one_run(scenario, 1.0, "idle", None)    # warm-up: numba caches, JSBSim files
    unpaced: dict[str, list[dict]] = {c: [] for c in CONDITIONS}
    for r in range(args.repeats):
        order = CONDITIONS[r % len(CONDITIONS):] + CONDITIONS[:r % len(CONDITIONS)]
        for condition in order:
            unpaced[condition].append(one_run(scenario, args.duration, condition, None))
    med = {c: statistics.median(x["us_per_step"] for x in runs) for c, runs in unpaced.items()}
    cpu = {c: statistics.median(x["cpu_us_per_step"] for x in runs) for c, runs in unpaced.items()}
    # noise on a shared machine only adds time: the fastest repeat estimates the intrinsic cost
    best = {c: min(x["us_per_step"] for x in runs) for c, runs in unpaced.items()}
    best_cpu = {c: min(x["cpu_us_per_step"] for x in runs) for c, runs in unpaced.items()}
    paced = {c: one_run(scenario, args.paced_duration, c, 1.0) for c in ("off", "stalled", "reading")}
    return {
        "end_of_run": end_of_runs(args),
        "scenario": args.scenario,
        "sink": sink,
        "unpaced": {"duration_s": args.duration, "repeats": args.repeats,
                    "median_us_per_step": med,
                    "ratio_to_off": {c: med[c] / med["off"] for c in CONDITIONS},
                    "stalled_to_idle": med["stalled"] / med["idle"],
                    "stalled_to_reading": med["stalled"] / med["reading"],
                    "median_cpu_us_per_step": cpu,
                    "cpu_ratio_to_off": {c: cpu[c] / cpu["off"] for c in CONDITIONS},
                    "min_us_per_step": best, "min_ratio_to_off": {c: best[c] / best["off"] for c in CONDITIONS},
                    "min_stalled_to_idle": best["stalled"] / best["idle"],
                    "min_stalled_to_reading": best["stalled"] / best["reading"],
                    "min_cpu_us_per_step": best_cpu,
                    "min_cpu_ratio_to_off": {c: best_cpu[c] / best_cpu["off"] for c in CONDITIONS},
                    "runs": unpaced},
        "paced": {"speed": 1.0, "duration_s": args.paced_duration,
                  "loop_over_sim_time": {c: p["loop_s"] / p["sim_s"] for c, p in paced.items()},
                  "cpu_us_per_step": {c: p["cpu_us_per_step"] for c, p in paced.items()},
                  "reading_client_msgs_per_s": paced["reading"]["client"]["per_s"],
                  "runs": paced},
    }


def report(r: dict) -> None:
    if "unpaced" in r:
        report_costs(r)
    e = r["end_of_run"]
    if e["runs"]:
        print(f"end of a run: `jsbsim-wake run {r['scenario']} --duration {e['duration_s']:g} --speed {e['speed']:g} "
              f"--foxglove` as a "
              f"subprocess, output captured (wall s from the start)")
        for x in e["runs"]:
            if x["output_closed_s"] is not None:
                closed = f"output closed {x['output_closed_s']:6.1f} ({x['output_after_exit_s']:.2f} after the exit)"
            else:
                closed = (f"output still open {END_WAIT_S:g} s after the exit; closed "
                          f"{x['output_closed_when_client_closed_s']:.1f} once the client went away")
            print(f"  {x['condition']:<8} run exited {x['run_exit_s']:6.1f} (status {x['exit_status']}), {closed}")


def report_costs(r: dict) -> None:
    u, p, k = r["unpaced"], r["paced"], r["sink"]
    print(f"engine side, per step ({k['repeats']} interleaved repeats of {k['updates_per_repeat']} steps; "
          f"the loop's own overhead is 'nothing'): median / fastest us")
    for name in k["median_us_per_step"]:
        print(f"  {name:<22} {k['median_us_per_step'][name]:7.2f} / {k['min_us_per_step'][name]:7.2f}")
    print(f"  ({k['stats']})")
    print(f"scenario {r['scenario']!r}; unpaced {u['duration_s']:g} s x {u['repeats']} interleaved repeats (median)")
    for c in CONDITIONS:
        print(f"  {c:<8} wall {u['median_us_per_step'][c]:8.1f} us/step  x{u['ratio_to_off'][c]:.3f} of off   "
              f"engine CPU {u['median_cpu_us_per_step'][c]:8.1f} us/step  x{u['cpu_ratio_to_off'][c]:.3f}")
    print(f"  stalled / idle    {u['stalled_to_idle']:.3f}   stalled / reading {u['stalled_to_reading']:.3f}")
    print("  fastest repeat (noise only adds time):")
    for c in CONDITIONS:
        print(f"  {c:<8} wall {u['min_us_per_step'][c]:8.1f} us/step  x{u['min_ratio_to_off'][c]:.3f} of off   "
              f"engine CPU {u['min_cpu_us_per_step'][c]:8.1f} us/step  x{u['min_cpu_ratio_to_off'][c]:.3f}")
    print(f"  stalled / idle    {u['min_stalled_to_idle']:.3f}   stalled / reading {u['min_stalled_to_reading']:.3f}")
    for c in CONDITIONS[1:]:
        last = u["runs"][c][-1]
        extra = f"; client {last['client']}" if "client" in last else ""
        print(f"    last {c}: {last['live']}{extra}")
    print(f"paced at speed 1 for {p['duration_s']:g} s: loop wall time / simulated time, engine CPU per step")
    for c, v in p["loop_over_sim_time"].items():
        run_ = p["runs"][c]
        extra = f"; client {run_['client']}" if "client" in run_ else ""
        print(f"  {c:<8} {v:.4f}  {p['cpu_us_per_step'][c]:7.1f} us/step   {run_['live'] or ''}{extra}")
    print(f"  the reading client received {p['reading_client_msgs_per_s']:.0f} messages/s")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="refueling")
    p.add_argument("--duration", type=float, default=30.0, help="simulated s per unpaced run")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--paced-duration", type=float, default=10.0, help="simulated s per paced run")
    p.add_argument("--end-duration", type=float, default=25.0,
                   help="simulated s of the end-of-run measurement (0: skip it)")
    p.add_argument("--end-speed", type=float, default=1.0, help="--speed of the end-of-run measurement")
    p.add_argument("--end-only", action="store_true", help="only the end-of-run measurement")
    p.add_argument("--json", action="store_true")
    p.add_argument("--client", metavar="URL", help=argparse.SUPPRESS)
    p.add_argument("--mode", choices=("stalled", "never", "reading"), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.client:
        return client_main(args.client, args.mode)
    r = ({"scenario": args.scenario, "end_of_run": end_of_runs(args)} if args.end_only else run(args))
    if args.json:
        print(json.dumps(r, indent=2))
    else:
        report(r)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
