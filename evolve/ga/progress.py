"""The one-line progress report of a generation, for the terminal and run.log; the progress of
other long work on stderr (:class:`Meter`); and the one way a run prints to stdout
(:func:`print_progress`), which a closed stdout never stops."""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping
from typing import Any

from evolve.records import streams

log = logging.getLogger("evolve")


def format_duration(seconds: float) -> str:
    """h:mm:ss ("?" for an unknown duration)."""
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}"


def progress_line(
    record: Mapping[str, Any], generations: int, elapsed_s: float, left_s: float
) -> str:
    """A logbook record as "gen 3/30  best ...  mean ...  evals ...  left ~h:mm:ss"."""
    width = len(str(generations))
    return (
        f"gen {record['gen']:>{width}}/{generations}  best {record['max']:.6g}  "
        f"mean {record['mean']:.6g}  evals {record['evals']}  reused {record['reused']}  "
        f"failed {record['failed']}  "
        f"{record['evals_per_s']:.2f} evals/s  elapsed {format_duration(elapsed_s)}  "
        f"left ~{format_duration(left_s)}"
    )


class Meter:
    """The progress of a long piece of work, the one way the commands show it (``evolve
    evaluate``'s episodes, ``evolve replay``'s simulated seconds): "LABEL: DONE/TOTAL UNIT  elapsed
    h:mm:ss  left ~h:mm:ss", the time left at the mean rate so far, to ``sink`` (default: stderr,
    :func:`evolve.records.streams.problem`), at most every ``every_s`` seconds, and at the end."""

    def __init__(
        self,
        label: str,
        total: float,
        unit: str,
        every_s: float = 0.0,
        sink: Callable[[str], None] | None = None,
    ) -> None:
        self.label, self.total, self.unit, self.every_s = label, total, unit, every_s
        self.sink = streams.problem if sink is None else sink
        self.start = self._shown = time.perf_counter()
        self._ended = False

    def line(self, done: float, elapsed_s: float) -> str:
        left = elapsed_s / done * (self.total - done) if done else math.inf
        return (
            f"{self.label}: {done:g}/{self.total:g} {self.unit}  elapsed "
            f"{format_duration(elapsed_s)}  left ~{format_duration(left)}"
        )

    def update(self, done: float) -> None:
        """``done`` of the total units are done: show it, unless shown less than ``every_s``
        ago; the end (``done == total``) once, unless all of it took less than ``every_s``."""
        now = time.perf_counter()
        since = now - (self._shown if done < self.total else self.start)
        if self._ended or since < self.every_s:
            return
        self._shown, self._ended = now, done >= self.total
        self.sink(self.line(done, now - self.start))


def print_progress(line: str) -> None:
    """The default progress sink: stdout, flushed.

    If stdout cannot be written any more (its reader has gone: ``evolve run ... | head -1``; a
    closed terminal; ``> /dev/full``), the run goes on: stdout points at the null device from
    then on (:func:`evolve.records.streams.write`), and a warning says so once (the progress is
    in run.log)."""
    exc = streams.write(line)
    if exc is None:
        return
    message = (
        f"stdout cannot be written ({type(exc).__name__}: {exc}); the run goes on, its progress "
        "is in run.log"
    )
    if log.handlers:
        log.warning(message)  # run.log, and stderr as "warning: ..."
    else:  # outside a run's log (its first and last lines): the same words on stderr
        streams.problem(f"warning: {message}")
