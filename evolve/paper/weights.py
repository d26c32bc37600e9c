"""The report's study of Eq (4)'s weights, which the paper does not give (w1-w3, alpha1, alpha2,
and our v_floor): which weights make S_t rank gaits by how often they climb?

Gaits trot randomized slope1 courses (:mod:`evolve.paper.weights_sweep`), then every recorded
episode is re-scored under a grid of weights with the env's own scoring functions and the
weights are picked by a written rule (:mod:`evolve.paper.weights_grid`). The current defaults
(``ScoreParams()``) are judged beside them, under the monotone reading and the paper's.

    evolve reproduce --only weights [--quick] [--out DIR]        sweep and grid
    evolve reproduce --only weights --episodes DIR/weights_episodes.csv   the grid alone

It is also a section of the full ``evolve reproduce`` (:func:`exp_weights`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from evolve.commands.plots import plot_weight_study
from evolve.paper import weights_grid as wg
from evolve.paper import weights_sweep as ws
from evolve.paper.report import Report, md_table
from evolve.records.atomicio import jsonable, write_csv
from hunter_env.task.score import ScoreParams

GRID_FILE, FIGURE_FILE = "weights_grid.csv", "weights.png"
#: the table's columns after the row's name
HEADER = ("reading", "w1", "w2", "w3", "alpha1", "alpha2", "v_floor", "rho")


def run_study(
    out: Path,
    settings,
    episodes_csv: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The sweep (or the recorded table ``episodes_csv``: no simulation) and the grid; writes
    the episode table, the grid and the figure into ``out``; returns the study's numbers."""
    t0 = time.perf_counter()
    if episodes_csv is not None:
        rows = ws.read_episodes(Path(episodes_csv))
    else:
        free, fixed = ws.QUICK_GENOMES if settings.quick else ws.FULL_GENOMES
        rows = ws.sweep(ws.genomes(free, fixed), ws.courses(), settings.workers, progress)
    sweep_s = time.perf_counter() - t0
    ws.write_episodes(rows, out / ws.EPISODES_FILE)
    episodes = ws.study_episodes(rows)
    genomes = wg.Genomes(episodes)
    defaults = ScoreParams()
    t1 = time.perf_counter()
    grid_rows = wg.study(episodes, wg.grid(defaults))
    pick, best = wg.select(grid_rows, defaults)
    grid_s = time.perf_counter() - t1
    write_csv(out / GRID_FILE, list(grid_rows[0]), grid_rows)
    chosen = wg.params_of(pick, defaults)
    today, mean_today = wg.judge(episodes, genomes, defaults)
    paper, mean_paper = wg.judge(episodes, genomes, replace(defaults, score_reading="paper"))
    _, mean_chosen = wg.judge(episodes, genomes, chosen)
    named = {g: genomes.ids.index(i) for i, g in ((0, "default"), (1, "paper")) if i in genomes.ids}
    means = {"defaults_paper": mean_paper, "defaults": mean_today, "chosen": mean_chosen}
    ranks = {  # 1 = the largest mean S_t of all gaits
        gait: {key: int(np.sum(m > m[j])) + 1 for key, m in means.items()}
        for gait, j in named.items()
    }
    _figure(out / FIGURE_FILE, grid_rows, today, pick, genomes, mean_today, mean_chosen)
    levels, counts = np.unique(genomes.success, return_counts=True)
    families: dict[str, int] = {}
    for r in rows:
        if r["course"] == 0:
            families[r["family"]] = families.get(r["family"], 0) + 1
    return {
        "source": str(episodes_csv) if episodes_csv is not None else "simulated",
        "episodes": len(rows),
        "excluded": len(rows) - len(episodes),
        "genomes": len(genomes.ids),
        "families": families,
        "course_seeds": sorted({r["reset_seed"] for r in rows}),
        "success_levels": {f"{v:g}": int(c) for v, c in zip(levels, counts, strict=True)},
        "fell_share": float(np.mean([e.fell for e in episodes])),
        "combinations": len(grid_rows),
        "within_tolerance": sum(r["rho"] >= best["rho"] - wg.RHO_TOLERANCE for r in grid_rows),
        "rule": {"rho_tolerance": wg.RHO_TOLERANCE, "min_share": wg.MIN_SHARE},
        "defaults_paper": jsonable(paper),
        "defaults": jsonable(today),
        "best": jsonable(best),
        "chosen": jsonable(pick),
        "ranks": ranks,
        "named_success": {g: float(genomes.success[j]) for g, j in named.items()},
        "sweep_s": sweep_s,
        "grid_s": grid_s,
    }


