"""Whether a window can be opened here, asked without importing MuJoCo (so that a command can
still choose headless rendering, ``MUJOCO_GL``, before MuJoCo loads): :func:`viewer_unavailable`
says why the MuJoCo viewer cannot open one, :func:`display_error` tries the display in a child
process (a DISPLAY that is set can still have no X server behind it).
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from collections.abc import Callable, Mapping

#: the MUJOCO_GL values that select offscreen OpenGL, without a window
HEADLESS_GL = ("egl", "osmesa")


def viewer_unavailable(
    environ: Mapping[str, str] = os.environ,
    platform: str = sys.platform,
    probe: Callable[[Mapping[str, str]], str | None] | None = None,
) -> str | None:
    """Why the MuJoCo viewer cannot open a window here, or None: MUJOCO_GL selects headless
    rendering, or (Linux) neither DISPLAY nor WAYLAND_DISPLAY is set, or the display cannot be
    opened (``probe``, default :func:`display_error`: a DISPLAY with no X server behind it)."""
    gl = environ.get("MUJOCO_GL", "").strip().lower()
    if gl in HEADLESS_GL:
        return f"MUJOCO_GL={gl} selects headless rendering, and the viewer needs a window"
    if platform.startswith("linux") and not (
        environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY")
    ):
        return "there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set)"
    return (probe or display_error)(environ)


#: GLFW's initialisation, in a child process: it opens the display, as the viewer does
_GLFW_PROBE = """
import sys, warnings
warnings.simplefilter("ignore")
import glfw
errors = []
glfw.set_error_callback(lambda code, text: errors.append(text.decode(errors="replace")))
ok = glfw.init()
print("; ".join(errors) or "glfw.init() failed")
sys.exit(0 if ok else 1)
"""
#: how long the probe may take (s)
PROBE_TIMEOUT_S = 20.0


def display_error(environ: Mapping[str, str] = os.environ) -> str | None:
    """Why GLFW cannot open the display of ``environ`` (DISPLAY, WAYLAND_DISPLAY), or None.

    Tried in a child process (about 0.2 s): where it fails, MuJoCo's viewer would end this
    process ("could not initialize GLFW"); once per display per process."""
    return _display_error(tuple(sorted(environ.items())))


@functools.cache
def _display_error(environ: tuple[tuple[str, str], ...]) -> str | None:
    child = dict(environ)
    shown = ", ".join(f"{k}={child[k]!r}" for k in ("DISPLAY", "WAYLAND_DISPLAY") if child.get(k))
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _GLFW_PROBE],
            env=child,
            capture_output=True,
            text=True,
            timeout=PROBE_TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        return f"the display ({shown}) did not answer within {PROBE_TIMEOUT_S:g} s"
    if proc.returncode == 0:
        return None
    lines = (proc.stdout.strip() or proc.stderr.strip() or "no reason given").splitlines()
    return f"the display ({shown}) cannot be opened ({lines[-1]})"
