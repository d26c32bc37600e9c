"""The closed loop: MuJoCo physics, HUNTER's sensors and the trot controller at its own rate.

Physics + sensors + controller only; what the robot is asked to do (start, goal, falls, the
score) is the task, :class:`hunter_env.task.trot.TrotTask`, which starts each episode through
:meth:`HunterSim.reset_context` (the simulation never imports it). One
:meth:`HunterSim.control_step` runs the controller on the last sensor read-out
(:meth:`~HunterSim.act`), advances the physics by ``control_dt / physics_dt`` MuJoCo steps
(:meth:`~HunterSim.advance`) and reads the sensors again (:meth:`~HunterSim.sense`). The
controller step and the read-out are compiled (``hunter_env/control/kernel.py``,
:func:`hunter_env.sim.sensors.trunk_readout`). Stepping a whole episode, one control step after
another until the task's event, is the episode loop's (:mod:`hunter_env.loop`, a tier above
this one): it runs the same steps in one compiled call, on the arrays :meth:`HunterSim.loop_arrays`
names, or through :meth:`HunterSim.control_step` in Python.

Listeners (``sim.add_listener(obj)``) observe the loop: ``obj.on_control_step(sim)`` after every
control step, ``obj.on_physics_step(sim)`` after every physics step. Both are optional; while no
listener has ``on_physics_step``, a control step's physics steps run in one ``mj_step`` call.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import mujoco
import numpy as np

from hunter_env import _validate as check
from hunter_env import clock
from hunter_env.compiled import native
from hunter_env.control.gait import ControlSwitches, GaitParams, TrotController
from hunter_env.control.kernel import KernelArrays
from hunter_env.sim.pushes import Push, PushArrays, apply_pushes, push_arrays
from hunter_env.sim.sensors import (
    FORCES,
    R_ROLL_RATE,
    R_VY,
    READOUT_SIZE,
    HunterSensors,
    ReadoutArrays,
    read_trunk,
)
from hunter_env.world.courses import make_course
from hunter_env.world.model import DEFAULT_TIMESTEP, ContactParams, build_model

#: default control period (s): the controller runs at 250 Hz, the physics at 500 Hz (a rate real
#: legged robots run their leg loops at; the outcome converges from 1 to 10 ms:
#: hunter_env/assets/README.md "Timesteps")
DEFAULT_CONTROL_DT = 0.004


class Physics(NamedTuple):
    """What compiled code needs to step a simulation's physics itself (MuJoCo's C ``mj_step``,
    :mod:`hunter_env.compiled.native`)."""

    #: the addresses of the bindings' ``mjModel*`` and ``mjData*``
    model: int
    data: int
    #: physics steps per control step, and the physics timestep (s)
    nsub: int
    timestep: float


class SimArrays(NamedTuple):
    """The simulation's arrays a compiled loop steps (:meth:`HunterSim.loop_arrays`)."""

    #: the controller's parameters, state and report
    controller: KernelArrays
    #: MjData's ``ctrl``: the joint targets the controller writes
    ctrl: np.ndarray
    #: the read-out (:func:`hunter_env.sim.sensors.read_trunk`)
    readout: ReadoutArrays
    #: MjData's warning counters, and its ``qpos``
    warnings: np.ndarray
    qpos: np.ndarray
    #: the episode's pushes (:func:`hunter_env.sim.pushes.apply_pushes`)
    pushes: PushArrays


@dataclass(frozen=True)
class SimConfig:
    """What defines a simulation besides the gait parameters."""

    course: object = "slope1"
    contact: ContactParams = field(default_factory=ContactParams)
    physics_dt: float = DEFAULT_TIMESTEP
    control_dt: float = DEFAULT_CONTROL_DT
    switches: ControlSwitches = field(default_factory=ControlSwitches)
    trunk_mass_scale: float = 1.0

    def substeps(self) -> int:
        """Physics steps per control step; ValueError unless both periods are finite and > 0 s
        and control_dt is a whole multiple of physics_dt."""
        for name in ("physics_dt", "control_dt"):
            check.number("", name, getattr(self, name), strict=True, what="number of seconds")
        if not clock.is_whole(self.control_dt, self.physics_dt):
            raise ValueError(
                f"control_dt ({self.control_dt} s) must be a whole multiple of physics_dt "
                f"({self.physics_dt} s)"
            )
        return clock.steps_in(self.control_dt, self.physics_dt)


