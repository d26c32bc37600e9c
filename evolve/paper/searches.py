"""The report's two GA searches (configs/yaw.yaml, configs/impedance.yaml) through evolve's run
API, and the experiments built on their best genomes: sections 1 and 2 of the report."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from evolve.commands.plots import plot_angles, plot_fitness, plot_xy
from evolve.commands.summary import read_logbook
from evolve.config.bundled import directory as configs_directory
from evolve.config.errors import ConfigError
from evolve.config.load import load_config
from evolve.ga.best import read_best
from evolve.ga.outputs import BEST_FILE, FITNESS_FIGURE, LOGBOOK_FILE
from evolve.ga.run import start
from evolve.paper.facts import (
    K_SWEEP_N_PER_M,
    K_SWEEP_STEP_N_PER_M,
    PAPER_GAIT,
    PAPER_IMPEDANCE,
    UNTUNED,
)
from evolve.paper.jobs import Job, JobRunner, Settings, pairs, summarize
from evolve.paper.report import Report, md_table
from evolve.records import streams

#: the GA of a quick report: 2 generations of 4
QUICK_GA = ("ga.generations=2", "ga.population=4", "ga.hall_of_fame=2")
#: section 1's settings (result keys): under Sec II's conditions, where Figs 4-5 are judged, and
#: with every control of Sec III on, for comparison
UNTUNED_SEC2, TUNED_SEC2 = "untuned, Sec II conditions", "GA-tuned, Sec II conditions"
UNTUNED_ALL, TUNED_ALL = "untuned, all controls", "GA-tuned, all controls"
#: Sec II's conditions as controller switches: the admittance on at configs/yaw.yaml's fixed M
#: and K, Sec III.C's yaw control off (no variable impedance, Eq (10), and so no thrust); why:
#: docs/paper.md "The trajectory search (Sec II, Table I)". configs/yaw.yaml's env.kwargs say
#: the same (a test keeps the two equal)
SEC2_CONDITIONS = {"variable_impedance": False}
#: the genes configs/yaw.yaml tunes: the trajectory
TRAJECTORY = ("stride_m", "foot_height_m", "initial_position_m", "bending_m")


def ga_run(
    config_name: str,
    out: Path,
    settings: Settings,
    reuse: str | None,
    quick_overrides: Sequence[str] = QUICK_GA,
) -> Path:
    """Run configs/<name>.yaml (shortened in quick mode) into out/ga-<name>, or reuse a run
    directory."""
    if reuse:
        run_dir = Path(reuse)
        if not (run_dir / BEST_FILE).is_file():
            raise ConfigError(
                [f"{run_dir}: no best.json (not a finished evolve run)"], "command line"
            )
        return run_dir
    overrides = list(quick_overrides) if settings.quick else []
    # the config as shipped with evolve, never a file of that name in the working directory
    config = load_config(
        configs_directory() / f"{config_name}.yaml",
        overrides,
        probe=False,
        workers=settings.workers,
    )
    run_dir = out / f"ga-{config_name}"
    run_dir.mkdir(parents=True, exist_ok=False)
    start(config, run_dir, progress=lambda line: streams.problem(f"  [{config_name}] {line}"))
    # the run's figure, as `evolve run` draws it (the GA core draws none)
    plot_fitness(read_logbook(run_dir / LOGBOOK_FILE), run_dir / FITNESS_FIGURE, config.fitness)
    return run_dir


def best_of(run_dir: Path) -> dict[str, Any]:
    """A finished run's best.json and logbook."""
    best, _ = read_best(run_dir, "evolve reproduce")
    return {"best": best, "logbook": read_logbook(run_dir / LOGBOOK_FILE)}


def gait_of(action: dict[str, float]) -> tuple:
    return pairs(**{k: float(v) for k, v in action.items()})


