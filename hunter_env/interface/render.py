"""Rendering for the env: offscreen rgb_array frames and the live ``human`` viewer, both from a
side camera that tracks the trunk.

The viewer is a listener of the simulation (``sim.add_listener(viewer)``): it syncs after control
steps, about 60 times per simulated second, paced to real time. Where it cannot open a window
(:func:`hunter_env.interface.display.viewer_unavailable`: no display, headless GL, or a display that
cannot be opened), :class:`HumanViewer` raises :class:`NoDisplayError` as the env is made,
instead of the viewer ending the process ("could not initialize GLFW", exit 1).
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from hunter_env.interface.display import viewer_unavailable
from hunter_env.sim.simulation import HunterSim


def track_trunk(cam: mujoco.MjvCamera, sim: HunterSim) -> None:
    """A side view that follows the trunk."""
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = sim.sensors.trunk
    cam.distance, cam.azimuth, cam.elevation = 1.8, 90.0, -15.0
    cam.lookat[:] = sim.data.xpos[sim.sensors.trunk]


class FrameRenderer:
    """rgb_array frames (height, width, 3) uint8 of one simulation."""

    def __init__(self, sim: HunterSim, width: int, height: int) -> None:
        vis = sim.model.vis.global_
        vis.offwidth, vis.offheight = max(vis.offwidth, width), max(vis.offheight, height)
        self._renderer = mujoco.Renderer(sim.model, height=height, width=width)
        self._camera = mujoco.MjvCamera()
        track_trunk(self._camera, sim)

    def render(self, sim: HunterSim) -> np.ndarray:
        self._renderer.update_scene(sim.data, camera=self._camera)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class NoDisplayError(RuntimeError):
    """``render_mode="human"`` where no window can be opened."""


class HumanViewer:
    """``mujoco.viewer.launch_passive`` on a simulation, opened at the first :meth:`sync`; as a
    listener it shows the state about 60 times per simulated second, in real time.

    Made where no window can be opened, it raises :class:`NoDisplayError` (the viewer itself
    would end the process)."""

    FRAME_S = 1.0 / 60.0

    def __init__(self) -> None:
        reason = viewer_unavailable()
        if reason is not None:
            raise NoDisplayError(
                f"render_mode='human' opens the MuJoCo viewer, but {reason}; it would end the "
                "process ('could not initialize GLFW'). Run where a display is (or under "
                "xvfb-run), or use render_mode='rgb_array' for frames and videos (headless with "
                "MUJOCO_GL=egl or osmesa), or render_mode=None. Gymnasium's check_env(env) makes "
                "the env in every render mode: call check_env(env, skip_render_check=True) here."
            )
        self._handle = None

    def on_control_step(self, sim: HunterSim) -> None:
        self.sync(sim)

    def sync(self, sim: HunterSim, force: bool = False) -> None:
        if self._handle is None:
            import mujoco.viewer

            self._handle = mujoco.viewer.launch_passive(sim.model, sim.data)
            with self._handle.lock():
                track_trunk(self._handle.cam, sim)
            self._frame_t, self._frame_wall = -math.inf, time.perf_counter()
        if not self._handle.is_running():
            return
        t = sim.time
        if not force and t - self._frame_t < self.FRAME_S:
            return
        self._handle.sync()
        ahead = (t - self._frame_t) - (time.perf_counter() - self._frame_wall)
        if math.isfinite(ahead) and 0.0 < ahead < 1.0:  # not after a reset (t jumps back)
            time.sleep(ahead)
        self._frame_t, self._frame_wall = t, time.perf_counter()

    def close(self) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None
