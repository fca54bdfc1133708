"""The scenario's mean wind reaches the aircraft (issue 20): ground speed = airspeed + wind, in every mode.

Two F-16s at 25,000 ft, 150 m/s true airspeed, heading north; the wing 60 m
behind and 18 m (two spans) right of the lead, out of the strongest downwash.
Every check is a closed form of the kinematics of a uniform wind W (the
velocity of the air over the ground, NED):

* the air-relative velocity is v_air = v_ground - W - (wake) - (turbulence),
  JSBSim's own rule (vAeroUVW = vUVW - Tl2b * TotalWindNED);
* in a 20 m/s headwind the ground speed is TAS - 20 = 130 m/s;
* the mean wind stays in ``atmosphere/wind-*-fps`` at every step.

Tolerances, in physical units:

* ``CLOSURE_TOL_MPS`` = 1e-3 m/s for the kinematic identity.  JSBSim's
  reported air data (true airspeed, alpha, beta), attitude and ground
  velocity close it to 2.5e-8 m/s in every mode here (measured; the
  recorded values are the same doubles).  The bug it catches is the whole
  wind, 15-20 m/s.
* ``FLOWN_TOL_MPS`` = 0.05 m/s for ground speed and airspeed as flown: the
  trim holds to 0.001 m/s over 3 s (JSBSim's trim tolerance on udot,
  1e-3 ft/s^2), the autopilots move the wing in the lead's wake by
  0.02-0.03 m/s (measured 129.977-130.008 m/s over the ground).

Every mode: straight and path wake; turbulence none, JSBSim's own
(``milspec``) and the shared field; the command line (a recorded MCAP
file), a ``Session``, an environment reset (a second episode on pooled
FDMs) and a ``StepLoop`` on an ``FdmPool`` whose FDMs flew another wind before.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import jsbsim_wake as jw
from jsbsim_wake.jsbsim_io.pool import FdmPool
from jsbsim_wake.physics.frames import R_b_from_ned
from jsbsim_wake.physics.turbulence.milspec import Spectrum, milspec_intensity
from jsbsim_wake.record import load_run
from jsbsim_wake.record.topics import AircraftTopic
from jsbsim_wake.scenario import parse_scenario
from jsbsim_wake.sim.loop import StepLoop
from jsbsim_wake.sim.run_summary import RunOptions
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.telemetry import AC
from jsbsim_wake.units import M_PER_FT

V_TAS_MPS = 150.0
ALT_M = 7620.0                       # 25,000 ft
HEADWIND = (-20.0, 0.0, 0.0)         # from the north: ground speed 130 m/s heading north
FROM_323 = (-12.0, 9.0, 0.0)         # 15 m/s from 323 deg
CLOSURE_TOL_MPS = 1e-3
FLOWN_TOL_MPS = 0.05
SEVERITY = 3                         # MIL-F-8785C Fig. 7 curve 3: sigma 0.82 m/s at 25 kft
SIGMA_MPS = milspec_intensity(ALT_M, SEVERITY, 15.0, Spectrum.DRYDEN).sigma_mps[0]

TURBULENCE = {
    "none": 'turbulence = "none"\n',
    "jsbsim": f'turbulence = "milspec"\nturbulence_severity = {SEVERITY}\n'
              'turbulence_wind_20ft_mps = 15.0\nseed = 11\n',
    "shared": f'turbulence_field = "shared"\nturbulence_severity = {SEVERITY}\n'
              'turbulence_wind_20ft_mps = 15.0\nseed = 11\n',
}


def scenario_text(wind, *, wake: str = "straight", turbulence: str = "none", duration_s: float = 3.0,
                  offset=(60.0, 18.0, 0.0), heading_deg: float = 0.0) -> str:
    x, y, z = offset
    return f"""
name = "f16-wind"
duration_s = {duration_s}
dt_s = 0.008333333333333333
wake = "{wake}"
[origin]
lat_deg = 36.0
lon_deg = -115.0
alt_m = {ALT_M}
[coupling]
vortex = "modified_hvm"
weighting = "scaled_1"
rate_terms = 1
[atmosphere]
wind_ned_mps = [{wind[0]}, {wind[1]}, {wind[2]}]
{TURBULENCE[turbulence]}
[[aircraft]]
name = "lead"
model = "f16"
role = "leader"
airspeed_mps = {V_TAS_MPS}
heading_deg = {heading_deg}
[[aircraft]]
name = "wing"
model = "f16"
role = "trailer"
leader = "lead"
unit = "m"
start = [{x}, {y}, {z}]
  [[aircraft.script]]
  name = "hold"
  at_s = 0.0
  to = [{x}, {y}, {z}]
