"""Shared test setup: headless rendering by default.

MuJoCo picks its OpenGL backend from MUJOCO_GL when it is first imported, so this runs before any
test module imports it. A MUJOCO_GL set by the caller (e.g. ``osmesa`` in CI) is kept.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
