"""Section 10 of the report: does the outcome converge in the control rate and the physics
timestep, and does the paper's own gait trot? (``evolve reproduce --only convergence``.)

A controller is a continuous-time law; a simulated outcome that flips with the rate the law is
sampled at, or with the integrator's step, is an artifact. The study runs the default gait on
slope 1 and slope 2 from ``Settings.convergence_seeds`` reset-noise seeds at each control period
of :data:`CONTROL_DTS` (physics at :data:`PHYSICS_FOR_RATES`, which divides them all) and at each
physics timestep of :data:`PHYSICS_DTS` (control at the default rate), then the paper's Sec III.E
gait (``paper_action()`` at T = 1 s) on flat ground, slope 1 and slope 2 at the default rates.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from evolve.paper.facts import PAPER_GAIT, PAPER_PERIOD_S
from evolve.paper.jobs import Job, JobRunner, Settings, pairs, summarize
from evolve.paper.report import Report, md_table
from hunter_env.clock import is_whole
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT
from hunter_env.world.model import DEFAULT_TIMESTEP

#: control periods of the rate study (s), and the physics timestep they all run at (s)
CONTROL_DTS = (0.001, 0.002, 0.004, 0.005, 0.01)
PHYSICS_FOR_RATES = 0.001
#: physics timesteps of the timestep study (s), at the default control period
PHYSICS_DTS = (0.0005, 0.001, 0.002)
#: course -> how long a run may last (s): enough for the slowest gait to reach the end
COURSE_S = {"slope1": 60.0, "slope2": 90.0}
#: the paper gait's courses: the flat one is a 20 s trot (its goal is not reached in 20 s)
PAPER_COURSE_S = {"flat": 20.0, **COURSE_S}
#: the targets: reached the end in at least this share of the seeds at every setting, and the
#: mean max |yaw| within this many degrees across the settings of a course
MIN_REACHED = 0.9
MAX_YAW_SPREAD_DEG = 2.0
#: Sec III.E's gait at the paper's period
PAPER_JOB_GAIT = pairs(**PAPER_GAIT, period_s=PAPER_PERIOD_S)


def settings_grid(quick: bool) -> list[tuple[float, float]]:
    """(control_dt, physics_dt) of every setting, once each: the rate study, then the
    timestep study's other timesteps (those that divide the default control period)."""
    rates = (0.002, DEFAULT_CONTROL_DT) if quick else CONTROL_DTS
    steps = (PHYSICS_FOR_RATES, 0.002) if quick else PHYSICS_DTS
    grid = [(c, PHYSICS_FOR_RATES) for c in sorted(set(rates))]
    grid += [(DEFAULT_CONTROL_DT, p) for p in steps if is_whole(DEFAULT_CONTROL_DT, p)]
    return list(dict.fromkeys(grid))


def convergence_jobs(settings: Settings) -> list[Job]:
    """Every run of the section, labelled "study|course|control_dt|physics_dt" (study "rates"
    for the default gait, "paper" for the paper's), one per seed."""
    courses = {"slope1": 40.0} if settings.quick else COURSE_S
    paper_courses = {"flat": 20.0} if settings.quick else PAPER_COURSE_S
    groups = [
        (f"rates|{course}|{c:g}|{p:g}", course, secs, {"sim": pairs(control_dt=c, physics_dt=p)})
        for c, p in settings_grid(settings.quick)
        for course, secs in courses.items()
    ]
    paper = f"{DEFAULT_CONTROL_DT:g}|{DEFAULT_TIMESTEP:g}"
    groups += [
        (f"paper|{course}|{paper}", course, secs, {"gait": PAPER_JOB_GAIT})
        for course, secs in paper_courses.items()
    ]
    return [
        Job(label=label, course=course, seconds=secs, seed=seed, **job)
        for label, course, secs, job in groups
        for seed in settings.convergence_seeds
    ]


def trotted(run: dict[str, Any]) -> bool:
    """Reached the end of a sloped course; on flat ground, trotted the whole run upright."""
    if run["job"]["course"] == "flat":
        return run["outcome"] == "time"
    return bool(run["reached_end"])


