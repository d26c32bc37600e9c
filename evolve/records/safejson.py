"""What a run directory hands the reader, capped: files are refused by their size before they
are read, and JSON by its nesting depth (one reader for checkpoints, best.json, versions.json,
config.yaml and logbook.csv: a run directory may come from anyone).

A file over its limit is never read: its size is the file system's, checked on the open file,
and no more than the limit is read even if it grows meanwhile. JSON nested deeper than
:data:`MAX_DEPTH` is refused (evolve's own files nest at most about 10 deep), so no reader that
walks the data recursively can run out of stack.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

MB = 1 << 20
#: the nesting depth of JSON (and YAML) evolve reads: objects and arrays within each other
MAX_DEPTH = 32


class FileTooLarge(ValueError):
    """A file larger than what evolve reads from a run directory."""


class TooDeep(ValueError):
    """JSON (or YAML) nested deeper than :data:`MAX_DEPTH`."""

    def __init__(self, limit: int = MAX_DEPTH) -> None:
        super().__init__(f"nested more than {limit} levels deep (a file of evolve nests less)")


def _megabytes(size: int) -> str:
    return f"{size / MB:.3g} MB" if size >= MB else f"{size} bytes"


def read_capped(path: str | Path, limit_bytes: int, what: str) -> bytes:
    """The bytes of ``path`` if it holds at most ``limit_bytes``, else :class:`FileTooLarge`
    (``what``: the kind of file, for the message); OSError as ``open`` raises it."""
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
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
