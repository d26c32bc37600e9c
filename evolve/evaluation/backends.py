"""Where evaluations run: one interface, one class per execution engine.

A backend is a context manager built from a run's settings (:func:`make_backend`) whose
:meth:`Backend.map` has the signature of the builtin ``map`` (what DEAP's ``toolbox.map`` expects)
and returns a list in input order::

    with make_backend("process", spec, workers=2) as backend:
        results = backend.map(partial(fitness.evaluate, spec), genes_list)

``fn`` must be a picklable module-level callable (a ``functools.partial`` of one is fine). Each
worker process keeps one env (:mod:`evolve.evaluation.workers`: built when the worker starts,
reused by :func:`evolve.evaluation.fitness.evaluate`), so a backend is created once per run, not
per generation.

Engines (:data:`BACKENDS`; the config's ``backend`` accepts exactly these names):

- "process": :class:`ProcessBackend`, worker processes on this machine
(:mod:`evolve.evaluation.pool`);
- "dask": ``evolve.evaluation.dask_backend.DaskBackend``, the tasks of a dask.distributed cluster (a
  ``LocalCluster`` or a running scheduler). Its module is imported only when it is chosen, so that
  ``import evolve`` never imports dask; :func:`evolve.config.engines.missing_requirement` tells,
  without importing it, whether the optional packages it needs are installed (the config checks
  that).

Adding an engine: subclass :class:`Backend`, implement ``_start``, ``map`` and ``close``, list it in
:data:`BACKENDS` (its name and optional packages in :mod:`evolve.config.engines`), its options in
:func:`backend_for`.

A list of genomes evaluated on N workers with timings (``evolve bench``) is
:mod:`evolve.evaluation.batch`.
"""

from __future__ import annotations

import importlib
import logging
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable
from typing import Any, ClassVar

from evolve.config.engines import missing_requirement
from evolve.evaluation import workers
from evolve.evaluation.fitness import EvalSpec
from evolve.evaluation.pool import Batch, EvalClock, Event, Loss, WorkerPool, seconds

log = logging.getLogger("evolve")

#: an evaluation whose worker died (or hung and was stopped) this many times while running it
#: is given up
MAX_ATTEMPTS = 3


class WorkerCrashError(RuntimeError):
    """Workers keep dying and no ``on_lost`` fallback was given."""


class BackendStartError(RuntimeError):
    """The workers cannot be reached or used as configured (an unreachable scheduler, workers
    that run other code); the CLI reports it as bad input (exit 2)."""