def verdicts(rows: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per course: the fewest seeds that reached the end at any setting, the spread of the mean
    max |yaw| across the settings, and whether both targets hold."""
    out: dict[str, dict[str, Any]] = {}
    for course in COURSE_S:
        mine = [r for r in rows.values() if r["course"] == course and r["study"] != "paper"]
        if not mine:
            continue
        share = min(r["trotted"] / r["runs"] for r in mine)
        yaws = [r["Y_deg"] for r in mine]
        spread = float(max(yaws) - min(yaws))
        out[course] = {
            "min_reached_share": share,
            "yaw_spread_deg": spread,
            "converged": share >= MIN_REACHED and spread <= MAX_YAW_SPREAD_DEG,
        }
    return out


def exp_convergence(report: Report, settings: Settings, runner: JobRunner) -> None:
    """The rate and timestep study and the paper's gait: two tables and the verdicts."""
    runs = runner.run(convergence_jobs(settings))
    groups: dict[str, list[dict[str, Any]]] = {}
    for run in runs:
        groups.setdefault(run["label"], []).append(run)
    rows: dict[str, dict[str, Any]] = {}
    for label, group in groups.items():
        study, course, control, physics = label.split("|")
        rows[label] = {
            "study": study,
            "course": course,
            "control_dt": control,
            "physics_dt": physics,
            "trotted": sum(trotted(r) for r in group),
            "max_yaw_deg_per_seed": [float(r["max_yaw_deg"]) for r in group],
            **summarize(group),
        }
    verdict = verdicts(rows)
    header = ["course", "control (ms)", "physics (ms)", "reached end", "fell"]
    header += ["max |pitch|", "max |roll|", "max |yaw| (deg)", "yaw sd"]

    def line(r: dict[str, Any]) -> list[Any]:
        return [
            r["course"],
            f"{float(r['control_dt']) * 1e3:g}",
            f"{float(r['physics_dt']) * 1e3:g}",
            f"{r['trotted']}/{r['runs']}",
            f"{r['fell']}/{r['runs']}",
            r["P_deg"],
            r["R_deg"],
            r["Y_deg"],
            float(np.std(r["max_yaw_deg_per_seed"])),
        ]

    ordered = sorted(
        (r for r in rows.values() if r["study"] != "paper"),
        key=lambda r: (r["course"], float(r["control_dt"]), float(r["physics_dt"])),
    )
    paper = [r for r in rows.values() if r["study"] == "paper"]
    targets = "; ".join(
        f"{course}: fewest reached {v['min_reached_share']:.0%}, yaw spread "
        f"{v['yaw_spread_deg']:.1f} deg -> {'converged' if v['converged'] else 'NOT converged'}"
        for course, v in verdict.items()
    )
    paper_rows = [line(r) for r in paper]
    text = (
        "## 10. Convergence in the control rate and the physics timestep; the paper's gait\n\n"
        f"Default gait, {len(settings.convergence_seeds)} reset-noise seed(s) per row; control "
        f"periods at physics {PHYSICS_FOR_RATES * 1e3:g} ms, physics timesteps at the default "
        f"control period ({DEFAULT_CONTROL_DT * 1e3:g} ms). Targets: reached the end in at least "
        f"{MIN_REACHED:.0%} of the seeds at every setting and the mean max |yaw| within "
        f"{MAX_YAW_SPREAD_DEG:g} deg across settings. {targets}.\n\n"
        + md_table(header, [line(r) for r in ordered])
        + "\n\n**The paper's Sec III.E gait** (`paper_action()`, T = "
        f"{PAPER_PERIOD_S:g} s), at the default rates; flat ground: a 20 s trot without a fall.\n\n"
        + md_table(["course", *header[1:3], "trotted / reached end", *header[4:]], paper_rows)
        + "\n"
    )
    report.add("convergence", text, {"rows": rows, "verdicts": verdict})
