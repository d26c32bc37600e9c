"""A run: the generational GA, started in a new run directory or continued from a checkpoint.

The loop (DEAP's ``eaSimple`` with elitism, generations counted from 1; ``ga.strategy: cma``
replaces selection and variation by CMA-ES's sampling and update, :mod:`evolve.ga.cmaes`)::

    generation 1:  population = toolbox.population(n); evaluate all
    generation g:  elites    = the best ``elitism`` of generation g-1, unchanged
                   offspring = varAnd(select(population, n - elitism), cxpb, mutpb)
                   evaluate the offspring whose genes changed (a genome evaluated before in
                   the run takes over its result: ``ga.reuse_fitness``)
                   population = elites + offspring

After each generation the checkpoint (:mod:`evolve.ga.checkpoint`) and the run's files
(:mod:`evolve.ga.outputs`) are written, and resume starts at the next generation. With the
evaluations independent of the worker and of the order (see :mod:`evolve.evaluation.fitness`), an
interrupted and resumed run ends with the same population, hall of fame and logbook as an
uninterrupted one, bar the wall-clock columns.

The GA core draws no figure: the command line draws ``fitness.png`` from the logbook.
"""

from __future__ import annotations

import contextlib
import json
import logging
import random
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

from deap import algorithms, tools

from evolve.config.genome import derive_seed
from evolve.config.schema import RunConfig
from evolve.evaluation import backends, fitness
from evolve.evaluation.fitness import EvalResult, EvalSpec
from evolve.evaluation.scenarios import outcome_counts
from evolve.ga import cmaes, run_versions, toolbox
from evolve.ga.checkpoint import GAState, Resume, save_checkpoint
from evolve.ga.outputs import write_outputs, write_run_files
from evolve.ga.progress import print_progress, progress_line
from evolve.ga.run_dir import run_log
from evolve.records.provenance import result_versions

log = logging.getLogger("evolve")

#: results that the genes determine (an error or a lost worker may be transient: not reused)
REUSABLE = ("ok", "unstable", "nonfinite")

Progress = Callable[[str], None]


class RunError(RuntimeError):
    """The run cannot go on (not a config problem): exit 1."""


# -- the loop -------------------------------------------------------------------------------------
def _log_failures(gen: int, genes_list, results: list[EvalResult], spec: EvalSpec) -> int:
    failed = 0
    k = len(spec.scenarios)
    for genes, res in zip(genes_list, results, strict=True):
        if not res.ok:
            failed += 1
            log.warning(
                "gen %d: individual %s failed (%s): %s; %s",
                gen,
                json.dumps(spec.space.gene_dict(genes)),
                res.status,
                res.reason,
                f"fitness set to {spec.failure_fitness:g}"
                if k == 1
                else f"each failed scenario counts {spec.failure_fitness:g} in the "
                f"{spec.aggregate} of {k}",
            )
    return failed


def _evaluate(
    tb, invalid: list, state: GAState, reuse: bool, gen: int, spec: EvalSpec
) -> tuple[int, int, tuple[float, float]]:
    """Give each individual of ``invalid`` its fitness, score and status through the toolbox's
    map/evaluate; returns (episodes simulated, failed ones among them, (wall seconds of the
    evaluations, the seconds the workers spent in their episodes, summed)).

    With ``reuse``, each distinct genome is simulated once per run and its result looked up
    afterwards (``state.known``); without, every individual is simulated, as in DEAP's
    ``eaSimple``."""
    keys = [tuple(ind) for ind in invalid]
    todo = [k for k in dict.fromkeys(keys) if k not in state.known] if reuse else keys
    t0 = time.perf_counter()
    results = tb.map(tb.evaluate, [list(k) for k in todo])
    times = (time.perf_counter() - t0, sum(r.seconds for r in results))
    failed = _log_failures(gen, todo, results, spec)
    if len(results) >= 2 and all(r.status in ("error", "lost") for r in results):
        raise RunError(
            f"generation {gen}: every evaluation failed, e.g. {results[0].reason}; this is a "
            "problem of the env, its kwargs or the workers, not of individuals"
        )
    if reuse:
        fresh = {k: (gen, r) for k, r in zip(todo, results, strict=True)}
        outcome = [fresh[k] if k in fresh else state.known[k] for k in keys]
        state.known.update({k: v for k, v in fresh.items() if v[1].status in REUSABLE})
    else:
        outcome = [(gen, r) for r in results]
    for ind, (found, res) in zip(invalid, outcome, strict=True):
        ind.fitness.values = (res.fitness,)
        ind.score, ind.status, ind.generation = res.score, res.status, found
        ind.scenarios = list(res.scenarios)  # plain data: a checkpoint holds JSON
    return len(todo), failed, times


