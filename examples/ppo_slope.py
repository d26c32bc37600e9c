"""PPO on HunterSlope-v1 with the robust run's randomization, judged like the GA's gait.

    pip install -e ".[rl]"          # stable-baselines3 and torch (CPU is enough)
    python examples/ppo_slope.py --minutes 30 --out runs/ppo

Trains Stable-Baselines3's PPO on randomized slope-1 scenarios (``configs/robust.yaml``'s
``evaluation.randomize``: every sloped segment +-5 deg, friction 0.5-0.9, trunk mass x0.9-1.1,
reset noise 0.02) with the env's learning modes: the progress reward (``reward_mode="progress"``),
the normalized gait action (0 = the default gait, so the freshly initialized policy, whose mean
action is ~0, starts at the hand-tuned gait) and the cycle observation. Training stops at
``--minutes`` of wall time or ``--timesteps`` env steps, whichever comes first.

Then ``evolve evaluate``'s judge (:func:`evolve.commands.evaluate.evaluate_gaits`) runs the
deterministic policy, the default gait and the GA's robust best (``--best``, a best.json of
``evolve run robust``) on the same held-out variants of slope 1 and slope 2 (``--episodes`` per
course, the held-out seeds of ``evolve evaluate --seed 0``). Writes into ``--out``: model.zip,
monitor CSVs, learning_curve.png, evaluate.json, table.md and run.json (steps, wall time, CPU,
versions). The measured result: docs/rl.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from matplotlib.figure import Figure

import hunter_env  # noqa: F401 - registers the ids
from evolve.commands.evaluate import HeldOutRequest, evaluate_gaits, read_best, tables
from evolve.config.bundled import config_path
from evolve.config.yamlio import read_config_file
from evolve.evaluation.policy import Policy, SB3Policy
from evolve.records.atomicio import write_json
from evolve.records.provenance import versions

ENV_ID = "HunterSlope-v1"
#: the env's learning modes (HunterEnv's manual); the judge runs the policy with the first two
POLICY_ENV = {"observation_mode": "cycle", "action_mode": "normalized"}
TRAIN_ENV = {**POLICY_ENV, "reward_mode": "progress"}
#: what the monitor CSVs record of each episode, beside the return and length
INFO_KEYS = ("S_t", "is_success", "fell", "distance_m")
#: PPO's settings: SB3's defaults but for the rollout (256 steps x 2 envs; episodes are ~30
#: steps) and the initial action std (exp(-1.5) = 0.22 of the normalized box: SB3's 1.0 throws
#: the gait across the whole box and the robot falls)
PPO_SETTINGS = {
    "n_steps": 256,
    "batch_size": 64,
    "n_epochs": 10,
    "learning_rate": 3e-4,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "policy_kwargs": {"log_std_init": -1.5, "net_arch": [64, 64]},
}


def cpu_model() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo), else the platform's machine type."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.partition(":")[2].strip()
    except OSError:
        pass
    return platform.machine()


def robust_randomization() -> dict:
    """configs/robust.yaml's ``evaluation.randomize`` (the robust run's scenarios)."""
    return dict(read_config_file(config_path("robust"))["evaluation"]["randomize"])


def train_env() -> gym.Env:
    """One training env: the learning modes, the robust run's randomization."""
    randomize = {
        k: tuple(v) if isinstance(v, list) else v for k, v in robust_randomization().items()
    }
    return gym.make(ENV_ID, **TRAIN_ENV, **randomize)


def make_env(rank: int, monitor_dir: Path):
    """A factory of one training env (for SubprocVecEnv), its episodes logged to a CSV."""

    def build():
        import torch
        from stable_baselines3.common.monitor import Monitor

        torch.set_num_threads(1)
        return Monitor(train_env(), str(monitor_dir / f"env{rank}"), info_keywords=INFO_KEYS)

    return build


def train(args: argparse.Namespace, out: Path) -> tuple[Path, dict]:
    """PPO until the wall-time or step budget; the model file and what the run did."""
    # the [rl] extra, imported here: the parser and the judge's request import without it
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import SubprocVecEnv, VecNormalize

    class WallClock(BaseCallback):
        """Stops training after ``seconds`` of wall time."""

        def __init__(self, seconds: float) -> None:
            super().__init__()
            self.seconds = seconds
            self.start = time.perf_counter()

        def _on_step(self) -> bool:
            return time.perf_counter() - self.start < self.seconds

    monitor_dir = out / "monitor"
    monitor_dir.mkdir(parents=True, exist_ok=True)
    venv = SubprocVecEnv([make_env(i, monitor_dir) for i in range(args.envs)])
    venv.seed(args.seed)
    venv = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=PPO_SETTINGS["gamma"])
    model = PPO("MlpPolicy", venv, seed=args.seed, device="cpu", verbose=0, **PPO_SETTINGS)
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=WallClock(60.0 * args.minutes))
    wall = time.perf_counter() - start
    path = out / "model.zip"
    model.save(path)
    venv.close()
    return path, {"timesteps": int(model.num_timesteps), "train_wall_s": wall}


