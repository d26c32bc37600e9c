"""The trot task (dm_control style): where the robot starts, where it must go, what ends an
episode, and the paper's score, Eq (4), tracked at the control rate.

The task is a listener of a :class:`~hunter_env.simulation.HunterSim`: attached with
``sim.add_listener(task)``, its :meth:`TrotTask.on_control_step` runs after every control step's
physics, feeds the score tracker and sets :attr:`TrotTask.last_event`, at which
``HunterSim.run(n, task)`` stops. It changes the simulation only to start an episode
(:meth:`TrotTask.initialize_episode`); after that it reads it (trunk position, body angles, the
instability flag).

    task.initialize_episode(sim, rng, noise_scale)
    event = sim.run(control_steps, task)  # UNSTABLE, FELL, REACHED_END or None
    task.breakdown()                      # Eq (4) terms, names.SCORE_KEYS + MEASURED_KEYS

An episode that falls is scored as read at the fall (``hunter_env/score.py``: under the monotone
reading, the fall limit for P and R, 180 deg for Y, S_vmin = S_vmax = 0), from the FELL event on
until the next :meth:`TrotTask.initialize_episode`.
"""

from __future__ import annotations

import math
import operator
from typing import TYPE_CHECKING

import numpy as np

from hunter_env import native
from hunter_env.control.jit import jit
from hunter_env.control.kernel import control_step
from hunter_env.score import ScoreParams, ScoreTracker, track_sample
from hunter_env.sensors import summarize, trunk_readout
from hunter_env.terrain import Course, surface_distance, surface_height

if TYPE_CHECKING:
    from hunter_env.simulation import HunterSim

#: where the trunk starts on the course (world x, m): the hind feet 5 cm after the course start
START_X = 0.30
#: fall: trunk centre lower than this over the local terrain (m), or |roll|, |pitch| beyond
FALL_HEIGHT_M = 0.22
FALL_ANGLE_RAD = math.radians(50.0)
#: the same limit in degrees, as the score reads a fall (exactly ``math.degrees(FALL_ANGLE_RAD)``)
FALL_ANGLE_DEG = math.degrees(FALL_ANGLE_RAD)
#: the events that end an episode (:meth:`TrotTask.event`); REACHED_END is Gymnasium's
#: ``is_success`` in the env's info
UNSTABLE, FELL, REACHED_END = "unstable", "fell", "reached_end"
#: the episode loop's summary argument when no listener asks for one (an empty array: none)
NO_SUMMARY = (np.zeros(0), np.zeros(3))
#: the events by the code the compiled functions return (0: the episode goes on)
EVENTS = (None, UNSTABLE, FELL, REACHED_END)
#: the task's constants for the compiled functions, one float64 array: the course distance of
#: the start (m), the goal's world x (m), the fall height (m) and the fall angle (rad)
(K_START, K_GOAL, K_FALL_HEIGHT, K_FALL_ANGLE) = range(4)


# -- the task's rules, compiled (one home each: the methods below and the episode loop) ------------
@jit
def fallen(k, xb, zb, x, z, roll, pitch):
    """Trunk centre (world x, z) less than the fall height over the surface through (xb, zb), or
    |roll| or |pitch| beyond the fall angle (``k``: the task's constants, ``K_*``)."""
    return (
        z - surface_height(xb, zb, x) < k[K_FALL_HEIGHT]
        or abs(roll) > k[K_FALL_ANGLE]
        or abs(pitch) > k[K_FALL_ANGLE]
    )


@jit
def event_code(k, xb, zb, unstable, x, z, roll, pitch):
    """The episode's end in that state, checked in order: UNSTABLE (1), FELL (2), REACHED_END (3);
    0 if none (:data:`EVENTS`)."""
    if unstable:
        return 1
    if fallen(k, xb, zb, x, z, roll, pitch):
        return 2
    if x >= k[K_GOAL]:
        return 3
    return 0


@jit
def task_sample(task, tracker, t_s, unstable, x, z, roll, pitch, yaw):
    """The task after a control step: one score sample of the ``tracker`` (state, ring): the
    distance along the course since the start, the body angles; then the event code
    (:func:`event_code`). ``task``: (k, xb, zb, sb, cos), the constants and the surface arrays
    (:meth:`TrotTask.loop_arrays`)."""
    k, xb, zb, sb, cos = task
    distance = surface_distance(xb, sb, cos, x) - k[K_START]
    track_sample(tracker[0], tracker[1], t_s, distance, roll, pitch, yaw)
    return event_code(k, xb, zb, unstable, x, z, roll, pitch)