"""


def scenario(wind, **kw):
    text = scenario_text(wind, **kw)
    return parse_scenario(tomllib.loads(text), name="f16-wind", source_text=text)


@dataclass
class Track:
    """One aircraft's per-step record (n steps), SI, NED."""

    t_s: np.ndarray
    position_m: np.ndarray           # (n, 3) from the VL origin
    v_ground_mps: np.ndarray         # (n, 3)
    v_air_mps: np.ndarray            # (n, 3) from the true airspeed, alpha, beta and the attitude
    tas_mps: np.ndarray              # (n,)
    wake_mps: np.ndarray             # (n, 3) the wake's effective wind computed at this step
    turbulence_mps: np.ndarray       # (n, 3) the shared field's (NaN otherwise)
    mean_wind_mps: np.ndarray | None = None    # (n, 3) atmosphere/wind-*-fps, read from the FDM
    total_wind_mps: np.ndarray | None = None   # (n, 3) atmosphere/total-wind-*-fps
    wind_psi_rad: np.ndarray | None = None     # (n,) atmosphere/psiw-rad


def air_velocity_ned(tas, alpha, beta, phi, theta, psi) -> np.ndarray:
    """v_air in NED from JSBSim's airspeed, wind angles and attitude, (n, 3)."""
    out = np.empty((tas.size, 3))
    for k in range(tas.size):
        ca, sa, cb, sb = math.cos(alpha[k]), math.sin(alpha[k]), math.cos(beta[k]), math.sin(beta[k])
        v_b = tas[k] * np.array([ca * cb, sb, sa * cb])
        out[k] = R_b_from_ned(phi[k], theta[k], psi[k]).T @ v_b
    return out


def _fdm_winds(fdm) -> tuple[list[float], list[float], float]:
    mean = [fdm[f"atmosphere/wind-{c}-fps"] * M_PER_FT for c in ("north", "east", "down")]
    total = [fdm[f"atmosphere/total-wind-{c}-fps"] * M_PER_FT for c in ("north", "east", "down")]
    return mean, total, fdm["atmosphere/psiw-rad"]


def wind_direction_rad(wind) -> float:
    """The direction W blows towards, JSBSim's psiw in [0, 2 pi) (0 without a horizontal wind)."""
    return math.atan2(wind[1], wind[0]) % (2.0 * math.pi) if (wind[0] or wind[1]) else 0.0


class Recorder:
    """Per-step rows of a running StepLoop (telemetry and the FDMs' wind properties)."""

    def __init__(self, loop: StepLoop) -> None:
        self.loop = loop
        self.rows: list[np.ndarray] = []
        self.mean: list[list[list[float]]] = []
        self.total: list[list[list[float]]] = []
        self.psi: list[list[float]] = []

    def sample(self) -> None:
        self.rows.append(self.loop.sim.telemetry.aircraft.copy())
        winds = [_fdm_winds(v.fdm) for v in self.loop.sim.vehicles]
        self.mean.append([w[0] for w in winds])
        self.total.append([w[1] for w in winds])
        self.psi.append([w[2] for w in winds])

    def tracks(self) -> dict[str, Track]:
        rows = np.array(self.rows)
        mean, total, psi = np.array(self.mean), np.array(self.total), np.array(self.psi)
        out = {}
        for i, name in enumerate(self.loop.sim.telemetry.names):
            r = rows[:, i]
            out[name] = Track(
                t_s=r[:, AC.T_S], position_m=r[:, AC.N_M:AC.D_M + 1],
                v_ground_mps=r[:, AC.VN_MPS:AC.VD_MPS + 1],
                v_air_mps=air_velocity_ned(r[:, AC.VTAS_MPS], r[:, AC.ALPHA_RAD], r[:, AC.BETA_RAD],
                                           r[:, AC.PHI_RAD], r[:, AC.THETA_RAD], r[:, AC.PSI_RAD]),
                tas_mps=r[:, AC.VTAS_MPS], wake_mps=r[:, AC.WIND_N_MPS:AC.WIND_D_MPS + 1],
                turbulence_mps=r[:, AC.TURBULENCE_N_MPS:AC.TURBULENCE_D_MPS + 1],
                mean_wind_mps=mean[:, i], total_wind_mps=total[:, i], wind_psi_rad=psi[:, i])
        return out


