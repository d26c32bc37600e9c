"""Batches on a backend's workers: a list of genomes evaluated, with timings (``evolve bench``'s
measure of the evaluation path, and the reference batches of the tests), and a list of single
episodes in chunks that show progress (:func:`run_episodes`: ``evolve evaluate``'s and
``evolve frontier``'s). (The GA maps its generations on the backend itself,
:mod:`evolve.ga.run`.)"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any

from evolve.evaluation import fitness, workers
from evolve.evaluation.backends import Backend, make_backend
from evolve.evaluation.fitness import EvalResult, EvalSpec


@dataclass(frozen=True)
class EvalBatch:
    """Results of a batch, in input order, and its timings."""

    results: list[EvalResult]
    #: wall seconds of the map call (the workers already running)
    wall_s: float
    #: wall seconds to start the workers and build their envs (0 if given a running backend)
    startup_s: float

    @property
    def evals_per_s(self) -> float:
        return len(self.results) / self.wall_s if self.wall_s > 0 else float("inf")

    @property
    def fitnesses(self) -> list[float]:
        return [r.fitness for r in self.results]


def evaluate_batch(
    backend: Backend, spec: EvalSpec, genes_list: Sequence[Sequence[float]]
) -> EvalBatch:
    """Evaluate genomes on a running backend; lost individuals get the failure fitness."""
    start = time.perf_counter()
    results = backend.map(
        partial(fitness.evaluate, spec),
        [list(g) for g in genes_list],
        on_lost=partial(fitness.lost_result, spec),
    )
    return EvalBatch(results, time.perf_counter() - start, 0.0)


def evaluate_genes(
    spec: EvalSpec,
    genes_list: Sequence[Sequence[float]],
    workers: int = 2,
    backend: str = "process",
    **options: Any,
) -> EvalBatch:
    """Start ``workers`` workers, wait until each has built its env, evaluate, stop them."""
    start = time.perf_counter()
    with make_backend(backend, spec, workers, **options) as engine:
        warm_up(engine)
        startup = time.perf_counter() - start
        batch = evaluate_batch(engine, spec, genes_list)
    return EvalBatch(batch.results, batch.wall_s, startup)


def warm_up(backend: Backend, timeout_s: float = 120.0) -> set[int]:
    """Have every worker start and build its env; returns the worker pids seen."""
    seen: set[int] = set()
    deadline = time.monotonic() + timeout_s
    while len(seen) < backend.workers and time.monotonic() < deadline:
        replies = backend.map(partial(_hold_and_report, backend.spec), range(backend.workers))
        seen.update(pid for pid, _ in replies)
    return seen


def _hold_and_report(spec: EvalSpec | None, _: int, hold_s: float = 0.05) -> tuple[int, int]:
    # each call holds its worker briefly, so that a batch of N calls reaches N workers
    status = workers.worker_status(spec)
    time.sleep(hold_s)
    return status


def run_episodes(
    backend: Backend, spec: Any, items: Sequence, on_chunk: Callable[[int], None] | None = None
) -> list[EvalResult]:
    """The items' episodes (:func:`evolve.evaluation.fitness.evaluate_action`'s items, ``spec``
    with its fitness key and failure fitness) on ``backend``, in chunks of a few per worker, each
    chunk's end told to ``on_chunk`` (the episodes done so far); lost ones get the failure
    fitness."""
    chunk = max(1, 4 * backend.workers)
    results: list[EvalResult] = []
    for first in range(0, len(items), chunk):
        results += backend.map(
            partial(fitness.evaluate_action, spec),
            list(items[first : first + chunk]),
            on_lost=partial(fitness.lost_result, spec),
        )
        if on_chunk is not None:
            on_chunk(len(results))
    return results
