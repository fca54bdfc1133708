"""Sweeps on a hand-started Dask cluster (real `dask scheduler` / `dask worker` processes on
loopback, in temporary folders outside the checkout): a scenario file that carries its own
aircraft folder, recordings that come home, a worker without the package, bad scheduler
addresses, and the exit status of a sweep with a failed run."""

from __future__ import annotations

import http.server
import json
import math
import os
import shutil
import site
import socket
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import jsbsim_wake
from jsbsim_wake.jsbsim_io.loader import project_aircraft_dir
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.sweep import load_sweep, read_table
from jsbsim_wake.sweep.tasks import Batch, execute

PACKAGE_ROOT = Path(jsbsim_wake.__file__).resolve().parents[1]   # holds jsbsim_wake/
#: a one-line error and exit 2 must come within this (the issue's bound)
ONE_LINE_BOUND_S = 30.0

SCENARIO = """\
name = "own-uav"
duration_s = 3.0
aircraft_dir = "models"          # relative to this file, not to the current folder
[origin]
lat_deg = 32.7357
lon_deg = -97.1081
alt_m = 150.0
[coupling]
vortex = "modified_hvm"
weighting = "scaled_1"
rate_terms = 1
[[aircraft]]
name = "lead"
model = "my_uav"
gains = "paper_uav"
role = "leader"
airspeed_mps = 19.8171
[[aircraft]]
name = "wing"
model = "my_uav"
gains = "paper_uav"
role = "trailer"
leader = "lead"
start = [2.0, 1.2, 0.0]
  [[aircraft.script]]
  name = "hold"
  at_s = 0.0
  to = [2.0, 1.2, 0.0]
"""

SWEEP = """\
name = "own-uav-sweep"
scenario = "../scenario/own.toml"
keep = "mcap"
record_rate_hz = 10.0
[grid]
trailer_y_span = [1.0, 1.4]
[[metrics]]
kind = "thrust_change_pct"
after_s = 1.0
[[metrics]]
kind = "max_abs_roll_rad"
"""


def _env(package: bool = True) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if package:
        env["PYTHONPATH"] = str(PACKAGE_ROOT)
    return env


def _cli(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "import sys; from jsbsim_wake.cli import main; "
                             "sys.exit(main(sys.argv[1:]))", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                            env=_env())


def _run_cli(*args: str, cwd: Path, timeout: float = 180.0) -> tuple[int, str, str, float]:
    t0 = time.monotonic()
    proc = _cli(*args, cwd=cwd)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out, err, time.monotonic() - t0


def _comparable(cols: dict) -> dict:
    return {k: ["nan" if isinstance(x, float) and math.isnan(x) else x for x in v]
            for k, v in cols.items() if k != "wall_time_s"}


