"""What a run writes to its directory, besides the checkpoints::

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

import contextlib
import csv
import fcntl
import io
import json
import logging
import os
import sys
from collections.abc import Iterator, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from evolve.config.errors import ConfigError
from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.config.validation import Int, Real, issues_of
from evolve.evaluation.fitness import EvalSpec
from evolve.ga.checkpoint import GAState
from evolve.records.atomicio import atomic_write, jsonable, new_file_mode, write_json
from evolve.records.provenance import versions

VERSIONS_FILE = "versions.json"
LOGBOOK_FILE = "logbook.csv"
HALL_OF_FAME_FILE = "hall_of_fame.json"
BEST_FILE = "best.json"
LOG_FILE = "run.log"
FITNESS_FIGURE = "fitness.png"
LOCK_FILE = ".lock"
#: the logbook's wall-clock columns (the only ones that differ between equivalent runs)
TIMING_COLUMNS = ("wall_s", "evals_per_s")
#: the logbook's columns of the generation's best individual's scenarios: how many of its K
#: reached the end, how many fell (K = 1 too: 0 or 1)
SCENARIO_COLUMNS = ("best_reached", "best_fell")


def new_run_dir(config: RunConfig, out: str | Path | None = None) -> Path:
    """``--out DIR`` (must not hold a run yet), else ``<output_dir>/<name>-<timestamp>``; an
    OSError naming the path if it cannot be created (the CLI: "cannot create/write PATH")."""
    if out is not None:
        path = Path(out)
        if path.exists() and not path.is_dir():
            raise ConfigError(
                [f"--out {path}: exists and is not a directory; choose a new directory"],
                "command line",
            )
        if path.is_dir() and any(path.iterdir()):
            raise ConfigError(
                [
                    f"--out {path}: exists and is not empty; choose another directory, or "
                    f"continue that run with `evolve resume {path}`"
                ],
                "command line",
            )
        path.mkdir(parents=True, exist_ok=True)
        return path
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(config.output_dir) / f"{config.name}-{stamp}"
    path, k = base, 1
    while True:
        try:
            path.mkdir(parents=True)
            return path
        except FileExistsError:
            k += 1
            path = base.with_name(f"{base.name}-{k}")


def _lock_holder(fd: int) -> str:
    """ " (pid N)" of the process that wrote its pid into the lock file, else ""."""
    text = os.pread(fd, 32, 0).decode(errors="replace").strip()
    return f" (pid {text})" if text.isdigit() else ""


@contextlib.contextmanager
def run_lock(run_dir: Path, source: str) -> Iterator[None]:
    """Hold ``run_dir/.lock`` while the block runs, so that one process at a time runs (or
    resumes) a run; ConfigError naming the holder's pid if another process holds it.

    A POSIX record lock (``fcntl.lockf``): held by this process only, not by the workers it
    forks (so a killed run's workers never keep it), and released when the process ends however
    it ends. The file stays (removing it would let a waiting process lock a file that is gone)."""
    path = Path(run_dir) / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, new_file_mode())
    try:
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # EACCES or EAGAIN: another process holds it
            raise ConfigError(
                [
                    f"{run_dir}: another process{_lock_holder(fd)} is running this run (it holds "
                    f"{path}); wait for it to end or stop it, then resume: evolve resume {run_dir}"
                ],
                source,
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def check_unlocked(run_dir: Path, source: str) -> None:
    """ConfigError if another process holds ``run_dir``'s lock (it is running the run)."""
    if (Path(run_dir) / LOCK_FILE).is_file():
        with run_lock(run_dir, source):
            pass


def first_missing(path: Path) -> Path | None:
    """The outermost of ``path`` and its parents that does not exist (what ``mkdir(parents=True)``
    creates first), or None if ``path`` exists."""
    path = Path(path)
    if path.exists():
        return None
    missing = path
    for parent in path.parents:
        if parent.exists():
            break
        missing = parent
    return missing


def remove_empty_dirs(path: Path, top: Path) -> None:
    """Remove ``path`` and its parents up to ``top`` while they are empty: what a run that never
    started created (e.g. ``runs/`` and its run directory), nothing that holds a file."""
    path, top = Path(path), Path(top)
    for folder in (path, *path.parents):
        try:
            folder.rmdir()
        except OSError:
            return
        if folder == top:
            return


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


@contextlib.contextmanager
def run_log(run_dir: Path) -> Iterator[None]:
    """Log the "evolve" logger to ``run_dir/run.log`` (INFO: progress, failures) and its warnings
    to stderr."""
    logger = logging.getLogger("evolve")
    file_handler = logging.FileHandler(Path(run_dir) / LOG_FILE)
    file_handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    console = logging.StreamHandler(sys.stderr)
    console.setLevel(logging.WARNING)
    console.setFormatter(logging.Formatter("warning: %(message)s"))
    old_level = logger.level
    logger.setLevel(logging.INFO)
    logger.addHandler(file_handler)
    logger.addHandler(console)
    try:
        yield
    finally:
        logger.removeHandler(file_handler)
        logger.removeHandler(console)
        logger.setLevel(old_level)
        file_handler.close()


# -- reading best.json back ------------------------------------------------------------------------
class _BestEnv(BaseModel):
    model_config = ConfigDict(extra="allow")

    id: str = Field(min_length=1)
    max_episode_steps: Int(1) | None = None
    kwargs: dict[str, Any] | None = None


class BestSummary(BaseModel):
    """What show reads from a best.json (other keys pass unchecked)."""

    model_config = ConfigDict(extra="allow")

    fitness_key: str
    #: null: a non-finite fitness (written as JSON null)
    fitness: Real | None
    action: dict[str, Real] = Field(min_length=1)
    genes: dict[str, Real]
    score: dict[str, Any] = Field(default_factory=dict)
    scenarios: list[dict[str, Any]] = Field(default_factory=list)


class BestFile(BestSummary):
    """What replay and evaluate read from a best.json: the episode to run again, too."""

    env: _BestEnv
    reset_seed: Int(0)
    failure_fitness: Real = -1.0


def read_best(
    path: str | Path, source: str, model: type[BestSummary] = BestFile
) -> tuple[dict, Path]:
    """best.json (of a run directory, or the file) -> (its data, its directory); ConfigError
    naming the file and what is wrong with it (not JSON, e.g. truncated; a key that ``model``
    needs missing or of the wrong type)."""
    path = Path(path)
    file = path / BEST_FILE if path.is_dir() else path
    if not file.is_file():
        raise ConfigError(
            [f"{file}: no such file (no {BEST_FILE} there: give a run directory or a {BEST_FILE})"],
            source,
        )
    try:
        data = json.loads(file.read_bytes())
    except OSError as exc:
        raise ConfigError([f"{file}: cannot be read ({exc.strerror or exc})"], source) from None
    except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve, not valid JSON (truncated?): {exc}"], source
        ) from None
    if not isinstance(data, dict):
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve: a JSON {type(data).__name__}, not an object"],
            source,
        )
    try:
        model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError([f"{file}: {issue}" for issue in issues_of(exc, model)], source) from None
    return data, file.parent
