"""Section 7 of the report: the studies behind the model card's deviations
(hunter_env/assets/README.md "Deviations"): gait period x foot height, control rate, physics
timestep, contact damping."""

from __future__ import annotations

from typing import Any

from evolve.paper.facts import PAPER_GAIT, PAPER_PERIOD_S
from evolve.paper.jobs import Job, JobRunner, Settings, pairs, summarize
from evolve.paper.report import Report, md_table
from hunter_env.clock import is_whole
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT
from hunter_env.world.model import DEFAULT_TIMESTEP, ContactParams, paper_damping_ratio

#: each study's courses and how long a run lasts there (s): the flat course's goal is not
#: reached in 20 s
COURSES_S = (("slope1", 50.0), ("flat", 20.0))


def study_jobs(settings: Settings) -> list[Job]:
    """Every run of the four studies, labelled "study|setting"."""
    quick = settings.quick
    grid_t = (0.8, 1.0) if quick else (0.6, 0.7, 0.8, 0.9, 1.0)
    grid_h = (0.03,) if quick else (0.03, 0.05, 0.08)
    rates = (0.002, 0.01) if quick else (0.002, 0.004, 0.006, 0.008, 0.01, 0.012, 0.02)
    # the physics timesteps that divide the default control period
    steps = (0.002,) if quick else (0.0005, 0.001, 0.002, 0.0025, 0.004, 0.005)
    steps = tuple(dt for dt in steps if is_whole(DEFAULT_CONTROL_DT, dt))
    zeta = round(paper_damping_ratio(), 3)
    zetas = (zeta, 1.0) if quick else (zeta, 0.3, 1.0)

    def repeated(study: str, name: str, **job: Any) -> list[Job]:
        return [Job(label=f"{study}|{name}", seed=s, **job) for s in settings.seeds]

    jobs: list[Job] = []
    for period in grid_t:
        for height in grid_h:
            for course, secs in COURSES_S:
                jobs += repeated(
                    "period",
                    f"T={period}, h_f={height}, {course}",
                    course=course,
                    seconds=secs,
                    gait=pairs(period_s=period, foot_height_m=height),
                )
    for c in rates:
        for course, secs in COURSES_S:
            jobs += repeated(
                "control",
                f"control_dt={c}, {course}",
                course=course,
                seconds=min(secs, 40.0),
                sim=pairs(control_dt=c),
            )
    for dt in steps:
        jobs += repeated(
            "timestep", f"physics_dt={dt}, slope1", seconds=40.0, sim=pairs(physics_dt=dt)
        )
    for z in zetas:
        for course, secs in COURSES_S:
            jobs += repeated(
                "contact",
                f"dampratio={z}, {course}",
                course=course,
                seconds=min(secs, 40.0),
                contact=pairs(dampratio=z),
            )
    return jobs


TITLES = {
    "period": (
        f"Gait period T and foot height h_f (paper: T {PAPER_PERIOD_S} s, h_f "
        f"{PAPER_GAIT['foot_height_m']:.3f} m)"
    ),
    "control": f"Control period (default {DEFAULT_CONTROL_DT:g} s)",
    "timestep": f"Physics timestep (default {DEFAULT_TIMESTEP:g} s)",
    "contact": (
        f"Contact damping ratio (paper's damper on a stance foot: "
        f"{paper_damping_ratio():.3f}; default {ContactParams().dampratio:g})"
    ),
}


def exp_deviations(report: Report, settings: Settings, runner: JobRunner) -> None:
    """The four studies, one table each."""
    runs = runner.run(study_jobs(settings))
    results: dict[str, dict[str, Any]] = {}
    for run in runs:
        study, name = run["label"].split("|")
        results.setdefault(study, {}).setdefault(name, []).append(run)
    tables, numbers = [], {}
    for study, named in results.items():
        rows = []
        numbers[study] = {}
        for name, group in named.items():
            s = summarize(group)
            numbers[study][name] = s
            rows.append(
                [
                    name,
                    f"{s['reached_end']}/{s['runs']}",
                    f"{s['fell']}/{s['runs']}",
                    s["distance_m"],
                    s["P_deg"],
                    s["R_deg"],
                    s["Y_deg"],
                ]
            )
        tables.append(
            f"**{TITLES[study]}**\n\n"
            + md_table(
                [
                    "setting",
                    "reached end",
                    "fell",
                    "distance (m)",
                    "max |pitch|",
                    "max |roll|",
                    "max |yaw|",
                ],
                rows,
            )
        )
    text = (
        "## 7. The deviations' evidence (model card, "
        '`hunter_env/assets/README.md "Deviations"`)\n\n'
        f"{len(settings.seeds)} seed(s) per row; slope 1 runs 40-50 s, flat runs 20 s (the "
        "flat course's goal is not reached in 20 s).\n\n" + "\n\n".join(tables) + "\n"
    )
    report.add("deviations", text, numbers)
