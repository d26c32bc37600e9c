"""Read-outs from MjData: body angles, angular and linear velocity, foot contact forces.

Kept apart from the task (score, termination) and from the env plumbing (dm_control style).
No read-out loops over the scene's contacts: the foot forces come from MuJoCo's per-body
external forces. The simulation's read-out after every control step (:func:`trunk_readout`:
body angles and foot forces into one array) is compiled (``hunter_env/compiled/jit.py``).

Angle conventions (rad, docs/paper.md "Frames and angles"): yaw about world z (nose left
positive), roll about the body x axis (left side up positive), pitch *nose-up positive* (the
paper's sign: climbing gives pitch > 0). Euler order z-y-x (yaw, then pitch, then roll).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from hunter_env.compiled.jit import jit
from hunter_env.names import LEGS

#: a foot whose contact force is above this is "in contact" (N)
CONTACT_THRESHOLD_N = 1.0


@jit
def quat_to_rpy(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(roll, pitch nose-up, yaw) in rad from a unit quaternion (MuJoCo order w, x, y, z)."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    pitch_rh = math.asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, -pitch_rh, yaw


@jit
def forces_along(cfrc_ext, feet, xmat, body, axis, out):
    """The feet's contact forces (rows ``feet`` of ``cfrc_ext``, world frame) along axis
    ``axis`` (0 x, 1 y, 2 z) of body ``body``'s frame (its row of ``xmat``) into ``out`` (N):
    the world force dotted with that column of the body's rotation."""
    for i in range(len(feet)):
        f = cfrc_ext[feet[i]]
        r = xmat[body]
        out[i] = f[3] * r[axis] + f[4] * r[axis + 3] + f[5] * r[axis + 6]


#: the read-out's layout (:func:`trunk_readout`): roll, pitch, yaw (rad), the four foot forces
#: along trunk z (N), the roll rate (rad/s, the gyro's x) and the lateral velocity (m/s, the
#: velocimeter's y, body frame)
READOUT_SIZE = 9
FORCES = slice(3, 7)
R_ROLL_RATE, R_VY = 7, 8


@jit
def trunk_readout(quat, yaw0, cfrc_ext, feet, xmat, trunk, gyro, vel, out):
    """What the controller reads after a control step, into ``out`` (:data:`READOUT_SIZE`):
    roll, pitch, yaw (rad; yaw relative to ``yaw0`` wrapped to +-pi) from the IMU quaternion
    ``quat``, the feet's contact forces along the trunk z axis (N, :func:`forces_along`), the
    roll rate from the gyro ``gyro`` and the lateral velocity from the velocimeter ``vel``."""
    roll, pitch, yaw = quat_to_rpy(quat[0], quat[1], quat[2], quat[3])
    out[0] = roll
    out[1] = pitch
    out[2] = (yaw - yaw0 + math.pi) % (2.0 * math.pi) - math.pi
    forces_along(cfrc_ext, feet, xmat, trunk, 2, out[3:7])
    out[7] = gyro[0]
    out[8] = vel[1]


class ReadoutArrays(NamedTuple):
    """What :func:`trunk_readout` reads and writes, for compiled code that reads the trunk itself
    (:func:`read_trunk`; :meth:`hunter_env.sim.simulation.HunterSim.loop_arrays`)."""

    #: the read-out written (:data:`READOUT_SIZE`)
    out: np.ndarray
    #: the IMU orientation (a view into ``sensordata``)
    quat: np.ndarray
    #: the heading at reset (rad)
    yaw0: float
    #: MjData's ``cfrc_ext``, ``xmat``
    cfrc_ext: np.ndarray
    xmat: np.ndarray
    #: the foot bodies' ids, the trunk's
    feet: np.ndarray
    trunk: int
    #: the gyro's and the velocimeter's sensor data (views)
    gyro: np.ndarray
    vel: np.ndarray


@jit
def read_trunk(r):
    """:func:`trunk_readout` of the arrays ``r`` (a :class:`ReadoutArrays`)."""
    trunk_readout(r.quat, r.yaw0, r.cfrc_ext, r.feet, r.xmat, r.trunk, r.gyro, r.vel, r.out)


#: a cycle summary's array (:func:`summarize`): the sums of the 6 signals (roll, pitch, yaw, gyro
#: x, y, z), their maxima of |.|, and the number of samples
SUMMARY_SIZE = 13


class Summary(NamedTuple):
    """A cycle summary as compiled code fills it (:func:`summarize`; an empty ``array``: none)."""

    #: layout :data:`SUMMARY_SIZE`
    array: np.ndarray
    #: the gyro read-out it takes the rates from (rad/s; a view into ``sensordata``)
    gyro: np.ndarray


@jit
def summarize(summary, readout, gyro):
    """One sample into ``summary`` (layout :data:`SUMMARY_SIZE`): the body angles of the
    read-out (its first three entries, rad) and the gyro rates (rad/s) added to their sums,
    their absolute values to their maxima. An empty ``summary`` takes nothing."""
    if summary.size == 0:
        return
    for i in range(6):
        v = readout[i] if i < 3 else gyro[i - 3]
        summary[i] += v
        a = abs(v)
        if a > summary[6 + i]:
            summary[6 + i] = a
    summary[12] += 1.0


class HunterSensors:
    """Addresses of HUNTER's sensors and bodies in a compiled model, and the read-outs."""

    def __init__(self, model: mujoco.MjModel) -> None:
        def adr(name: str) -> slice:
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
            start = int(model.sensor_adr[sid])
            return slice(start, start + int(model.sensor_dim[sid]))

        self.quat = adr("imu_quat")
        self.gyro = adr("imu_gyro")
        self.acc = adr("imu_acc")
        self.vel = adr("imu_vel")
        self.trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self.foot_bodies = np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_foot") for leg in LEGS]
        )
        self.foot_geoms = np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot") for leg in LEGS]
        )
        self.joint_qpos = slice(7, 19)
        self.joint_qvel = slice(6, 18)

    def rpy(self, data: mujoco.MjData) -> tuple[float, float, float]:
        """(roll, pitch, yaw) of the trunk from the IMU orientation sensor (rad)."""
        w, x, y, z = data.sensordata[self.quat].tolist()
        return quat_to_rpy(w, x, y, z)

    def foot_forces_world(self, data: mujoco.MjData) -> np.ndarray:
        """Net contact force on each foot (4, 3) in the world frame (N): the ground's push.

        MuJoCo's ``cfrc_ext`` (filled by mj_rnePostConstraint, which the IMU accelerometer
        requires on every step) holds each body's external force; the foot bodies carry only
        their foot sphere's contacts.
        """
        return data.cfrc_ext[self.foot_bodies, 3:6]

    def contact_flags(self, data: mujoco.MjData) -> np.ndarray:
        forces = self.foot_forces_world(data)
        return np.einsum("ij,ij->i", forces, forces) > CONTACT_THRESHOLD_N**2

    def body_velocity(self, data: mujoco.MjData) -> np.ndarray:
        """Linear velocity of the IMU in the trunk frame (m/s)."""
        return data.sensordata[self.vel]

    def angular_velocity(self, data: mujoco.MjData) -> np.ndarray:
        """Gyro: trunk angular velocity in the trunk frame (rad/s)."""
        return data.sensordata[self.gyro]