class Backend:
    """Runs ``fn(item)`` for many items in worker processes; a context manager."""

    name: ClassVar[str] = ""

    def __init__(self, spec: EvalSpec | None, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.spec = spec
        self.workers = workers
        #: how many times the workers were lost and replaced
        self.restarts = 0

    def __enter__(self) -> Backend:
        self._start()
        return self

    def __exit__(self, exc_type: object, *exc_info: object) -> None:
        if exc_type is None:
            self.close()
        else:  # an error or Ctrl-C: do not wait for evaluations nobody will read
            self.kill()

    @property
    def description(self) -> str:
        """Where the evaluations run, for the user ("2 process worker(s)")."""
        return f"{self.workers} {self.name} worker(s)"

    def _start(self) -> None:
        """Start the workers (they build their env once here)."""

    def map(
        self,
        fn: Callable[[Any], Any],
        items: Iterable[Any],
        on_lost: Callable[[Any, str], Any] | None = None,
    ) -> list:
        """``[fn(x) for x in items]``, computed by the workers, in input order.

        An item whose worker died while running it, or hung past the :class:`EvalClock` limit,
        is run again; after :data:`MAX_ATTEMPTS` such losses, ``on_lost(item, reason)`` gives its
        result (without ``on_lost``: :class:`WorkerCrashError`). Items waiting for a worker are
        never charged."""
        raise NotImplementedError

    def close(self) -> None:
        """Stop the workers once they are idle; idempotent."""

    def kill(self) -> None:
        """Stop the workers now, abandoning their evaluations; idempotent."""
        self.close()


class ProcessBackend(Backend):
    """Worker processes on this machine (:class:`evolve.evaluation.pool.WorkerPool`), one
    evaluation at a time each.

    A worker that dies (SIGKILL, segfault, OOM) or hangs past the timeout (:class:`EvalClock`;
    it is killed) costs only the evaluation it was running: that one is run again, charged one
    attempt, and given up after :data:`MAX_ATTEMPTS`; evaluations waiting for a worker, or
    running on the others, are not charged. The worker is replaced at once."""

    name = "process"

    def __init__(
        self,
        spec: EvalSpec | None,
        workers: int,
        start_method: str | None = None,
        eval_timeout_s: float | None = None,
    ) -> None:
        super().__init__(spec, workers)
        self.start_method = start_method
        self.clock = EvalClock(eval_timeout_s)
        self._pool: WorkerPool | None = None
        self._batches = 0

    def _start(self) -> None:
        self._ensure_pool()

    def _ensure_pool(self) -> WorkerPool:
        if self._pool is None:
            self._pool = WorkerPool(
                self.workers,
                multiprocessing.get_context(self.start_method),
                initializer=workers.init_worker,
                initargs=(self.spec, os.getpid()),
            )
            self._pool.fill()
        return self._pool

    def map(
        self,
        fn: Callable[[Any], Any],
        items: Iterable[Any],
        on_lost: Callable[[Any, str], Any] | None = None,
    ) -> list:
        items = list(items)

        def lost(i: int, reason: str) -> Any:
            if on_lost is None:
                raise WorkerCrashError(f"item {i}: {reason}")
            return on_lost(items[i], reason)

        self._batches += 1
        batch = Batch(self._batches, len(items), MAX_ATTEMPTS, lost)
        pool = self._ensure_pool()
        for worker in pool.busy():  # still on a batch left by an exception: nobody will read it
            pool.stop(worker)
        while batch.left:
            pool.fill()  # replace the workers lost
            for worker in pool.idle()[: len(batch.todo)]:
                i = batch.todo.popleft()
                pool.send(worker, (batch.id, i), fn, items[i])
            for event in pool.wait(self._wait_s(pool)):
                self._handle(batch, event)
            self._watch(batch, pool)
            if batch.start_deaths >= MAX_ATTEMPTS and not any(w.ready for w in pool.workers):
                batch.give_up_waiting(
                    f"the worker process died {batch.start_deaths} times in a row as it started, "
                    f"before it could evaluate anything ({batch.start_cause})"
                )
        return batch.results

    def _handle(self, batch: Batch, event: Event) -> None:
        i = batch.index(event.task)
        if event.kind == "died":
            self.restarts += 1
        if event.kind == "ready":
            batch.start_deaths = 0
        elif event.kind == "done" and i is not None:
            batch.finish(i, event.value)
            self.clock.record(time.monotonic() - event.worker.started)
        elif event.kind == "error" and i is not None:
            raise event.value
        elif event.kind == "died" and i is not None:
            self._lost(batch, i, Loss("died", event.value))
        elif event.kind == "died" and not event.worker.ready:
            batch.start_deaths += 1
            batch.start_cause = event.value
            log.warning("a worker process died as it started (%s)", event.value)
        elif event.kind == "died":
            log.warning("a worker process died while idle (%s); replacing it", event.value)

    def _lost(self, batch: Batch, i: int, loss: Loss) -> None:
        attempts = batch.charge(i, loss)
        log.warning(
            "a worker process %s; %s (item %d, attempt %d of %d: %s)",
            loss.kind,
            "restarting the pool and re-running 1 unfinished evaluation(s)"
            if attempts < MAX_ATTEMPTS
            else "the evaluation it was running is given up",
            i,
            attempts,
            MAX_ATTEMPTS,
            loss.cause,
        )

    def _watch(self, batch: Batch, pool: WorkerPool) -> None:
        """Warn about long evaluations; kill the workers whose evaluation timed out."""
        now = time.monotonic()
        for worker in pool.busy():
            i, running = batch.index(worker.task), worker.running_s(now)
            verdict = self.clock.verdict(running, worker.warned) if i is not None else None
            if verdict == "stop":
                ended = pool.stop(worker)
                self.restarts += 1
                cause = f"no result within {seconds(running)} s ({self.clock.rule()}), {ended}"
                self._lost(batch, i, Loss("hung", cause))
            elif verdict == "warn":
                worker.warned = True
                where = f"worker process {worker.pid}"
                log.warning("%s", self.clock.long_warning(f"item {i}", running, where))

    def _wait_s(self, pool: WorkerPool) -> float:
        """Until the next warning or timeout is due (at most 1 s: the limit may change)."""
        now = time.monotonic()
        due = [self.clock.due_s(w.running_s(now), w.warned) for w in pool.busy()]
        return max(0.0, min([1.0, *due]))

    def close(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.close()

    def kill(self) -> None:
        """Stop now (Ctrl-C): kill the workers without waiting for their evaluations."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.kill()


#: name -> the class, or "module:Class" for an engine whose module imports optional packages
#: (imported by :func:`backend_class` when chosen); the names are the config's
#: (:data:`evolve.config.engines.ENGINES`)
BACKENDS: dict[str, type[Backend] | str] = {
    "process": ProcessBackend,
    "dask": "evolve.evaluation.dask_backend:DaskBackend",
}


def backend_class(name: str) -> type[Backend]:
    """The class of backend ``name`` (importing its module if it is listed as "module:Class")."""
    try:
        entry = BACKENDS[name]
    except KeyError:
        raise ValueError(f"unknown backend {name!r}; allowed: {', '.join(BACKENDS)}") from None
    if isinstance(entry, str):
        missing = missing_requirement(name)
        if missing:
            raise BackendStartError(missing)
        module, _, attr = entry.partition(":")
        entry = getattr(importlib.import_module(module), attr)
    return entry


def make_backend(name: str, spec: EvalSpec | None, workers: int, **options: Any) -> Backend:
    """A backend by name; ``options`` are the class's own (``start_method`` for "process",
    ``scheduler`` for "dask", ``eval_timeout_s`` for both)."""
    return backend_class(name)(spec, workers, **options)


def backend_for(config, spec: EvalSpec) -> Backend:
    """The backend a config.RunConfig asks for."""
    options = {
        "process": {"start_method": config.start_method},
        "dask": {"scheduler": config.scheduler},
    }.get(config.backend, {})
    options["eval_timeout_s"] = config.eval_timeout_s
    return make_backend(config.backend, spec, config.workers, **options)
