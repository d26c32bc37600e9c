"""Every figure evolve draws, with matplotlib's Agg backend (files, no window).

- :func:`plot_fitness`: a run's best and mean fitness per generation (``fitness.png``);
- :func:`plot_body_angles`, :func:`plot_foot_trajectory`: one replayed episode
  (``evolve replay``, an :class:`evolve.commands.replay.EpisodeTrace`);
- :func:`plot_angles`, :func:`plot_xy`: the figures of ``evolve reproduce``'s report;
- :func:`plot_evaluate`: ``evolve evaluate``'s held-out test (``evaluate.png``);
- :func:`plot_ladder`: one family of ``evolve frontier`` (``frontier_<family>.png``);
- :func:`plot_weight_study`: the report's study of Eq (4)'s weights (``weights.png``).
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from evolve.records.atomicio import atomic_write
from hunter_env.names import LEGS


class EpisodeTrace(Protocol):
    """What the episode plots read from a trace (evolve.commands.replay.EpisodeTrace has it):
    per control step the time (s), roll-pitch-yaw (rad), the foot targets (body frame) and the
    feet (world frame)."""

    time_s: Sequence[float]
    rpy: Sequence[tuple[float, float, float]]
    foot_target: Sequence[np.ndarray]
    foot_world: Sequence[np.ndarray]

    def __len__(self) -> int: ...


def pyplot():
    """matplotlib.pyplot on the Agg backend (imported late: the backend is chosen first)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, dpi: int) -> None:
    """``fig`` into ``path`` (its format from the suffix) whole or not at all (a full disk leaves
    no empty or cut PNG: :func:`~evolve.records.atomicio.atomic_write`), then closed."""
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
    finally:
        pyplot().close(fig)
    atomic_write(Path(path), buffer.getvalue())


