"""What a run directory hands the reader, capped: files are refused by their size before they
are read, and JSON by its nesting depth (one reader for checkpoints, best.json, versions.json,
config.yaml and logbook.csv: a run directory may come from anyone).

A file over its limit is never read: its size is the file system's, checked on the open file,
and no more than the limit is read even if it grows meanwhile. JSON nested deeper than
:data:`MAX_DEPTH` is refused (evolve's own files nest at most about 10 deep), so no reader that
walks the data recursively can run out of stack.
"""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path
from typing import Any

MB = 1 << 20
#: the nesting depth of JSON (and YAML) evolve reads: objects and arrays within each other
MAX_DEPTH = 32


class FileTooLarge(ValueError):
    """A file larger than what evolve reads from a run directory."""


class NotRegularFile(OSError):
    """A path that is not a regular file (a FIFO, a device, a socket): evolve reads no such
    thing, so that a named pipe cannot block it and a device cannot feed it without end."""

    def __init__(self, path: str | Path, mode: int) -> None:
        super().__init__(errno.EINVAL, f"not a regular file but {_kind(mode)}", str(path))


def _kind(mode: int) -> str:
    """What a file mode that is not a regular file's is, for a message."""
    kinds = (
        (stat.S_ISFIFO, "a named pipe (FIFO)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISDIR, "a directory"),
    )
    return next((name for test, name in kinds if test(mode)), "not a file")


class TooDeep(ValueError):
    """JSON (or YAML) nested deeper than :data:`MAX_DEPTH`."""

    def __init__(self, limit: int = MAX_DEPTH) -> None:
        super().__init__(f"nested more than {limit} levels deep (a file of evolve nests less)")


def _megabytes(size: int) -> str:
    return f"{size / MB:.3g} MB" if size >= MB else f"{size} bytes"


def read_capped(path: str | Path, limit_bytes: int, what: str) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``limit_bytes``, else
    :class:`FileTooLarge` (``what``: the kind of file, for the message); OSError as ``open``
    raises it, or :class:`NotRegularFile` (a FIFO, a device, a socket: opened without waiting
    for a writer, and not read)."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO does not block
    with open(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise NotRegularFile(path, info.st_mode)
        size = info.st_size
        data = fh.read(limit_bytes + 1) if size <= limit_bytes else b""
    if size > limit_bytes or len(data) > limit_bytes:
        raise FileTooLarge(
            f"{_megabytes(max(size, len(data)))}, more than the {_megabytes(limit_bytes)} "
            f"that {what} may be; evolve does not read it"
        )
    return data


def deeper_than(data: Any, limit: int = MAX_DEPTH) -> bool:
    """Whether lists and dicts in ``data`` nest more than ``limit`` deep (walked without
    recursion)."""
    stack = [(data, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            children = value.values()
        elif isinstance(value, list):
            children = value
        else:
            continue
        if depth > limit:
            return True
        stack.extend((child, depth + 1) for child in children)
    return False


def parse_json(raw: bytes, limit: int = MAX_DEPTH) -> Any:
    """JSON data of UTF-8 bytes (NaN and the infinities as Python's json reads them);
    UnicodeDecodeError or json.JSONDecodeError as ``json.loads`` raises them, :class:`TooDeep`
    for data nested more than ``limit`` deep (the parser's own recursion limit included)."""
    text = raw.decode("utf-8")
    try:
        data = json.loads(text)
    except RecursionError:
        raise TooDeep(limit) from None
    if deeper_than(data, limit):
        raise TooDeep(limit)
    return data
