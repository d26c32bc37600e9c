"""A run: the generational GA, its run directory, per-generation checkpoints, resume.

The loop (DEAP's ``eaSimple`` with elitism, generations counted from 1)::

    generation 1:  population = toolbox.population(n); evaluate all
    generation g:  elites    = the best ``elitism`` of generation g-1, unchanged
                   offspring = varAnd(select(population, n - elitism), cxpb, mutpb)
                   evaluate the offspring whose genes changed (a genome evaluated before in
                   the run takes over its result: ``ga.reuse_fitness``)
                   population = elites + offspring

After generation g the checkpoint holds the population, hall of fame, logbook and the state of the
``random`` module *after* generation g, and resume starts at generation g + 1. (DEAP's checkpoint
recipe stores the generation index before it is run and so runs it twice on resume.) With the
evaluations independent of the worker and of the order (see ``fitness``), an interrupted and
resumed run ends with the same population, hall of fame and logbook as an uninterrupted one, bar
the wall-clock columns.

Run directory::

    config.yaml          the resolved config (every setting explicit)
    versions.json        python, mujoco, gymnasium, deap, numpy, this package; config fingerprint
    logbook.csv          per generation: evals, reused, failed, min/mean/max/std fitness, best
                         genes, wall seconds
    hall_of_fame.json    the best distinct genomes, with their score breakdowns
    best.json            the best genome, its full action, score breakdown, env and reset seed
    fitness.png          best and mean fitness per generation
    run.log              progress and every failed evaluation with its reason
    checkpoints/gen-NNNN.pkl   one per generation, each written atomically
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import logging
import math
import os
import pickle
import platform
import random
import re
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from datetime import datetime
from functools import partial
from pathlib import Path
from typing import Any

from deap import algorithms, tools

from evolve import backends, fitness, toolbox
from evolve.config import ConfigError, RunConfig, read_config_file, validate_config
from evolve.fitness import EvalResult, EvalSpec
from evolve.genome import derive_seed

log = logging.getLogger("evolve")

CHECKPOINT_FORMAT = 1
CHECKPOINT_DIR = "checkpoints"
#: versions that must match for a checkpoint to be resumed (they decide the results); with an
#: editable install the version of hunter never changes, so its sources are hashed as well
RESULT_PACKAGES = ("hunter", "hunter_env_source", "evolve_source", "deap", "mujoco", "gymnasium",
                   "numpy")
TIMING_COLUMNS = ("wall_s", "evals_per_s")
#: results that the genes determine (an error or a lost worker may be transient: not reused)
REUSABLE = ("ok", "unstable", "nonfinite")


class RunError(RuntimeError):
    """The run cannot go on (not a config problem): exit 1."""


# -- versions -------------------------------------------------------------------------------------
def versions() -> dict[str, str]:
    """The versions that make a run reproducible."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for package in ("hunter", "mujoco", "gymnasium", "deap", "numpy", "pydantic"):
        try:
            out[package] = version(package)
        except PackageNotFoundError:
            out[package] = "not installed"
    for package in ("hunter_env", "evolve"):
        out[f"{package}_source"] = source_hash(package)
    out["platform"] = platform.platform()
    return out


def source_hash(package: str) -> str:
    """A short hash of a package's Python sources and model files (what an editable install
    changes without changing the version number)."""
    import importlib.util

    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        return "not installed"
    root = Path(spec.origin).parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.suffix in (".py", ".xml") and "__pycache__" not in path.parts:
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


