"""What a run leaves for people: the fitness plot, the summary table, and the replay of a gait
with its body-angle and foot-trajectory plots (and optionally a video or the live viewer).

The replay runs the same :func:`evolve.fitness.run_episode` as the GA, with the run's reset seed,
so it reproduces the stored fitness exactly; to record per-control-step data it wraps the
simulation's ``control_step`` (``env.unwrapped.sim``, a :class:`hunter_env.simulation.HunterSim`),
which leaves the env's own logic untouched.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

LEG_NAMES = ("FL", "FR", "HL", "HR")


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# -- fitness -------------------------------------------------------------------------------------
def plot_fitness(rows: Sequence[Mapping[str, Any]], path: Path, fitness_key: str = "S_t") -> None:
    """Best and mean fitness per generation (min-max band shaded)."""
    plt = pyplot()
    gen = [r["gen"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    if rows:
        ax.fill_between(gen, [r["min"] for r in rows], [r["max"] for r in rows], alpha=0.15,
                        color="C0", label="min-max")
        ax.plot(gen, [r["max"] for r in rows], "o-", color="C0", label="best")
        ax.plot(gen, [r["mean"] for r in rows], "s--", color="C1", label="mean")
    ax.set_xlabel("generation")
    ax.set_ylabel(f"fitness {fitness_key} (Eq 4)")
    ax.set_title("GA fitness per generation")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# -- summary -------------------------------------------------------------------------------------
def read_logbook(path: Path) -> list[dict[str, Any]]:
    """logbook.csv -> rows with numbers as numbers."""
    rows = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            rows.append({k: _number(v) for k, v in row.items()})
    return rows


def _number(text: str) -> Any:
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def format_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A plain-text table, numbers right-aligned with 6 significant digits."""
    def cell(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.6g}"
        return "" if v is None else str(v)

    cells = [[cell(r.get(c)) for c in columns] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(columns, widths, strict=True)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(lines)


def summary(run_dir: Path) -> str:
    """The text of ``evolve show``: status, per-generation table, best genes and score."""
    run_dir = Path(run_dir)
    from evolve.config import read_config_file

    config = read_config_file(run_dir / "config.yaml")
    total = config.get("ga", {}).get("generations", "?")
    rows = read_logbook(run_dir / "logbook.csv") if (run_dir / "logbook.csv").is_file() else []
    done = rows[-1]["gen"] if rows else 0
    state = "complete" if done == total else f"incomplete (resume with: evolve resume {run_dir})"
    out = [f"run {run_dir}: {config.get('env', {}).get('id')}, fitness {config.get('fitness')}, "
           f"seed {config.get('seed')}, {done}/{total} generations, {state}", ""]
    if rows:
        gene_cols = [c for c in rows[0] if c.startswith("best_")]
        out.append(format_table(rows, ["gen", "evals", "reused", "failed", "min", "mean", "max",
                                       "std",
                                       *gene_cols, "wall_s", "evals_per_s"]))
        out.append("")
        walls = sum(r["wall_s"] for r in rows)
        evals = sum(r["evals"] for r in rows)
        out.append(f"{evals} evaluations in {walls:.1f} s of generations "
                   f"({evals / walls if walls else 0:.2f} evals/s)")
    best_path = run_dir / "best.json"
    if best_path.is_file():
        best = json.loads(best_path.read_text())
        out += ["", f"best: {best['fitness_key']} = {best['fitness']:.6g} "
                    f"(generation {best.get('generation')})"]
        out.append(format_table([{"component": k, "value": v,
                                  "gene": "yes" if k in best["genes"] else "fixed"}
                                 for k, v in best["action"].items()],
                                ["component", "value", "gene"]))
        out += ["", "score breakdown:", format_score(best.get("score", {}))]
    return "\n".join(out)


def format_score(score: Mapping[str, Any]) -> str:
    return "\n".join(f"  {k:<14} {v:.6g}" if isinstance(v, float) else f"  {k:<14} {v}"
                     for k, v in score.items() if v is not None)


# -- replay --------------------------------------------------------------------------------------
@dataclass
class EpisodeTrace:
    """Per-control-step read-outs of one episode."""

    time_s: list[float] = field(default_factory=list)
    rpy: list[tuple[float, float, float]] = field(default_factory=list)
    #: the controller's foot targets in the body frame (4 x 3, m): the ellipses of Eq (1)-(9)
    foot_target: list[np.ndarray] = field(default_factory=list)
    #: the feet in the world frame (4 x 3, m)
    foot_world: list[np.ndarray] = field(default_factory=list)
    trunk_x: list[float] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.time_s)


class Recorder:
    """Wraps ``env.unwrapped.sim.control_step`` to record an :class:`EpisodeTrace`; optionally
    grabs a frame every ``frame_every`` control steps (render_mode "rgb_array")."""

    def __init__(self, frame_every: int = 0) -> None:
        self.trace = EpisodeTrace()
        self.frame_every = frame_every

    def install(self, env) -> None:
        """``on_reset`` hook of run_episode: the sim may be rebuilt at reset, so wrap it there."""
        base = env.unwrapped
        sim = base.sim
        step = type(sim).control_step.__get__(sim)
        trace, every = self.trace, self.frame_every

        def control_step() -> str | None:
            event = step()
            trace.time_s.append(sim.time)
            trace.rpy.append(tuple(float(a) for a in sim.rpy()))
            trace.foot_target.append(np.array(sim.controller.state.foot_target, dtype=float))
            trace.foot_world.append(np.array(sim.data.xpos[sim.sensors.foot_bodies], dtype=float))
            trace.trunk_x.append(sim.trunk_x)
            if every and len(trace.time_s) % every == 1 % every:
                trace.frames.append(base.render())
            return event

        sim.control_step = control_step