class Cluster:
    """A `dask scheduler` and its `dask worker` processes, each in its own folder."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.procs: list[subprocess.Popen] = []
        self.address = ""

    def _spawn(self, argv: list[str], folder: Path, env: dict[str, str]) -> subprocess.Popen:
        folder.mkdir(parents=True)
        log = (folder / "log.txt").open("w")
        proc = subprocess.Popen(argv, cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(proc)
        return proc

    def start_scheduler(self) -> str:
        info = self.root / "scheduler.json"
        self._spawn([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", str(info)], self.root / "scheduler", _env())
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if info.exists():
                try:
                    self.address = json.loads(info.read_text())["address"]
                    return self.address
                except (json.JSONDecodeError, KeyError):
                    pass
            time.sleep(0.1)
        raise RuntimeError("the scheduler did not start")

    def start_worker(self, name: str, python: str = sys.executable, package: bool = True) -> None:
        folder = self.root / name
        self._spawn([python, "-m", "dask", "worker", self.address, "--nthreads", "1", "--nworkers", "1",
                     "--no-dashboard", "--local-directory", str(folder / "dask"), "--name", name],
                    folder, _env(package))

    def wait_for_workers(self, n: int) -> None:
        from dask.distributed import Client
        with Client(self.address, timeout=30) as client:
            client.wait_for_workers(n, timeout=90)

    def stop(self) -> None:
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory) -> Iterator[Cluster]:
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.start_scheduler()
        c.start_worker("worker-a")
        c.start_worker("worker-b")
        c.wait_for_workers(2)
        yield c
    finally:
        c.stop()


@pytest.fixture(scope="module")
def own_uav(tmp_path_factory) -> Path:
    """A user folder: scenario/own.toml with aircraft_dir = "models" (the paper UAV copied under
    another model name), and sweep/s.toml naming the scenario by a relative path."""
    root = tmp_path_factory.mktemp("user")
    model = root / "scenario" / "models" / "my_uav"
    shutil.copytree(project_aircraft_dir() / "paper_uav", model)
    (model / "paper_uav.xml").rename(model / "my_uav.xml")
    (root / "scenario" / "own.toml").write_text(SCENARIO)
    (root / "sweep").mkdir()
    (root / "sweep" / "s.toml").write_text(SWEEP)
    (root / "elsewhere").mkdir()      # the client's current folder: neither the sweep's nor the scenario's
    return root


@pytest.fixture(scope="module")
def serial_own(own_uav, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial-own")
    rc, _, err, _ = _run_cli("sweep", str(own_uav / "sweep" / "s.toml"), "--workers", "0",
                             "--out", str(out), "--quiet", cwd=own_uav / "elsewhere")
    assert rc == 0, err
    return out


def test_scenario_file_with_its_own_aircraft_on_a_hand_started_cluster(cluster, own_uav, serial_own,
                                                                       tmp_path):
    out = tmp_path / "out"
    rc, stdout, err, _ = _run_cli("sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler",
                                  cluster.address, "--out", str(out), cwd=own_uav / "elsewhere")
    assert rc == 0, err
    assert "2 workers" in stdout and "runs/s" in stdout
    cols = read_table(out / "results.parquet")
    assert cols["status"] == ["completed", "completed"]
    assert _comparable(cols) == _comparable(read_table(serial_own / "results.parquet"))
    # the recordings are under the client's --out, and nowhere in the workers' folders
    for rel in cols["mcap"]:
        run = load_run(out / rel)
        assert abs(run.topic("wing", AircraftTopic.STATE)["t_s"][-1] - 3.0) < 0.2
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(Path(r).name for r in cols["mcap"])
    assert not list(cluster.root.rglob("*.mcap"))
    # the trailer in the leader's upwash needs less thrust than solo, more so closer in
    assert cols["thrust_change_pct"][0] < cols["thrust_change_pct"][1] < 0


def test_a_run_needs_only_its_task_not_the_users_folder(own_uav, tmp_path):
    spec = load_sweep(str(own_uav / "sweep" / "s.toml"))
    moved = tmp_path / "moved"
    shutil.move(own_uav / "scenario" / "models", moved)
    try:
        result = execute(Batch(spec.kind, spec.runs[:1], spec.metrics, record=True,
                               record_rate_hz=10.0))
    finally:
        shutil.move(moved, own_uav / "scenario" / "models")
    assert result.rows[0]["status"] == "completed", result.rows[0]["error"]
    assert result.recordings[spec.runs[0].key][:8] == b"\x89MCAP0\r\n"


def test_aircraft_dir_resolves_against_the_scenario_file(own_uav, tmp_path):
    """The same sweep loads from any current folder (as `run` does), and a model edit changes
    the runs' keys (no stale rows on resume)."""
    here = os.getcwd()
    try:
        os.chdir(tmp_path)
        spec = load_sweep(str(own_uav / "sweep" / "s.toml"))
    finally:
        os.chdir(here)
    model = own_uav / "scenario" / "models" / "my_uav" / "my_uav.xml"
    text = model.read_text()
    try:
        model.write_text(text + "\n<!-- edited -->\n")
        edited = load_sweep(str(own_uav / "sweep" / "s.toml"))
    finally:
        model.write_text(text)
    assert {r.key for r in spec.runs}.isdisjoint(r.key for r in edited.runs)


# ------------------------------------------------------------------ clusters that cannot run it