# -- files ----------------------------------------------------------------------------------------
def atomic_write(path: Path, data: bytes | str) -> None:
    """Write to a temporary file in the same directory, fsync, then rename over ``path``."""
    path = Path(path)
    payload = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _jsonable(value: Any) -> Any:
    """NaN / inf -> None, numpy scalars -> Python, recursively (strict JSON)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: Path, data: Any) -> None:
    atomic_write(path, json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n")


def new_run_dir(config: RunConfig, out: str | Path | None = None) -> Path:
    """``--out DIR`` (must not hold a run yet), else ``<output_dir>/<name>-<timestamp>``."""
    if out is not None:
        path = Path(out)
        if path.exists() and (not path.is_dir() or any(path.iterdir())):
            raise ConfigError([f"--out {path}: exists and is not empty; choose another directory, "
                               f"or continue that run with `evolve resume {path}`"], "command line")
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


# -- state ----------------------------------------------------------------------------------------
@dataclass
class GAState:
    """Everything the GA needs to continue after a finished generation."""

    generation: int
    population: list
    hall_of_fame: tools.HallOfFame
    logbook: tools.Logbook
    random_state: Any
    evaluations: int = 0
    failures: int = 0
    #: genes -> (generation, result) of each evaluation whose outcome is a property of the genes
    #: (see REUSABLE), for ``ga.reuse_fitness``
    known: dict = field(default_factory=dict)


def logbook_header(gene_names) -> list[str]:
    return (["gen", "evals", "reused", "failed", "min", "mean", "max", "std"]
            + [f"best_{n}" for n in gene_names] + list(TIMING_COLUMNS))


def checkpoint_path(run_dir: Path, generation: int) -> Path:
    return Path(run_dir) / CHECKPOINT_DIR / f"gen-{generation:04d}.pkl"


def result_versions() -> dict[str, str]:
    """The versions that decide results (:data:`RESULT_PACKAGES`), as of now."""
    return {k: v for k, v in versions().items() if k in RESULT_PACKAGES}


def save_checkpoint(run_dir: Path, state: GAState, config: RunConfig,
                    code_versions: dict[str, str]) -> Path:
    """``code_versions``: :func:`result_versions` taken when the run (or resume) started, i.e.
    of the code the workers imported."""
    path = checkpoint_path(run_dir, state.generation)
    path.parent.mkdir(exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "fingerprint": config.fingerprint(),
        "versions": dict(code_versions),
        "state": state,
    }
    atomic_write(path, pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))
    return path


def list_checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    folder = Path(run_dir) / CHECKPOINT_DIR
    found = []
    for p in folder.glob("gen-*.pkl") if folder.is_dir() else ():
        m = re.fullmatch(r"gen-(\d+)\.pkl", p.name)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found)


def load_checkpoint(path: Path) -> dict:
    # individuals unpickle into deap.creator classes; this module imported evolve.toolbox, which
    # creates them (DEAP >= 1.4 would also re-create them from the pickle)
    with open(path, "rb") as fh:
        payload = pickle.load(fh)  # noqa: S301 - our own checkpoint, from the user's run dir
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError([f"{path}: not a checkpoint of this format (expected format "
                           f"{CHECKPOINT_FORMAT})"], "resume")
    return payload


# -- outputs --------------------------------------------------------------------------------------
def _entry(ind, spec: EvalSpec, rank: int | None = None) -> dict:
    entry = {} if rank is None else {"rank": rank}
    entry.update({
        "fitness": ind.fitness.values[0],
        "generation": getattr(ind, "generation", None),
        "status": getattr(ind, "status", "ok"),
        "genes": spec.space.gene_dict(ind),
        "action": spec.space.action_dict(ind),
        "score": getattr(ind, "score", {}),
    })
    return entry


def write_outputs(run_dir: Path, config: RunConfig, spec: EvalSpec, state: GAState,
                  code_versions: dict[str, str], plot: bool = False) -> None:
    """logbook.csv, hall_of_fame.json, best.json (with the code versions that computed it, so a
    replay can tell when the env has changed since), and with ``plot`` fitness.png."""
    run_dir = Path(run_dir)
    header = logbook_header(config.gene_names)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=header, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in state.logbook:
        writer.writerow({k: _jsonable(row.get(k)) for k in header})
    atomic_write(run_dir / "logbook.csv", buf.getvalue())
    hof = state.hall_of_fame
    write_json(run_dir / "hall_of_fame.json", {
        "fitness_key": config.fitness,
        "entries": [_entry(ind, spec, rank) for rank, ind in enumerate(hof, start=1)],
    })
    if len(hof):
        best = _entry(hof[0], spec)
        best.update({
            "run": config.name,
            "fitness_key": config.fitness,
            "env": {"id": config.env.id, "max_episode_steps": config.env.max_episode_steps,
                    "kwargs": dict(config.env.kwargs)},
            "reset_seed": spec.reset_seed,
            "failure_fitness": spec.failure_fitness,
            "config_fingerprint": config.fingerprint(),
            "versions": dict(code_versions),
        })
        write_json(run_dir / "best.json", best)
    if plot:
        from evolve.report import plot_fitness

        plot_fitness(list(state.logbook), run_dir / "fitness.png", config.fitness)


# -- progress -------------------------------------------------------------------------------------
def format_duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}"


def progress_line(record: dict, generations: int, elapsed_s: float, left_s: float) -> str:
    width = len(str(generations))
    return (f"gen {record['gen']:>{width}}/{generations}  best {record['max']:.6g}  "
            f"mean {record['mean']:.6g}  evals {record['evals']}  reused {record['reused']}  "
            f"failed {record['failed']}  "
            f"{record['evals_per_s']:.2f} evals/s  elapsed {format_duration(elapsed_s)}  "
            f"left ~{format_duration(left_s)}")


def print_progress(line: str) -> None:
    print(line, flush=True)


# -- the loop -------------------------------------------------------------------------------------
def _log_failures(gen: int, genes_list, results: list[EvalResult], spec: EvalSpec) -> int:
    failed = 0
    for genes, res in zip(genes_list, results, strict=True):
        if not res.ok:
            failed += 1
            log.warning("gen %d: individual %s failed (%s): %s; fitness set to %g", gen,
                        json.dumps(spec.space.gene_dict(genes)), res.status, res.reason,
                        spec.failure_fitness)
    return failed


def _evaluate(tb, invalid: list, state: GAState, reuse: bool, gen: int,
              spec: EvalSpec) -> tuple[int, int]:
    """Give each individual of ``invalid`` its fitness, score and status through the toolbox's
    map/evaluate; returns (episodes simulated, failed ones among them).

    With ``reuse``, each distinct genome is simulated once per run and its result looked up
    afterwards (``state.known``); without, every individual is simulated, as in DEAP's
    ``eaSimple``."""
    keys = [tuple(ind) for ind in invalid]
    todo = [k for k in dict.fromkeys(keys) if k not in state.known] if reuse else keys
    results = tb.map(tb.evaluate, [list(k) for k in todo])
    failed = _log_failures(gen, todo, results, spec)
    if len(results) >= 2 and all(r.status in ("error", "lost") for r in results):
        raise RunError(f"generation {gen}: every evaluation failed, e.g. {results[0].reason}; "
                       "this is a problem of the env, its kwargs or the workers, not of "
                       "individuals")
    if reuse:
        fresh = {k: (gen, r) for k, r in zip(todo, results, strict=True)}
        outcome = [fresh[k] if k in fresh else state.known[k] for k in keys]
        state.known.update({k: v for k, v in fresh.items() if v[1].status in REUSABLE})
    else:
        outcome = [(gen, r) for r in results]
    for ind, (found, res) in zip(invalid, outcome, strict=True):
        ind.fitness.values = (res.fitness,)
        ind.score, ind.status, ind.generation = res.score, res.status, found
    return len(todo), failed


def evolve(config: RunConfig, run_dir: Path, backend: backends.Backend,
           state: GAState | None = None, stop_after: int | None = None,
           progress: Callable[[str], None] = print_progress,
           code_versions: dict[str, str] | None = None) -> GAState:
    """Run generations ``state.generation + 1 .. config.ga.generations`` (all, if ``state`` is
    None), checkpointing each; ``stop_after``: stop once that generation is done (tests);
    ``code_versions``: :func:`result_versions` of the code the workers run (default: now)."""
    spec = EvalSpec.from_config(config)
    ga = config.ga
    map_fn = partial(backend.map, on_lost=partial(fitness.lost_result, spec))
    tb = toolbox.build_toolbox(spec.space, ga, spec, map_fn=map_fn)
    stats = toolbox.make_statistics()
    code_versions = code_versions or result_versions()
    if state is None:
        random.seed(derive_seed(config.seed, "ga"))
        logbook = tools.Logbook()
        logbook.header = logbook_header(config.gene_names)
        state = GAState(0, [], toolbox.make_hall_of_fame(ga.hall_of_fame), logbook,
                        random.getstate())
    random.setstate(state.random_state)
    run_start = time.perf_counter()
    done_before = sum(row["wall_s"] for row in state.logbook)

    for gen in range(state.generation + 1, ga.generations + 1):
        t0 = time.perf_counter()
        if gen == 1:
            elites, offspring = [], tb.population(n=ga.population)
        else:
            elites = [tb.clone(ind) for ind in tools.selBest(state.population, ga.elitism)]
            offspring = tb.select(state.population, ga.population - ga.elitism)
            offspring = algorithms.varAnd(offspring, tb, ga.crossover_prob, ga.mutation_prob)
        invalid = [ind for ind in offspring if not ind.fitness.valid]
        evals, failed = _evaluate(tb, invalid, state, ga.reuse_fitness, gen, spec)
        population = elites + offspring
        state.hall_of_fame.update(population)
        best = tools.selBest(population, 1)[0]
        wall = time.perf_counter() - t0
        record = {"gen": gen, "evals": evals, "reused": len(invalid) - evals, "failed": failed,
                  **{k: float(v) for k, v in stats.compile(population).items()},
                  **{f"best_{k}": v for k, v in spec.space.gene_dict(best).items()},
                  "wall_s": wall, "evals_per_s": evals / wall if wall > 0 else 0.0}
        state.logbook.record(**record)
        state.generation, state.population = gen, population
        state.random_state = random.getstate()
        state.evaluations += evals
        state.failures += failed
        save_checkpoint(run_dir, state, config, code_versions)
        write_outputs(run_dir, config, spec, state, code_versions)
        walls = [row["wall_s"] for row in state.logbook]
        left = (ga.generations - gen) * (sum(walls) / len(walls))
        line = progress_line(record, ga.generations,
                             done_before + time.perf_counter() - run_start, left)
        log.info(line)
        progress(line)
        if stop_after is not None and gen >= stop_after:
            break
    return state


# -- run / resume ---------------------------------------------------------------------------------
@contextlib.contextmanager
def run_log(run_dir: Path) -> Iterator[None]:
    """Log to ``run_dir/run.log`` (INFO: progress, failures) and warnings to stderr."""
    logger = logging.getLogger("evolve")
    file_handler = logging.FileHandler(Path(run_dir) / "run.log")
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


def start(config: RunConfig, run_dir: Path, backend: backends.Backend | None = None,
          stop_after: int | None = None,
          progress: Callable[[str], None] = print_progress) -> GAState:
    """A new run in ``run_dir`` (created, empty): write config and versions, evolve, finish."""
    run_dir = Path(run_dir)
    atomic_write(run_dir / "config.yaml", config.to_yaml())
    write_json(run_dir / "versions.json", {**versions(), "config_fingerprint":
                                           config.fingerprint(), "command": sys.argv})
    return _execute(config, run_dir, None, backend, stop_after, progress)


def _execute(config: RunConfig, run_dir: Path, state: GAState | None,
             backend: backends.Backend | None, stop_after: int | None,
             progress: Callable[[str], None]) -> GAState:
    spec = EvalSpec.from_config(config)
    code_versions = result_versions()  # before the workers import the code
    with run_log(run_dir):
        log.info("run %s: %s, %d generations x %d individuals, %d %s worker(s), seed %d",
                 run_dir, config.env.id, config.ga.generations, config.ga.population,
                 config.workers, config.backend, config.seed)
        if backend is None:
            with backends.backend_for(config, spec) as owned:
                state = evolve(config, run_dir, owned, state, stop_after, progress,
                               code_versions)
        else:
            state = evolve(config, run_dir, backend, state, stop_after, progress, code_versions)
        write_outputs(run_dir, config, spec, state, code_versions, plot=True)
        if state.generation >= config.ga.generations:
            log.info("run complete: %d generations, %d evaluations (%d failed)",
                     state.generation, state.evaluations, state.failures)
    return state


def load_run_config(run_dir: Path, **runtime: Any) -> RunConfig:
    """The resolved config of a run directory; ``runtime`` may change workers/backend/start."""
    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        raise ConfigError([f"{run_dir}: not a run directory (no config.yaml)"], "command line")
    raw = read_config_file(path)
    if isinstance(raw, dict):
        raw.update({k: v for k, v in runtime.items() if v is not None})
    return validate_config(raw, str(path), probe=False)


def prepare_resume(run_dir: Path, force: bool = False, **runtime: Any) \
        -> tuple[RunConfig, GAState]:
    """The config and state to continue a run from its last checkpoint, or ConfigError if the
    checkpoint belongs to another config or to other package versions."""
    config = load_run_config(run_dir, **runtime)
    found = list_checkpoints(run_dir)
    if not found:
        raise ConfigError([f"{run_dir}: no checkpoint yet (the run stopped before its first "
                           "generation finished); start it again with `evolve run`"], "resume")
    _, path = found[-1]
    payload = load_checkpoint(path)
    problems = []
    if payload["fingerprint"] != config.fingerprint():
        problems.append(f"{path.name} was written by another config (fingerprint "
                        f"{payload['fingerprint']}, but {run_dir}/config.yaml gives "
                        f"{config.fingerprint()}); a run can only be resumed with the config it "
                        "started with (workers and backend may change)")
    now = result_versions()
    changed = {k: (payload["versions"].get(k), now.get(k)) for k in RESULT_PACKAGES
               if payload["versions"].get(k) != now.get(k)}
    if changed and not force:
        problems.append(f"{path.name} was written with other package versions ("
                        + ", ".join(f"{k} {a} -> now {b}" for k, (a, b) in changed.items())
                        + "); its results would not continue identically "
                          "(--force resumes anyway)")
    if problems:
        raise ConfigError(problems, "resume")
    return config, payload["state"]


def resume(run_dir: Path, force: bool = False, backend: backends.Backend | None = None,
           stop_after: int | None = None, progress: Callable[[str], None] = print_progress,
           **runtime: Any) -> GAState:
    """Continue a run from its last checkpoint (generation k done -> starts at k + 1)."""
    config, state = prepare_resume(run_dir, force, **runtime)
    if state.generation >= config.ga.generations:
        progress(f"{run_dir}: already complete ({state.generation}/{config.ga.generations} "
                 "generations)")
        write_outputs(run_dir, config, EvalSpec.from_config(config), state,
                      load_checkpoint(list_checkpoints(run_dir)[-1][1])["versions"], plot=True)
        return state
    progress(f"resuming {run_dir} after generation {state.generation}/{config.ga.generations}")
    return _execute(config, Path(run_dir), state, backend, stop_after, progress)
