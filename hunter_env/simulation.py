"""The closed loop: MuJoCo physics, HUNTER's sensors and the trot controller at its own rate.

This is the plumbing shared by the demo (``python -m hunter_env.demo``), the Gymnasium env and the
benchmarks. One :meth:`HunterSim.control_step` reads the sensors, runs the controller once, and
advances the physics by ``control_dt / physics_dt`` MuJoCo steps in one ``mj_step`` call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from hunter_env.control.gait import ControlSwitches, GaitParams, TrotController
from hunter_env.model import DEFAULT_TIMESTEP, ContactParams, build_model
from hunter_env.score import ScoreParams, ScoreTracker
from hunter_env.sensors import HunterSensors, quat_to_rpy
from hunter_env.terrain import Course

#: default control period (s): the controller runs at 100 Hz, the physics at 500 Hz
DEFAULT_CONTROL_DT = 0.01
#: where the trunk starts on the course (world x, m): the hind feet 5 cm after the course start
START_X = 0.30
#: fall: trunk centre lower than this over the local terrain (m), or |roll|, |pitch| beyond
FALL_HEIGHT_M = 0.22
FALL_ANGLE_RAD = math.radians(50.0)
#: the events that end an episode (HunterSim.event)
UNSTABLE, FELL, FINISHED = "unstable", "fell", "finished"


@dataclass(frozen=True)
class SimConfig:
    """What defines a simulation besides the gait parameters."""

    course: object = "slope1"
    contact: ContactParams = field(default_factory=ContactParams)
    physics_dt: float = DEFAULT_TIMESTEP
    control_dt: float = DEFAULT_CONTROL_DT
    switches: ControlSwitches = field(default_factory=ControlSwitches)
    score: ScoreParams = field(default_factory=ScoreParams)
    trunk_mass_scale: float = 1.0

    def substeps(self) -> int:
        for name in ("physics_dt", "control_dt"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number of seconds > 0, got {v!r}")
        n = self.control_dt / self.physics_dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            raise ValueError(
                f"control_dt ({self.control_dt} s) must be a whole multiple of physics_dt "
                f"({self.physics_dt} s)"
            )
        return int(round(n))


class HunterSim:
    """HUNTER on a course under the trot controller."""

    def __init__(self, config: SimConfig | None = None, params: GaitParams | None = None) -> None:
        self.config = config or SimConfig()
        self.nsub = self.config.substeps()
        self.course = Course.from_spec(self.config.course)
        self._goal_x = self.course.goal_x
        self.model = build_model(self.course, self.config.contact, self.config.physics_dt,
                                 self.config.trunk_mass_scale)
        self.data = mujoco.MjData(self.model)
        self.sensors = HunterSensors(self.model)
        self.controller = TrotController(params or GaitParams(), self.config.switches)
        self.controller.params = replace_mass(self.controller.params, self.total_mass)
        self.tracker = ScoreTracker(self.config.score, self.controller.params.period_s,
                                    self.config.control_dt, self.controller.params.start_ramp_s)
        #: record the deepest contact penetration (diagnostics; costs a little per step)
        self.track_penetration = False
        #: called with the sim after every physics step when set (recordings); None: the
        #: control step's physics steps run in one mj_step call
        self.substep_hook = None
        self.reset()

    @property
    def total_mass(self) -> float:
        return float(self.model.body_mass.sum())

    @property
    def params(self) -> GaitParams:
        return self.controller.params

    def set_params(self, params: GaitParams) -> None:
        self.controller.set_params(replace_mass(params, self.total_mass))

    # -- episode --------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator | None = None, noise_scale: float = 0.0) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home"))
        d.qpos[0] = START_X
        d.qpos[2] += float(self.course.height(START_X))
        if noise_scale > 0.0:
            rng = rng or np.random.default_rng()
            d.qpos[7:] += rng.uniform(-noise_scale, noise_scale, 12)
            d.qvel[6:] += rng.uniform(-noise_scale, noise_scale, 12)
            d.ctrl[:] = d.qpos[7:]
        mujoco.mj_forward(m, d)
        self.controller.reset()
        self.yaw0 = self.sensors.rpy(d)[2]
        self.start_distance = float(self.course.arc_length(START_X))
        self.tracker.reset(0.0)
        self.unstable = False
        self.max_penetration_m = 0.0
        # live views into MjData, rebuilt at every reset (so an unpickled sim stays honest):
        # reading through them skips MjData's attribute lookups at the control rate
        self._warnings = d.warning.number
        self._no_warnings = bytes(self._warnings.nbytes)
        self._qpos = d.qpos
        self._quat = d.sensordata[self.sensors.quat]
        self._rpy = self._read_rpy()

    def _read_rpy(self) -> tuple[float, float, float]:
        roll, pitch, yaw = quat_to_rpy(*self._quat.tolist())
        yaw = (yaw - self.yaw0 + math.pi) % (2.0 * math.pi) - math.pi
        return roll, pitch, yaw

    def rpy(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw) in rad; yaw relative to the heading at reset, wrapped to +-pi.

        Read from the IMU orientation sensor after the last control step."""
        return self._rpy

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def trunk_x(self) -> float:
        return float(self._qpos[0])

    def distance(self) -> float:
        """Distance travelled along the course surface since reset (m)."""
        return self.course.arc_length(float(self._qpos[0])) - self.start_distance

    def height_over_terrain(self) -> float:
        x, _, z = self._qpos[:3].tolist()
        return z - self.course.height(x)

    def _fallen(self, x: float, z: float) -> bool:
        roll, pitch, _ = self._rpy
        return (z - self.course.height(x) < FALL_HEIGHT_M or abs(roll) > FALL_ANGLE_RAD
                or abs(pitch) > FALL_ANGLE_RAD)

    def fell(self) -> bool:
        """Trunk centre below FALL_HEIGHT_M over the terrain, or |roll| or |pitch| beyond
        FALL_ANGLE_RAD."""
        x, _, z = self._qpos[:3].tolist()
        return self._fallen(x, z)

    def reached_end(self) -> bool:
        """The trunk passed the course's goal (1 m onto its final segment)."""
        return self.trunk_x >= self._goal_x

    def event(self) -> str | None:
        """What ends an episode now: UNSTABLE, FELL, FINISHED, or None (checked in that order):
        :attr:`unstable`, :meth:`fell`, :meth:`reached_end` in one read of the state."""
        if self.unstable:
            return UNSTABLE
        x, _, z = self._qpos[:3].tolist()
        if self._fallen(x, z):
            return FELL
        if x >= self._goal_x:
            return FINISHED
        return None

    def warning_count(self) -> int:
        """MuJoCo warnings raised since the last reset (any kind: MuJoCo resets a diverged
        state silently, the counters are what tells)."""
        return int(self._warnings.sum())

    # -- control steps --------------------------------------------------------------------------
    def control_step(self) -> str | None:
        """Sensors -> controller -> nsub physics steps; returns :meth:`event` after it.

        Sets ``unstable`` on any MuJoCo warning (a non-finite state raises MuJoCo's BADQPOS /
        BADQVEL / BADQACC warnings, and MuJoCo resets a diverged state silently)."""
        d = self.data
        roll, pitch, yaw = self._rpy
        d.ctrl[:] = self.controller.step(self.config.control_dt, roll, pitch, yaw,
                                         self.sensors.foot_normal_forces(d))
        if self.substep_hook is None:
            mujoco.mj_step(self.model, d, nstep=self.nsub)
        else:  # the same steps one at a time, for recordings at the physics rate
            for _ in range(self.nsub):
                mujoco.mj_step(self.model, d)
                self.substep_hook(self)
        if self._warnings.tobytes() != self._no_warnings:  # any counter above zero
            self.unstable = True
        if self.track_penetration and d.ncon:
            self.max_penetration_m = max(self.max_penetration_m, -float(d.contact.dist.min()))
        self._rpy = roll, pitch, yaw = self._read_rpy()
        self.tracker.update(d.time, self.distance(), roll, pitch, yaw)
        return self.event()

    def run(self, control_steps: int) -> str | None:
        """Up to ``control_steps`` control steps, stopping at the first event; returns it."""
        for _ in range(control_steps):
            event = self.control_step()
            if event is not None:
                return event
        return None


def replace_mass(params: GaitParams, mass_kg: float) -> GaitParams:
    """The gait's expected-load model uses the robot's actual mass."""
    return params if params.robot_mass_kg == mass_kg else replace(params, robot_mass_kg=mass_kg)
