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

A damaged entry (an index or data file cut short or garbled: a disk that filled up, a copy that
stopped) is a cache miss, not an error: :class:`RepairingCache` warns once
(:class:`DamagedCacheWarning`, naming the cache directory), compiles the function and writes its
entry again.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import warnings
from pathlib import Path
from typing import ClassVar

import numba
from numba.core.caching import FunctionCache


def sources_digest(directory: Path = Path(__file__).parent.parent) -> str:
    """A hash of the Python sources under ``directory`` (the ``hunter_env`` package: compiled
    functions live in compiled/, control/, world/, sim/, task/ and loop.py)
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


class DamagedCacheWarning(RuntimeWarning):
    """An entry of the compiled-code cache could not be read; its function is compiled again."""


class RepairingCache(FunctionCache):
    """numba's per-function cache (an index file and a data file per signature) for which an
    entry that cannot be read is a cache miss: what pickle or numba raise on a file cut short or
    garbled is reported as a :class:`DamagedCacheWarning`, once per process and cache directory,
    the function is compiled, and its entry is written again (a damaged index is replaced by an
    empty one first)."""

    #: the cache directories this process has warned about (numba's compiler resets Python's
    #: warning registry, so its "once per location" does not hold)
    warned: ClassVar[set[str]] = set()

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception:  # noqa: BLE001 - whatever a damaged file makes pickle or numba raise
            directory = os.path.dirname(self.cache_path)
            if directory not in self.warned:
                self.warned.add(directory)
                warnings.warn(
                    f"hunter_env: the compiled-code cache {directory} holds damaged files (cut "
                    "short or garbled); the functions concerned are compiled again and their "
                    "files rewritten (removing the directory starts it afresh)",
                    DamagedCacheWarning,
                    stacklevel=2,
                )
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception:  # noqa: BLE001 - a damaged index: saving reads it first
            with contextlib.suppress(OSError):  # unwritable now: the function stays in memory
                self.flush()  # an empty index in place of the damaged one
                super().save_overload(sig, data)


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
        dispatcher = numba.njit(cache=True, **options)(function)
        cache = getattr(dispatcher, "_cache", None)
        if isinstance(cache, FunctionCache):
            if not cache.cache_path.startswith(CACHE_DIR):
                # CACHE_DIR cannot be used (a file is in the way): numba chose the package's own
                # __pycache__, which is not the package's to fill
                return numba.njit(**options)(function)
            # the cache enable_caching() made, in the class that survives a damaged entry
            dispatcher._cache = RepairingCache(dispatcher.py_func)
        return dispatcher
    except RuntimeError:  # numba found no writable cache directory at all
        return numba.njit(**options)(function)
    finally:
        numba.config.CACHE_DIR = saved


def jit_disabled() -> bool:
    """True when numba runs the functions as plain Python (``NUMBA_DISABLE_JIT=1``)."""
    return bool(numba.config.DISABLE_JIT)
