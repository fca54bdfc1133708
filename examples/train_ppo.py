"""Train a station keeper with Stable-Baselines3 PPO, then evaluate it on held-back seeds.

One command (the ``train`` extra: ``pip install -e '.[train]'``)::

    python examples/train_ppo.py --task station-keeping --mode absolute --minutes 15

writes to ``--out`` (default ``runs/ppo-<task>-<mode>``):

* ``learning_curve.png``: training episodes' return and RMS station error
  against environment steps, and the deterministic policy's RMS on the
  validation seeds against wall-clock minutes, beside the built-in autopilot's;
* ``evaluation.json`` / ``evaluation.csv``: the trained policy and the built-in
  autopilot, episode by episode, on the held-back test seeds;
* ``model.zip``, ``vecnormalize.pkl`` (the policy and its observation
  normaliser), ``monitor/`` (SB3's per-episode logs), ``progress.csv``.

Seeds: training episodes draw from the generators seeded ``--seed + rank``;
validation (during training) uses seeds 500000.., the final test 900000..:
three disjoint sets.  The hyperparameters are :data:`HYPERPARAMETERS`, by
action mode (``--hp NAME=VALUE`` overrides one).  ``--smoke`` runs a few thousand steps and
two short test episodes: the check CI runs.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

# at the top level: SB3's subprocesses start from a forkserver that imports this script's top level,
# so the environments' ids are registered there too (Gymnasium 1.x has no plugin hook for that)
import jsbsim_wake.rl  # noqa: F401,E402

#: PPO's settings (SB3 names) by action mode; the README's table
HYPERPARAMETERS = {
    # residual: the policy starts as the built-in autopilot (a zero action flies it exactly); large, careful
    # updates on long rollouts keep it from getting worse than that start
    "residual": {
        "learning_rate": 3e-4,
        "n_steps": 1024,            # per environment, per rollout
        "batch_size": 256,
        "n_epochs": 10,
        "gamma": 0.99,
        "gae_lambda": 0.95,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "vf_coef": 0.5,
        "max_grad_norm": 0.5,
        "net_arch": [128, 128],     # separate policy and value networks of this shape, tanh
        "log_std_init": -1.0,       # initial exploration: std 0.37 of the action's unit
        "use_sde": False,           # generalised state-dependent exploration (smooth in time)
        "sde_sample_freq": -1,      # with use_sde: redraw the exploration matrix every n steps (-1: per rollout)
    },
    # absolute: from scratch, the trailer thrown off station in ~2 s; white noise on the surfaces at 20 Hz
    # mostly shakes it, exploration that is smooth in time (gSDE, redrawn every 4 decisions) finds the
    # holding controls in far fewer steps; short rollouts update often; a 2.5 s horizon (gamma 0.98 at 20 Hz)
    "absolute": {
        "learning_rate": 5e-4,
        "n_steps": 256,
        "batch_size": 128,
        "n_epochs": 10,
        "gamma": 0.98,
        "gae_lambda": 0.9,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "vf_coef": 0.5,
        "max_grad_norm": 0.5,
        "net_arch": [128, 128],
        "log_std_init": -2.0,
        "use_sde": True,
        "sde_sample_freq": 4,
    },
}

VALIDATION_SEED0 = 500_000
TEST_SEED0 = 900_000


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="station-keeping", choices=("station-keeping", "refueling-contact"))
    p.add_argument("--mode", default="absolute", choices=("absolute", "residual"))
    p.add_argument("--minutes", type=float, default=15.0, help="training wall-clock budget (default 15)")
    p.add_argument("--timesteps", type=int, default=20_000_000, help="training step cap (default: the budget rules)")
    p.add_argument("--n-envs", type=int, default=2, help="environments (default 2)")
    p.add_argument("--vec-env", default="subproc", choices=("subproc", "dummy"),
                   help="subproc: each environment in its own process (default); dummy: all in this one")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=None, help="output folder (default runs/ppo-<task>-<mode>)")
    p.add_argument("--test-episodes", type=int, default=10, help="held-back test episodes (default 10)")
    p.add_argument("--validation-episodes", type=int, default=3)
    p.add_argument("--validate-every-min", type=float, default=1.0)
    p.add_argument("--turbulence-severity", type=int, default=None, help="override the task's (0: calm)")
    p.add_argument("--agent-hz", type=float, default=None, help="override the task's decision rate")
    p.add_argument("--no-vecnormalize", action="store_true", help="train on the env's own scaled observations")
    p.add_argument("--n-steps", type=int, default=None, help="override n_steps")
    p.add_argument("--learning-rate", type=float, default=None)
    p.add_argument("--log-std-init", type=float, default=None)
    p.add_argument("--hp", action="append", default=[], metavar="NAME=VALUE",
                   help="override any PPO setting of the table, e.g. --hp gamma=0.98 --hp net_arch=64,64")
    p.add_argument("--smoke", action="store_true", help="a few thousand steps, two short test episodes (CI)")
    p.add_argument("--replot", action="store_true", help="only draw --out's learning_curve.png again from its files")
    args = p.parse_args(argv)
    if args.n_envs < 1 or args.minutes <= 0 or args.timesteps < 1 or args.test_episodes < 1:
        p.error("--n-envs, --minutes, --timesteps and --test-episodes must be positive")
    if args.smoke:
        args.timesteps = min(args.timesteps, 3072)
        args.test_episodes = min(args.test_episodes, 2)
        args.validation_episodes = 1
        args.n_steps = args.n_steps or 512
    try:
        args.hp = parse_overrides(args.hp)
    except ValueError as exc:
        p.error(f"--hp: {exc}")
    if args.out is None:
        args.out = Path("runs") / f"ppo-{args.task}-{args.mode}"
    return args


def parse_overrides(items: list[str]) -> dict:
    """``NAME=VALUE`` strings -> {NAME: value}, each value of its setting's type in :data:`HYPERPARAMETERS`."""
    table = HYPERPARAMETERS["residual"]
    out: dict = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or name not in table:
            raise ValueError(f"{item!r}: expected NAME=VALUE with NAME one of {', '.join(table)}")
        default = table[name]
        try:
            if isinstance(default, list):
                value = [int(v) for v in text.split(",")]
            elif isinstance(default, bool):
                value = text.lower() in ("1", "true", "yes")
            else:
                value = type(default)(float(text)) if isinstance(default, int) else float(text)
        except ValueError:
            raise ValueError(f"{item!r}: {text!r} is not a value for {name}") from None
        out[name] = value
    return out