def exp_yaw(report: Report, settings: Settings, runner: JobRunner, yaw_run: Path) -> None:
    """[II.C-E, Figs 4-5] untuned vs GA-tuned trajectory on slope1, under Sec II's conditions and
    with all controls."""
    ga = best_of(yaw_run)
    action = ga["best"]["action"]
    tuned = {k: action[k] for k in TRAJECTORY}
    tuned_under = ga["best"].get("env", {}).get("kwargs") or {}
    sec2 = pairs(**SEC2_CONDITIONS)
    settings_rows = [
        (UNTUNED_SEC2, pairs(**UNTUNED), sec2),
        (TUNED_SEC2, gait_of(tuned), sec2),
        (UNTUNED_ALL, pairs(**UNTUNED), ()),
        (TUNED_ALL, gait_of(tuned), ()),
    ]
    seeds = settings.yaw_seeds
    jobs = [
        Job(label=name, gait=gait, switches=sw, seed=s, record=s == 0)
        for name, gait, sw in settings_rows
        for s in seeds
    ]
    runs = runner.run(jobs)
    by = {name: [r for r in runs if r["label"] == name] for name, _, _ in settings_rows}
    rows, results = (
        [],
        {
            "tuned_genes": tuned,
            "tuned_under": tuned_under,
            "sec2_conditions": SEC2_CONDITIONS,
            "seeds": list(seeds),
            "ga_best_fitness": ga["best"]["fitness"],
            "ga_generations": len(ga["logbook"]),
            "settings": {},
        },
    )
    for name, _, _ in settings_rows:
        s = summarize(by[name])
        results["settings"][name] = s
        rows.append(
            [
                name,
                f"{s['reached_end']}/{s['runs']}",
                s["distance_m"],
                s["Y_deg"],
                s["R_deg"],
                s["S_t"],
            ]
        )
    plot_angles(
        [by[n][0] for n in (UNTUNED_SEC2, TUNED_SEC2)],
        report.figure("fig4_5_yaw.png"),
        "Figs 4-5: untuned (Sec II.C) vs GA-tuned trajectory on slope1, Sec II's conditions",
    )
    plot_fitness(ga["logbook"], report.figure("fig_ga_fitness.png"), "S_t")
    results["fitness_curve"] = [
        {"gen": r["gen"], "max": r["max"], "mean": r["mean"]} for r in ga["logbook"]
    ]
    first, found_in = ga["logbook"][0], ga["best"].get("generation")
    found = "" if found_in is None else f" in generation {found_in}"
    switches = ", ".join(f"{k}={v}" for k, v in SEC2_CONDITIONS.items())
    under = ", ".join(f"{k}={v}" for k, v in tuned_under.items()) or "the env's defaults"
    text = f"""## 1. Untuned vs GA-tuned trajectory on slope 1 (Sec II.C-E, Figs 4-5)

The untuned trajectory is Sec II.C's (l_f {UNTUNED["stride_m"]} m, h_f \
{UNTUNED["foot_height_m"]} m; the paper's "0.75 m, 0.5 m" read as typos); the tuned one is
the best of `configs/yaw.yaml`, tuned under {under} ({len(ga["logbook"])} generations;
generation 1's best S_t {first["max"]:.2f}, the run's best {ga["best"]["fitness"]:.2f}{found}):
stride {tuned["stride_m"]:.4f} m, foot height {tuned["foot_height_m"]:.4f} m, initial position
{tuned["initial_position_m"]:.4f} m, bending {tuned["bending_m"]:.4f} m.

"Sec II conditions" are the paper's before Sec III.C's yaw control ({switches}): the
admittance on at M 18 kg, K 3000 N/m, the trajectory's rotation and the posture on; no variable
impedance and so no thrust. Figs 4-5 are judged there. "All controls" adds Sec III.C's yaw
control. {len(seeds)} reset-noise seed(s) each ({seeds[0]}-{seeds[-1]}); max |yaw| and |roll|
are means of the measured maxima.

{
        md_table(
            [
                "setting",
                "reached end",
                "distance (m)",
                "max |yaw| (deg)",
                "max |roll| (deg)",
                "S_t",
            ],
            rows,
        )
    }

![Figs 4-5](fig4_5_yaw.png)

*Figs 4-5 (paper): body angles on slope 1, untuned and GA-tuned trajectory under Sec II's
conditions (seed {seeds[0]}).*

![GA fitness](fig_ga_fitness.png)

*The GA's fitness per generation (configs/yaw.yaml).*
"""
    report.add("yaw", text, results)


