"""Files written whole or not at all (a resume after a crash never reads half a file)."""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import tempfile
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
    file gets the permissions of a new file under the umask (0644 under umask 022)."""
    path = Path(path)
    payload = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            os.chmod(tmp, new_file_mode())
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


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


def write_json(path: Path, data: Any) -> None:
    """``data`` as strict, indented JSON (non-finite numbers as null), atomically."""
    atomic_write(path, json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n")