def _figure(
    path: Path,
    grid_rows: Sequence[dict[str, Any]],
    today: dict[str, Any],
    pick: dict[str, Any],
    genomes: wg.Genomes,
    mean_today: np.ndarray,
    mean_chosen: np.ndarray,
) -> None:
    def best_rho(rows: Sequence[dict[str, Any]]) -> float:
        rhos = [r["rho"] for r in rows if math.isfinite(r["rho"])]
        return max(rhos) if rhos else math.nan

    curves = {
        f"w3 = {ratio:g} w": (
            list(wg.W_GRID),
            [
                best_rho([r for r in grid_rows if r["w1"] == w and r["w3"] == w * ratio])
                for w in wg.W_GRID
            ],
        )
        for ratio in wg.W3_RATIOS
    }
    marks = [
        (f"current defaults, rho {today['rho']:+.3f}", today["w1"], today["rho"]),
        (f"chosen, rho {pick['rho']:+.3f}", pick["w1"], pick["rho"]),
    ]
    heat = np.full((len(wg.ALPHA1_GRID), len(wg.ALPHA2_GRID)), np.nan)
    for r in grid_rows:
        if (
            r["w1"] == pick["w1"]
            and r["w3"] == pick["w3"]
            and (r["v_floor"] == pick["v_floor"] or r["alpha1"] == 0.0)
        ):
            heat[wg.ALPHA1_GRID.index(r["alpha1"]), wg.ALPHA2_GRID.index(r["alpha2"])] = r["rho"]
    title = f"rho at the chosen w {pick['w1']:g}, w3 {pick['w3']:g}, v_floor {pick['v_floor']:g}"
    scatter = [
        (f"current defaults: rho {today['rho']:+.3f}", genomes.success, mean_today),
        (f"chosen: rho {pick['rho']:+.3f}", genomes.success, mean_chosen),
    ]
    plot_weight_study(curves, marks, (wg.ALPHA1_GRID, wg.ALPHA2_GRID, heat, title), scatter, path)


def _row(name: str, r: dict[str, Any]) -> list[str]:
    rho = "-" if r["rho"] is None else f"{r['rho']:+.3f}"
    shares = [
        "-" if r[f"share_{t}"] is None else f"{100 * r[f'share_{t}']:.0f} %" for t in wg.TERMS
    ]
    fields = [f"{r[k]:g}" for k in wg.FIELDS]
    return [name, r["score_reading"], *fields, rho, *shares]


def describe(params: dict[str, Any]) -> str:
    """A grid row's weights in one line."""
    return ", ".join(f"{k} {params[k]:g}" for k in wg.FIELDS)


def exp_weights(report: Report, settings, episodes_csv: Path | None = None) -> dict[str, Any]:
    """[Eq (4)] the weight study as a section of the report; returns its numbers."""
    r = run_study(report.out, settings, episodes_csv)
    table = md_table(
        ["weights", *HEADER, *(f"{t} share" for t in wg.TERMS)],
        [
            _row("current defaults", r["defaults_paper"]),
            _row("current defaults", r["defaults"]),
            _row("largest rho of the grid", r["best"]),
            _row("**chosen**", r["chosen"]),
        ],
    )
    fam = ", ".join(f"{n} {name}" for name, n in r["families"].items())
    ranks = "; ".join(
        f"the {gait} gait (success {r['named_success'][gait]:g}) ranks "
        f"{k['defaults_paper']} / {k['defaults']} / {k['chosen']}"
        for gait, k in r["ranks"].items()
    )
    levels = ", ".join(f"{lv}: {n}" for lv, n in r["success_levels"].items())
    text = f"""## 8. Eq (4)'s weights (w1-w3, alpha1, alpha2, v_floor): a study

The paper gives no values for the weights. {r["genomes"]} gaits ({fam}; random genes within
configs/yaw.yaml's Table I bounds and configs/impedance.yaml's M, K bounds) each trot the same
{len(r["course_seeds"])} randomized slope1 courses (every slope +-5 deg, friction 0.5-0.9,
trunk mass x0.9-1.1, reset noise 0.02; tuning-range reset seeds, never `evolve evaluate`'s):
{r["episodes"]} episodes ({r["excluded"]} not ended normally, left out), {
        100 * r["fell_share"]:.0f} % of them falls.
Gaits per success rate (the share of its courses whose end a gait reached): {levels}.
Every episode is then re-scored, without simulating, under {r["combinations"]} combinations
(w1 = w2 = w in {list(wg.W_GRID)}, w3 = {list(wg.W3_RATIOS)} w, alpha1 in
{list(wg.ALPHA1_GRID)} m/s, alpha2 in {list(wg.ALPHA2_GRID)} s/m, v_floor in
{list(wg.V_FLOOR_GRID)} m/s) with the env's own Eq (4) (`hunter_env/task/score.py`), monotone
reading. rho: Spearman's rank correlation between a gait's mean S_t and its success rate;
shares: each term's part of S_t summed over all episodes.

Rule: the largest rho; among the {r["within_tolerance"]} combinations within
{wg.RHO_TOLERANCE} of it, the one nearest the current defaults (`ScoreParams()`) in log10 space
with every term's share >= {100 * wg.MIN_SHARE:.0f} %. Rerun: `evolve reproduce --only weights`;
the grid alone on this table: `evolve reproduce --only weights --episodes
{ws.EPISODES_FILE}`.

{table}

Of the {r["genomes"]} gaits by mean S_t (paper reading, current defaults / monotone, current
defaults / monotone, chosen): {ranks}.

![weights](weights.png)

*Left: the best rho per w. Middle: rho over alpha1 x alpha2 at the chosen w, w3, v_floor.
Right: every gait's mean S_t against its success rate, current defaults and chosen weights.*
In sample: the success rate and S_t come from the same {len(r["course_seeds"])} episodes per
gait, and the success rate has {len(r["success_levels"])} levels.
"""
    report.add("weights", text, r)
    return r
