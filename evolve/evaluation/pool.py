"""Worker processes that run one call at a time each, sent over a pipe of their own when idle.

The engine of the process backend (:class:`evolve.evaluation.backends.ProcessBackend` decides what
to run, retry, stop or give up). ``concurrent.futures.ProcessPoolExecutor`` hands calls to a shared
queue ahead of its workers and breaks as a whole when one of them dies, so that it cannot tell which
call a dead worker was running. A :class:`WorkerPool` knows which call each worker holds: a worker
that dies, or is stopped because it hangs, costs only its own call, the others go on, and the
lost worker is replaced (:meth:`WorkerPool.fill`).

A worker runs the initializer (builds its env), says it is ready, then answers each call with its
result or the exception it raised. It exits when it reads the end of its pipe (the main process
closed it or died).
"""

from __future__ import annotations

import contextlib
import os
import signal
import statistics
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.context import BaseContext
from multiprocessing.process import BaseProcess
from typing import Any, Literal, NamedTuple

#: seconds a worker asked to stop after its last call gets before it is killed
STOP_GRACE_S = 5.0
#: with ``eval_timeout_s: null``: a call is stopped after this many times the median
#: duration of the calls finished so far (in this process), ...
TIMEOUT_MEDIANS = 20.0
#: ... but never before this many seconds, ...
TIMEOUT_FLOOR_S = 60.0
#: ... and before any has finished, after this many seconds
FIRST_TIMEOUT_S = 300.0
#: an evaluation running longer than this fraction of its timeout is reported (once)
WARN_FRACTION = 0.5


class RemoteTraceback(Exception):
    """The traceback of an exception raised in a worker (the ``__cause__`` of the exception
    re-raised in the main process)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def _serve(conn: Connection, initializer: Callable | None, initargs: tuple) -> None:
    """A worker's life: initializer, "ready", then one reply per call until the pipe closes."""
    if initializer is not None:
        initializer(*initargs)
    conn.send(("ready", None, ""))
    while True:
        try:
            call = conn.recv()
        except (EOFError, OSError):  # the main process closed the pipe, or died
            return
        except Exception as exc:  # noqa: BLE001 - a call that cannot be unpickled here
            _reply(conn, ("error", exc, traceback.format_exc()))
            continue
        if call is None:
            return
        fn, item = call
        try:
            reply = ("ok", fn(item), "")
        except Exception as exc:  # noqa: BLE001 - the main process re-raises it
            reply = ("error", exc, traceback.format_exc())
        _reply(conn, reply)


def _reply(conn: Connection, reply: tuple) -> None:
    try:
        conn.send(reply)
    except (EOFError, OSError):
        os._exit(0)  # nobody is listening any more
    except Exception as exc:  # noqa: BLE001 - a result or exception that does not pickle
        conn.send(("error", RuntimeError(f"cannot send the reply back: {exc!r}"), ""))


def seconds(value: float) -> str:
    """A duration for a message: one decimal below 10 s ("0.6", "1.5"), whole seconds above."""
    return f"{value:.1f}" if value < 10 else f"{value:.0f}"


def exit_description(exitcode: int | None) -> str:
    """How a process ended, for a user ("killed by SIGKILL", "exit code 17")."""
    if exitcode is None:
        return "still running"
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


@dataclass(eq=False)
class Worker:
    """One worker process and its end of the pipe."""

    process: BaseProcess
    conn: Connection
    #: the initializer is done: the worker takes calls
    ready: bool = False
    #: the token of the call it runs (None: idle)
    task: Any = None
    #: time.monotonic() when that call was sent
    started: float = 0.0
    #: a warning about the call's duration was given
    warned: bool = False

    @property
    def pid(self) -> int:
        return self.process.pid or 0

    def running_s(self, now: float) -> float:
        return now - self.started if self.task is not None else 0.0


class Event(NamedTuple):
    """What :meth:`WorkerPool.wait` saw: "ready" (a worker can take calls), "done" (``value`` is
    the result), "error" (``value`` the exception, its ``__cause__`` the worker's traceback),
    "died" (``value`` how the process ended). ``task`` is the token the worker held."""

    kind: str
    worker: Worker
    task: Any
    value: Any