def fly_loop(loop: StepLoop) -> dict[str, Track]:
    rec = Recorder(loop)
    assert loop.start(), loop.reason
    rec.sample()
    while not loop.done:
        loop.act()
        if not loop.done:
            rec.sample()
    assert loop.ok, loop.reason
    return rec.tracks()


def fly_cli(path: Path, tmp_path: Path) -> dict[str, Track]:
    out = tmp_path / "run.mcap"
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", str(path), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    run = load_run(out)
    tracks = {}
    for name in ("lead", "wing"):
        s, w = run.topic(name, AircraftTopic.STATE), run.topic(name, AircraftTopic.WAKE)
        tracks[name] = Track(
            t_s=s["t_s"], position_m=np.stack([s["n_m"], s["e_m"], s["d_m"]], axis=1),
            v_ground_mps=np.stack([s["vn_mps"], s["ve_mps"], s["vd_mps"]], axis=1),
            v_air_mps=air_velocity_ned(s["vtas_mps"], s["alpha_rad"], s["beta_rad"], s["phi_rad"],
                                       s["theta_rad"], s["psi_rad"]),
            tas_mps=s["vtas_mps"],
            wake_mps=np.stack([w["wind_n_mps"], w["wind_e_mps"], w["wind_d_mps"]], axis=1),
            turbulence_mps=np.stack([w["turbulence_n_mps"], w["turbulence_e_mps"], w["turbulence_d_mps"]],
                                    axis=1))
    return tracks


def fly(entry: str, wind, tmp_path: Path, **kw) -> dict[str, Track]:
    """Fly the scenario through one entry point; per-step tracks of both aircraft."""
    sc = scenario(wind, **kw)
    if entry == "cli":
        path = tmp_path / "f16-wind.toml"
        path.write_text(scenario_text(wind, **kw))
        return fly_cli(path, tmp_path)
    if entry == "session":
        s = jw.Session(sc)
        s.reset()
        rec = Recorder(s.loop)
        rec.sample()
        while not s.done:
            s.step()
            if not s.done:
                rec.sample()
        assert s.reason == "completed", s.reason
        s.close()
        return rec.tracks()
    if entry == "env":
        pytest.importorskip("gymnasium")
        from jsbsim_wake.rl import StationKeepingEnv
        env = StationKeepingEnv(scenario=sc, residual=True, agent_hz=30.0)   # 30 samples a second
        env.reset(seed=1)
        for _ in range(10):                      # a first episode, cut short by the reset below
            env.step(np.zeros(4, dtype=np.float32))
        env.reset(seed=2)                        # the second episode flies the first one's FDMs
        pool = env.flight.session.fdm_pool
        assert (pool.loaded, pool.reused) == (2, 2)
        rec = Recorder(env.flight.session.loop)
        rec.sample()
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(np.zeros(4, dtype=np.float32))
            done = terminated or truncated
            if not done:
                rec.sample()
        assert truncated and env.flight.session.loop.reason == "completed", env.flight.session.loop.reason
        env.close()
        return rec.tracks()
    if entry == "pool":
        pool = FdmPool()
        # the FDMs first fly the opposite wind, then this scenario on the reset FDMs
        other = scenario(tuple(-w for w in wind), **{**kw, "duration_s": 1.0})
        # no solo runs (they would fly the pool's FDMs again): this counts the runs' own loads
        fly_loop(StepLoop(other, RunOptions(fdm_pool=pool, solo=SoloMode.CONSTANT)))
        tracks = fly_loop(StepLoop(sc, RunOptions(fdm_pool=pool, solo=SoloMode.CONSTANT)))
        assert (pool.loaded, pool.reused) == (2, 2)
        return tracks
    raise ValueError(entry)


