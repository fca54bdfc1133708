"""Fly every bundled scenario on two versions of the code and compare their recordings bit for bit.

    python scripts/compare_runs.py BEFORE AFTER [--duration 20] [--scenarios formation,...] [--variants]

BEFORE and AFTER are git revisions of this repository (checked out into
temporary worktrees) or paths of source trees.  Each scenario is flown with
``python -m jsbsim_wake run SCENARIO --duration S --out FILE`` by each tree,
in a numba cache of its own (a cache shared between trees could serve one
tree's compiled kernels to the other), and the two files' data topics
(``/aircraft/<name>/state``, ``wake``, ``autopilot``) are compared message by
message: every byte but the header's stamp (bytes 4-11 of a CDR message: the
wall-clock start time plus the simulation time), which differs from run to
run.  The script phase events are compared by text.  With ``--variants``,
``refueling`` is also flown in JSBSim's own turbulence, in the shared field
and in a crosswind (seeded).

Prints one line per scenario and exits 1 if any data topic differs.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from mcap.reader import make_reader

REPO = Path(__file__).resolve().parents[1]
#: every bundled scenario (the files of jsbsim_wake/scenarios)
SCENARIOS = tuple(sorted(p.stem for p in (REPO / "jsbsim_wake" / "scenarios").glob("*.toml")))
#: Bytes of a CDR data message that hold its stamp (after the 4-byte encapsulation header).
STAMP = slice(4, 12)
VARIANTS = {
    "refueling+jsbsim-turbulence": 'turbulence = "milspec"\nturbulence_severity = 3\n'
                                   'turbulence_wind_20ft_mps = 15.0\nseed = 7\n',
    "refueling+shared-field": 'turbulence_field = "shared"\nturbulence_severity = 3\n'
                              'turbulence_wind_20ft_mps = 15.0\nseed = 7\n',
}
CROSSWIND = ("refueling+crosswind", "wind_ned_mps = [-12.0, 9.0, 0.0]")


def _tree(spec: str, tmp: Path) -> Path:
    path = Path(spec)
    if path.is_dir():
        return path.resolve()
    out = tmp / f"tree-{spec.replace('/', '_')}"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(out), spec], check=True)
    return out


def _scenario_files(tmp: Path, variants: bool) -> dict[str, str]:
    """Scenario name -> what to pass to ``run`` (a bundled name or a TOML path)."""
    out = {name: name for name in SCENARIOS}
    if variants:
        base = (REPO / "jsbsim_wake" / "scenarios" / "refueling.toml").read_text()
        for name, extra in VARIANTS.items():
            p = tmp / f"{name}.toml"
            p.write_text(base.replace("[atmosphere]\n", "[atmosphere]\n" + extra, 1)
                         .replace('turbulence = "none"\n', "", 1 if "milspec" in extra else 0))
            out[name] = str(p)
        name, line = CROSSWIND
        p = tmp / f"{name}.toml"
        p.write_text(base.replace("wind_ned_mps = [0.0, 0.0, 0.0]", line, 1))
        out[name] = str(p)
    return out


def _fly(tree: Path, scenario: str, out: Path, duration_s: float, cache: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(cache)}
    p = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", scenario, "--duration", str(duration_s),
                        "--out", str(out), "--quiet"], env=env, capture_output=True, text=True, cwd=tree)
    return f"rc {p.returncode}" + (f": {p.stderr.strip().splitlines()[-1]}" if p.returncode and p.stderr else "")


def _data_messages(path: Path) -> tuple[dict[str, list[bytes]], list[str]]:
    topics: dict[str, list[bytes]] = {}
    events: list[str] = []
    with open(path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            t = channel.topic
            if t.startswith("/aircraft/") and t.rsplit("/", 1)[-1] in ("state", "wake", "autopilot"):
                body = message.data
                topics.setdefault(t, []).append(body[:STAMP.start] + body[STAMP.stop:])
            elif t == "/events":
                events.append(message.data.decode(errors="replace").split('"message":', 1)[-1])
    return topics, events


def compare(a: Path, b: Path) -> str:
    """'' when the data topics are identical, else what differs first."""
    ta, ea = _data_messages(a)
    tb, eb = _data_messages(b)
    if set(ta) != set(tb):
        return f"topics differ: {sorted(set(ta) ^ set(tb))}"
    for topic in sorted(ta):
        ma, mb = ta[topic], tb[topic]
        if len(ma) != len(mb):
            return f"{topic}: {len(ma)} against {len(mb)} messages"
        for i, (x, y) in enumerate(zip(ma, mb)):
            if x != y:
                return f"{topic}: message {i} differs"
    if ea != eb:
        return "events differ"
    return ""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--variants", action="store_true", help="also turbulence (JSBSim's, shared) and a crosswind")
    args = ap.parse_args(argv)
    failed = 0
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        trees = [_tree(args.before, tmp), _tree(args.after, tmp)]
        scenarios = {k: v for k, v in _scenario_files(tmp, args.variants).items()
                     if k in args.scenarios.split(",") or k not in SCENARIOS}
        try:
            for name, spec in scenarios.items():
                files = [tmp / f"{name}-{i}.mcap" for i in range(2)]
                status = [_fly(t, spec, f, args.duration, tmp / f"cache-{i}")
                          for i, (t, f) in enumerate(zip(trees, files))]
                if any(s != "rc 0" for s in status):
                    print(f"{name:<30} not flown: before {status[0]}, after {status[1]}")
                    failed += 1
                    continue
                diff = compare(*files)
                counts = sum(len(v) for v in _data_messages(files[0])[0].values())
                print(f"{name:<30} {'identical' if not diff else 'DIFFERS: ' + diff} ({counts} data messages)")
                failed += bool(diff)
        finally:
            for t in trees:
                if str(t).startswith(str(tmp)):
                    subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(t)], check=False)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
