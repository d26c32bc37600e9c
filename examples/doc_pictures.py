"""The pictures of the docs made from the env: the README's (``HunterSlope-v1``'s own
``render_mode="rgb_array"`` frames of the default gait climbing slope 1), and those of
docs/env.md "The world beyond the paper's courses": each course kind with the default gait on it
(the same renderer, a camera placed per kind), and the trunk's sideways path after lateral
pushes of growing impulse.

    MUJOCO_GL=egl python examples/doc_pictures.py --out docs
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
from matplotlib.figure import Figure
from matplotlib.image import imsave

import hunter_env  # noqa: F401 - registers the ids
from hunter_env.interface.actions import default_action

#: file -> (course, default-gait steps before the picture, camera azimuth, elevation, distance)
SCENES = {
    "world_cross_slope.png": ("cross_slope", 1, 160.0, -10.0, 2.4),
    "world_stairs.png": (
        {"kind": "stairs", "rise_m": 0.05, "count": 4, "down": True},
        4,
        60.0,
        -12.0,
        2.6,
    ),
    "world_rough.png": ({"kind": "rough", "amplitude_m": 0.04, "seed": 1}, 6, 30.0, -8.0, 2.4),
}
#: the push picture's impulses (N s, to the robot's left at 4.0 s, over 100 ms)
IMPULSES = (0.0, 10.0, 20.0, 30.0)
#: the README picture's frames: after these env steps on slope 1 (flat, the slope's foot, on it)
README_STEPS = (5, 9, 11, 15)


def readme_frames() -> np.ndarray:
    """Four rgb_array frames of the default gait on slope 1, two by two (320 x 180 each)."""
    env = gym.make("HunterSlope-v1", render_mode="rgb_array", width=320, height=180)
    env.reset(seed=0)
    frames = []
    for step in range(1, max(README_STEPS) + 1):
        env.step(default_action())
        if step in README_STEPS:
            frames.append(env.render())
    env.close()
    return np.concatenate(
        [np.concatenate(frames[:2], axis=1), np.concatenate(frames[2:], axis=1)], axis=0
    )


def scene(course, steps: int, azimuth: float, elevation: float, distance: float) -> np.ndarray:
    env = gym.make("HunterFlat-v1", course=course)
    env.reset(seed=0)
    for _ in range(steps):
        env.step(default_action())
    sim = env.unwrapped.sim
    renderer = mujoco.Renderer(sim.model, height=360, width=640)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = sim.data.xpos[sim.sensors.trunk]
    cam.azimuth, cam.elevation, cam.distance = azimuth, elevation, distance
    renderer.update_scene(sim.data, camera=cam)
    frame = renderer.render()
    renderer.close()
    env.close()
    return frame


def push_paths() -> dict[float, tuple[np.ndarray, np.ndarray, str]]:
    """impulse -> (times, the trunk's y, how the episode ended), one control cycle per sample."""
    out = {}
    for impulse in IMPULSES:
        push = {"impulse_n_s": impulse, "direction_deg": 90.0, "time_s": 4.0}
        env = gym.make("HunterFlat-v1", pushes=[push] if impulse else None)
        env.reset(seed=0)
        times, ys = [0.0], [float(env.unwrapped.sim.trunk_position()[1])]
        end = "ran out of time"
        for _ in range(15):
            *_, terminated, truncated, info = env.step(default_action())
            times.append(env.unwrapped.sim.time)
            ys.append(env.unwrapped.sim.trunk_position()[1])
            if terminated or truncated:
                end = next(k for k in ("fell", "left_course", "is_success", "stalled") if info[k])
                break
        out[impulse] = (np.array(times), np.array(ys), end)
    return out


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="docs", help="directory for the pictures")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    imsave(out / "hunter_slope1.png", readme_frames())
    for name, (course, steps, az, el, dist) in SCENES.items():
        imsave(out / name, scene(course, steps, az, el, dist))
    fig = Figure(figsize=(6.4, 3.2), dpi=100)  # no pyplot: no global backend to choose
    ax = fig.subplots()
    for impulse, (t, y, end) in push_paths().items():
        ax.plot(t, 100 * y, label=f"{impulse:g} N s ({end})")
    ax.axvline(4.0, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("trunk y (cm)")
    ax.set_title("Default gait on flat ground, pushed to its left at 4 s for 100 ms")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "world_push.png")
    for name in ["hunter_slope1.png", *SCENES, "world_push.png"]:
        print(f"wrote {out / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
