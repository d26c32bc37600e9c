"""Helpers of the env tests: short episodes, bit-exact comparison, the MuJoCo state."""

import gymnasium as gym
import numpy as np

import hunter_env  # noqa: F401 - registers the ids
from hunter_env.names import (
    ACTION_HIGH,
    ACTION_LOW,
    EPISODE_INFO_KEYS,
    MEASURED_KEYS,
    SCORE_KEYS,
)
from hunter_env.sim.sensors import forces_along

IDS = {"HunterSlope-v1": "slope1", "HunterCourse-v1": "slope2", "HunterFlat-v1": "flat"}
#: the info keys of a reset, and of a step
RESET_INFO_KEYS = set(EPISODE_INFO_KEYS) - {"gait"}
INFO_KEYS = set(SCORE_KEYS) | set(MEASURED_KEYS) | RESET_INFO_KEYS


def make(env_id="HunterSlope-v1", steps=4, **kwargs):
    return gym.make(env_id, max_episode_steps=steps, **kwargs)


def run(env, actions, seed):
    """(observations, rewards, infos, terminated flags) of an episode from reset(seed)."""
    obs, info = env.reset(seed=seed)
    out = ([obs], [], [info], [])
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out[0].append(obs), out[1].append(r), out[2].append(info), out[3].append(term)
        if term or trunc:
            break
    return out


def bits(x):
    """A value's exact bytes (floats compared bit for bit, NaN included)."""
    if isinstance(x, dict):
        return {k: bits(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [bits(v) for v in x]
    if isinstance(x, (float, np.floating, np.ndarray)):
        return np.asarray(x, dtype=np.float64).tobytes()
    return x


def foot_friction(sim):
    (value,) = set(sim.model.geom_friction[sim.sensors.foot_geoms, 0].tolist())
    return value


def mj_state(env):
    d = env.unwrapped.sim.data
    return {k: getattr(d, k).copy() for k in ("qpos", "qvel", "act", "ctrl", "qacc_warmstart")} | {
        "time": d.time
    }


def random_actions(n, seed):
    space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float64)
    space.seed(seed)
    return [space.sample() for _ in range(n)]


def foot_forces_body(sensors, data) -> np.ndarray:
    """The feet's contact forces (4, 3) in the trunk frame (N): column k is the world force
    dotted with column k of the trunk's rotation, by the read-out's own compiled
    :func:`~hunter_env.sim.sensors.forces_along`."""
    out = np.zeros((3, 4))
    for axis in range(3):
        forces_along(data.cfrc_ext, sensors.foot_bodies, data.xmat, sensors.trunk, axis, out[axis])
    return out.T


def foot_normal_forces(sensors, data) -> list[float]:
    """The four feet's contact force along the trunk z axis (N), as the admittance gets it."""
    return foot_forces_body(sensors, data)[:, 2].tolist()
