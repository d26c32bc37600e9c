"""What runs inside a Dask worker for the dask backend (:mod:`evolve.evaluation.dask_backend`):
the plugin that builds the run's env as a worker joins, the task wrapper that runs one
evaluation at a time and reports its start to the client, and the call a nanny runs to kill its
hung worker process."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable
from typing import Any

from distributed import WorkerPlugin, get_worker

from evolve.evaluation import workers
from evolve.evaluation.fitness import EvalSpec

#: the name the env plugin is registered under (a later run on the same cluster replaces it)
PLUGIN_NAME = "evolve-env"
#: the event topic on which each task reports its start (key, worker address, pid)
START_TOPIC = "evolve-evaluation-start"

#: held while this process's env is used: a worker started with several threads still runs one
#: evaluation at a time (the env of :mod:`evolve.evaluation.workers` is one per process)
_ENV_LOCK = threading.Lock()


def one_at_a_time(fn: Callable[[Any], Any], item: Any) -> tuple[Any, float]:
    """``fn(item)`` under this process's env lock, reported to the client as it starts; returns
    the result and the seconds it took (the task the workers run)."""
    with _ENV_LOCK:
        worker = get_worker()
        worker.log_event(
            START_TOPIC,
            {"key": worker.get_current_task(), "worker": worker.address, "pid": os.getpid()},
        )
        start = time.perf_counter()
        return fn(item), time.perf_counter() - start


def kill_worker_process(pid: int) -> str:
    """Run on a nanny: SIGKILL its worker process (also a stopped one); it starts a new one."""
    os.kill(pid, signal.SIGKILL)
    return "killed"


class EnvPlugin(WorkerPlugin):
    """Builds the run's env in a worker process when the worker joins the cluster (or when the
    plugin is registered), in :mod:`evolve.evaluation.workers`' per-process cache.

    ``ignore_sigint``: the worker leaves Ctrl-C to the main process (a LocalCluster's workers
    share its terminal; the main process stops them), as the process backend's workers do."""

    def __init__(self, spec: EvalSpec | None, ignore_sigint: bool = False) -> None:
        self.spec = spec
        self.ignore_sigint = ignore_sigint

    def setup(self, worker) -> None:  # noqa: ARG002 - WorkerPlugin's signature
        if self.ignore_sigint:
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            except ValueError:  # not the worker's main thread: leave it
                pass
        if self.spec is None:
            return
        with _ENV_LOCK:
            try:
                workers.worker_status(self.spec)
            except Exception:  # noqa: BLE001, S110 - evaluate() reports it per individual
                pass
