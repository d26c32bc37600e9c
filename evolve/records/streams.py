"""The process's stdout and stderr, written so that a reader that has gone never stops a command.

A stream can stop taking writes: its reader left (``evolve run ... | head -1``: EPIPE), it is a
full device (``> /dev/full``: ENOSPC), the terminal closed (EIO), or it was closed (ValueError).
:func:`write` then points the stream's file descriptor at the null device, so that nothing that
is still buffered, nor any later write, fails again, and returns the error; what to do about it
is the caller's: a run goes on (its progress is in run.log), a command whose output is its
result stops quietly (:class:`ReaderGone`, exit :data:`EXIT_READER_GONE`).
"""

from __future__ import annotations

import errno
import logging
import os
import sys

#: the exit code of a command whose stdout reader left: 128 + SIGPIPE, what the shell reports for
#: a program that SIGPIPE ended (``seq 1000000 | head -1`` under ``set -o pipefail``)
EXIT_READER_GONE = 141


class ReaderGone(Exception):
    """The reader of stdout has gone (EPIPE): the command's output has nowhere to go."""


def _stream(name: str):
    return sys.stdout if name == "stdout" else sys.stderr


def write(text: str, name: str = "stdout") -> Exception | None:
    """``text`` and a newline to ``sys.stdout`` or ``sys.stderr`` (``name``), flushed; None, or
    the error that stopped it (the stream points at the null device from then on)."""
    try:
        print(text, file=_stream(name), flush=True)
        return None
    except (OSError, ValueError) as exc:  # ValueError: the stream is closed
        silence(name)
        return exc


def silence(name: str) -> None:
    """Point stdout or stderr at the null device, also what is still buffered in it."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, _stream(name).fileno())
        finally:
            os.close(devnull)
    except (OSError, ValueError):  # no file descriptor: replace the stream object instead
        setattr(sys, name, open(os.devnull, "w"))  # noqa: SIM115 - for as long as the process lives


def output(text: str) -> None:
    """A command's result on stdout: ReaderGone if its reader has gone; for another error (a full
    device) an OSError that names ``<stdout>`` (the CLI: "cannot create/write <stdout>: ...")."""
    exc = write(text)
    if exc is None:
        return
    if isinstance(exc, OSError) and exc.errno == errno.EPIPE:
        raise ReaderGone from None
    if isinstance(exc, OSError):
        raise OSError(exc.errno, exc.strerror, "<stdout>") from None
    raise OSError(errno.EBADF, "the stream is closed", "<stdout>") from None


def problem(text: str) -> None:
    """A message for the user on stderr; dropped if stderr cannot be written."""
    write(text, "stderr")


class StderrHandler(logging.Handler):
    """A logging handler that writes to stderr through :func:`write`: a stderr that cannot be
    written drops the messages (run.log, the other handler, keeps them) instead of printing
    "--- Logging error ---" for each."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            text = self.format(record)
        except Exception:  # noqa: BLE001 - logging's own convention
            self.handleError(record)
            return
        write(text, "stderr")
