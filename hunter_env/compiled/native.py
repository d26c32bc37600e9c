"""MuJoCo's ``mj_step`` as a C function pointer, so compiled code can step the physics.

The episode loop (:func:`hunter_env.task.trot.run_episode_steps`) runs the controller, the physics,
the read-out and the task in one compiled call per env step instead of four Python calls per
control step; it steps MuJoCo through the very library the ``mujoco`` bindings loaded
(``libmujoco`` beside them: the same code and the same global state, so its steps are the
bindings' ``mj_step`` bit for bit), on the raw ``mjModel*`` and ``mjData*`` of the bindings'
objects (their ``_address``). :data:`MJ_STEP` is None where that library cannot be found; the
loop then runs in Python (:meth:`hunter_env.sim.simulation.HunterSim.run`).

One difference: a MuJoCo *error* (not a warning: e.g. its arena overflowing) inside the compiled
loop cannot be turned into a Python exception: MuJoCo prints it and ends the process (in
``evolve run``, a lost worker); warnings, which is what a diverging state raises, are counted as
before and end the episode as UNSTABLE.
"""

from __future__ import annotations

import ctypes
import sys
from pathlib import Path

import mujoco


def _library_path() -> Path | None:
    """The libmujoco shipped beside the bindings (Linux .so, macOS .dylib, Windows .dll)."""
    here = Path(mujoco.__file__).resolve().parent
    pattern = {"darwin": "libmujoco*.dylib", "win32": "mujoco*.dll"}.get(
        sys.platform, "libmujoco.so*"
    )
    found = sorted(here.glob(pattern))
    return found[0] if found else None


def _library() -> ctypes.CDLL | None:
    """That library, if it is the bindings' own release (its ``mj_versionString`` says so)."""
    path = _library_path()
    if path is None:
        return None
    try:
        library = ctypes.CDLL(str(path))
        library.mj_versionString.restype = ctypes.c_char_p
        same = library.mj_versionString().decode() == mujoco.mj_versionString()
    except (OSError, AttributeError):
        return None
    return library if same else None


_LIBRARY = _library()


def _function(name: str):
    """``void name(const mjModel*, mjData*)`` of that library as a ctypes function, or None."""
    if _LIBRARY is None:
        return None
    return ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)((name, _LIBRARY))


#: ``void mj_step(const mjModel* m, mjData* d)``, callable from compiled code (None: unavailable)
MJ_STEP = _function("mj_step")
#: a step that does no physics, for timing the rest of the loop (``evolve bench``): MuJoCo's
#: ``mj_checkPos``, a scan of qpos for bad values that changes nothing while they are finite
NO_PHYSICS = _function("mj_checkPos")