def plot_fitness(rows: Sequence[Mapping[str, Any]], path: Path, fitness_key: str = "S_t") -> None:
    """Best and mean fitness per generation (min-max band shaded); ``rows`` are logbook rows."""
    plt = pyplot()
    gen = [r["gen"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    if rows:
        ax.fill_between(
            gen,
            [r["min"] for r in rows],
            [r["max"] for r in rows],
            alpha=0.15,
            color="C0",
            label="min-max",
        )
        ax.plot(gen, [r["max"] for r in rows], "o-", color="C0", label="best")
        ax.plot(gen, [r["mean"] for r in rows], "s--", color="C1", label="mean")
    ax.set_xlabel("generation")
    ax.set_ylabel(f"fitness {fitness_key} (Eq 4)")
    ax.set_title("GA fitness per generation")
    ax.grid(alpha=0.3)
    if rows:
        ax.legend()
    save_figure(fig, path, dpi=100)


# -- one replayed episode ------------------------------------------------------------------------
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
    save_figure(fig, path, dpi=100)


def plot_foot_trajectory(trace: EpisodeTrace, path: Path, title: str = "") -> None:
    """Left: each foot's target in the body frame, x-z (the ellipses, paper Fig 16). Right: the
    feet's world height along the course."""
    plt = pyplot()
    fig, (ax_body, ax_world) = plt.subplots(1, 2, figsize=(11.0, 4.2), layout="constrained")
    if len(trace):
        target = np.array(trace.foot_target)
        world = np.array(trace.foot_world)
        for leg, name in enumerate(LEGS):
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
    save_figure(fig, path, dpi=100)


# -- the reproduction's figures ------------------------------------------------------------------
def plot_angles(runs: Sequence[Mapping[str, Any]], path: Path, title: str) -> None:
    """Roll, pitch, yaw (deg) over time, one line per run (paper Figs 4-5, 14, 18); each run has
    a "label" and a "trace" with "t", "roll", "pitch", "yaw" (rad)."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 6.5), sharex=True, layout="constrained")
    for run in runs:
        tr = run["trace"]
        for ax, key in zip(axes, ("roll", "pitch", "yaw"), strict=True):
            ax.plot(tr["t"], np.degrees(tr[key]), label=run["label"], lw=1.2)
    for ax, key in zip(axes, ("roll", "pitch", "yaw"), strict=True):
        ax.set_ylabel(f"{key} (deg)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].legend(fontsize=8, ncol=2)
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path, dpi=90)


def plot_xy(
    series: Sequence[tuple[str, Sequence[float], Sequence[float]]],
    path: Path,
    xlabel: str,
    ylabel: str,
    title: str,
    marker: str = "",
) -> None:
    """One line per (label, x, y) series on shared axes."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.8), layout="constrained")
    for label, x, y in series:
        ax.plot(x, y, marker, label=label, lw=1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi=90)


# -- evolve evaluate -----------------------------------------------------------------------------
def plot_evaluate(
    summary: Mapping[str, Mapping[str, Mapping[str, Any]]],
    episodes: Sequence[Mapping[str, Any]],
    path: Path,
) -> None:
    """``evolve evaluate``'s figure: left, the share of held-out variants whose end each gait
    reached, per course; right, the distribution of S_t per gait and course (box: quartiles,
    whiskers: 5th-95th percentile)."""
    plt = pyplot()
    courses = list(summary)
    gaits = list(next(iter(summary.values()))) if summary else []
    fig, (ax_bar, ax_box) = plt.subplots(1, 2, figsize=(11.0, 4.2), layout="constrained")
    width = 0.8 / max(1, len(gaits))
    for g, gait in enumerate(gaits):
        x = np.arange(len(courses)) + (g - (len(gaits) - 1) / 2) * width
        shares = [summary[c][gait]["reached_pct"] for c in courses]
        ax_bar.bar(x, shares, width, label=gait, color=f"C{g}")
    ax_bar.set_xticks(np.arange(len(courses)), courses)
    ax_bar.set_ylim(0, 105)
    ax_bar.set_ylabel("reached the end (% of variants)")
    ax_bar.set_title("held-out variants whose end was reached")
    data, labels, colors = [], [], []
    for course in courses:
        for g, gait in enumerate(gaits):
            data.append([e["S_t"] for e in episodes if e["course"] == course and e["gait"] == gait])
            labels.append(f"{gait}\n{course}" if g == 0 or len(courses) == 1 else gait)
            colors.append(f"C{g}")
    if data:
        boxes = ax_box.boxplot(data, whis=(5, 95), patch_artist=True, tick_labels=labels)
        for patch, color in zip(boxes["boxes"], colors, strict=True):
            patch.set_facecolor(color)
            patch.set_alpha(0.5)
        for c in range(1, len(courses)):
            ax_box.axvline(c * len(gaits) + 0.5, color="0.6", lw=0.8)
    ax_box.set_ylabel("S_t (Eq 4)")
    ax_box.set_title("S_t per episode")
    for ax in (ax_bar, ax_box):
        ax.grid(alpha=0.3, axis="y")
    if gaits:
        ax_bar.legend(fontsize="small")
    save_figure(fig, path, dpi=100)


def plot_ladder(
    title: str,
    unit: str,
    levels: Sequence[float],
    gaits: Mapping[str, Mapping[str, Any]],
    path: Path,
    frontier_rate: float,
) -> None:
    """One family of ``evolve frontier``: the success rate per level, a line per gait (the levels
    it ran), its Wilson 95 % interval as a band, the frontier's rate as a dashed line. ``gaits``:
    name -> its ladder record (``n``, ``reached``, ``wilson95``, ``frontier``)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8), layout="constrained")
    x = np.arange(len(levels))
    for g, (name, ladder) in enumerate(gaits.items()):
        ran = [i for i, n in enumerate(ladder["n"]) if n]
        rates = [ladder["reached"][i] / ladder["n"][i] for i in ran]
        low = [ladder["wilson95"][i][0] for i in ran]
        high = [ladder["wilson95"][i][1] for i in ran]
        front = ladder["frontier"]
        label = f"{name} (frontier {'none' if front is None else f'{front:g}'})"
        ax.plot(x[ran], rates, "o-", color=f"C{g}", label=label, lw=1.4)
        ax.fill_between(x[ran], low, high, color=f"C{g}", alpha=0.15, lw=0)
    ax.axhline(frontier_rate, color="0.5", lw=0.8, ls="--")
    ax.set_xticks(x, [f"{v:g}" for v in levels])
    ax.set_xlabel(f"level ({unit})" if unit else "level")
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("reached the end (share of episodes)")
    ax.set_title(title, fontsize="medium")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="lower left")
    save_figure(fig, path, dpi=100)


# -- the weight study of evolve reproduce ----------------------------------------------------------
def plot_weight_study(
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]],
    marks: Sequence[tuple[str, float, float]],
    heat: tuple[Sequence[float], Sequence[float], np.ndarray, str],
    scatter: Sequence[tuple[str, Sequence[float], Sequence[float]]],
    path: Path,
) -> None:
    """The weight study's figure. Left: the best rank correlation per w, one line per label
    (``curves``: label -> (w values, rho)), and the marked combinations (label, w, rho).
    Middle: rho over alpha1 x alpha2 (``heat``: alpha1 values, alpha2 values, rho with a row
    per alpha1, title). Right: each genome's mean S_t (scaled to its maximum) against its success
    rate (``scatter``: label, success rates, mean S_t), jittered sideways."""
    plt = pyplot()
    fig, (ax_w, ax_heat, ax_sc) = plt.subplots(1, 3, figsize=(16.0, 4.6), layout="constrained")
    for label, (ws, rhos) in curves.items():
        ax_w.plot(ws, rhos, "o-", label=label, lw=1.2)
    for i, (label, w, rho) in enumerate(marks):
        ax_w.plot([w], [rho], "*", ms=13, color=f"C{len(curves) + i}", label=label)
    ax_w.set_xscale("log")
    ax_w.set_xlabel("w = w1 = w2 (per deg)")
    ax_w.set_ylabel("Spearman rho (mean S_t, success rate)")
    ax_w.set_title("best rho per w (over alpha1, alpha2, v_floor)", fontsize=10)
    ax_w.legend(fontsize=8)
    a1, a2, rho, title = heat
    image = ax_heat.imshow(np.asarray(rho, dtype=float), origin="lower", cmap="viridis")
    ax_heat.set_xticks(range(len(a2)), [f"{v:g}" for v in a2])
    ax_heat.set_yticks(range(len(a1)), [f"{v:g}" for v in a1])
    ax_heat.set_xlabel("alpha2 (s/m)")
    ax_heat.set_ylabel("alpha1 (m/s)")
    ax_heat.set_title(title, fontsize=10)
    fig.colorbar(image, ax=ax_heat, label="rho")
    jitter = np.random.default_rng(0)
    for i, (label, success, mean_s_t) in enumerate(scatter):
        x = np.asarray(success, dtype=float)
        y = np.asarray(mean_s_t, dtype=float)
        top = y.max() if len(y) and y.max() > 0 else 1.0
        dx = jitter.uniform(-0.02, 0.02, len(x))
        ax_sc.scatter(x + dx, y / top, s=14, alpha=0.6, marker="ox"[i % 2], label=label)
    ax_sc.set_xlabel("success rate (share of the courses whose end it reached)")
    ax_sc.set_ylabel("mean S_t / its maximum")
    ax_sc.set_title("genomes: mean S_t against success", fontsize=10)
    ax_sc.legend(fontsize=8)
    for ax in (ax_w, ax_sc):
        ax.grid(alpha=0.3)
    save_figure(fig, path, dpi=90)
