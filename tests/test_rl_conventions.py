"""The conventions RL libraries expect, each with the real library.

Rendering and Gymnasium's RecordVideo, Gymnasium's SyncVectorEnv and AsyncVectorEnv,
Stable-Baselines3's make_vec_env and env checker (the ``train`` extra; skipped without it),
PettingZoo's API tests for the parallel and the AEC form (``station_keeping_v0``).
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import gymnasium  # noqa: E402
from pettingzoo.test import api_test, parallel_api_test  # noqa: E402

from jsbsim_wake.rl import ENV_ID, REFUELING_ENV_ID, StationKeepingEnv, station_keeping_v0  # noqa: E402
from jsbsim_wake.rl import render as rd  # noqa: E402
from jsbsim_wake.telemetry import AC  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _sb3():
    try:
        import stable_baselines3
    except ModuleNotFoundError:
        pytest.skip("stable-baselines3 is not installed (the train extra: "
                    "pip install torch==2.13.0 && pip install -e '.[train]')")
    return stable_baselines3


# ------------------------------------------------------------------ rendering
def _rows(n: int) -> np.ndarray:
    rows = np.zeros((n, len(AC)))
    rows[:, AC.PSI_RAD] = 0.0           # heading north: the frame's x behind = south, y right = east
    return rows


def test_the_station_view_puts_the_agent_where_its_error_says() -> None:
    rows = _rows(2)
    station = np.array([2.0, 1.0, 0.0])
    error = np.array([0.0, 0.3, -0.2])          # 0.3 m right of its station, 0.2 m above
    rows[1, AC.CMD_X_M:AC.CMD_Z_M + 1] = station
    # NED position of the trailer: x behind = south (-N), y right = east, z down
    rows[1, AC.N_M], rows[1, AC.E_M], rows[1, AC.D_M] = -(station[0] + error[0]), station[1] + error[1], error[2]
    size, span = 200, 1.0
    img = rd.render_frame(rows, 0, [-1, 0], [1], [0], [span, span], size=size)
    assert img.shape == (size, 3 * size, 3) and img.dtype == np.uint8
    panel = img[:, 2 * size:]
    px_per_m = (size / 2 - 4) / (1.2 * span)
    mask = np.all(panel == rd.AGENT, axis=2)
    # the agent's disc (radius 2.5 px) is centred at the station + error, y right, z down
    col, row = size / 2 + error[1] * px_per_m, size / 2 + error[2] * px_per_m
    disc = mask[int(row) - 1:int(row) + 2, int(col) - 1:int(col) + 2]
    assert disc.all()
    # the station's cross is green at the centre; the leader's tip vortex core (cyan) is left of it
    assert np.all(panel[size // 2, size // 2 - 5] == rd.STATION)
    assert np.any(np.all(panel == rd.VORTEX, axis=2)[:, : size // 2])
    # the top view draws the leader white and the vortices cyan
    top = img[:, :size]
    assert np.any(np.all(top == rd.LEADER, axis=2)) and np.any(np.all(top == rd.VORTEX, axis=2))


def test_rgb_array_frames_follow_the_flight() -> None:
    env = gymnasium.make(ENV_ID, render_mode="rgb_array", duration_s=1.0)
    assert env.metadata["render_fps"] == 20.0 and "rgb_array" in env.metadata["render_modes"]
    env.reset(seed=0)
    first = env.render()
    for _ in range(10):
        env.step(env.action_space.sample())
    later = env.render()
    env.close()
    assert first.shape == later.shape == (200, 600, 3) and first.dtype == np.uint8
    assert not np.array_equal(first, later)
    with pytest.warns(UserWarning, match="without render_mode"):
        quiet = StationKeepingEnv(duration_s=0.5)
        quiet.reset(seed=0)
        assert quiet.render() is None
    quiet.close()


def test_record_video_writes_the_episode(tmp_path: Path) -> None:
    pytest.importorskip("moviepy", reason="RecordVideo needs moviepy (pip install moviepy)")
    import imageio.v3 as iio
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gymnasium.make(REFUELING_ENV_ID, render_mode="rgb_array", duration_s=2.0),
                      video_folder=str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=1)
    done, steps = False, 0
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(4, dtype=np.float32))
        done = terminated or truncated
        steps += 1
    env.close()
    videos = sorted((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and steps == 20                      # 2 s at 10 Hz
    frames = iio.imread(videos[0], plugin="pyav") if _has_pyav() else _frames_ffmpeg(videos[0])
    assert len(frames) == steps + 1 and frames[0].shape[:2] == (200, 600)


def _has_pyav() -> bool:
    try:
        import av  # noqa: F401
    except ModuleNotFoundError:
        return False
    return True


def _frames_ffmpeg(path: Path) -> list[np.ndarray]:
    import imageio_ffmpeg
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    return [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in reader]


# ----------------------------------------------------------- vector environments
def _make(seed_offset: int = 0):
    return lambda: gymnasium.make(ENV_ID, duration_s=1.0)


def _fly(venv, steps: int) -> tuple[np.ndarray, np.ndarray]:
    obs, _ = venv.reset(seed=[11, 12])
    rng = np.random.default_rng(5)
    trace, rewards = [obs], []
    for _ in range(steps):
        obs, r, terminated, truncated, infos = venv.step(rng.uniform(-0.2, 0.2, (2, 4)).astype(np.float32))
        trace.append(obs)
        rewards.append(r)
    return np.array(trace), np.array(rewards)


def test_sync_and_async_vector_envs_fly_the_same_episodes() -> None:
    sync = gymnasium.vector.SyncVectorEnv([_make(), _make()])
    asynchronous = gymnasium.vector.AsyncVectorEnv([_make(), _make()])
    assert sync.single_observation_space == asynchronous.single_observation_space
    assert sync.single_action_space.shape == (4,)
    a, ra = _fly(sync, 25)              # past the end of the 20-step episodes: the next starts by itself
    b, rb = _fly(asynchronous, 25)
    sync.close()
    asynchronous.close()
    assert a.shape == (26, 2, 32) and a.dtype == np.float32
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a[:, 0], a[:, 1])                 # two seeds, two episodes
    assert np.all((ra <= 0) & (ra >= -1) | (ra == 0))


SLIM_KEYS = {"t_s", "station_error_m", "rms_error_m", "termination", "reason", "start"}


def test_slim_info_carries_the_full_infos_floats_through_an_async_vector_env() -> None:
    full = gymnasium.vector.AsyncVectorEnv([_make(), _make()])
    slim = gymnasium.vector.AsyncVectorEnv([lambda: gymnasium.make(ENV_ID, duration_s=1.0, info="slim")] * 2)
    rng = np.random.default_rng(5)
    (obs_f, info_f), (obs_s, info_s) = full.reset(seed=[11, 12]), slim.reset(seed=[11, 12])
    np.testing.assert_array_equal(obs_f, obs_s)
    ended = 0
    for n in range(25):             # past the end of the 20-step episodes, into the next ones
        a = rng.uniform(-0.2, 0.2, (2, 4)).astype(np.float32)
        obs_f, r_f, term_f, trunc_f, info_f = full.step(a)
        obs_s, r_s, term_s, trunc_s, info_s = slim.step(a)
        np.testing.assert_array_equal(obs_f, obs_s)
        np.testing.assert_array_equal(r_f, r_s)
        assert {k.lstrip("_") for k in info_s} <= SLIM_KEYS
        for key in ("t_s", "station_error_m", "rms_error_m"):
            assert info_s[key].dtype == np.float64
            np.testing.assert_array_equal(info_s[key], info_f[key])
        if (trunc_s | term_s).any():
            # the episode's end names its termination (none: it ran its 1 s) and the run's reason
            ended += 1
            assert info_s["_termination"].tolist() == (trunc_s | term_s).tolist()
            assert info_s["termination"].tolist() == info_f["termination"].tolist() == [None, None]
            assert info_s["reason"].tolist() == info_f["reason"].tolist() == ["completed", "completed"]
        else:
            assert "termination" not in info_s and "reason" not in info_s
    assert ended == 1
    full.close()
    slim.close()


# ------------------------------------------------------------ Stable-Baselines3
def test_sb3_env_checker_and_make_vec_env() -> None:
    _sb3()
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.env_util import make_vec_env

    for residual in (False, True):
        env = StationKeepingEnv("refueling-contact", residual=residual, duration_s=1.0)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env)
        env.close()
        assert [str(w.message) for w in caught] == []
    # SB3 passes render_mode="rgb_array" itself, and wraps each env in its Monitor
    venv = make_vec_env(ENV_ID, n_envs=2, seed=3, env_kwargs={"duration_s": 1.0, "residual": True})
    assert venv.render_mode == "rgb_array"
    obs = venv.reset()
    assert obs.shape == (2, 32)
    for _ in range(25):
        obs, rewards, dones, infos = venv.step(np.zeros((2, 4), dtype=np.float32))
    assert dones.dtype == bool and "rms_error_m" in infos[0]
    frames = venv.get_images()
    venv.close()
    assert len(frames) == 2 and frames[0].shape == (200, 600, 3)


def test_sb3_subprocess_vector_env_from_a_script(tmp_path: Path) -> None:
    """SubprocVecEnv's workers start from a forkserver: a user's script that imports jsbsim_wake.rl at its top."""
    _sb3()
    script = tmp_path / "user.py"
    script.write_text(textwrap.dedent("""
        import numpy as np
        import jsbsim_wake.rl  # registers the ids, here and in the workers the forkserver starts
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import SubprocVecEnv

        if __name__ == "__main__":
            venv = make_vec_env("jsbsim_wake/StationKeeping-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
                                env_kwargs={"duration_s": 0.5})
            obs = venv.reset()
            for _ in range(15):
                obs, rewards, dones, infos = venv.step(np.zeros((2, 4), dtype=np.float32))
            print(type(venv).__name__, obs.shape, int(dones.sum()), infos[0]["termination"])
            venv.close()
    """))
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["SubprocVecEnv", "(2,", "32)", "0", "None"]


# ----------------------------------------------------------------- PettingZoo
def test_pettingzoo_module_parallel_env_passes_the_parallel_api_test() -> None:
    env = station_keeping_v0.parallel_env(duration_s=1.0)
    assert env.metadata["name"] == "jsbsim_wake_station_keeping_v0"
    parallel_api_test(env, num_cycles=100)
    env.close()


def test_pettingzoo_module_aec_env_passes_the_api_test() -> None:
    env = station_keeping_v0.env(duration_s=1.0)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="We recommend agents to be named")   # wing1, wing2 are names
        api_test(env, num_cycles=100)
    env.close()


def test_the_aec_form_flies_the_parallel_episode() -> None:
    actions = {"wing1": np.array([0.1, -0.05, 0.0, 0.2], dtype=np.float32),
               "wing2": np.array([-0.1, 0.05, 0.1, -0.2], dtype=np.float32)}
    par = station_keeping_v0.parallel_env(duration_s=1.0)
    obs, _ = par.reset(seed=4)
    par_trace = []
    for _ in range(5):
        obs, rewards, *_ = par.step(actions)
        par_trace.append((obs["wing1"], obs["wing2"], rewards["wing1"], rewards["wing2"]))
    par.close()
    aec = station_keeping_v0.env(duration_s=1.0)
    aec.reset(seed=4)
    aec_trace = []
    for _ in range(5):
        for agent in ("wing1", "wing2"):
            assert aec.agent_selection == agent
            aec.step(actions[agent])
        aec_trace.append((aec.observe("wing1"), aec.observe("wing2"), aec.rewards["wing1"], aec.rewards["wing2"]))
    aec.close()
    for (a1, a2, ra1, ra2), (b1, b2, rb1, rb2) in zip(par_trace, aec_trace):
        np.testing.assert_array_equal(a1, b1)
        np.testing.assert_array_equal(a2, b2)
        assert math.isclose(ra1, rb1) and math.isclose(ra2, rb2)
