"""The run directory: made (``--out DIR`` or a new timestamped one), locked (one process runs or
resumes a run: ``.lock`` holds its pid), logged to (``run.log``)."""

from __future__ import annotations

import contextlib
import fcntl
import logging
import os
from collections.abc import Iterator
from datetime import datetime
from pathlib import Path

from evolve.config.errors import ConfigError
from evolve.config.schema import RunConfig
from evolve.records import streams
from evolve.records.atomicio import new_file_mode

LOG_FILE = "run.log"
LOCK_FILE = ".lock"


def new_run_dir(config: RunConfig, out: str | Path | None = None) -> Path:
    """``--out DIR`` (must not hold a run yet), else ``<output_dir>/<name>-<timestamp>``; an
    OSError naming the path if it cannot be created (the CLI: "cannot create/write PATH")."""
    if out is not None:
        path = Path(out)
        if path.exists() and not path.is_dir():
            raise ConfigError(
                [f"--out {path}: exists and is not a directory; choose a new directory"],
                "command line",
            )
        if path.is_dir() and not never_started(path) and any(path.iterdir()):
            raise ConfigError(
                [
                    f"--out {path}: exists and is not empty; choose another directory, or "
                    f"continue that run with `evolve resume {path}`"
                ],
                "command line",
            )
        path.mkdir(parents=True, exist_ok=True)
        return path
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(config.output_dir) / f"{config.name}-{stamp}"
    path, k = base, 1
    while True:
        try:
            path.mkdir(parents=True)
            return path
        except FileExistsError:
            k += 1
            path = base.with_name(f"{base.name}-{k}")


def never_started(run_dir: Path) -> bool:
    """``run_dir`` holds its lock file and nothing else: a run stopped before it wrote its first
    file (its config.yaml); ``evolve run --out`` may start a run there again."""
    names = [p.name for p in Path(run_dir).iterdir()] if Path(run_dir).is_dir() else []
    return names == [LOCK_FILE]


def check_started(run_dir: Path, source: str) -> None:
    """ConfigError explaining a run directory that :func:`never_started`: nothing to continue."""
    if never_started(run_dir):
        raise ConfigError(
            [
                f"{run_dir}: a run that stopped before it wrote its config.yaml (the directory "
                f"holds only {LOCK_FILE}): there is nothing to continue or show; start it again "
                f"with: evolve run CONFIG --out {run_dir}"
            ],
            source,
        )


def _lock_holder(fd: int) -> str:
    """ " (pid N)" of the process that wrote its pid into the lock file, else ""."""
    text = os.pread(fd, 32, 0).decode(errors="replace").strip()
    return f" (pid {text})" if text.isdigit() else ""


@contextlib.contextmanager
def run_lock(run_dir: Path, source: str) -> Iterator[None]:
    """Hold ``run_dir/.lock`` while the block runs, so that one process at a time runs (or
    resumes) a run; ConfigError naming the holder's pid if another process holds it.

    A POSIX record lock (``fcntl.lockf``): held by this process only, not by the workers it
    forks (so a killed run's workers never keep it), and released when the process ends however
    it ends. The file stays (removing it would let a waiting process lock a file that is gone)."""
    path = Path(run_dir) / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, new_file_mode())
    try:
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # EACCES or EAGAIN: another process holds it
            raise ConfigError(
                [
                    f"{run_dir}: another process{_lock_holder(fd)} is running this run (it holds "
                    f"{path}); wait for it to end or stop it, then resume: evolve resume {run_dir}"
                ],
                source,
            ) from None
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:  # a full disk: the write names no file
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        yield
    finally:
        os.close(fd)  # releases the lock


def check_unlocked(run_dir: Path, source: str) -> None:
    """ConfigError if another process holds ``run_dir``'s lock (it is running the run)."""
    if (Path(run_dir) / LOCK_FILE).is_file():
        with run_lock(run_dir, source):
            pass


@contextlib.contextmanager
def run_log(run_dir: Path) -> Iterator[None]:
    """Log the "evolve" logger to ``run_dir/run.log`` (INFO: progress, failures) and its warnings
    to stderr."""
    logger = logging.getLogger("evolve")
    file_handler = logging.FileHandler(Path(run_dir) / LOG_FILE)
    file_handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    console = streams.StderrHandler()  # a stderr that cannot be written stops nothing
    console.setLevel(logging.WARNING)
    console.setFormatter(logging.Formatter("warning: %(message)s"))
    old_level = logger.level
    logger.setLevel(logging.INFO)
    logger.addHandler(file_handler)
    logger.addHandler(console)
    try:
        yield
    finally:
        logger.removeHandler(file_handler)
        logger.removeHandler(console)
        logger.setLevel(old_level)
        file_handler.close()