def env_kwargs(args: argparse.Namespace, duration_s: float | None = None) -> dict:
    kw: dict = {"task": args.task, "residual": args.mode == "residual"}
    if args.turbulence_severity is not None:
        kw["turbulence_severity"] = args.turbulence_severity
    if args.agent_hz is not None:
        kw["agent_hz"] = args.agent_hz
    if duration_s is not None:
        kw["duration_s"] = duration_s
    return kw


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.replot:
        return replot(args.out)
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize
    except ModuleNotFoundError as exc:
        print(f"train_ppo: needs the train extra (pip install -e '.[train]'): "
              f"{exc}", file=sys.stderr)
        return 2
    from jsbsim_wake.rl.evaluate import builtin_results, evaluate, summarise

    torch.set_num_threads(1)            # the environments need the other core
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    hp = dict(HYPERPARAMETERS[args.mode])
    for key in ("n_steps", "learning_rate", "log_std_init"):
        if getattr(args, key) is not None:
            hp[key] = getattr(args, key)
    hp.update(args.hp)
    env_id = {"station-keeping": "jsbsim_wake/StationKeeping-v0",
              "refueling-contact": "jsbsim_wake/RefuelingContact-v0"}[args.task]
    kw = env_kwargs(args)
    kw.pop("task")
    test_duration = 5.0 if args.smoke else None
    # the training environments give the slim info: the monitor reads only rms_error_m and termination, and
    # every step's info crosses the workers' pipes
    venv = make_vec_env(env_id, n_envs=args.n_envs, seed=args.seed, env_kwargs={**kw, "info": "slim"},
                        vec_env_cls=SubprocVecEnv if args.n_envs > 1 and args.vec_env == "subproc" else DummyVecEnv,
                        monitor_dir=str(out / "monitor"),
                        monitor_kwargs={"info_keywords": ("rms_error_m", "termination")})
    use_norm = not args.no_vecnormalize
    if use_norm:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=hp["gamma"])
    model = PPO("MlpPolicy", venv, learning_rate=hp["learning_rate"], n_steps=hp["n_steps"],
                batch_size=hp["batch_size"], n_epochs=hp["n_epochs"], gamma=hp["gamma"],
                gae_lambda=hp["gae_lambda"], clip_range=hp["clip_range"], ent_coef=hp["ent_coef"],
                vf_coef=hp["vf_coef"], max_grad_norm=hp["max_grad_norm"], use_sde=hp["use_sde"],
                sde_sample_freq=hp["sde_sample_freq"], seed=args.seed, device="cpu",
                policy_kwargs={"net_arch": {"pi": hp["net_arch"], "vf": hp["net_arch"]},
                               "activation_fn": torch.nn.Tanh, "log_std_init": hp["log_std_init"]},
                verbose=0)

    def policy(obs: np.ndarray) -> np.ndarray:
        x = venv.normalize_obs(obs) if use_norm else obs
        action, _ = model.predict(x, deterministic=True)
        return action

    validation_seeds = [VALIDATION_SEED0 + k for k in range(args.validation_episodes)]
    eval_kw = env_kwargs(args, test_duration)
    builtin_validation = summarise(builtin_results(validation_seeds, **eval_kw))
    progress: list[dict] = []
    t0 = time.perf_counter()

    def validate() -> None:
        s = summarise(evaluate(policy, validation_seeds, **eval_kw))
        progress.append({"wall_min": (time.perf_counter() - t0) / 60, "timesteps": model.num_timesteps,
                         "rms_error_m": s["rms_error_m_mean"], "completed": s["completed"],
                         "episodes": s["episodes"], "flown_s": s["duration_s_mean"]})
        print(f"  {progress[-1]['wall_min']:5.1f} min {model.num_timesteps:9d} steps: validation RMS "
              f"{s['rms_error_m_mean']:.3f} m ({s['completed']}/{s['episodes']} completed, "
              f"{s['duration_s_mean']:.1f} s flown; built-in "
              f"{builtin_validation['rms_error_m_mean']:.3f} m)", flush=True)

    class Budget(BaseCallback):
        """Stop at the wall-clock budget; validate every few minutes."""

        def __init__(self) -> None:
            super().__init__()
            self.next_validation = args.validate_every_min * 60

        def _on_step(self) -> bool:
            elapsed = time.perf_counter() - t0
            if elapsed >= self.next_validation:
                self.next_validation += args.validate_every_min * 60
                validate()
            return elapsed < args.minutes * 60

    print(f"training PPO on {env_id} {kw} with {args.n_envs} environment(s), up to {args.minutes:g} min "
          f"or {args.timesteps} steps", flush=True)
    model.learn(total_timesteps=args.timesteps, callback=Budget())
    train_s = time.perf_counter() - t0
    validate()
    model.save(out / "model.zip")
    if use_norm:
        venv.save(str(out / "vecnormalize.pkl"))
    venv.close()

    test_seeds = [TEST_SEED0 + k for k in range(args.test_episodes)]
    trained = evaluate(policy, test_seeds, **eval_kw)
    builtin = builtin_results(test_seeds, **eval_kw)
    report = {"task": args.task, "mode": args.mode, "env_id": env_id, "env_kwargs": eval_kw,
              "hyperparameters": hp, "vecnormalize": use_norm, "n_envs": args.n_envs,
              "timesteps": int(model.num_timesteps), "train_wall_s": train_s,
              "steps_per_s": model.num_timesteps / train_s, "test_seeds": test_seeds,
              "trained": summarise(trained), "builtin": summarise(builtin),
              "episodes": [{"seed": a.seed, "trained": a.as_dict(), "builtin": b.as_dict()}
                           for a, b in zip(trained, builtin)],
              "validation": progress, "builtin_validation": builtin_validation}
    ratios = [a.rms_error_m / b.rms_error_m for a, b in zip(trained, builtin)]
    report["rms_ratio_to_builtin"] = {"mean": float(np.mean(ratios)), "max": float(np.max(ratios)),
                                      "min": float(np.min(ratios))}
    (out / "evaluation.json").write_text(json.dumps(report, indent=2, default=str))
    with (out / "evaluation.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "trained_rms_m", "trained_max_m", "trained_termination", "builtin_rms_m",
                    "builtin_max_m", "ratio"])
        for a, b, r in zip(trained, builtin, ratios):
            w.writerow([a.seed, f"{a.rms_error_m:.4f}", f"{a.max_error_m:.4f}", a.termination or "",
                        f"{b.rms_error_m:.4f}", f"{b.max_error_m:.4f}", f"{r:.3f}"])
    with (out / "progress.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["wall_min", "timesteps", "rms_error_m", "completed", "episodes", "flown_s"])
        w.writeheader()
        w.writerows(progress)
    plot_learning_curve(out, progress, builtin_validation["rms_error_m_mean"], title=f"PPO {args.task} {args.mode}",
                        agent_hz=decision_hz(args))
    t, b = report["trained"], report["builtin"]
    print(f"trained {model.num_timesteps} steps in {train_s / 60:.1f} min ({report['steps_per_s']:.0f} steps/s)")
    print(f"test seeds {test_seeds[0]}..{test_seeds[-1]}: RMS station error trained {t['rms_error_m_mean']:.3f} m "
          f"(max {t['rms_error_m_max']:.3f}, {t['completed']}/{t['episodes']} completed), built-in "
          f"{b['rms_error_m_mean']:.3f} m (max {b['rms_error_m_max']:.3f}); ratio trained / built-in "
          f"mean {report['rms_ratio_to_builtin']['mean']:.2f}, worst {report['rms_ratio_to_builtin']['max']:.2f}")
    print(f"wrote {out}/learning_curve.png, evaluation.json, evaluation.csv, model.zip")
    return 0


def _monitor_episodes(folder: Path) -> dict[str, np.ndarray]:
    """Every training episode of SB3's monitor files, in order of wall time."""
    rows = []
    for path in sorted(folder.glob("*.monitor.csv")):
        with path.open() as f:
            f.readline()                     # the JSON header
            rows += list(csv.DictReader(f))
    rows.sort(key=lambda r: float(r["t"]))
    def col(name: str) -> np.ndarray:
        return np.array([float(r[name]) if r[name] not in ("", "None") else math.nan for r in rows])
    ended = np.array([r.get("termination") not in ("", "None", None) for r in rows])
    return {"r": col("r"), "l": col("l"), "t": col("t"), "rms": col("rms_error_m"), "terminated": ended}


def decision_hz(args: argparse.Namespace) -> float:
    """The environments' decision rate (the task's unless overridden), Hz."""
    from jsbsim_wake.rl.tasks import TASKS
    return float(args.agent_hz if args.agent_hz is not None else TASKS[args.task].agent_hz)


def replot(out: Path) -> int:
    """Draw ``out``'s learning_curve.png again from its monitor files, progress.csv and evaluation.json."""
    missing = [name for name in ("evaluation.json", "progress.csv", "monitor") if not (out / name).exists()]
    if missing:
        print(f"train_ppo: --replot: {out} has no {missing[0]} (not a finished run's folder)", file=sys.stderr)
        return 2
    report = json.loads((out / "evaluation.json").read_text())
    with (out / "progress.csv").open() as f:
        progress = [{k: float(v) for k, v in row.items() if v not in ("", None)} for row in csv.DictReader(f)]
    from jsbsim_wake.rl.tasks import TASKS
    hz = report["env_kwargs"].get("agent_hz") or TASKS[report["task"]].agent_hz
    plot_learning_curve(out, progress, report["builtin_validation"]["rms_error_m_mean"],
                        title=f"PPO {report['task']} {report['mode']}", agent_hz=float(hz))
    print(f"wrote {out}/learning_curve.png")
    return 0


def plot_learning_curve(out: Path, progress: list[dict], builtin_rms_m: float, title: str,
                        agent_hz: float) -> None:
    """Training returns, seconds flown and RMS against steps; validation RMS against minutes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ep = _monitor_episodes(out / "monitor")
    steps = np.cumsum(ep["l"]) if len(ep["l"]) else np.zeros(0)

    def smooth(x: np.ndarray, n: int = 20) -> np.ndarray:
        if len(x) < 2:
            return x
        n = max(1, min(n, len(x) // 5 or 1))
        return np.convolve(x, np.ones(n) / n, mode="valid") if n > 1 else x

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    if len(steps):
        n = len(smooth(ep["r"]))
        ax[0].plot(steps, ep["r"], ".", ms=2, alpha=0.3, color="tab:blue")
        ax[0].plot(steps[len(steps) - n:], smooth(ep["r"]), color="tab:blue")
        # the monitor's returns are undiscounted: an episode that flies longer off station can return less
        # while the discounted objective improves, so show how long the episodes last beside them
        ax0b = ax[0].twinx()
        ax0b.plot(steps[len(steps) - n:], smooth(ep["l"] / agent_hz), color="tab:green", lw=1)
        ax0b.set_ylabel("seconds flown", color="tab:green")
        ax0b.set_ylim(0, None)
        ax[1].semilogy(steps, ep["rms"], ".", ms=2, alpha=0.3, color="tab:orange")
        ax[1].semilogy(steps[len(steps) - n:], smooth(ep["rms"]), color="tab:orange", label="RMS |e|")
        ax1b = ax[1].twinx()
        ax1b.plot(steps[len(steps) - n:], smooth(ep["terminated"].astype(float)), color="tab:red", lw=1)
        ax1b.set_ylabel("terminated fraction", color="tab:red")
        ax1b.set_ylim(0, 1.05)
    ax[0].set(xlabel="environment steps", ylabel="episode return", title="training episodes")
    ax[1].set(xlabel="environment steps", ylabel="RMS station error, m", title="training episodes")
    if progress:
        ax[2].semilogy([p["wall_min"] for p in progress], [p["rms_error_m"] for p in progress], "o-",
                       label="PPO (deterministic)")
    ax[2].axhline(builtin_rms_m, color="k", ls="--", label="built-in autopilot")
    ax[2].set(xlabel="wall-clock minutes", ylabel="RMS station error, m", title="validation seeds")
    ax[2].legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8, frameon=False)
    if progress and all("flown_s" in p for p in progress):
        # a terminated episode's RMS is over the seconds it flew: show them beside it
        ax2b = ax[2].twinx()
        ax2b.plot([p["wall_min"] for p in progress], [p["flown_s"] for p in progress], "s:", color="tab:green",
                  ms=3)
        ax2b.set_ylabel("seconds flown (mean)", color="tab:green")
        ax2b.set_ylim(0, 1.15 * max(p["flown_s"] for p in progress))
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
