"""The one-line progress report of a generation, for the terminal and run.log, and the one way
the commands print to stdout (:func:`print_progress`), which a closed stdout never stops."""

from __future__ import annotations

import logging
import math
import os
import sys
from collections.abc import Mapping
from typing import Any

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


def print_progress(line: str) -> None:
    """The default progress sink: stdout, flushed.

    If stdout cannot be written any more (its reader has gone: ``evolve run ... | head -1``; a
    closed terminal), the run goes on: stdout is pointed at the null device from then on, and a
    warning says so once (the progress is in run.log)."""
    try:
        print(line, flush=True)
    except (OSError, ValueError) as exc:  # BrokenPipeError, EIO; ValueError: stdout closed
        _silence_stdout(exc)


def _silence_stdout(exc: Exception) -> None:
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, sys.stdout.fileno())  # also what is still buffered goes there
        finally:
            os.close(devnull)
    except (OSError, ValueError):  # no file descriptor: drop the stream instead
        sys.stdout = open(os.devnull, "w")  # for as long as the process lives
    message = (
        f"stdout cannot be written ({type(exc).__name__}: {exc}); the run goes on, its progress "
        "is in run.log"
    )
    if log.handlers:
        log.warning(message)  # run.log, and stderr as "warning: ..."
    else:  # outside a run's log (its last lines): the same words on stderr
        print(f"warning: {message}", file=sys.stderr, flush=True)
