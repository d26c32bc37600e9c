"""A worker process: its envs, each built once and reused, and its life tied to the parent's.

Each process (a pool worker, a Dask worker, or the main process evaluating in place) holds one
env per distinct (id, kwargs, time limit) its scenarios ask for (up to :data:`MAX_ENVS`, the
least recently used dropped first), built when the worker starts or on first use, and keeps them
while the runs it serves ask for the same envs; :func:`evolve.evaluation.fitness.evaluate`
evaluates with them. A run over a list of courses builds one env per course, not one per episode.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import threading
import time
from collections import OrderedDict
from collections.abc import Iterable, Mapping
from typing import Any, Protocol

from evolve.config.envs import make_env

#: envs a process keeps at most (a Dask worker serving many runs would otherwise collect them)
MAX_ENVS = 8


class EnvSpec(Protocol):
    """Which env a worker must hold (an :class:`evolve.evaluation.fitness.EvalSpec` is one)."""

    env_id: str
    env_kwargs: Mapping[str, Any]
    max_episode_steps: int | None


def env_key(spec: EnvSpec) -> str:
    """Identifies the env of ``spec``: two specs with the same key share a worker's env."""
    return json.dumps(
        [spec.env_id, dict(spec.env_kwargs), spec.max_episode_steps], sort_keys=True, default=repr
    )


class WorkerEnv:
    """A process's envs, each built on first use and reused while specs ask for it."""

    def __init__(self, max_envs: int = MAX_ENVS) -> None:
        self.envs: OrderedDict[str, Any] = OrderedDict()
        self.max_envs = max_envs
        #: envs built by this process so far
        self.builds = 0

    def get(self, spec: EnvSpec):
        key = env_key(spec)
        if key in self.envs:
            self.envs.move_to_end(key)
            return self.envs[key]
        env = make_env(spec.env_id, spec.env_kwargs, spec.max_episode_steps)
        self.builds += 1
        self.envs[key] = env
        while len(self.envs) > self.max_envs:
            _close(self.envs.popitem(last=False)[1])
        return env

    def discard(self, spec: EnvSpec | None = None) -> None:
        """Throw away the env of ``spec`` (None: all of them)."""
        keys = list(self.envs) if spec is None else [env_key(spec)]
        for key in keys:
            if key in self.envs:
                _close(self.envs.pop(key))


def _close(env) -> None:
    try:
        env.close()
    except Exception:  # noqa: BLE001, S110 - a broken env is being thrown away
        pass


def envs_of(spec: Any) -> Iterable[EnvSpec]:
    """The envs a spec needs: its scenarios' (an EvalSpec), or the spec itself (an EnvSpec)."""
    return getattr(spec, "scenarios", None) or (spec,)


#: this process's envs (in a worker: the ones it evaluates with)
_ENV = WorkerEnv()


def env_for(spec: EnvSpec):
    """This process's env for ``spec`` (built now if it holds none for it)."""
    return _ENV.get(spec)


def discard_env(spec: EnvSpec | None = None) -> None:
    """Throw this process's env for ``spec`` away (after an exception its state is unknown);
    None: all of them."""
    _ENV.discard(spec)


def prepare(spec: Any) -> None:
    """Build every env ``spec`` needs (:func:`envs_of`) that this process does not hold yet."""
    for env_spec in envs_of(spec):
        _ENV.get(env_spec)


def worker_status(spec: Any = None) -> tuple[int, int]:
    """(pid, envs built so far) of the process this runs in; builds the envs of ``spec``
    (:func:`prepare`) if given."""
    if spec is not None:
        prepare(spec)
    return os.getpid(), _ENV.builds


def init_worker(spec: Any, parent_pid: int) -> None:
    """Pool initializer: leave Ctrl-C to the parent, die on SIGTERM (a forked worker inherits the
    CLI's SIGTERM handler, which would turn terminate() into a KeyboardInterrupt that the pool
    survives), exit if the parent dies (:func:`_exit_with_parent`), build the envs of ``spec``
    (an EvalSpec or EnvSpec)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    threading.Thread(target=_exit_with_parent, args=(parent_pid, os.getppid()), daemon=True).start()
    if spec is not None:
        try:
            prepare(spec)
        except Exception:  # noqa: BLE001 - evaluate() reports the error per individual
            _ENV.discard()


def _exit_with_parent(parent_pid: int, own_parent: int, period_s: float = 0.5) -> None:
    """Exit (``os._exit``) within ``period_s`` of the death of the main process ``parent_pid``,
    also while it is an unreaped zombie (which ``os.kill(pid, 0)`` still finds): when the pipe
    multiprocessing keeps from it to this process reaches its end (under spawn and forkserver;
    under fork, workers started later hold copies of it), or when this process's own parent
    (``own_parent``: the main process, or a forkserver) changes, since a dying process's
    children are given to another parent as it dies."""
    parent = multiprocessing.parent_process()  # None: not started by multiprocessing
    while True:
        time.sleep(period_s)
        if os.getppid() != own_parent:
            os._exit(1)
        if not (parent.is_alive() if parent is not None else _parent_alive(parent_pid)):
            os._exit(1)


def _parent_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
