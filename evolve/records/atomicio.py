"""Files written whole or not at all (a resume after a crash never reads half a file)."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

#: the temporary file of a write to ``NAME``: ``.NAME.<8 characters of mkstemp>.tmp``
_TEMPORARY = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp")


def new_file_mode() -> int:
    """The mode a new file gets under this process's umask, 0o666 & ~umask (a mkstemp file is
    0600 whatever the umask)."""
    try:
        with open("/proc/self/status") as fh:  # Linux: read the umask without changing it
            for line in fh:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    umask = os.umask(0o022)  # elsewhere: set it and put it back
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write(path: Path, data: bytes | str) -> None:
    """Write to a temporary file in the same directory, fsync, then rename over ``path``; the
    file gets the permissions of a new file under the umask (0644 under umask 022). An OSError
    names ``path`` (a full disk's ENOSPC comes from a write, which names no file); ``path`` is
    then as it was."""
    path = Path(path)
    payload = data.encode() if isinstance(data, str) else data
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _naming(exc, path) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            os.chmod(tmp, new_file_mode())
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _naming(exc, path) from None
        raise


def _naming(exc: OSError, path: Path) -> OSError:
    """``exc`` about ``path`` (the target, not the temporary file the error may name)."""
    return type(exc)(exc.errno, exc.strerror or str(exc), str(path))


#: what :func:`check_writable` writes: enough to need a free block of a full disk
_PROBE = b"\0" * 4096


def first_missing(path: Path) -> Path | None:
    """The outermost of ``path`` and its parents that does not exist (what ``mkdir(parents=True)``
    creates first), or None if ``path`` exists."""
    path = Path(path)
    if path.exists():
        return None
    missing = path
    for parent in path.parents:
        if parent.exists():
            break
        missing = parent
    return missing


def remove_empty_dirs(path: Path, top: Path) -> None:
    """Remove ``path`` and its parents up to ``top`` while they are empty: what a run that never
    started created (e.g. ``runs/`` and its run directory), nothing that holds a file."""
    path, top = Path(path), Path(top)
    for folder in (path, *path.parents):
        try:
            folder.rmdir()
        except OSError:
            return
        if folder == top:
            return


def check_writable(folder: Path) -> None:
    """Make ``folder`` (and its parents) and write a file there and remove it again, before work
    whose results go there begins: an OSError naming the folder if it cannot be made or written
    (read-only, permission denied, a full disk); the folders it made are then removed again."""
    folder = Path(folder)
    created = first_missing(folder)
    folder.mkdir(parents=True, exist_ok=True)  # its OSError names the path
    probe = folder / ".evolve-write-test"
    try:
        atomic_write(probe, _PROBE)
    except OSError as exc:
        if created is not None:
            remove_empty_dirs(folder, created)
        raise _naming(exc, folder) from None
    probe.unlink()


def remove_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files that :func:`atomic_write` left in ``folder`` when a kill
    interrupted it (only while no process writes there); returns them, sorted."""
    folder = Path(folder)
    found = sorted(
        p
        for p in (folder.iterdir() if folder.is_dir() else ())
        if _TEMPORARY.fullmatch(p.name) and p.is_file()
    )
    for p in found:
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
    return found


def jsonable(value: Any) -> Any:
    """NaN / inf -> None, numpy scalars -> Python, recursively (strict JSON)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[Mapping[str, Any]]) -> None:
    """``rows`` (dicts keyed by ``columns``) as CSV under a header of ``columns``, atomically."""
    text = io.StringIO(newline="")  # the csv module writes its own line endings
    writer = csv.DictWriter(text, list(columns))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(path, text.getvalue())


def write_json(path: Path, data: Any) -> None:
    """``data`` as strict, indented JSON (non-finite numbers as null), atomically."""
    atomic_write(path, json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n")