def generation_times(
    wall_s: float, eval_s: float, simulate_s: float, workers: int, checkpoint_s: float
) -> dict:
    """Where a generation's wall seconds went (the logbook's timing columns, docs/evolve.md
    "Outputs"): ``simulate_s``, the seconds the workers spent in episodes, summed; ``wait_s``,
    the part of the evaluations' wall time not covered by simulating on every worker (dispatch,
    results coming back, workers idle while the last episodes finish); ``bookkeeping_s``, the
    GA's own work outside the evaluations (selection, variation, statistics, hall of fame), so
    that wall_s = simulate_s / workers + wait_s + bookkeeping_s; and ``checkpoint_s``, the
    seconds between the previous row and this generation's start: writing the previous
    generation's checkpoint and outputs (about 0 for the first generation a process runs: a
    checkpoint cannot hold the time it takes to write itself, so each row holds its
    predecessor's)."""
    return {
        "simulate_s": simulate_s,
        "wait_s": eval_s - simulate_s / max(workers, 1),
        "bookkeeping_s": wall_s - eval_s,
        "checkpoint_s": checkpoint_s,
    }


def evolve(
    config: RunConfig,
    spec: EvalSpec,
    backend: backends.Backend,
    run_dir: Path,
    state: GAState | None = None,
    stop_after: int | None = None,
    progress: Progress = print_progress,
    code_versions: dict[str, str] | None = None,
) -> GAState:
    """Run generations ``state.generation + 1 .. config.ga.generations`` (all, if ``state`` is
    None) on ``backend``, checkpointing each; ``stop_after``: stop once that generation is done
    (tests); ``code_versions``: :func:`~evolve.records.provenance.result_versions` of the code the
    workers run (default: now)."""
    ga = config.ga
    map_fn = partial(backend.map, on_lost=partial(fitness.lost_result, spec))
    tb = toolbox.build_toolbox(spec.space, ga, spec, map_fn=map_fn)
    stats = toolbox.make_statistics()
    code_versions = code_versions or result_versions()
    if state is None:
        random.seed(derive_seed(config.seed, "ga"))
        logbook = tools.Logbook()
        logbook.header = toolbox.logbook_header(config.gene_names)
        state = GAState(
            0, [], toolbox.make_hall_of_fame(ga.hall_of_fame), logbook, random.getstate()
        )
        if ga.strategy == cmaes.NAME:
            state.strategy = cmaes.initial_state(
                spec.space, ga.population, ga.cma_sigma, config.seed
            )
    random.setstate(state.random_state)
    run_start = recorded = time.perf_counter()  # recorded: when the last row was
    done_before = sum(row["wall_s"] for row in state.logbook)

    for gen in range(state.generation + 1, ga.generations + 1):
        t0 = time.perf_counter()
        if ga.strategy == cmaes.NAME:
            drawn, samples, offspring = cmaes.generate(state.strategy, spec.space, ga.population)
            elites = []
        elif gen == 1:
            elites, offspring = [], tb.population(n=ga.population)
        else:
            elites = [tb.clone(ind) for ind in tools.selBest(state.population, ga.elitism)]
            offspring = tb.select(state.population, ga.population - ga.elitism)
            offspring = algorithms.varAnd(offspring, tb, ga.crossover_prob, ga.mutation_prob)
        invalid = [ind for ind in offspring if not ind.fitness.valid]
        evals, failed, (eval_s, simulate_s) = _evaluate(
            tb, invalid, state, ga.reuse_fitness, gen, spec
        )
        if ga.strategy == cmaes.NAME:
            state.strategy = cmaes.update(drawn, samples, offspring)
            if state.strategy is drawn:
                log.warning(
                    "gen %d: CMA-ES has converged (its update would leave no distribution to "
                    "sample from); the run samples the last one",
                    gen,
                )
        population = elites + offspring
        state.hall_of_fame.update(population)
        best = tools.selBest(population, 1)[0]
        reached, fell = outcome_counts(getattr(best, "scenarios", ()))
        wall = time.perf_counter() - t0
        record = {
            "gen": gen,
            "evals": evals,
            "reused": len(invalid) - evals,
            "failed": failed,
            **{k: float(v) for k, v in stats.compile(population).items()},
            **{f"best_{k}": v for k, v in spec.space.gene_dict(best).items()},
            "best_reached": reached,
            "best_fell": fell,
            "wall_s": wall,
            "evals_per_s": evals / wall if wall > 0 else 0.0,
            **generation_times(wall, eval_s, simulate_s, backend.workers, t0 - recorded),
        }
        state.logbook.record(**record)
        state.generation, state.population = gen, population
        state.random_state = random.getstate()
        state.evaluations += evals
        state.failures += failed
        recorded = time.perf_counter()
        save_checkpoint(run_dir, state, config, code_versions)
        write_outputs(run_dir, config, spec, state, code_versions)
        walls = [row["wall_s"] for row in state.logbook]
        left = (ga.generations - gen) * (sum(walls) / len(walls))
        elapsed = done_before + time.perf_counter() - run_start
        line = progress_line(record, ga.generations, elapsed, left)
        log.info(line)
        progress(line)
        if stop_after is not None and gen >= stop_after:
            break
    return state