def _one_line_exit_2(args: list[str], cwd: Path, *words: str) -> str:
    rc, out, err, wall = _run_cli(*args, cwd=cwd, timeout=ONE_LINE_BOUND_S + 30)
    lines = err.strip().splitlines()
    assert rc == 2, (rc, err)
    assert len(lines) == 1 and "Traceback" not in err, err
    assert wall < ONE_LINE_BOUND_S, wall
    for w in words:
        assert w in lines[0], lines[0]
    assert out == ""
    return lines[0]


def _python_without_the_package(folder: Path) -> str:
    """A virtual environment with every installed package of this one except jsbsim_wake."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(folder)], check=True)
    target = next((folder / "lib").glob("python*/site-packages"))
    for sp in site.getsitepackages():
        for entry in Path(sp).iterdir():
            name = entry.name.lower()
            if "jsbsim_wake" in name or name.endswith(".pth") or (target / entry.name).exists():
                continue
            (target / entry.name).symlink_to(entry)
    python = str(folder / "bin" / "python")
    probe = subprocess.run([python, "-c", "import dask.distributed, jsbsim; import jsbsim_wake"],
                           env=_env(package=False), capture_output=True, text=True, cwd=folder)
    assert "No module named 'jsbsim_wake'" in probe.stderr, probe.stderr
    return python


def test_a_worker_without_the_package_is_one_line_and_exit_2(own_uav, tmp_path):
    c = Cluster(tmp_path / "bad-cluster")
    try:
        c.root.mkdir()
        c.start_scheduler()
        c.start_worker("bare-worker", python=_python_without_the_package(tmp_path / "bare-venv"),
                       package=False)
        c.wait_for_workers(1)
        line = _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", c.address,
                                 "--out", str(tmp_path / "out")], own_uav / "elsewhere",
                                c.address, "1 of 1 workers", "cannot import jsbsim_wake",
                                "No module named 'jsbsim_wake'")
        assert "bare-worker" in line or "tcp://127.0.0.1" in line
        assert c.procs[-1].poll() is None          # the worker is alive, not crashed by a task
        assert not (tmp_path / "out").exists()          # nothing half-written
    finally:
        c.stop()


def test_a_scheduler_without_workers_is_one_line_and_exit_2(own_uav, tmp_path):
    c = Cluster(tmp_path / "lonely")
    try:
        c.root.mkdir()
        c.start_scheduler()
        _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", c.address,
                          "--worker-wait", "3", "--out", str(tmp_path / "out")], own_uav / "elsewhere",
                         c.address, "no workers after 3 s")
    finally:
        c.stop()


class _Server:
    """A loopback TCP server in a thread: ``silent`` accepts and never answers, ``http`` answers
    whatever it is sent with an HTTP 400 response (as web servers do to bytes they cannot parse)."""

    def __init__(self, mode: str) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.mode = mode
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.mode == "http":
                threading.Thread(target=self._http, args=(conn,), daemon=True).start()

    @staticmethod
    def _http(conn: socket.socket) -> None:
        try:
            if conn.recv(65536):
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
        except OSError:
            pass

    def close(self) -> None:
        self.sock.close()
        for c in self.conns:
            c.close()


@pytest.mark.parametrize("mode, words", [
    ("silent", ("did not answer Dask's handshake",)),
    ("http", ("answered in another protocol",)),
])
def test_a_bad_scheduler_port_is_one_line_and_exit_2(mode, words, own_uav, tmp_path):
    server = _Server(mode)
    try:
        address = f"tcp://127.0.0.1:{server.port}"
        _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", address,
                          "--out", str(tmp_path / "out")], own_uav / "elsewhere", address, *words)
    finally:
        server.close()


def test_a_real_http_server_and_a_closed_port_are_one_line_and_exit_2(own_uav, tmp_path):
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        address = f"tcp://127.0.0.1:{httpd.server_address[1]}"
        _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", address,
                          "--out", str(tmp_path / "out")], own_uav / "elsewhere", address)
    finally:
        httpd.shutdown()
        httpd.server_close()
    with socket.socket() as s:                 # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        closed = s.getsockname()[1]
    _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", f"127.0.0.1:{closed}",
                      "--out", str(tmp_path / "out")], own_uav / "elsewhere", "connection refused",
                     f"tcp://127.0.0.1:{closed}")


def test_a_worker_port_is_not_a_scheduler(cluster, own_uav, tmp_path):
    from dask.distributed import Client
    with Client(cluster.address, timeout=30) as client:
        worker = sorted(client.scheduler_info(n_workers=-1)["workers"])[0]
    _one_line_exit_2(["sweep", str(own_uav / "sweep" / "s.toml"), "--scheduler", worker,
                      "--out", str(tmp_path / "out")], own_uav / "elsewhere", worker,
                     "is a Dask Worker, not a Dask scheduler")


# ------------------------------------------------------------------ exit status

def test_a_sweep_with_a_failed_run_exits_1_with_the_table_written(own_uav, tmp_path):
    text = textwrap.dedent("""\
        name = "one-fails"
        scenario = "../scenario/own.toml"
        keep = "mcap"
        record_rate_hz = 5.0
        [set]
        duration_s = 1.5
        [grid]
        trailer_y_span = [1.0, 1.4]
        trailer_z_span = [0.0]
        [[metrics]]
        kind = "max_abs_roll_rad"
        [[plots]]
        x = "trailer_y_span"
        y = "trailer_z_span"
        value = "max_abs_roll_rad"
        """)
    path = own_uav / "sweep" / "fails.toml"
    path.write_text(text)
    spec = load_sweep(str(path))
    out = tmp_path / "out"
    (out / "runs" / f"{spec.runs[1].key}.mcap").mkdir(parents=True)   # that recording cannot be written
    rc, stdout, err, _ = _run_cli("sweep", str(path), "--workers", "0", "--out", str(out),
                                  cwd=own_uav / "elsewhere")
    assert rc == 1, err
    cols = read_table(out / "results.parquet")
    assert cols["status"] == ["completed", "failed"]
    assert "cannot write the recording" in cols["error"][1]
    assert "failed          1 of 2 runs; first: run 1: cannot write the recording" in stdout
    assert err.strip().splitlines()[-1].startswith("jsbsim-wake sweep: 1 of 2 runs failed")
    assert (out / "max_abs_roll_rad.png").stat().st_size > 0
    assert len((out / "results.csv").read_text().splitlines()) == 3


def test_heat_map_grid_marks_failed_cells():
    from jsbsim_wake.sweep.plot import heatmap_grid
    from jsbsim_wake.sweep.spec import PlotSpec
    cols = {"x": [0.0, 1.0, 0.0, 1.0], "y": [0.0, 0.0, 1.0, 1.0], "v": [1.0, math.nan, 3.0, 4.0],
            "status": ["completed", "failed", "diverged", "completed"]}
    xs, ys, mean, diverged, failed = heatmap_grid(PlotSpec("x", "y", "v", "v.png", "v"), cols)
    assert failed.tolist() == [[False, True], [False, False]]
    assert diverged.tolist() == [[False, False], [True, False]]
    assert mean[0, 0] == 1.0 and math.isnan(mean[0, 1]) and math.isnan(mean[1, 0]) and mean[1, 1] == 4.0


def test_worker_identity_and_what_counts_as_another_copy():
    from jsbsim_wake.sweep.probe import identity, mismatch
    mine = identity()
    assert mine["version"] == jsbsim_wake.__version__ and len(mine["source"]) == 64
    assert identity() == mine and mismatch(mine, dict(mine)) is None
    assert "has jsbsim_wake 0.0.1, this client" in mismatch(mine, {**mine, "version": "0.0.1"})
    assert "other source files" in mismatch(mine, {**mine, "source": "0" * 64})
    assert "has JSBSim 1.0.0" in mismatch(mine, {**mine, "jsbsim": "1.0.0"})
    assert mismatch(mine, {"error": "ModuleNotFoundError: No module named 'jsbsim_wake'"}) == \
        "cannot import jsbsim_wake (ModuleNotFoundError: No module named 'jsbsim_wake')"