def k_sweep(quick: bool) -> tuple[float, ...]:
    """The stiffnesses of Sec III.A's sweep (N/m); quick: its ends and the paper's choice."""
    low, high = K_SWEEP_N_PER_M
    if quick:
        return (low, PAPER_GAIT["stiffness_n_per_m"], high)
    return tuple(np.arange(low, high + 1.0, K_SWEEP_STEP_N_PER_M))


def exp_impedance(report: Report, settings: Settings, runner: JobRunner, imp_run: Path) -> None:
    """[III.A] the impedance search and the K sweep."""
    ga = best_of(imp_run)
    action = ga["best"]["action"]
    m, k = float(action["mass_kg"]), float(action["stiffness_n_per_m"])
    found = {
        "mass_kg": m,
        "stiffness_n_per_m": k,
        "damping_n_s_per_m": 2.0 * math.sqrt(m * k),
        "S_theta": ga["best"]["fitness"],
    }
    ks = k_sweep(settings.quick)
    mass = PAPER_GAIT["mass_kg"]
    jobs = [
        Job(
            label=f"K={kk:.0f}",
            course="flat",
            seconds=30.0,
            seed=s,
            gait=pairs(mass_kg=mass, stiffness_n_per_m=float(kk)),
        )
        for kk in ks
        for s in settings.seeds
    ]
    runs = runner.run(jobs)
    sweep = []
    for kk in ks:
        group = [r for r in runs if r["label"] == f"K={kk:.0f}"]
        sweep.append(
            {
                "K": float(kk),
                "S_theta": float(np.mean([r["S_theta"] for r in group])),
                "fell": sum(r["outcome"] == "fell" for r in group),
            }
        )
    best_k = max(sweep, key=lambda r: r["S_theta"])["K"]
    plot_xy(
        [("S_theta (mean over seeds)", [r["K"] for r in sweep], [r["S_theta"] for r in sweep])],
        report.figure("sec3a_k_sweep.png"),
        f"stiffness K (N/m), M = {mass:g} kg",
        "S_theta",
        "Sec III.A: K sweep on flat ground",
        "o-",
    )
    rows = [
        ["M (kg)", PAPER_IMPEDANCE["mass_kg"], m],
        ["K (N/m)", PAPER_IMPEDANCE["stiffness_n_per_m"], k],
        ["B (N s/m)", PAPER_IMPEDANCE["damping_n_s_per_m"], found["damping_n_s_per_m"]],
        ["K chosen by the sweep (N/m)", PAPER_GAIT["stiffness_n_per_m"], best_k],
    ]
    text = f"""## 2. Impedance search (Sec III.A)

`configs/impedance.yaml`: genes M and K, B = 2 sqrt(M K), fitness S_theta on flat ground
({len(ga["logbook"])} generations). Then M fixed at {mass:g} kg and K swept over
{", ".join(f"{kk:.0f}" for kk in ks)} N/m on flat ground ({len(settings.seeds)} seed(s), 30 s).

{md_table(["", "paper", "MuJoCo"], rows)}

{md_table(["K (N/m)", "S_theta", "falls"], [[r["K"], r["S_theta"], r["fell"]] for r in sweep])}

![K sweep](sec3a_k_sweep.png)

*Sec III.A (no figure in the paper): S_theta over the stiffness sweep.*
"""
    report.add(
        "impedance",
        text,
        {"found": found, "paper": PAPER_IMPEDANCE, "k_sweep": sweep, "best_k": best_k},
    )