class HunterSim:
    """HUNTER on a course under the trot controller."""

    def __init__(self, config: SimConfig | None = None, params: GaitParams | None = None) -> None:
        self.config = config or SimConfig()
        self.nsub = self.config.substeps()
        self._control_dt = float(self.config.control_dt)
        self.course = make_course(self.config.course)
        self.model = build_model(
            self.course, self.config.contact, self.config.physics_dt, self.config.trunk_mass_scale
        )
        self.data = mujoco.MjData(self.model)
        self.sensors = HunterSensors(self.model)
        self.controller = TrotController(
            params or GaitParams(), self.config.switches, robot_mass_kg=self.total_mass
        )
        self._listeners: list[Any] = []
        self._on_control: tuple = ()
        self._on_physics: tuple = ()
        self.reset()

    @property
    def total_mass(self) -> float:
        return float(self.model.body_mass.sum())

    @property
    def params(self) -> GaitParams:
        return self.controller.params

    def set_params(self, params: GaitParams) -> None:
        self.controller.set_params(params)

    # -- listeners ------------------------------------------------------------------------------
    def add_listener(self, listener: Any) -> None:
        """Call ``listener.on_control_step(sim)`` after every control step and
        ``listener.on_physics_step(sim)`` after every physics step (each optional), in the
        order the listeners were added."""
        if any(x is listener for x in self._listeners):
            raise ValueError(f"{listener!r} is already a listener of this simulation")
        self._listeners.append(listener)
        self._bind_listeners()

    def remove_listener(self, listener: Any) -> None:
        for i, x in enumerate(self._listeners):
            if x is listener:
                del self._listeners[i]
                self._bind_listeners()
                return
        raise ValueError(f"{listener!r} is not a listener of this simulation")

    @property
    def listeners(self) -> tuple:
        return tuple(self._listeners)

    def _bind_listeners(self) -> None:
        # bound methods, looked up once here rather than at every step
        def bound(name: str) -> tuple:
            methods = (getattr(x, name, None) for x in self._listeners)
            return tuple(m for m in methods if m is not None)

        self._on_control = bound("on_control_step")
        self._on_physics = bound("on_physics_step")

    # -- episode --------------------------------------------------------------------------------
    @contextmanager
    def reset_context(self) -> Iterator[mujoco.MjData]:
        """Start an episode (dm_control's ``Physics.reset_context``): the state is set to the
        model's home keyframe (trunk at world x 0, soles on z = 0), the ``with`` body may move it
        (a task places the robot at its start,
        :meth:`hunter_env.task.trot.TrotTask.initialize_episode`), then MuJoCo's forward pass, a
        fresh controller, the heading of yaw 0 and a read-out."""
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home"))
        yield d
        mujoco.mj_forward(m, d)
        self.controller.reset()
        self.yaw0 = self.sensors.rpy(d)[2]
        self.unstable = False
        # live views into MjData, rebuilt at every reset (so an unpickled sim stays honest):
        # reading through them skips MjData's attribute lookups at the control rate
        self._warnings = d.warning.number
        self._no_warnings = bytes(self._warnings.nbytes)
        self._qpos = d.qpos
        self._ctrl = d.ctrl
        #: the read-out (hunter_env.sim.sensors.READOUT_SIZE): roll, pitch, yaw (rad), the four
        #: foot forces along trunk z (N), the roll rate (rad/s), the lateral velocity (m/s)
        self._readout = np.zeros(READOUT_SIZE)
        self._force = self._readout[FORCES]
        s = self.sensors
        self._readout_arrays = ReadoutArrays(
            self._readout,
            d.sensordata[s.quat],
            float(self.yaw0),
            d.cfrc_ext,
            d.xmat,
            s.foot_bodies,
            int(s.trunk),
            d.sensordata[s.gyro],
            d.sensordata[s.vel],
        )
        self.set_pushes(())
        self.sense()

    def set_pushes(self, pushes: tuple[Push, ...]) -> None:
        """The episode's pushes on the trunk (:mod:`hunter_env.sim.pushes`), counted in control
        steps from now; a reset clears them."""
        self.pushes = tuple(pushes)
        self._pushes = push_arrays(self.pushes, self.data.xfrc_applied[self.sensors.trunk])

    def reset(self) -> None:
        """The home keyframe as it is (:meth:`reset_context` with nothing moved)."""
        with self.reset_context():
            pass

    def forward(self) -> None:
        """After moving the state by hand: MuJoCo's forward pass and a fresh sensor read-out
        (what a control step ends with), so the read-outs and the task see the new state."""
        mujoco.mj_forward(self.model, self.data)
        self.sense()

    def sense(self) -> None:
        """The read-out the controller gets at the next control step (and observers now): body
        angles, foot forces, roll rate and lateral velocity, one compiled call
        (:func:`~hunter_env.sim.sensors.read_trunk`)."""
        read_trunk(self._readout_arrays)
        self._keep_angles()

    def _keep_angles(self) -> None:
        # the body angles of the read-out as floats, what rpy() and the next act() give
        self._rpy = tuple(self._readout[:3].tolist())

    @property
    def foot_force_n(self) -> list[float]:
        """The four feet's contact force along the trunk z axis (N) after the last control step,
        as the controller gets it at the next (:func:`~hunter_env.sim.sensors.trunk_readout`)."""
        return self._force.tolist()

    @property
    def readout(self) -> np.ndarray:
        """The read-out array itself (:data:`hunter_env.sim.sensors.READOUT_SIZE`: roll, pitch,
        yaw in rad, the four foot forces along trunk z in N, the roll rate in rad/s, the lateral
        velocity in m/s), as the last control step left it; read-only by convention."""
        return self._readout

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

    def trunk_position(self) -> list[float]:
        """World x, y, z of the trunk centre (m)."""
        return self._qpos[:3].tolist()

    def height_over_terrain(self) -> float:
        """The trunk centre's height over the ground under it (m)."""
        x, y, z = self._qpos[:3].tolist()
        return z - self.course.height(x, y)

    def warning_count(self) -> int:
        """MuJoCo warnings raised since the last reset (any kind: MuJoCo resets a diverged
        state silently, the counters are what tells)."""
        return int(self._warnings.sum())

    # -- control steps --------------------------------------------------------------------------
    def control_step(self) -> None:
        """:meth:`act` -> :meth:`advance` -> :meth:`sense` -> the listeners' ``on_control_step``."""
        self.act()
        self.advance()
        self.sense()
        for listener in self._on_control:
            listener(self)

    def act(self) -> None:
        """The controller, on the last read-out, writes the joint targets into ``data.ctrl``."""
        roll, pitch, yaw = self._rpy
        r = self._readout
        self.controller.step(
            self._control_dt, roll, pitch, yaw, self._force, self._ctrl, r[R_ROLL_RATE], r[R_VY]
        )

    def advance(self) -> None:
        """``nsub`` physics steps (the ``on_physics_step`` listeners after each); sets
        ``unstable`` on any MuJoCo warning (a non-finite state raises MuJoCo's BADQPOS /
        BADQVEL / BADQACC warnings, and MuJoCo resets a diverged state silently)."""
        d = self.data
        apply_pushes(self._pushes)
        if not self._on_physics:
            mujoco.mj_step(self.model, d, nstep=self.nsub)
        else:  # the same steps one at a time, for the listeners at the physics rate
            for _ in range(self.nsub):
                mujoco.mj_step(self.model, d)
                for listener in self._on_physics:
                    listener(self)
        self._note_warnings()

    def _note_warnings(self) -> None:
        if self._warnings.tobytes() != self._no_warnings:  # any counter above zero
            self.unstable = True

    #: whether a loop may run this simulation's steps compiled (:mod:`hunter_env.loop`; False:
    #: always in Python, e.g. to compare the two); off where MuJoCo's C step is not found
    compiled_loop = native.MJ_STEP is not None

    def physics(self) -> Physics:
        """What compiled code needs to step this simulation's physics (:class:`Physics`)."""
        m, d = self.model, self.data
        return Physics(m._address, d._address, self.nsub, m.opt.timestep)

    def loop_arrays(self) -> SimArrays:
        """What a compiled loop steps (:func:`hunter_env.loop.run_episode_steps`): the
        controller's arrays with this sim's control period packed, ``ctrl``, the read-out's
        arrays, the warning counters and ``qpos``."""
        controller = self.controller.compiled_arrays(self._control_dt)
        return SimArrays(
            controller, self._ctrl, self._readout_arrays, self._warnings, self._qpos, self._pushes
        )

    def after_loop(self) -> None:
        """After a compiled loop: the read-out it left and the instability flag, as
        :meth:`sense` and :meth:`advance` would have set them."""
        self._keep_angles()
        self._note_warnings()