def closure_residual(tr: Track, wind) -> np.ndarray:
    """v_ground - v_air - W - wake - shared turbulence, (n, 3), m/s.

    The wake and the shared field's wind of step k are written into JSBSim's
    gust channel for the run() that makes step k + 1; step 0 follows the solo
    step, flown with no wake.
    """
    gust = np.zeros_like(tr.wake_mps)
    gust[1:] = tr.wake_mps[:-1]
    turb = np.nan_to_num(tr.turbulence_mps)
    gust[1:] += turb[:-1]
    return tr.v_ground_mps - tr.v_air_mps - np.asarray(wind) - gust


ENTRIES = ("cli", "session", "env", "pool")
MODES = [(w, t) for w in ("straight", "path") for t in ("none", "jsbsim", "shared")]


@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("wake, turbulence", MODES)
def test_ground_velocity_is_air_velocity_plus_the_wind(entry, wake, turbulence, tmp_path):
    """15 m/s from 323 deg: v_ground - v_air = W (+ wake, + turbulence) at every step, for both aircraft."""
    tracks = fly(entry, FROM_323, tmp_path, wake=wake, turbulence=turbulence)
    W = np.array(FROM_323)
    every_step = entry != "env"              # the environment is sampled once per agent step (30 Hz)
    for name, tr in tracks.items():
        assert tr.t_s.size >= (300 if every_step else 80) and tr.t_s[-1] > 2.9
        if tr.mean_wind_mps is not None:     # in process: the wind is in JSBSim at every step
            np.testing.assert_allclose(tr.mean_wind_mps, np.broadcast_to(W, tr.mean_wind_mps.shape),
                                       rtol=0, atol=1e-9)
            # the direction JSBSim's own turbulence is oriented by is the wind's
            np.testing.assert_allclose(tr.wind_psi_rad, wind_direction_rad(W), rtol=0, atol=1e-12)
            # what JSBSim adds up (mean wind + gust channel + its own turbulence) closes the velocities
            r = tr.v_ground_mps - tr.v_air_mps - tr.total_wind_mps
            assert np.abs(r).max() < CLOSURE_TOL_MPS, (name, np.abs(r).max())
        if not every_step:
            continue
        r = closure_residual(tr, W)
        print(f"{entry} {wake} {turbulence} {name}: max |v_ground - v_air - W - gust| "
              f"{np.linalg.norm(r, axis=1).max():.4f} m/s, max | |v_ground - W| - TAS | "
              f"{np.abs(np.linalg.norm(tr.v_ground_mps - W, axis=1) - tr.tas_mps).max():.4f} m/s")
        if turbulence == "jsbsim":
            # JSBSim's own turbulence is not recorded: what is left is that turbulence itself
            assert np.abs(r).max() < 5.0 * SIGMA_MPS, (name, np.abs(r).max())
            assert np.abs(r.mean(axis=0)).max() < 2.0 * SIGMA_MPS, (name, r.mean(axis=0))
        else:
            assert np.linalg.norm(r, axis=1).max() < CLOSURE_TOL_MPS, (name, np.abs(r).max())
    lead = tracks["lead"]
    if turbulence == "none":            # the lead feels no wake: |v_ground - W| is its airspeed
        err = np.abs(np.linalg.norm(lead.v_ground_mps - W, axis=1) - lead.tas_mps)
        assert err.max() < CLOSURE_TOL_MPS, err.max()
        assert np.abs(lead.tas_mps - V_TAS_MPS).max() < FLOWN_TOL_MPS


@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("wake", ["straight", "path"])
def test_a_20_mps_headwind_takes_20_mps_off_the_ground_speed(entry, wake, tmp_path):
    """Heading north at 150 m/s TAS in a 20 m/s north wind: 130 m/s over the ground at every step."""
    tracks = fly(entry, HEADWIND, tmp_path, wake=wake)
    for name, tr in tracks.items():
        gs = np.linalg.norm(tr.v_ground_mps, axis=1)
        print(f"{entry} {wake} {name}: ground speed {gs.min():.3f}-{gs.max():.3f} m/s, "
              f"TAS {tr.tas_mps.min():.3f}-{tr.tas_mps.max():.3f} m/s")
        assert np.abs(gs - (V_TAS_MPS + HEADWIND[0])).max() < FLOWN_TOL_MPS, (name, gs.min(), gs.max())
    lead = tracks["lead"]
    assert np.abs(lead.tas_mps - V_TAS_MPS).max() < FLOWN_TOL_MPS


