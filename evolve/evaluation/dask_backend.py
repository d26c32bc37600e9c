"""The "dask" backend: evaluations as the tasks of a dask.distributed cluster.

Imported only when the dask backend is chosen (:func:`evolve.evaluation.backends.backend_class`):
importing evolve never imports dask. Needs the cluster extra, ``pip install -e ".[cluster]"``.

Where the workers come from:

- no scheduler address: a ``LocalCluster`` of ``workers`` worker *processes* with one thread each
  (a MuJoCo env is not shared between threads, and the GIL would serialise threads), each under a
  nanny that starts it again if it dies;
- a scheduler address (``tcp://host:8786``): the workers of that running cluster (``workers`` is
  then however many it has). A scheduler that does not answer within :data:`CONNECT_TIMEOUT_S`
  is a :class:`~evolve.evaluation.backends.BackendStartError`, and so are workers that cannot
  import this package or run other versions of the code that decides results (they would give other
  fitnesses).

How evaluations are distributed: one task per genome, submitted together for a generation; the
scheduler hands each worker one task at a time (one thread) and sends it the next as soon as it
is done, so a fast worker takes more. Keys are unique (``pure=False``): the GA may evaluate
identical genomes on purpose (``ga.reuse_fitness: false``) and Dask must not merge them into one
task. Each worker builds its env once, as it joins: :class:`EnvPlugin` fills the same per-process
cache that the process backend's initializer fills (:mod:`evolve.evaluation.workers`), and
:func:`evolve.evaluation.fitness.evaluate` reuses it.

A lost worker (killed, crashed, its host gone) is handled by Dask: the scheduler runs its
unfinished tasks again elsewhere (and recomputes results only it held), the nanny restarts it. A
task running during three worker deaths fails (``KilledWorker``: a LocalCluster's
``allowed-failures`` matches :data:`evolve.evaluation.backends.MAX_ATTEMPTS`, a remote scheduler
has its own) and its result is ``on_lost(item, reason)``. A LocalCluster hands a worker one task at
a time (``worker-saturation`` 1.0): a death charges the task it ran, not one queued behind it.

A hung evaluation (:class:`~evolve.evaluation.pool.EvalClock`, the config's ``eval_timeout_s``):
each task reports its start (an event the client subscribes to); one running past half its limit is
reported, and at its limit its worker process is killed through its nanny (on the worker's host,
remote or not): a worker death like any other. A worker without a nanny is only reported.
"""

from __future__ import annotations

import contextlib
import logging
import random
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import CancelledError
from dataclasses import dataclass
from functools import partial
from typing import Any

import dask
from dask.utils import funcname
from distributed import Client, LocalCluster
from distributed import TimeoutError as DaskTimeoutError
from distributed.comm.addressing import get_address_host_port
from distributed.scheduler import KilledWorker

from evolve.evaluation.backends import MAX_ATTEMPTS, Backend, BackendStartError, WorkerCrashError
from evolve.evaluation.dask_worker import (
    PLUGIN_NAME,
    START_TOPIC,
    EnvPlugin,
    kill_worker_process,
    one_at_a_time,
)
from evolve.evaluation.fitness import EvalSpec
from evolve.evaluation.pool import EvalClock, seconds
from evolve.records.provenance import differences, result_versions

log = logging.getLogger("evolve")

#: seconds to reach a scheduler before giving up
CONNECT_TIMEOUT_S = 5.0


#: seconds to reach a scheduler before giving up
CONNECT_TIMEOUT_S = 5.0


@dataclass
class RunningTask:
    """A task the client saw start: when (``time.monotonic()``), on which worker (address and
    process id), and whether its long run was reported already."""

    since: float
    address: str
    pid: int
    warned: bool = False


@contextlib.contextmanager
def global_random_kept() -> Iterator[None]:
    """Restore the state of Python's global ``random`` afterwards.

    dask.distributed draws from it in this process (the in-process scheduler of a LocalCluster
    picks the worker to fetch a result from with ``random.choice``; message compression samples
    bytes with ``random.randint``), and DEAP's operators draw the GA's stream from it too: without
    this, the GA's choices, and so the run, would depend on the backend."""
    state = random.getstate()
    try:
        yield
    finally:
        random.setstate(state)


def version_mismatches(here: dict[str, str], others: dict[str, dict[str, str]]) -> list[str]:
    """One line per worker (address -> its result_versions) whose versions differ from ``here``."""
    lines = []
    for address, theirs in sorted(others.items()):
        diff = differences(here, theirs)
        if diff:
            lines.append(
                f"{address}: " + ", ".join(f"{k} {b} (here {a})" for k, (a, b) in diff.items())
            )
    return lines