@jit(nogil=True)
def run_episode_steps(
    n, mj_step, model, data, nsub, timestep, t_s, controller, sensed, task, tracker, summary
):
    """Up to ``n`` control steps in one compiled call, each what
    :meth:`~hunter_env.simulation.HunterSim.control_step` and :meth:`TrotTask.on_control_step`
    do in Python: the controller on the last read-out, ``nsub`` MuJoCo steps (``mj_step`` on the
    ``mjModel*`` and ``mjData*`` addresses ``model`` and ``data``, :mod:`hunter_env.native`), the
    read-out, the task's sample; stops at the first event. ``controller`` = (prm, state, report,
    ctrl) and ``sensed`` = (readout, quat, yaw0, cfrc_ext, feet, xmat, trunk, warnings, qpos)
    (:meth:`HunterSim.loop_arrays`); ``task``, ``tracker``: :func:`task_sample`'s; ``summary``
    = (array, gyro): a cycle summary the step's read-out is added to
    (:func:`hunter_env.sensors.summarize`; an empty array: none); ``t_s``: data.time at the
    start.

    Returns (steps run, event code, data.time as the loop counted it). Code -1: MuJoCo warned in
    the last step's physics; that step's task sample is left to the caller (MuJoCo resets a
    diverged state, and data.time with it, which the loop cannot see)."""
    prm, state, report, ctrl = controller
    readout, quat, yaw0, cfrc_ext, feet, xmat, trunk, warnings, qpos = sensed
    force = readout[3:]
    for i in range(n):
        control_step(prm, state, report, readout[0], readout[1], readout[2], force, ctrl)
        for _ in range(nsub):
            mj_step(model, data)
            t_s += timestep  # what mj_step does to data.time (checked after the loop)
        trunk_readout(quat, yaw0, cfrc_ext, feet, xmat, trunk, readout)
        summarize(summary[0], readout, summary[1])
        for w in warnings:
            if w > 0:
                return i + 1, -1, t_s
        code = task_sample(
            task, tracker, t_s, False, qpos[0], qpos[2], readout[0], readout[1], readout[2]
        )
        if code != 0:
            return i + 1, code, t_s
    return n, 0, t_s