def distance_to_air_path_m(trailer: Track, leader: Track, wind, after_s: float = 1.0) -> np.ndarray:
    """Distance of the trailer from the leader's path through the air mass, per step (t >= after_s), m.

    In the air mass (coordinates p - W t) the leader's past positions form its
    air path; the air the trailer meets is the air the leader flew through
    when the trailer lies on it.
    """
    W = np.asarray(wind)
    path = leader.position_m - leader.t_s[:, None] * W            # (n, 3)
    seg = np.diff(path, axis=0)
    seg_len2 = np.einsum("ij,ij->i", seg, seg)
    out = []
    for k in np.nonzero(trailer.t_s >= after_s)[0]:
        q = trailer.position_m[k] - trailer.t_s[k] * W
        u = np.clip(np.einsum("ij,ij->i", q - path[:-1], seg) / seg_len2, 0.0, 1.0)
        d = np.linalg.norm(path[:-1] + u[:, None] * seg - q, axis=1)
        out.append(d.min())
    return np.array(out)


@pytest.mark.parametrize("wake", ["straight", "path"])
def test_in_a_crosswind_the_trailer_flies_on_the_leaders_air_path(wake, tmp_path):
    """20 m/s from the east at 150 m/s TAS: the drift angle is atan(20/150) = 7.6 deg.

    In a uniform wind the flight relative to the air is that of still air (the
    wake, the autopilots and the aerodynamics see only air-relative motion;
    the wind changes only the ground speed's share of the tiny Coriolis and
    centripetal terms).  So the trailer, 60 m behind in the leader's heading
    frame, lies on the leader's air path as closely as it does in still air
    (its station-keeping error in the leader's downwash), and 60 sin(7.6 deg)
    = 7.93 m off the leader's ground track.
    """
    wind = (0.0, -20.0, 0.0)
    windy = fly("session", wind, tmp_path, wake=wake, offset=(60.0, 0.0, 0.0), duration_s=4.0)
    calm = fly("session", (0.0, 0.0, 0.0), tmp_path, wake=wake, offset=(60.0, 0.0, 0.0), duration_s=4.0)
    # a wind due west: JSBSim would not derive its direction itself (it does so only for a north wind)
    assert np.all(windy["lead"].wind_psi_rad == 1.5 * math.pi)
    d_air = distance_to_air_path_m(windy["wing"], windy["lead"], wind)
    d_calm = distance_to_air_path_m(calm["wing"], calm["lead"], (0.0, 0.0, 0.0))
    d_ground = distance_to_air_path_m(windy["wing"], windy["lead"], (0.0, 0.0, 0.0))
    drift = math.atan2(20.0, V_TAS_MPS)
    print(f"{wake}: trailer off the leader's air path {d_air.max():.3f} m (max; in still air "
          f"{d_calm.max():.3f} m), off its ground track {d_ground.mean():.2f} m "
          f"(60 sin(drift) = {60 * math.sin(drift):.2f} m)")
    assert np.abs(d_air - d_calm).max() < 0.01
    assert d_air.max() < 0.5
    assert abs(d_ground.mean() - 60.0 * math.sin(drift)) < 0.2


@pytest.mark.parametrize("wake", ["straight", "path"])
def test_the_filaments_lie_along_the_generators_air_velocity(wake, tmp_path):
    """Straight mode: the paper's filaments lie along the wind-frame x axis, the air-relative velocity;
    path mode: the flown path drifts with the wind, so it lies there too.  In a 20 m/s crosswind the
    ground track is 0.133 rad (7.6 deg) off that direction."""
    wind = np.array([0.0, -20.0, 0.0])
    sc = scenario(tuple(wind), wake=wake, duration_s=3.0)
    s = jw.Session(sc)
    s.reset()
    worst, track_off = 0.0, 0.0
    while not s.done:
        s.step()
        if s.done or s.t_s < 1.0:                  # path mode: let the seeded history flow out
            continue
        tel = s.loop.sim.telemetry
        lead = tel.aircraft[0]
        for f in range(2):
            start, end = tel.filaments_ned_m[0, f]
            back = start - end                     # along the direction of flight
            heading_fil = math.atan2(back[1], back[0])
            # the generator's air velocity as JSBSim has it (airspeed, alpha, beta, attitude)
            v_air = air_velocity_ned(*(lead[[c]] for c in (AC.VTAS_MPS, AC.ALPHA_RAD, AC.BETA_RAD,
                                                           AC.PHI_RAD, AC.THETA_RAD, AC.PSI_RAD)))[0]
            heading_air = math.atan2(v_air[1], v_air[0])
            heading_track = math.atan2(lead[AC.VE_MPS], lead[AC.VN_MPS])
            worst = max(worst, abs(heading_fil - heading_air))
            track_off = max(track_off, abs(heading_fil - heading_track))
    s.close()
    print(f"{wake}: filament heading - air-velocity heading {worst:.2e} rad; - ground track {track_off:.3f} rad")
    assert worst < 1e-3
    assert track_off > 0.12