class WorkerPool:
    """``size`` worker processes of a multiprocessing context, each with its own pipe."""

    def __init__(
        self,
        size: int,
        context: BaseContext,
        initializer: Callable | None = None,
        initargs: tuple = (),
    ) -> None:
        self.size = size
        self.context = context
        self.initializer = initializer
        self.initargs = initargs
        self.workers: list[Worker] = []

    def fill(self) -> int:
        """Start workers until there are ``size``; returns how many were started."""
        started = 0
        while len(self.workers) < self.size:
            mine, theirs = self.context.Pipe(duplex=True)
            process = self.context.Process(
                target=_serve, args=(theirs, self.initializer, self.initargs), daemon=True
            )
            process.start()
            theirs.close()
            self.workers.append(Worker(process, mine))
            started += 1
        return started

    def idle(self) -> list[Worker]:
        return [w for w in self.workers if w.ready and w.task is None]

    def busy(self) -> list[Worker]:
        return [w for w in self.workers if w.task is not None]

    def send(self, worker: Worker, task: Any, fn: Callable, item: Any) -> None:
        """Have an idle, ready worker run ``fn(item)``; ``task`` comes back with its event."""
        worker.task, worker.started, worker.warned = task, time.monotonic(), False
        try:
            worker.conn.send((fn, item))
        except (EOFError, OSError):  # it has died: wait() reports it, with this task
            pass

    def wait(self, timeout_s: float) -> list[Event]:
        """The events of the next ``timeout_s`` seconds at most (returns at the first)."""
        handles = [w.conn for w in self.workers] + [w.process.sentinel for w in self.workers]
        ready = set(wait(handles, timeout_s)) if handles else set()
        events: list[Event] = []
        for worker in list(self.workers):
            dead = worker.process.sentinel in ready
            if worker.conn in ready:
                dead = not self._read(worker, events) or dead
            if dead:
                self._remove(worker)
                events.append(Event("died", worker, worker.task, self._ended(worker)))
        return events

    def _read(self, worker: Worker, events: list[Event]) -> bool:
        """Read the worker's replies; False if its pipe is closed (it died)."""
        try:
            while worker.conn.poll():
                kind, value, remote_tb = worker.conn.recv()
                if kind == "ready":
                    worker.ready = True
                    events.append(Event("ready", worker, None, None))
                    continue
                task, worker.task = worker.task, None
                if kind == "error" and remote_tb:
                    value.__cause__ = RemoteTraceback(remote_tb)
                events.append(Event("done" if kind == "ok" else "error", worker, task, value))
        except (EOFError, OSError):
            return False
        except Exception as exc:  # noqa: BLE001 - a reply that does not unpickle here
            task, worker.task = worker.task, None
            error = RuntimeError(f"cannot read the reply of worker {worker.pid}: {exc!r}")
            events.append(Event("error", worker, task, error))
        return True

    def _ended(self, worker: Worker) -> str:
        worker.process.join(STOP_GRACE_S)
        return exit_description(worker.process.exitcode)

    def _remove(self, worker: Worker) -> None:
        if worker in self.workers:
            self.workers.remove(worker)
        with contextlib.suppress(OSError):
            worker.conn.close()

    def stop(self, worker: Worker) -> str:
        """Kill one worker now (SIGKILL: it also ends a stopped or hung process) and forget it;
        returns how it ended."""
        with contextlib.suppress(OSError):
            worker.process.kill()
        self._remove(worker)
        return self._ended(worker)

    def close(self) -> None:
        """Ask every worker to exit once its call is done, wait for them, kill the ones left."""
        for worker in self.workers:
            with contextlib.suppress(OSError, EOFError):
                worker.conn.send(None)
        deadline = time.monotonic() + STOP_GRACE_S
        for worker in self.workers:
            worker.process.join(max(0.0, deadline - time.monotonic()))
        self.kill()

    def kill(self) -> None:
        """Kill every worker now."""
        for worker in list(self.workers):
            self.stop(worker)