class TrotTask:
    """Trot along the simulation's course from ``start_x`` past the course's goal without
    falling; the score is Eq (4) of the trot so far (:class:`~hunter_env.score.ScoreTracker`).

    The task starts each episode itself (:meth:`initialize_episode`, as dm_control's tasks do):
    it places the robot, applies the reset noise and builds the score's cycle-average window
    from the episode's gait period, so one task serves every episode of every simulation it is
    attached to.
    """

    def __init__(self, score: ScoreParams | None = None, start_x: float = START_X) -> None:
        self.score = score or ScoreParams()
        self.start_x = float(start_x)
        #: the episode's course, goal and score tracker (set by :meth:`initialize_episode`)
        self.course: Course | None = None
        self.tracker: ScoreTracker | None = None
        #: world x the trunk must pass to reach the end (1 m onto the course's final segment)
        self.goal_x = math.nan
        #: the course distance (m) of the start: distances are counted from there
        self.start_distance = math.nan
        #: the event after the last control step (None: the episode goes on)
        self.last_event: str | None = None
        #: a FELL event happened since the episode started: the score is read at the fall
        self.has_fallen = False
        #: the compiled rules' constants (K_*) and the course's surface arrays (xb, zb, sb, cos)
        self._constants = np.zeros(4)
        self._surface: tuple = ()

    # -- episode ---------------------------------------------------------------------------------
    def initialize_episode(
        self, sim: HunterSim, rng: np.random.Generator | None = None, noise_scale: float = 0.0
    ) -> None:
        """Start an episode on ``sim``: the home pose with the trunk at world x ``start_x`` on
        the course's surface; with ``noise_scale`` > 0, uniform noise of that size on the joint
        angles (rad) and velocities (rad/s), drawn from ``rng``; the score window of ``sim``'s
        gait period (its control clock's whole number of steps) and start-up ramp."""
        with sim.reset_context() as d:
            d.qpos[0] = self.start_x
            d.qpos[2] += float(sim.course.height(self.start_x))
            if noise_scale > 0.0:
                rng = rng or np.random.default_rng()
                d.qpos[7:] += rng.uniform(-noise_scale, noise_scale, 12)  # the 12 joints
                d.qvel[6:] += rng.uniform(-noise_scale, noise_scale, 12)
                d.ctrl[:] = d.qpos[7:]
        self.course = sim.course
        self.goal_x = self.course.goal_x
        self.start_distance = float(self.course.arc_length(self.start_x))
        course = self.course
        self._surface = (course.x_breaks, course.z_breaks, course.s_breaks, course.cosines)
        self._constants = np.array(
            [self.start_distance, self.goal_x, FALL_HEIGHT_M, FALL_ANGLE_RAD], dtype=np.float64
        )
        params = sim.params
        self.tracker = ScoreTracker(
            self.score, params.period_s, sim.config.control_dt, params.start_ramp_s
        )
        self.last_event = None
        self.has_fallen = False

    def on_control_step(self, sim: HunterSim) -> None:
        """Listener: one score sample and the event check, after each control step."""
        x, _, z = sim.trunk_position()
        roll, pitch, yaw = sim.rpy()
        task, tracker = self.loop_arrays()
        code = task_sample(task, tracker, sim.data.time, sim.unstable, x, z, roll, pitch, yaw)
        self._set_event(EVENTS[code])

    def _set_event(self, event: str | None) -> None:
        self.last_event = event
        if event == FELL:
            self.has_fallen = True

    def run(self, sim: HunterSim, control_steps: int, summary: tuple | None = None) -> str | None:
        """Up to ``control_steps`` control steps of ``sim`` and this task's sample after each, in
        one compiled call (:func:`run_episode_steps`), bit for bit what
        ``HunterSim.run(control_steps, task)`` does in Python; stops at the first event and
        returns it (None when the steps ran out). ``summary``: (array, gyro) of the listener the
        loop fills in place of its ``on_control_step`` (``loop_summary``), or None. ``sim`` must
        have no other listener (HunterSim.run checks) and :data:`hunter_env.native.MJ_STEP` must
        exist."""
        control_steps = operator.index(control_steps)  # a TypeError for 2.7, as range() gives
        if control_steps <= 0:
            return None
        d = sim.data
        start = d.time
        steps, code, t_s = run_episode_steps(
            *self.loop_call(sim, control_steps, native.MJ_STEP, summary)
        )
        sim.after_loop()
        if code == -1:  # MuJoCo warned: the state is not trustworthy, nor the loop's clock
            self.on_control_step(sim)  # (the summary took the step: it reads no clock)
            return self.last_event
        if t_s != d.time:  # the loop's clock fed the tracker: it must be MuJoCo's
            raise RuntimeError(
                f"the compiled loop counted time {t_s!r} s, MuJoCo {d.time!r} s after {steps} "
                f"control steps from {start!r} s: this MuJoCo release advances data.time "
                "differently; run the steps in Python (HunterSim.run with a second listener)"
            )
        self._set_event(EVENTS[code])
        return self.last_event

    @property
    def runs_compiled(self) -> bool:
        """Whether :meth:`run` can take a simulation's steps (``HunterSim.run`` asks): MuJoCo's C
        step was found, and this is a TrotTask's own sample, not a subclass's override of
        :meth:`on_control_step` (the loop would skip it) nor a task with an ``on_physics_step``."""
        cls = type(self)
        return (
            native.MJ_STEP is not None
            and cls.on_control_step is TrotTask.on_control_step
            and getattr(self, "on_physics_step", None) is None
        )

    def loop_call(self, sim: HunterSim, n: int, mj_step, summary: tuple | None = None) -> tuple:
        """The arguments of :func:`run_episode_steps` for ``n`` control steps of ``sim`` from its
        state now, each stepping the physics with ``mj_step`` (:mod:`hunter_env.native`)."""
        m, d = sim.model, sim.data
        return (
            n, mj_step, m._address, d._address, sim.nsub, m.opt.timestep, d.time,
            *sim.loop_arrays(), *self.loop_arrays(), summary or NO_SUMMARY,
        )  # fmt: skip

    def loop_arrays(self) -> tuple[tuple, tuple]:
        """What the compiled loop reads and updates of this task: its constants and the
        course's surface arrays (k, xb, zb, sb, cos), and the score tracker's (state, ring)."""
        return (self._constants, *self._surface), (self.tracker.state, self.tracker.ring)

    # -- read-outs -------------------------------------------------------------------------------
    def fell(self, sim: HunterSim) -> bool:
        """Trunk centre below FALL_HEIGHT_M over the terrain, or |roll| or |pitch| beyond
        FALL_ANGLE_RAD."""
        x, _, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        return bool(fallen(self._constants, *self._surface[:2], x, z, roll, pitch))

    def reached_end(self, sim: HunterSim) -> bool:
        """The trunk passed the course's goal."""
        return sim.trunk_x >= self.goal_x

    def event(self, sim: HunterSim) -> str | None:
        """What ends an episode in ``sim``'s state now: UNSTABLE, FELL, REACHED_END, or None
        (checked in that order: ``sim.unstable``, :meth:`fell`, :meth:`reached_end`)."""
        x, _, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        return EVENTS[
            event_code(self._constants, *self._surface[:2], sim.unstable, x, z, roll, pitch)
        ]

    def distance(self, sim: HunterSim) -> float:
        """Distance travelled along the course surface since the start (m)."""
        return self.course.arc_length(sim.trunk_x) - self.start_distance

    def breakdown(self) -> dict[str, float]:
        """Eq (4) so far, read at the fall if the episode fell; keys
        :data:`hunter_env.names.SCORE_KEYS` (the values Eq (4) used), then
        :data:`hunter_env.names.MEASURED_KEYS` (the measured ones), plain floats
        (:meth:`ScoreTracker.breakdown`)."""
        return self.tracker.breakdown(FALL_ANGLE_DEG if self.has_fallen else None)
