"""The weight study's simulations (:mod:`evolve.paper.weights`): gaits on randomized courses,
and the per-episode table the offline grid re-scores.

The gaits: the controller's default gait, the paper's Sec III.E gait and random genomes drawn
from a seeded stream (Table I's four trajectory genes within configs/yaw.yaml's bounds; for most
of them M and K too, within configs/impedance.yaml's, for the rest yaw.yaml's fixed M and K).
Each trots the same randomized slope1 courses: ``HunterSlope-v1`` under the env's defaults
(every control of Sec III on, as the study was measured; configs/yaw.yaml runs its search under
Sec II's conditions instead) with ``evolve evaluate``'s default randomization, reset seeds from
the stream "weights/<j>" of :data:`STUDY_SEED` (tuning-range seeds, never held-out ones:
evolve/evaluation/scenarios.py), through evolve's own episode function
(:func:`evolve.evaluation.fitness.evaluate_action`) on the process backend. Every episode is a
row of :data:`EPISODES_FILE`: its genome, how it ended, what it measured and the env's own Eq (4)
terms (floats written as repr: they read back bit for bit).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from evolve.commands.evaluate import HeldOutSpec
from evolve.config.bundled import directory as configs_directory
from evolve.config.errors import ConfigError
from evolve.config.genome import derive_seed
from evolve.config.load import load_config
from evolve.evaluation import fitness
from evolve.evaluation.backends import make_backend
from evolve.evaluation.scenarios import (
    DEFAULT_HELD_OUT_RANDOMIZE,
    HELD_OUT_SEEDS,
    Scenario,
    make_scenarios,
    outcome,
)
from evolve.ga.progress import Meter
from evolve.paper import weights_grid as wg
from evolve.records.atomicio import write_csv
from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import ACTION_NAMES, FITNESS_KEYS, MEASURED_KEYS
from hunter_env.task.score import Measured

#: the seed of the study's streams: genomes ("weights/genomes") and courses ("weights/<j>")
STUDY_SEED = 0
#: courses per genome, and the random genomes: (with random M, K; with yaw.yaml's M, K)
COURSES = 4
FULL_GENOMES, QUICK_GENOMES = (150, 50), (3, 1)
#: the env and the course the genomes trot: slope 1 with every control on (the env's defaults),
#: where the documented S_t of the gaits is read
ENV_ID, COURSE = "HunterSlope-v1", "slope1"
#: the episode table, in the output directory
EPISODES_FILE = "weights_episodes.csv"
#: the episode table's columns
COLUMNS = (
    "genome",
    "family",
    *ACTION_NAMES,
    "course",
    "reset_seed",
    "status",
    "outcome",
    "reached_end",
    "fell",
    "steps",
    "distance_m",
    *MEASURED_KEYS,
    *FITNESS_KEYS,
    "seconds",
)
_INTS = ("genome", "course", "reset_seed", "steps")
_BOOLS = ("reached_end", "fell")
_TEXT = ("family", "status", "outcome")


@dataclass(frozen=True)
class Genome:
    """A gait of the sweep: its index, how it was drawn, its full action (env order)."""

    index: int
    family: str
    action: tuple[float, ...]


# -- the sweep -----------------------------------------------------------------------------------
def genomes(free_mk: int, fixed_mk: int, seed: int = STUDY_SEED) -> list[Genome]:
    """The default and the paper's gait, then ``free_mk`` random genomes with random M, K and
    ``fixed_mk`` with configs/yaw.yaml's fixed M, K, drawn in that order from one stream."""
    yaw = load_config(configs_directory() / "yaw.yaml")
    impedance = load_config(configs_directory() / "impedance.yaml")
    rng = np.random.default_rng(derive_seed(seed, "weights/genomes"))
    out = [
        Genome(0, "default", tuple(default_action().tolist())),
        Genome(1, "paper", tuple(paper_action().tolist())),
    ]
    for i in range(free_mk + fixed_mk):
        values = {n: float(rng.uniform(g.low, g.high)) for n, g in yaw.genes.items()}
        if i < free_mk:
            values |= {n: float(rng.uniform(g.low, g.high)) for n, g in impedance.genes.items()}
            family = "Table I + impedance"
        else:
            values |= {n: float(v) for n, v in yaw.fixed.items()}
            family = "Table I"
        out.append(Genome(len(out), family, tuple(values[n] for n in ACTION_NAMES)))
    return out