class EvalClock:
    """How long an evaluation may run before its worker is treated as hung (the config's
    ``eval_timeout_s``): a fixed number of seconds, or, with None, the automatic limit
    max(:data:`TIMEOUT_FLOOR_S`, :data:`TIMEOUT_MEDIANS` x the median duration of the
    evaluations finished so far; :data:`FIRST_TIMEOUT_S` before the first has finished)."""

    def __init__(self, fixed_s: float | None = None) -> None:
        if fixed_s is not None and not fixed_s > 0:
            raise ValueError(f"eval_timeout_s must be > 0 or None, got {fixed_s}")
        self.fixed_s = fixed_s
        self._durations: deque[float] = deque(maxlen=1000)
        self._median: float | None = None

    def record(self, seconds: float) -> None:
        """An evaluation finished after ``seconds`` (wall, as seen by the main process)."""
        self._durations.append(seconds)
        self._median = None

    def median_s(self) -> float | None:
        if self._median is None and self._durations:
            self._median = statistics.median(self._durations)
        return self._median

    def limit_s(self) -> float:
        if self.fixed_s is not None:
            return self.fixed_s
        median = self.median_s()
        if median is None:
            return FIRST_TIMEOUT_S
        return max(TIMEOUT_FLOOR_S, TIMEOUT_MEDIANS * median)

    def verdict(self, running_s: float, warned: bool) -> str | None:
        """What to do about a call running for ``running_s``: "stop" (past its limit), "warn"
        (past :data:`WARN_FRACTION` of it and not reported yet) or None."""
        limit = self.limit_s()
        if running_s >= limit:
            return "stop"
        return "warn" if running_s >= limit * WARN_FRACTION and not warned else None

    def due_s(self, running_s: float, warned: bool) -> float:
        """Seconds until :meth:`verdict` changes for that call."""
        return self.limit_s() * (1.0 if warned else WARN_FRACTION) - running_s

    def long_warning(self, what: str, running_s: float, where: str) -> str:
        """The warning about an evaluation that runs long."""
        return (
            f"an evaluation ({what}) has run for {seconds(running_s)} s on {where}; its worker "
            f"is stopped and the evaluation run again if it has no result after "
            f"{seconds(self.limit_s())} s ({self.rule()})"
        )

    def rule(self) -> str:
        """Where the limit comes from, for a message."""
        if self.fixed_s is not None:
            return "eval_timeout_s"
        median = self.median_s()
        if median is None:
            return "eval_timeout_s: null, no evaluation finished yet"
        return (
            f"eval_timeout_s: null, {TIMEOUT_MEDIANS:g}x the median {median:.2g} s, "
            f"at least {TIMEOUT_FLOOR_S:g} s"
        )


@dataclass(frozen=True)
class Loss:
    """How a worker was lost while it ran an item: it ``"died"``, or it ``"hung"`` (no result
    within the time limit, and was stopped); ``cause`` says how, for the messages."""

    kind: Literal["died", "hung"]
    cause: str


class Batch:
    """The bookkeeping of one map call on a pool: the results in input order, the items waiting
    for a worker (a lost one first), the attempts charged to each item.

    ``on_lost(i, reason)`` gives the result of an item given up."""

    def __init__(
        self, batch_id: int, size: int, max_attempts: int, on_lost: Callable[[int, str], Any]
    ) -> None:
        self.id, self.max_attempts, self.on_lost = batch_id, max_attempts, on_lost
        self.results: list[Any] = [None] * size
        self.todo = deque(range(size))
        self.left = size
        #: item -> how its workers were lost, one entry per attempt charged
        self.losses: dict[int, list[Loss]] = {}
        #: workers that died before they were ready, in a row, and how the last one ended
        self.start_deaths, self.start_cause = 0, ""

    def index(self, task: Any) -> int | None:
        """The item of a task token ``(batch id, item)`` if it is of this batch, else None."""
        return task[1] if isinstance(task, tuple) and task[0] == self.id else None

    def finish(self, i: int, value: Any) -> None:
        self.results[i] = value
        self.left -= 1

    def charge(self, i: int, loss: Loss) -> int:
        """The worker running item ``i`` is gone: one more attempt; run it again next, or give
        it up after ``max_attempts``. Returns the attempts charged so far."""
        losses = self.losses.setdefault(i, [])
        losses.append(loss)
        if len(losses) < self.max_attempts:
            self.todo.appendleft(i)
        else:
            causes = [x.cause for x in losses]
            hung = [x.kind == "hung" for x in losses]
            what = "hung" if all(hung) else "died or hung" if any(hung) else "died"
            self.finish(
                i,
                self.on_lost(
                    i,
                    f"the worker process {what} {len(causes)} times while this evaluation was "
                    f"running on it ({'; '.join(causes)})",
                ),
            )
        return len(losses)

    def give_up_waiting(self, reason: str) -> None:
        """Give up every item still waiting for a worker."""
        while self.todo:
            i = self.todo.popleft()
            self.finish(i, self.on_lost(i, reason))