def _peak_lag_steps(a: np.ndarray, b: np.ndarray, max_lag: int) -> tuple[float, float]:
    """Lag (steps, parabolic sub-step) and coefficient of the peak of corr(a(t), b(t + lag))."""
    a, b = a - a.mean(), b - b.mean()
    n = a.size
    cc = np.array([np.sum(a[: n - k] * b[k:]) / math.sqrt(np.sum(a[: n - k] ** 2) * np.sum(b[k:] ** 2))
                   for k in range(max_lag)])
    k = int(np.argmax(cc))
    y0, y1, y2 = cc[k - 1], cc[k], cc[k + 1]
    return k + 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2), float(y1)


def test_in_a_shared_field_the_trailer_meets_the_leaders_air_dx_over_the_airspeed_later():
    """Frozen field advected with W, 60 m in trail, 20 m/s headwind: the lag is dx / V_air = 48 steps
    (at dt = 1/120 s), not dx / V_ground = 55.4."""
    sc = scenario(HEADWIND, turbulence="shared", duration_s=30.0, offset=(60.0, 0.0, 0.0))
    loop = StepLoop(sc, RunOptions(wake=False, history_columns=(AC.TURBULENCE_D_MPS, AC.VTAS_MPS)))
    summary = loop.run()
    assert summary.ok, summary.reason
    h = loop.history
    settled = h.column(0, AC.T_S) >= 3.0
    lag, coef = _peak_lag_steps(h.column(0, AC.TURBULENCE_D_MPS)[settled],
                                h.column(1, AC.TURBULENCE_D_MPS)[settled], 90)
    gap = h.column(1, AC.REL_X_M)[settled].mean()
    v_air = h.column(1, AC.VTAS_MPS)[settled].mean()
    expected = gap / v_air / sc.dt_s
    print(f"lag {lag:.2f} steps (coefficient {coef:.4f}), expected gap / V_air = {expected:.2f}; "
          f"gap / V_ground would be {gap / (v_air + HEADWIND[0]) / sc.dt_s:.2f}")
    assert abs(expected - 48.0) < 0.5               # the trailer held its 60 m at 150 m/s TAS
    assert abs(lag - expected) < 0.5
    assert coef > 0.95


def test_a_vertical_wind_that_cannot_be_flown_level_is_bad_input(tmp_path):
    """|W_d| >= TAS: no level flight exists; one line naming the key, exit status 2, nothing written."""
    path = tmp_path / "updraft.toml"
    path.write_text(scenario_text((0.0, 0.0, -V_TAS_MPS)))
    out = tmp_path / "x.mcap"
    proc = subprocess.run([sys.executable, "-m", "jsbsim_wake", "run", str(path), "--out", str(out)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "atmosphere.wind_ned_mps" in proc.stderr
    assert not out.exists()


def test_a_vertical_wind_is_flown_level_over_the_ground(tmp_path):
    """2 m/s of updraft (W_d = -2): level over the ground, so the air-relative path descends at 2 m/s."""
    wind = (5.0, -7.0, -2.0)
    tracks = fly("session", wind, tmp_path)
    for name, tr in tracks.items():
        np.testing.assert_allclose(tr.mean_wind_mps, np.broadcast_to(wind, tr.mean_wind_mps.shape), atol=1e-9)
        assert np.abs(closure_residual(tr, wind)).max() < CLOSURE_TOL_MPS
    lead = tracks["lead"]
    assert np.abs(lead.v_ground_mps[:, 2]).max() < FLOWN_TOL_MPS
    assert np.abs(lead.v_air_mps[:, 2] - 2.0).max() < FLOWN_TOL_MPS
    assert np.abs(lead.tas_mps - V_TAS_MPS).max() < FLOWN_TOL_MPS
