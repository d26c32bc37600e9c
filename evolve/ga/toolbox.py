"""The DEAP pieces: creator classes, the toolbox under DEAP's fixed names, the statistics.

The creator classes are created once, at import, at module level. (DEAP 1.4 pickles a creator
class by value and re-creates ``creator.Gait`` when a checkpoint is loaded, so code refers to
``creator.Gait`` at the time of use, never to an alias taken at import.) The toolbox holds only
module-level functions and ``functools.partial``-style registrations, no lambdas.

Toolbox names (DEAP's conventions, as in ``deap.algorithms``):

- ``individual`` / ``population``: uniform random genomes within the gene bounds;
- ``mate``: bounded simulated binary crossover (``tools.cxSimulatedBinaryBounded``);
- ``mutate``: bounded polynomial mutation (``tools.mutPolynomialBounded``);
- ``select``: tournament selection (``tools.selTournament``);
- ``evaluate``: :func:`evolve.evaluation.fitness.evaluate` bound to the run's :class:`EvalSpec`;
- ``map``: the backend's map (parallel, order preserving).

The logbook's columns are :func:`logbook_header`'s.

All of DEAP's operators draw from Python's ``random`` module, so the GA's random stream is that
module's state: seeded from the run's seed, saved in every checkpoint, restored on resume.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np
from deap import base, creator, tools

from evolve.config.genome import GeneSpace, random_genes
from evolve.evaluation import fitness

with warnings.catch_warnings():
    warnings.simplefilter("ignore", RuntimeWarning)  # re-created on module reload
    creator.create("GaitFitness", base.Fitness, weights=(1.0,))
    creator.create("Gait", list, fitness=creator.GaitFitness)


def build_toolbox(
    space: GeneSpace, ga, spec: fitness.EvalSpec, map_fn: Callable = map
) -> base.Toolbox:
    """The toolbox for a run: ``ga`` is a config.GAConfig, ``map_fn`` the backend's map."""
    low, high = list(space.low), list(space.high)
    tb = base.Toolbox()
    tb.register("genes", random_genes, low, high)
    tb.register("individual", tools.initIterate, creator.Gait, tb.genes)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("mate", tools.cxSimulatedBinaryBounded, eta=ga.crossover_eta, low=low, up=high)
    tb.register(
        "mutate",
        tools.mutPolynomialBounded,
        eta=ga.mutation_eta,
        low=low,
        up=high,
        indpb=ga.gene_mutation_prob,
    )
    tb.register("select", tools.selTournament, tournsize=ga.tournament_size)
    tb.register("evaluate", fitness.evaluate, spec)
    tb.register("map", map_fn)
    return tb


def fitness_value(individual) -> float:
    """The single objective of an evaluated individual (Statistics key)."""
    return individual.fitness.values[0]


def make_statistics() -> tools.Statistics:
    """min, mean, max, std of the population's fitness."""
    stats = tools.Statistics(fitness_value)
    stats.register("min", np.min)
    stats.register("mean", np.mean)
    stats.register("max", np.max)
    stats.register("std", np.std)
    return stats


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
#: the timing columns an older evolve's logbook lacks (added 2026-12-18): a checkpoint without
#: them still resumes, its old rows with those cells empty
LATER_TIMING_COLUMNS = TIMING_COLUMNS[2:]
#: the logbook's columns of the generation's best individual's scenarios: how many of its K
#: reached the end, how many fell (K = 1 too: 0 or 1)
SCENARIO_COLUMNS = ("best_reached", "best_fell")


def logbook_header(gene_names: Sequence[str]) -> list[str]:
    """The logbook's columns: the generation, its evaluation counts, :func:`make_statistics`',
    the best individual's genes, its scenario outcomes, the wall clock."""
    return (
        ["gen", "evals", "reused", "failed", "min", "mean", "max", "std"]
        + [f"best_{n}" for n in gene_names]
        + list(SCENARIO_COLUMNS)
        + list(TIMING_COLUMNS)
    )


def make_hall_of_fame(size: int) -> tools.HallOfFame:
    """The best ``size`` distinct genomes ever evaluated."""
    return tools.HallOfFame(size)