def plot_body_angles(trace: EpisodeTrace, path: Path, title: str = "") -> None:
    """Roll, pitch, yaw (deg) over time (paper Figs 14, 18)."""
    plt = pyplot()
    rpy = np.degrees(np.array(trace.rpy)) if len(trace) else np.zeros((0, 3))
    fig, ax = plt.subplots(figsize=(7.0, 4.0), layout="constrained")
    for i, name in enumerate(("roll", "pitch", "yaw")):
        ax.plot(trace.time_s, rpy[:, i], label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("body angle (deg)")
    ax.set_title(title or "body angles")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_foot_trajectory(trace: EpisodeTrace, path: Path, title: str = "") -> None:
    """Left: each foot's target in the body frame, x-z (the ellipses, paper Fig 16). Right: the
    feet's world height along the course."""
    plt = pyplot()
    fig, (ax_body, ax_world) = plt.subplots(1, 2, figsize=(11.0, 4.2), layout="constrained")
    if len(trace):
        target = np.array(trace.foot_target)
        world = np.array(trace.foot_world)
        for leg, name in enumerate(LEG_NAMES):
            ax_body.plot(target[:, leg, 0], target[:, leg, 2], lw=0.8, label=name)
            ax_world.plot(world[:, leg, 0], world[:, leg, 2], lw=0.8, label=name)
    ax_body.set_xlabel("x, body frame (m)")
    ax_body.set_ylabel("z, body frame (m)")
    ax_body.set_title("foot targets (body frame)")
    ax_body.set_aspect("equal", adjustable="datalim")
    ax_world.set_xlabel("x, world (m)")
    ax_world.set_ylabel("foot height, world (m)")
    ax_world.set_title("feet along the course")
    for ax in (ax_body, ax_world):
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=100)
    plt.close(fig)


@dataclass
class ReplayOutcome:
    result: Any  # fitness.EvalResult
    trace: EpisodeTrace
    files: list[Path]
    #: the fitness best.json recorded (None when the course was changed)
    stored_fitness: float | None


def load_best(path: Path) -> tuple[dict, Path]:
    """best.json (a run directory or the file itself) -> (data, directory for the plots)."""
    path = Path(path)
    file = path / "best.json" if path.is_dir() else path
    if not file.is_file():
        from evolve.config import ConfigError

        raise ConfigError([f"{path}: no best.json there (give a run directory or a best.json)"],
                          "replay")
    return json.loads(file.read_text()), file.parent


def replay(best: Mapping[str, Any], out_dir: Path, course: str | None = None,
           video: Path | None = None, viewer: bool = False,
           max_episode_steps: int | None = None, fps: float = 25.0) -> ReplayOutcome:
    """Run the genome of ``best`` (best.json data) again, record it, write the plots."""
    from evolve.fitness import make_env, run_episode

    env_cfg = best["env"]
    kwargs = dict(env_cfg.get("kwargs") or {})
    if course is not None:
        kwargs["course"] = course
    if video is not None:
        kwargs["render_mode"] = "rgb_array"
    elif viewer:
        kwargs["render_mode"] = "human"
    steps = max_episode_steps or env_cfg.get("max_episode_steps")
    env = make_env(env_cfg["id"], kwargs, steps)
    frame_every = 0
    if video is not None:
        control_dt = float(getattr(env.unwrapped.sim.config, "control_dt", 0.01))
        frame_every = max(1, round(1.0 / (fps * control_dt)))
    recorder = Recorder(frame_every)
    action = np.array(list(best["action"].values()), dtype=np.float64)
    try:
        result = run_episode(env, action, int(best["reset_seed"]), best["fitness_key"],
                             float(best.get("failure_fitness", -1.0)), on_reset=recorder.install)
    finally:
        env.close()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    where = course or kwargs.get("course")
    title = (f"{env_cfg['id']}{f' on {where}' if where else ''}: "
             f"{best['fitness_key']} = {result.fitness:.4g}")
    suffix = f"-{course}" if course else ""
    files = [out_dir / f"body_angles{suffix}.png", out_dir / f"foot_trajectory{suffix}.png"]
    plot_body_angles(recorder.trace, files[0], title)
    plot_foot_trajectory(recorder.trace, files[1], title)
    if video is not None:
        import imageio.v2 as imageio

        control_dt = recorder.trace.time_s[1] - recorder.trace.time_s[0] \
            if len(recorder.trace) > 1 else 0.01
        imageio.mimwrite(video, recorder.trace.frames, fps=1.0 / (frame_every * control_dt))
        files.append(Path(video))
    stored = None if course is not None and course != (env_cfg.get("kwargs") or {}).get(
        "course") else best.get("fitness")
    return ReplayOutcome(result, recorder.trace, files, stored)


def fitness_matches(a: float | None, b: float | None) -> bool:
    return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