class DaskBackend(Backend):
    """Evaluations as tasks of a dask.distributed cluster (see the module docstring)."""

    name = "dask"

    def __init__(
        self,
        spec: EvalSpec | None,
        workers: int,
        scheduler: str | None = None,
        connect_timeout_s: float = CONNECT_TIMEOUT_S,
        eval_timeout_s: float | None = None,
    ) -> None:
        super().__init__(spec, workers)
        self.scheduler = scheduler
        self.connect_timeout_s = connect_timeout_s
        self.clock = EvalClock(eval_timeout_s)
        self.client: Client | None = None
        self.cluster: LocalCluster | None = None
        #: the tasks of the batch not collected yet: key -> future
        self._pending: dict[str, Any] = {}
        #: key -> a task that reported its start and is not collected yet
        self._running: dict[str, RunningTask] = {}
        self._running_lock = threading.Lock()

    @property
    def description(self) -> str:
        if self.scheduler:
            return f"{self.workers} Dask worker(s) of the scheduler at {self.scheduler}"
        address = self.cluster.scheduler_address if self.cluster is not None else "not started"
        return f"{self.workers} Dask worker process(es) in a LocalCluster ({address})"

    # -- start ----------------------------------------------------------------------------------
    def _start(self) -> None:
        try:
            with global_random_kept():
                self.client = self._connect() if self.scheduler else self._local_cluster()
                self._check_workers()
                plugin = EnvPlugin(self.spec, ignore_sigint=self.cluster is not None)
                self.client.register_plugin(plugin, name=PLUGIN_NAME)
                self.client.subscribe_topic(START_TOPIC, self._started)
        except BaseException:
            self.kill()
            raise

    def _local_cluster(self) -> Client:
        # allowed-failures is the scheduler's: a task is given up after MAX_ATTEMPTS deaths;
        # saturation 1: a worker holds only the task it runs (a death charges no queued one)
        settings = {
            "distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1,
            "distributed.scheduler.worker-saturation": 1.0,
        }
        with dask.config.set(settings):
            # the scheduler's HTTP server on a free local port (8787 may be taken), no dashboard
            self.cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address="127.0.0.1:0",
                scheduler_kwargs={"dashboard": False},
                silence_logs=logging.ERROR,
            )
        return Client(self.cluster, set_as_default=False)

    def _connect(self) -> Client:
        try:  # before a Client is made: a Client that fails to start prints a traceback as it goes
            get_address_host_port(self.scheduler)
        except ValueError as exc:
            raise BackendStartError(
                f"cannot connect to the Dask scheduler at {self.scheduler}: {exc}; give "
                "[scheme://]host:port, e.g. tcp://10.0.0.5:8786"
            ) from None
        start = time.monotonic()
        try:
            return Client(self.scheduler, timeout=self.connect_timeout_s, set_as_default=False)
        except Exception as exc:  # noqa: BLE001 - whatever the reason, the user must act
            waited = time.monotonic() - start
            if waited >= self.connect_timeout_s:  # what the message says is what happened
                how = f"within {self.connect_timeout_s:g} s"
            else:
                how = f"after {waited:.1f} s"  # it failed sooner than the limit
            raise BackendStartError(
                f"cannot reach the Dask scheduler at {self.scheduler} {how} "
                f"({type(exc).__name__}: {exc}); start one there "
                f"(`dask scheduler`, workers: `dask worker {self.scheduler} --nthreads 1`), "
                "or leave the scheduler unset for a LocalCluster on this machine"
            ) from None

    def _check_workers(self) -> None:
        assert self.client is not None
        info = self.client.scheduler_info()["workers"]
        if self.scheduler:
            self.workers = max(1, len(info))
            if not info:
                log.warning(
                    "no Dask worker is connected to %s yet; the evaluations wait for "
                    "workers to join",
                    self.scheduler,
                )
        threaded = sorted(a for a, w in info.items() if w.get("nthreads", 1) > 1)
        if threaded:
            log.warning(
                "Dask worker(s) %s have several threads but evaluate one genome at a "
                "time (one env per process); start workers with --nthreads 1 and "
                "--nworkers N to use N cores",
                ", ".join(threaded),
            )
        try:
            theirs = self.client.run(result_versions)
        except Exception as exc:  # noqa: BLE001 - typically: evolve is not installed there
            raise BackendStartError(
                f"the Dask workers cannot run evolve's code ({type(exc).__name__}: {exc}); "
                "install this package (pip install -e .) in the workers' Python environment"
            ) from None
        mismatches = version_mismatches(result_versions(), theirs)
        if mismatches:
            raise BackendStartError(
                "Dask workers run other versions of the code that decides results, so they "
                "would give other fitnesses; install the same code on every worker:\n    "
                + "\n    ".join(mismatches)
            )

    # -- map ------------------------------------------------------------------------------------
    def _worker_addresses(self) -> set[str]:
        assert self.client is not None
        return set(self.client.scheduler_info()["workers"])

    def map(
        self,
        fn: Callable[[Any], Any],
        items: Iterable[Any],
        on_lost: Callable[[Any, str], Any] | None = None,
    ) -> list:
        items = list(items)
        if not items:
            return []
        if self.client is None:
            raise RuntimeError("the dask backend is not started (use it as a context manager)")
        with global_random_kept():
            results = self._run(fn, items, on_lost)
        return results

    def _run(
        self, fn: Callable[[Any], Any], items: list, on_lost: Callable[[Any, str], Any] | None
    ) -> list:
        assert self.client is not None
        before = self._worker_addresses()
        # unique keys named for the function (pure=False): identical items stay separate tasks
        futures = self.client.map(partial(one_at_a_time, fn), items, key=funcname(fn), pure=False)
        with self._running_lock:
            self._pending = {f.key: f for f in futures}
            self._running = {k: e for k, e in self._running.items() if k in self._pending}
        results: list[Any] = []
        for i, future in enumerate(futures):
            try:
                value, seconds = self._result(future)
                self.clock.record(seconds)
                results.append(value)
            except KilledWorker as exc:
                reason = (
                    f"{exc.allowed_failures + 1} Dask workers died while this evaluation "
                    "was running on them"
                )
                if on_lost is None:
                    raise WorkerCrashError(f"item {i}: {reason}") from None
                results.append(on_lost(items[i], reason))
            except CancelledError:
                raise WorkerCrashError(
                    f"the Dask scheduler {self.scheduler or 'of the LocalCluster'} cancelled the "
                    "evaluations (was it stopped or restarted, or the connection to it lost?); "
                    "the finished generations are checkpointed: continue with `evolve resume "
                    "RUN_DIR` once it is back"
                ) from None
        gone = before - self._worker_addresses()
        if gone:
            self.restarts += len(gone)
            log.warning(
                "%d Dask worker(s) left during this batch (%s); the scheduler ran their "
                "evaluations again elsewhere",
                len(gone),
                ", ".join(sorted(gone)),
            )
        return results

    def _result(self, future) -> Any:
        """The future's result, watching the running tasks while waiting for it."""
        try:
            while True:
                try:
                    return future.result(timeout=1.0)
                except DaskTimeoutError:
                    self._watch()
        finally:
            with self._running_lock:
                self._pending.pop(future.key, None)
                self._running.pop(future.key, None)

    # -- hung evaluations -----------------------------------------------------------------------
    def _started(self, event: tuple[float, dict]) -> None:
        """The START_TOPIC handler (in the client's thread): a task started on a worker."""
        msg = event[1]
        with self._running_lock:  # perhaps another client's task: _watch drops those
            self._running[msg["key"]] = RunningTask(time.monotonic(), msg["worker"], msg["pid"])

    def _watch(self) -> None:
        """Warn about long evaluations; kill the worker of one that timed out."""
        now = time.monotonic()
        with self._running_lock:
            for key in [k for k in self._running if k not in self._pending]:
                del self._running[key]  # another client's, or collected already
            running = [(k, e) for k, e in self._running.items() if not self._pending[k].done()]
        alive = self._worker_addresses() if running else set()
        for key, task in running:
            since, address, pid = task.since, task.address, task.pid
            verdict = self.clock.verdict(now - since, task.warned)
            if address not in alive or verdict == "stop":  # not alive: the task runs again
                with self._running_lock:
                    self._running.pop(key, None)
            if address in alive and verdict == "stop":
                self._stop_hung(key, address, pid, now - since)
            elif address in alive and verdict == "warn":
                task.warned = True
                where = f"Dask worker {address} (pid {pid})"
                log.warning("%s", self.clock.long_warning(key, now - since, where))

    def _stop_hung(self, key: str, address: str, pid: int, running_s: float) -> None:
        assert self.client is not None
        try:
            outcome = self.client.run(
                kill_worker_process, pid, workers=[address], nanny=True, on_error="return"
            ).get(address, "the worker is gone")
        except Exception as exc:  # noqa: BLE001 - e.g. a worker without a nanny
            outcome = f"{type(exc).__name__}: {exc}"
        done = (
            f"its worker process {pid} was killed; the scheduler runs the evaluation again "
            f"(given up after {MAX_ATTEMPTS} such losses)"
            if outcome == "killed"
            else f"its worker process {pid} could not be stopped through its nanny ({outcome}); "
            "stop it yourself to have the evaluation run again"
        )
        log.warning(
            f"an evaluation ({key}) had no result within {seconds(running_s)} s "
            f"({self.clock.rule()}) on Dask worker {address}: {done}"
        )

    # -- stop -----------------------------------------------------------------------------------
    def close(self) -> None:
        """Close the client (the scheduler forgets our unfinished tasks) and a LocalCluster (its
        worker processes stop); also what :meth:`kill` does."""
        with global_random_kept():
            self._close()

    def _close(self) -> None:
        client, cluster, self.client, self.cluster = self.client, self.cluster, None, None
        if client is not None:
            if self.scheduler:  # leave a shared cluster as it was
                try:
                    client.unregister_worker_plugin(PLUGIN_NAME)
                except Exception:  # noqa: BLE001, S110 - never registered, or already gone
                    pass
            client.close()
        if cluster is not None:
            cluster.close()
