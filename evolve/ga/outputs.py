"""What a run writes to its directory, besides the checkpoints (run.log and .lock:
:mod:`evolve.ga.run_dir`; best.json read back: :mod:`evolve.ga.best`)::

    config.yaml          the resolved config (every setting explicit)
    versions.json        python, mujoco, gymnasium, deap, numpy, this package; config fingerprint
    logbook.csv          per generation: evals, reused, failed, min/mean/max/std fitness, best
                         genes, the best's scenario outcomes (best_reached, best_fell: of its K
                         scenarios, how many reached the end, how many fell), wall seconds
    hall_of_fame.json    the best distinct genomes, with their score breakdowns and scenarios
    best.json            the best genome, its full action, score breakdown, its K scenarios
                         (course, reset seed, fitness, status, outcome, score each), the env,
                         the evaluation section and scenario 0's reset seed
    run.log              progress and every failed evaluation with its reason
    .lock                held by the process that runs (or resumes) the run: the pid it wrote
    fitness.png          best and mean fitness per generation (drawn by the command line, not by
                         the GA core: evolve/cli.py)

Every file is rewritten whole, atomically, after each generation.
"""

from __future__ import annotations

import csv
import io
import sys
from collections.abc import Sequence
from pathlib import Path

from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.evaluation.fitness import EvalSpec
from evolve.ga.checkpoint import GAState
from evolve.records.atomicio import atomic_write, jsonable, write_json
from evolve.records.provenance import versions

VERSIONS_FILE = "versions.json"
LOGBOOK_FILE = "logbook.csv"
HALL_OF_FAME_FILE = "hall_of_fame.json"
BEST_FILE = "best.json"
FITNESS_FIGURE = "fitness.png"
#: the logbook's wall-clock columns (the only ones that differ between equivalent runs): the
#: generation's wall seconds (checkpoint aside) and evaluations per second, then where the wall
#: seconds went (:func:`evolve.ga.run.generation_times`)
TIMING_COLUMNS = (
    "wall_s",
    "evals_per_s",
    "simulate_s",
    "wait_s",
    "bookkeeping_s",
    "checkpoint_s",
)
#: the logbook's columns of the generation's best individual's scenarios: how many of its K
#: reached the end, how many fell (K = 1 too: 0 or 1)
SCENARIO_COLUMNS = ("best_reached", "best_fell")


def write_run_files(run_dir: Path, config: RunConfig) -> None:
    """config.yaml and versions.json of a new run."""
    run_dir = Path(run_dir)
    atomic_write(run_dir / RUN_CONFIG_FILE, config.to_yaml())
    write_json(
        run_dir / VERSIONS_FILE,
        {**versions(), "config_fingerprint": config.fingerprint(), "command": sys.argv},
    )


def logbook_header(gene_names: Sequence[str]) -> list[str]:
    return (
        ["gen", "evals", "reused", "failed", "min", "mean", "max", "std"]
        + [f"best_{n}" for n in gene_names]
        + list(SCENARIO_COLUMNS)
        + list(TIMING_COLUMNS)
    )


def _entry(ind, spec: EvalSpec, rank: int | None = None) -> dict:
    entry = {} if rank is None else {"rank": rank}
    entry.update(
        {
            "fitness": ind.fitness.values[0],
            "generation": getattr(ind, "generation", None),
            "status": getattr(ind, "status", "ok"),
            "genes": spec.space.gene_dict(ind),
            "action": spec.space.action_dict(ind),
            # the gait options of the genome (gait.* genes and fixed values), {} without any
            "gait": spec.space.gait(ind),
            "score": getattr(ind, "score", {}),
            "scenarios": list(getattr(ind, "scenarios", ())),
        }
    )
    return entry


def write_outputs(
    run_dir: Path,
    config: RunConfig,
    spec: EvalSpec,
    state: GAState,
    code_versions: dict[str, str],
) -> None:
    """logbook.csv, hall_of_fame.json and best.json (with the code versions that computed it, so
    a replay can tell when the env has changed since)."""
    run_dir = Path(run_dir)
    header = logbook_header(config.gene_names)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=header, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in state.logbook:
        writer.writerow({k: jsonable(row.get(k)) for k in header})
    atomic_write(run_dir / LOGBOOK_FILE, buf.getvalue())
    hof = state.hall_of_fame
    write_json(
        run_dir / HALL_OF_FAME_FILE,
        {
            "fitness_key": config.fitness,
            "entries": [_entry(ind, spec, rank) for rank, ind in enumerate(hof, start=1)],
        },
    )
    if len(hof):
        best = _entry(hof[0], spec)
        best.update(
            {
                "run": config.name,
                "fitness_key": config.fitness,
                "env": {
                    "id": config.env.id,
                    "max_episode_steps": config.env.max_episode_steps,
                    "kwargs": dict(config.env.kwargs),
                },
                "evaluation": config.evaluation.model_dump(mode="json"),
                "reset_seed": spec.reset_seed,
                "failure_fitness": spec.failure_fitness,
                "config_fingerprint": config.fingerprint(),
                "versions": dict(code_versions),
            }
        )
        write_json(run_dir / BEST_FILE, best)