# -- start / resume -------------------------------------------------------------------------------
def start(
    config: RunConfig,
    run_dir: Path,
    spec: EvalSpec | None = None,
    backend: backends.Backend | None = None,
    stop_after: int | None = None,
    progress: Progress = print_progress,
) -> GAState:
    """A new run in ``run_dir`` (created, empty): write config and versions, evolve.

    ``spec``: the run's evaluation spec, if the caller has built it (else built here, once);
    ``backend``: a started backend to evaluate on (else one is started for the run)."""
    run_dir = Path(run_dir)
    spec = EvalSpec.from_config(config) if spec is None else spec
    write_run_files(run_dir, config)
    return _execute(config, spec, run_dir, None, backend, stop_after, progress)


def resume(
    point: Resume,
    spec: EvalSpec | None = None,
    backend: backends.Backend | None = None,
    stop_after: int | None = None,
    progress: Progress = print_progress,
) -> GAState:
    """Continue a run from its last checkpoint (generation k done -> starts at k + 1);
    ``point``: :func:`evolve.ga.checkpoint.prepare_resume`, the config with the runtime settings
    that this continuation uses."""
    config, state, run_dir = point.config, point.state, point.run_dir
    spec = EvalSpec.from_config(config) if spec is None else spec
    generations = config.ga.generations
    if state.generation >= generations:
        progress(f"{run_dir}: already complete ({state.generation}/{generations} generations)")
        write_outputs(run_dir, config, spec, state, point.versions)
        return state
    progress(f"resuming {run_dir} after generation {state.generation}/{generations}")
    run_versions.record_resume(run_dir, state.generation, point.versions, point.disagreed)
    return _execute(config, spec, run_dir, state, backend, stop_after, progress)


def _execute(
    config: RunConfig,
    spec: EvalSpec,
    run_dir: Path,
    state: GAState | None,
    backend: backends.Backend | None,
    stop_after: int | None,
    progress: Progress,
) -> GAState:
    code_versions = result_versions()  # before the workers import the code
    with run_log(run_dir), contextlib.ExitStack() as stack:
        if backend is None:
            backend = stack.enter_context(backends.backend_for(config, spec))
        log.info(
            "run %s: %s, %d generations x %d individuals, %s, seed %d",
            run_dir,
            config.env.id,
            config.ga.generations,
            config.ga.population,
            backend.description,
            config.seed,
        )
        state = evolve(config, spec, backend, run_dir, state, stop_after, progress, code_versions)
        if state.generation >= config.ga.generations:
            log.info(
                "run complete: %d generations, %d evaluations (%d failed)",
                state.generation,
                state.evaluations,
                state.failures,
            )
    return state
