"""Compilation of the controller's functions with numba, and where the compiled code is cached.

Every equation function of ``control/`` (and the read-out, the course look-ups, the score
tracker and the task's episode loop beside it) is decorated with :func:`jit`: ``numba.njit`` with
``cache=True``. Called from Python on floats or arrays it runs compiled code; called from another
compiled function (the control step, ``control/kernel.py``) it is inlined there. With the
environment variable ``NUMBA_DISABLE_JIT=1`` numba leaves every function as written and the same
source runs as plain Python (slow, for debugging; a test checks both give the same episode).

The cache lives outside the package, so a read-only install works: in
``$NUMBA_CACHE_DIR`` if set, else in the user's cache directory (``$XDG_CACHE_HOME`` or
``~/.cache``) under ``hunter_env/numba``, in a subdirectory named by a hash of this package's
sources and the numba version. Numba checks only the stamp of a function's own file, not of the
functions it calls in other files; the hash makes any edit of the package start a fresh cache.
If no directory is writable the functions are compiled in memory at every start.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba


def sources_digest(directory: Path = Path(__file__).parent.parent) -> str:
    """A hash of the Python sources under ``directory`` (the ``hunter_env`` package: compiled
    functions live in control/ and beside it, in sensors.py, terrain.py, score.py and task.py)
    and the numba version (16 hex digits)."""
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(Path(directory).rglob("*.py")):
        digest.update(path.relative_to(directory).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> str:
    """The directory of this package's compiled-code cache (see the module docstring)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(user, "hunter_env", "numba")
    return os.path.join(base, sources_digest())


CACHE_DIR = cache_dir()


def jit(function=None, *, nogil: bool = False, inline: bool = False):
    """``numba.njit(cache=True)`` with the cache in :data:`CACHE_DIR` (in memory if no cache
    directory can be written); the function itself under ``NUMBA_DISABLE_JIT=1``. ``nogil``:
    the compiled code releases the GIL while it runs (``@jit(nogil=True)``: the episode loop,
    which runs a whole env step, so that the process's other threads keep running). ``inline``:
    compiled callers get the function's body in place of a call (numba's ``inline="always"``:
    the control step's parts, so that splitting the step into them costs nothing)."""
    if function is None:
        return lambda f: jit(f, nogil=nogil, inline=inline)
    options = {"nogil": nogil, "inline": "always" if inline else "never"}
    saved = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = CACHE_DIR  # read once, when the dispatcher picks its cache
    try:
        return numba.njit(cache=True, **options)(function)
    except RuntimeError:  # numba found no writable cache directory at all
        return numba.njit(**options)(function)
    finally:
        numba.config.CACHE_DIR = saved


def jit_disabled() -> bool:
    """True when numba runs the functions as plain Python (``NUMBA_DISABLE_JIT=1``)."""
    return bool(numba.config.DISABLE_JIT)
