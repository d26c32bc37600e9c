"""The trot task (dm_control style): where the robot starts, where it must go, what ends an
episode, and the paper's score, Eq (4), tracked at the control rate.

The task is a listener of a :class:`~hunter_env.sim.simulation.HunterSim`: attached with
``sim.add_listener(task)``, its :meth:`TrotTask.on_control_step` runs after every control step's
physics, feeds the score tracker and sets :attr:`TrotTask.last_event`, at which the episode loop
(:func:`hunter_env.loop.run`) stops. It changes the simulation only to start an episode
(:meth:`TrotTask.initialize_episode`); after that it reads it (trunk position, body angles, the
instability flag).

    task.initialize_episode(sim, rng, noise_scale)
    event = loop.run(sim, control_steps, task)  # UNSTABLE, FELL, REACHED_END or None
    task.breakdown()                            # Eq (4) terms, names.SCORE_KEYS + MEASURED_KEYS

An episode that falls is scored as read at the fall (``hunter_env/task/score.py``: under the
monotone reading, the fall limit for P and R, 180 deg for Y, S_vmin = S_vmax = 0), from the FELL
event on until the next :meth:`TrotTask.initialize_episode`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hunter_env.compiled.jit import jit
from hunter_env.compiled.layout import Layout
from hunter_env.task.score import ScoreParams, ScoreTracker, TrackerArrays, track_sample
from hunter_env.world.terrain import Course, Profile, surface_distance, surface_height

if TYPE_CHECKING:
    from hunter_env.sim.simulation import HunterSim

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
#: the events by the code the compiled functions return (0: the episode goes on)
EVENTS = (None, UNSTABLE, FELL, REACHED_END)
#: the task's constants for the compiled functions, one float64 array
CONSTANTS = Layout("task constants")
#: the course distance of the start (m)
K_START = CONSTANTS.slot("start_distance_m")
#: the goal's world x (m)
K_GOAL = CONSTANTS.slot("goal_x_m")
K_FALL_HEIGHT = CONSTANTS.slot("fall_height_m")
K_FALL_ANGLE = CONSTANTS.slot("fall_angle_rad")


class TaskArrays(NamedTuple):
    """What the task's compiled rules read (:meth:`TrotTask.arrays`)."""

    #: layout :data:`CONSTANTS`
    constants: np.ndarray
    #: the course's profile (the surface queries')
    profile: Profile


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
    """The task after a control step: one score sample of the ``tracker`` (a
    :class:`~hunter_env.task.score.TrackerArrays`): the distance along the course since the
    start, the body angles; then the event code (:func:`event_code`). ``task``: a
    :class:`TaskArrays`."""
    k, c = task.constants, task.profile
    distance = surface_distance(c.x_breaks, c.s_breaks, c.cosines, x) - k[K_START]
    track_sample(tracker.state, tracker.ring, t_s, distance, roll, pitch, yaw)
    return event_code(k, c.x_breaks, c.z_breaks, unstable, x, z, roll, pitch)


class TrotTask:
    """Trot along the simulation's course from ``start_x`` past the course's goal without
    falling; the score is Eq (4) of the trot so far (:class:`~hunter_env.task.score.ScoreTracker`).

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
        #: the compiled rules' arrays (set by :meth:`initialize_episode`)
        self._arrays: TaskArrays | None = None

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
        constants = np.zeros(CONSTANTS.size)
        constants[K_START], constants[K_GOAL] = self.start_distance, self.goal_x
        constants[K_FALL_HEIGHT], constants[K_FALL_ANGLE] = FALL_HEIGHT_M, FALL_ANGLE_RAD
        self._arrays = TaskArrays(constants, self.course.profile)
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
        code = task_sample(
            self._arrays, self.tracker.arrays, sim.data.time, sim.unstable, x, z, roll, pitch, yaw
        )
        self.record_event(EVENTS[code])

    def record_event(self, event: str | None) -> None:
        """The event after the last control step (what :meth:`on_control_step` found, or a
        compiled loop's sample of this task)."""
        self.last_event = event
        if event == FELL:
            self.has_fallen = True

    def arrays(self) -> tuple[TaskArrays, TrackerArrays]:
        """What compiled code reads and updates of this task: the rules' arrays, and the score
        tracker's."""
        return self._arrays, self.tracker.arrays

    # -- read-outs -------------------------------------------------------------------------------
    def fell(self, sim: HunterSim) -> bool:
        """Trunk centre below FALL_HEIGHT_M over the terrain, or |roll| or |pitch| beyond
        FALL_ANGLE_RAD."""
        x, _, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        k, c = self._arrays
        return bool(fallen(k, c.x_breaks, c.z_breaks, x, z, roll, pitch))

    def reached_end(self, sim: HunterSim) -> bool:
        """The trunk passed the course's goal."""
        return sim.trunk_x >= self.goal_x

    def event(self, sim: HunterSim) -> str | None:
        """What ends an episode in ``sim``'s state now: UNSTABLE, FELL, REACHED_END, or None
        (checked in that order: ``sim.unstable``, :meth:`fell`, :meth:`reached_end`)."""
        x, _, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        k, c = self._arrays
        return EVENTS[event_code(k, c.x_breaks, c.z_breaks, sim.unstable, x, z, roll, pitch)]

    def distance(self, sim: HunterSim) -> float:
        """Distance travelled along the course surface since the start (m)."""
        return self.course.arc_length(sim.trunk_x) - self.start_distance

    def breakdown(self) -> dict[str, float]:
        """Eq (4) so far, read at the fall if the episode fell; keys
        :data:`hunter_env.names.SCORE_KEYS` (the values Eq (4) used), then
        :data:`hunter_env.names.MEASURED_KEYS` (the measured ones), plain floats
        (:meth:`ScoreTracker.breakdown`)."""
        return self.tracker.breakdown(FALL_ANGLE_DEG if self.has_fallen else None)
