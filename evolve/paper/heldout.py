"""Section 9 of the report: Fig 5 re-judged on courses no search was tuned on.

The paper's Fig 5 shows the GA-tuned trajectory climbing the slope it was tuned on. A user runs
the GA to get a gait that climbs, so the question here is whether a tuned gait climbs randomized
variants of the courses that no tuning scenario used: the best of configs/yaw.yaml (the paper's
search: one deterministic slope-1 episode), the best of configs/robust.yaml (tuned over
randomized slope-1 scenarios), the controller's default gait and the paper's Sec III.E gait, all
on the same held-out variants of slope 1 and slope 2 (``evolve evaluate``'s seeds and
randomization). Slope 2 is never tuned on. Each run's gaits trot under that run's env: the
yaw-tuned one under Sec II's conditions (configs/yaw.yaml: no yaw control), the others with
every control on (configs/robust.yaml).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from evolve.commands.evaluate import (
    DEFAULT_COURSES,
    HeldOutRequest,
    evaluate_gaits,
    read_best,
)
from evolve.commands.plots import plot_evaluate
from evolve.ga.outputs import BEST_FILE
from evolve.paper.jobs import Settings
from evolve.paper.report import Report, md_table

#: held-out variants per course: the full report, and the quick one
EPISODES, QUICK_EPISODES = 50, 2
#: the gaits of the section, in the table's order: (label, run, gait in that run's evaluation)
GAITS = (
    ("yaw-tuned", "yaw", "best"),
    ("robust-tuned", "robust", "best"),
    ("default", "robust", "default"),
    ("paper", "robust", "paper"),
)
#: the columns of the section's table: (summary key, header)
COLUMNS = (
    ("reached_pct", "reached %"),
    ("fell_pct", "fell %"),
    ("max_yaw_deg", "|yaw| deg"),
    ("slip_m_s", "slip m/s"),
    ("S_t_mean", "S_t mean"),
    ("S_t_p5", "S_t p5"),
)


def _held_out(run_dir: Path, settings: Settings, only: tuple[str, ...] | None = None) -> dict:
    """``evolve evaluate`` of a finished run, in this process's terms (``only``: those of its
    gaits)."""
    request = HeldOutRequest(
        courses=DEFAULT_COURSES,
        episodes_per_course=QUICK_EPISODES if settings.quick else EPISODES,
        seed=0,
        workers=settings.workers,
        backend="process",
    )
    return evaluate_gaits(read_best(run_dir / BEST_FILE), request, only=only)


def held_out_summary(evaluations: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """course -> gait label -> its held-out numbers, from the runs' evaluations."""
    return {
        course: {label: evaluations[run]["summary"][course][gait] for label, run, gait in GAITS}
        for course in DEFAULT_COURSES
    }


def held_out_episodes(evaluations: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Every held-out episode of the section's gaits, labelled as the table labels them."""
    return [
        {**e, "gait": label}
        for label, run, gait in GAITS
        for e in evaluations[run]["episodes"]
        if e["gait"] == gait
    ]


def exp_heldout(report: Report, settings: Settings, yaw_run: Path, robust_run: Path) -> None:
    """[Fig 5, held out] the tuned gaits and the two fixed ones on unseen randomized courses."""
    # the default and paper gaits once, beside the robust run's best: the yaw run adds its best
    evaluations = {
        "yaw": _held_out(yaw_run, settings, only=("best",)),
        "robust": _held_out(robust_run, settings),
    }
    summary = held_out_summary(evaluations)
    figure = report.figure("fig5_held_out.png")
    plot_evaluate(summary, held_out_episodes(evaluations), figure)
    robust = evaluations["robust"]
    tables = []
    for course, by_gait in summary.items():
        rows = [[label] + [_cell(s, key) for key, _ in COLUMNS] for label, s in by_gait.items()]
        n = next(iter(by_gait.values()))["episodes"]
        tables.append(
            f"**{course}**, {n} held-out variants\n\n"
            + md_table(["gait", *(h for _, h in COLUMNS)], rows)
        )
    randomize = ", ".join(f"{k} {v}" for k, v in robust["randomize"].items())
    yaw_env, robust_env = (
        ", ".join(f"{k}={v}" for k, v in evaluations[run]["env"]["kwargs"].items())
        or "the env's defaults, every control on"
        for run in ("yaw", "robust")
    )
    text = f"""## 9. Fig 5 on held-out courses: do tuned gaits climb what they were not tuned on?

Every gait on the same randomized variants of slope 1 and slope 2 ({randomize}), drawn from
held-out seeds that no tuning scenario uses (`evolve evaluate`; slope 2 is never tuned on).
"yaw-tuned" is the best of configs/yaw.yaml (the paper's search: tuned for one deterministic
start), trotted as it was tuned ({yaw_env}); "robust-tuned" the best of configs/robust.yaml
(tuned over randomized slope-1 scenarios), "default" the controller's default gait, "paper" the
paper's Sec III.E gait, these three under {robust_env}.
|yaw| is the mean of the measured maxima; slip the mean of min(0, the slowest cycle-average
velocity); S_t under the default (monotone) reading.

{(chr(10) * 2).join(tables)}

![Fig 5 held out](fig5_held_out.png)
"""
    report.add(
        "heldout",
        text,
        {
            "summary": summary,
            "episodes_per_course": robust["episodes_per_course"],
            "randomize": robust["randomize"],
            "runs": {k: v["source"] for k, v in evaluations.items()},
            "wall_s": sum(v["wall_s"] for v in evaluations.values()),
        },
    )


def _cell(s: Mapping[str, Any], key: str) -> str:
    value = s[key]
    if value is None:
        return "-"
    return f"{value:.3f}" if key == "slip_m_s" else f"{value:.1f}"