def course_seeds(n: int = COURSES, seed: int = STUDY_SEED) -> list[int]:
    """The courses' reset seeds: tuning-range seeds (evolve/evaluation/scenarios.py), never held
    out."""
    seeds = [derive_seed(seed, f"weights/{j}") for j in range(n)]
    assert not any(HELD_OUT_SEEDS[0] <= s < HELD_OUT_SEEDS[1] for s in seeds)
    return seeds


def courses(n: int = COURSES, seed: int = STUDY_SEED) -> tuple[Scenario, ...]:
    """The randomized courses every genome trots: :data:`ENV_ID` with its defaults and its
    time limit, ``evolve evaluate``'s default randomization."""
    return make_scenarios(
        ENV_ID,
        {},
        None,
        DEFAULT_HELD_OUT_RANDOMIZE,
        [COURSE],
        course_seeds(n, seed),
    )


def episode_row(genome: Genome, j: int, scenario: Scenario, result: fitness.EvalResult) -> dict:
    """One episode as the table lists it (:data:`COLUMNS`; measurements empty if it failed)."""
    score = result.score
    row: dict[str, Any] = {"genome": genome.index, "family": genome.family}
    row |= dict(zip(ACTION_NAMES, genome.action, strict=True))
    row |= {
        "course": j,
        "reset_seed": scenario.reset_seed,
        "status": result.status,
        "outcome": outcome(result.status, score),
        "reached_end": bool(score.get("is_success", False)),
        "fell": bool(score.get("fell", False)),
        "steps": result.steps,
        "seconds": result.seconds,
    }
    for key in ("distance_m", *MEASURED_KEYS, *FITNESS_KEYS):
        row[key] = score.get(key, "")
    return row


def sweep(
    gaits: Sequence[Genome],
    scenarios: Sequence[Scenario],
    workers: int,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Every genome on every course, on ``workers`` processes; the table's rows. ``progress``:
    the sink of its progress lines (default: stderr)."""
    spec = HeldOutSpec(tuple(scenarios))
    items = [(list(g.action), sc) for g in gaits for sc in scenarios]
    results: list[fitness.EvalResult] = []
    chunk = max(4 * workers, len(items) // 10)
    meter = Meter("  [weights]", len(items), "episodes", sink=progress)
    with make_backend("process", spec, workers) as backend:
        for first in range(0, len(items), chunk):
            results += backend.map(
                partial(fitness.evaluate_action, spec),
                items[first : first + chunk],
                on_lost=partial(fitness.lost_result, spec),
            )
            meter.update(len(results))
    labels = [(g, j, sc) for g in gaits for j, sc in enumerate(scenarios)]
    return [episode_row(g, j, sc, r) for (g, j, sc), r in zip(labels, results, strict=True)]


# -- the episode table ---------------------------------------------------------------------------
def write_episodes(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """The table as CSV, written whole or not at all; floats as repr, so they read back bit for
    bit."""
    write_csv(path, COLUMNS, rows)


def _value(key: str, text: str) -> Any:
    if key in _TEXT:
        return text
    if key in _BOOLS:
        if text not in ("True", "False"):
            raise ValueError(f"{key} must be True or False, got {text!r}")
        return text == "True"
    if text == "":
        return None
    return int(text) if key in _INTS else float(text)


def read_episodes(path: Path) -> list[dict[str, Any]]:
    """The table written by :func:`write_episodes`; ConfigError naming the file and the row if
    it is not one."""
    try:
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
            if missing:
                raise ValueError(f"columns missing: {', '.join(missing)}")
            rows = []
            for line, raw in enumerate(reader, start=2):
                try:
                    rows.append({k: _value(k, raw[k]) for k in COLUMNS})
                except ValueError as exc:
                    raise ValueError(f"line {line}: {exc}") from None
    except (OSError, ValueError) as exc:
        raise ConfigError(
            [f"{path}: not a weight study's episode table ({exc})"], "--episodes"
        ) from None
    return rows


def study_episodes(rows: Sequence[dict[str, Any]]) -> list[wg.Episode]:
    """The episodes the grid re-scores: those that ended normally (status ok). A velocity the
    env reports as 0.0 because it was never measured reads and scores as "none" does under both
    readings (hunter_env/task/score.py: V1 = min(0, .), V2 = max(0, .), or absent if not < 0
    / >= 0)."""
    return [
        wg.Episode(
            r["genome"],
            Measured(*(float(r[k]) for k in MEASURED_KEYS)),
            r["fell"],
            r["reached_end"],
        )
        for r in rows
        if r["status"] == "ok"
    ]