def episodes(monitor_dir: Path) -> dict[str, np.ndarray]:
    """Every training episode of the monitor CSVs, in the order they ended: the columns r
    (return), l (length), t (wall s), INFO_KEYS, and timesteps (cumulative env steps)."""
    rows = []
    for path in sorted(monitor_dir.glob("*.monitor.csv")):
        with path.open() as f:
            f.readline()  # the monitor's JSON header
            rows += list(csv.DictReader(f))
    rows.sort(key=lambda r: float(r["t"]))
    value = {"True": 1.0, "False": 0.0}
    data = {
        k: np.array([value[r[k]] if r[k] in value else float(r[k]) for r in rows])
        for k in ("r", "l", "t", *INFO_KEYS)
    }
    data["timesteps"] = np.cumsum(data["l"])
    return data


def rolling_mean(x: np.ndarray, window: int) -> np.ndarray:
    """The mean of the last ``window`` values (fewer at the start)."""
    total = np.concatenate([[0.0], np.cumsum(x)])
    end = np.arange(1, len(x) + 1)
    begin = np.maximum(end - window, 0)
    return (total[end] - total[begin]) / (end - begin)


def plot_learning_curve(data: dict[str, np.ndarray], path: Path, window: int = 50) -> None:
    """Rolling means over ``window`` training episodes: return, S_t, success and fall shares."""
    fig = Figure(figsize=(13, 3.6))
    axes = fig.subplots(1, 3)
    x = data["timesteps"] / 1000.0
    axes[0].plot(x, rolling_mean(data["r"], window))
    axes[0].set_ylabel("episode return (progress reward)")
    axes[1].plot(x, rolling_mean(data["S_t"], window), color="C1")
    axes[1].set_ylabel("final S_t (Eq 4)")
    axes[2].plot(x, 100 * rolling_mean(data["is_success"], window), label="reached", color="C2")
    axes[2].plot(x, 100 * rolling_mean(data["fell"], window), label="fell", color="C3")
    axes[2].set_ylabel("% of episodes")
    axes[2].legend()
    for ax in axes:
        ax.set_xlabel("env steps (gait cycles), thousands")
        ax.grid(alpha=0.3)
    fig.suptitle(f"PPO on randomized slope 1, training episodes (rolling mean of {window})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def held_out_request(args: argparse.Namespace) -> HeldOutRequest:
    """The judge's held-out test: ``--episodes`` variants of slope 1 and slope 2 (``evolve
    evaluate --seed 0``'s), on ``--envs`` worker processes."""
    return HeldOutRequest(episodes_per_course=args.episodes, workers=args.envs, backend="process")


def judge(args: argparse.Namespace, model: Path) -> dict:
    """``evolve evaluate``'s held-out test of the GA's best (its best and the default gait) and
    the PPO policy, on the same scenarios."""
    policy = Policy(SB3Policy(model), POLICY_ENV, str(model))
    return evaluate_gaits(
        read_best(Path(args.best)),
        held_out_request(args),
        only=("best", "default"),
        policies={"ppo": policy},
    )


def rl_versions() -> dict[str, str]:
    """The versions of the [rl] extra's packages."""
    import stable_baselines3
    import torch

    return {"stable-baselines3": stable_baselines3.__version__, "torch": torch.__version__}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="runs/ppo", help="output directory")
    p.add_argument("--minutes", type=float, default=30.0, help="training wall-time budget")
    p.add_argument("--timesteps", type=int, default=1_000_000, help="training step budget")
    p.add_argument("--envs", type=int, default=2, help="training envs (processes)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--best", required=True, help="the GA's robust best.json (evolve run robust)")
    p.add_argument("--episodes", type=int, default=30, help="held-out variants per course")
    p.add_argument("--skip-training", action="store_true", help="judge out/model.zip again")
    return p


def main(argv: list[str] | None = None) -> int:
    import torch

    args = parser().parse_args(argv)
    held_out_request(args)  # a bad --episodes or --envs fails now, not after the training
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)
    run_file = out / "run.json"
    if args.skip_training:
        model, record = out / "model.zip", json.loads(run_file.read_text())
    else:
        model, record = train(args, out)
        record |= {
            "settings": {**PPO_SETTINGS, "envs": args.envs, "seed": args.seed},
            "env": {"id": ENV_ID, **TRAIN_ENV, "randomize": robust_randomization()},
            "cpu": cpu_model(),
            "cpu_count": os.cpu_count(),
            "load_average": os.getloadavg(),
            "versions": {**versions(), **rl_versions()},
        }
        run_file.write_text(json.dumps(record, indent=2))
    data = episodes(out / "monitor")
    plot_learning_curve(data, out / "learning_curve.png")
    start = time.perf_counter()
    result = judge(args, model)
    record["judge_wall_s"] = time.perf_counter() - start
    record["training_episodes"] = len(data["r"])
    run_file.write_text(json.dumps(record, indent=2))
    write_json(out / "evaluate.json", result)
    table = tables(result["summary"], markdown=True)
    (out / "table.md").write_text(table)
    print(json.dumps({k: v for k, v in record.items() if k != "settings"}, indent=1))
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
