"""The env's observation: a read-out of the simulation (dm_control style), and its bounds.

The layout is :data:`hunter_env.names.OBSERVATION_NAMES` (the table in ``HunterEnv``'s
docstring). Nothing is computed twice: the body angles and the foot forces are the simulation's
one sensor read-out (what the controller gets at its next step), the gait phase, the slope
estimate and the stage are what the controller reports in its state.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hunter_env.names import JOINT_NAMES, LEGS, OBSERVATION_NAMES, STAGES
from hunter_env.sim.simulation import HunterSim


def observation_bounds(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Low and high of the observation Box: finite where physical, infinite elsewhere."""
    inf = math.inf
    bounds = {
        "roll": (-math.pi, math.pi),
        "pitch": (-0.5 * math.pi, 0.5 * math.pi),
        "yaw": (-math.pi, math.pi),
        "phase_sin": (-1.0, 1.0),
        "phase_cos": (-1.0, 1.0),
        "slope_estimate": (-0.5 * math.pi, 0.5 * math.pi),
        "stage": (0.0, float(len(STAGES) - 1)),
    }
    for leg in LEGS:
        bounds[f"{leg}_contact"] = (0.0, 1.0)
    for j in JOINT_NAMES:
        bounds[f"{j}_pos"] = tuple(float(v) for v in model.joint(j).range)
    low = np.array([bounds.get(n, (-inf, inf))[0] for n in OBSERVATION_NAMES])
    high = np.array([bounds.get(n, (-inf, inf))[1] for n in OBSERVATION_NAMES])
    return low, high


def observe(sim: HunterSim) -> np.ndarray:
    """The observation vector (:data:`~hunter_env.names.OBSERVATION_NAMES`) of the simulation's
    current state."""
    d, s, st = sim.data, sim.sensors, sim.controller.state
    theta = st.phase_rad
    return np.concatenate(
        [
            sim.rpy(),
            s.angular_velocity(d),
            s.body_velocity(d),
            [sim.height_over_terrain()],
            d.qpos[s.joint_qpos],
            d.qvel[s.joint_qvel],
            s.contact_flags(d).astype(np.float64),
            sim.foot_force_n,
            [math.sin(theta), math.cos(theta), st.slope_estimate_rad, float(st.stage)],
        ]
    ).astype(np.float64)
