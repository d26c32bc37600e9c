"""The env's rendering: rgb_array frames, RecordVideo, and the human viewer (faked: no window);
no display: an exception, not the end of the process."""

import contextlib
import ctypes.util
import os
import subprocess
import sys

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from env_testutil import make
from gymnasium.utils.passive_env_checker import env_render_passive_checker

import hunter_env.interface.render
from hunter_env.interface.actions import default_action


# -- rendering ------------------------------------------------------------------------------------
def gl_missing_reason():
    """Why no frame can be rendered here, or None: the library MUJOCO_GL names is not installed."""
    backend = os.environ.get("MUJOCO_GL", "glfw").lower()
    lib = {"egl": "EGL", "osmesa": "OSMesa", "glfw": "glfw"}.get(backend, "GL")
    if backend == "glfw":
        try:
            import glfw  # noqa: F401
        except ImportError:
            return "MUJOCO_GL=glfw but the glfw package is not installed"
        return None if os.environ.get("DISPLAY") else "MUJOCO_GL=glfw needs a display"
    if ctypes.util.find_library(lib) is None:
        return f"no lib{lib} for MUJOCO_GL={backend}: install it (CI does) to render"
    return None


needs_gl = pytest.mark.skipif(gl_missing_reason() is not None, reason=str(gl_missing_reason()))


@needs_gl
@pytest.mark.parametrize("width, height", [(320, 240), (800, 600)])
def test_rgb_array_frame(width, height):
    env = make(render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    assert frame.std() > 10.0 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 100
    env.step(default_action())
    moved = env.render()
    assert moved is not frame and moved.shape == frame.shape
    env_render_passive_checker(env.unwrapped)
    env.close()
    env.close()  # closing twice is allowed


@needs_gl
def test_record_video_writes_a_video(tmp_path):
    pytest.importorskip("moviepy", reason="RecordVideo needs moviepy (pip install moviepy)")
    imageio = pytest.importorskip("imageio.v2")
    folder = tmp_path / "videos"
    env = gym.wrappers.RecordVideo(
        make(steps=3, render_mode="rgb_array", width=160, height=120),
        video_folder=str(folder),
        episode_trigger=lambda _: True,
    )
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(default_action())
        steps, done = steps + 1, term or trunc
    env.close()
    videos = sorted(folder.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000
    reader = imageio.get_reader(str(videos[0]))
    try:
        assert reader.count_frames() == steps + 1  # the reset frame and one per step
        assert reader.get_data(0).shape == (120, 160, 3)
    finally:
        reader.close()


class FakeViewer:
    """Stands in for mujoco.viewer's passive handle: counts syncs, opens no window."""

    def __init__(self, model, data):
        self.cam, self.syncs, self.closed, self.data = mujoco.MjvCamera(), [], False, data

    def lock(self):
        return contextlib.nullcontext()

    def is_running(self):
        return not self.closed

    def sync(self):
        self.syncs.append(self.data.time)

    def close(self):
        self.closed = True


def test_human_mode_syncs_a_viewer_paced_to_real_time(monkeypatch):
    import mujoco.viewer

    monkeypatch.setattr(
        hunter_env.interface.render, "viewer_unavailable", lambda: None
    )  # a display
    viewers, sleeps = [], []
    monkeypatch.setattr(
        mujoco.viewer,
        "launch_passive",
        lambda m, d: viewers.append(FakeViewer(m, d)) or viewers[-1],
    )
    monkeypatch.setattr(hunter_env.interface.render.time, "sleep", sleeps.append)
    env = make("HunterFlat-v1", render_mode="human")
    assert viewers == []  # no window until the first reset
    env.reset(seed=0)
    (viewer,) = viewers
    assert viewer.cam.type == mujoco.mjtCamera.mjCAMERA_TRACKING
    assert viewer.cam.trackbodyid == env.unwrapped.sim.sensors.trunk
    env.step(default_action())
    period = env.unwrapped.sim.params.period_s
    assert env.render() is None
    # about 60 frames per simulated second (every second 10 ms control step: 50), real time
    assert 0.8 * 50 * period <= len(viewer.syncs) <= 60 * period + 2
    assert sum(sleeps) <= period and all(s > 0 for s in sleeps)
    env.close()
    assert viewer.closed


# -- no display -----------------------------------------------------------------------------------
def display_opens(environ) -> None:
    """The probe of a display that opens (a display that does not: the dead_display case)."""
    return None


@pytest.mark.parametrize(
    "environ, platform, expected",
    [
        ({}, "linux", "there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set)"),
        ({"DISPLAY": ":0"}, "linux", None),
        ({"WAYLAND_DISPLAY": "wayland-0"}, "linux", None),
        ({"DISPLAY": ":0", "MUJOCO_GL": "egl"}, "linux", "MUJOCO_GL=egl selects headless"),
        ({"DISPLAY": ":0", "MUJOCO_GL": " OSMesa"}, "linux", "MUJOCO_GL=osmesa selects headless"),
        ({"DISPLAY": ":0", "MUJOCO_GL": "glfw"}, "linux", None),
        ({}, "darwin", None),  # macOS and Windows have no DISPLAY: the window system is there
        ({}, "win32", None),
    ],
)
def test_viewer_unavailable(environ, platform, expected):
    reason = hunter_env.interface.render.viewer_unavailable(environ, platform, probe=display_opens)
    assert reason == expected if expected is None else reason.startswith(expected)


HEADLESS_SCRIPT = """
import gymnasium as gym
import hunter_env
from gymnasium.utils.env_checker import check_env
from hunter_env.interface.render import NoDisplayError

try:
    gym.make("HunterFlat-v1", render_mode="human")
except NoDisplayError as exc:
    print("make:", exc)
env = gym.make("HunterFlat-v1")
try:
    check_env(env.unwrapped)  # makes the env in every render mode, "human" among them
except NoDisplayError as exc:
    print("check_env: NoDisplayError")
print("alive")
"""


@pytest.mark.parametrize("gl", [None, "egl", "dead_display"])
def test_human_mode_without_a_display_raises_instead_of_ending_the_process(gl):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("MUJOCO_GL", None)
    if gl == "egl":
        env.update(MUJOCO_GL=gl, DISPLAY=":0")  # a display, but headless GL asked for
    elif gl == "dead_display":
        env.update(DISPLAY=":9371")  # set, but no X server listens there
    proc = subprocess.run(
        [sys.executable, "-c", HEADLESS_SCRIPT],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[-2:] == ["check_env: NoDisplayError", "alive"]
    why = {
        None: "there is no display",
        "egl": "MUJOCO_GL=egl selects headless rendering",
        "dead_display": "the display (DISPLAY=':9371') cannot be opened (X11: Failed to open",
    }[gl]
    assert lines[0].startswith(f"make: render_mode='human' opens the MuJoCo viewer, but {why}")
    assert "check_env(env, skip_render_check=True)" in lines[0]
    assert "could not initialize GLFW" not in proc.stderr
