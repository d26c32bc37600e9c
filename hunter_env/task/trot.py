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
from hunter_env.world.ground import (
    CORRIDOR_HALF_WIDTH_M,
    Course,
    GroundArrays,
    ground_distance,
    ground_height,
)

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
#: ``is_success`` in the env's info; LEFT_COURSE: the trunk left the course's corridor sideways
UNSTABLE, FELL, REACHED_END, LEFT_COURSE = "unstable", "fell", "reached_end", "left_course"
#: the events by the code the compiled functions return (0: the episode goes on)
EVENTS = (None, UNSTABLE, FELL, REACHED_END, LEFT_COURSE)
#: the task's constants for the compiled functions, one float64 array
CONSTANTS = Layout("task constants")
#: the course distance of the start (m)
K_START = CONSTANTS.slot("start_distance_m")
#: the goal's world x (m)
K_GOAL = CONSTANTS.slot("goal_x_m")
K_FALL_HEIGHT = CONSTANTS.slot("fall_height_m")
K_FALL_ANGLE = CONSTANTS.slot("fall_angle_rad")
#: the corridor's half width (m): the trunk centre beyond it has left the course
K_CORRIDOR = CONSTANTS.slot("corridor_half_width_m")


class TaskArrays(NamedTuple):
    """What the task's compiled rules read (:meth:`TrotTask.arrays`)."""

    #: layout :data:`CONSTANTS`
    constants: np.ndarray
    #: the course's ground (:class:`~hunter_env.world.ground.GroundArrays`)
    ground: GroundArrays


# -- the task's rules, compiled (one home each: the methods below and the episode loop) ------------
@jit
def fallen(k, g, x, y, z, roll, pitch):
    """Trunk centre (world x, y, z) less than the fall height over the ground ``g`` under it, or
    |roll| or |pitch| beyond the fall angle (``k``: the task's constants, ``K_*``)."""
    return (
        z - ground_height(g, x, y) < k[K_FALL_HEIGHT]
        or abs(roll) > k[K_FALL_ANGLE]
        or abs(pitch) > k[K_FALL_ANGLE]
    )


@jit
def event_code(k, g, unstable, x, y, z, roll, pitch):
    """The episode's end in that state, checked in order: UNSTABLE (1), FELL (2), LEFT_COURSE
    (4), REACHED_END (3); 0 if none (:data:`EVENTS`)."""
    if unstable:
        return 1
    if fallen(k, g, x, y, z, roll, pitch):
        return 2
    if abs(y) > k[K_CORRIDOR]:
        return 4
    if x >= k[K_GOAL]:
        return 3
    return 0


@jit
def task_sample(task, tracker, t_s, unstable, x, y, z, roll, pitch, yaw):
    """The task after a control step: one score sample of the ``tracker`` (a
    :class:`~hunter_env.task.score.TrackerArrays`): the distance along the course since the
    start, the body angles; then the event code (:func:`event_code`). ``task``: a
    :class:`TaskArrays`."""
    k, g = task.constants, task.ground
    distance = ground_distance(g, x) - k[K_START]
    track_sample(tracker.state, tracker.ring, t_s, distance, roll, pitch, yaw)
    return event_code(k, g, unstable, x, y, z, roll, pitch)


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
        #: the course distance (m) from the start to the goal
        self.goal_distance = math.nan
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
        the course's surface (on a cross-slope, rolled about x to stand on it); with
        ``noise_scale`` > 0, uniform noise of that size on the joint angles (rad) and velocities
        (rad/s), drawn from ``rng``; the score window of ``sim``'s gait period (its control
        clock's whole number of steps) and start-up ramp."""
        with sim.reset_context() as d:
            d.qpos[0] = self.start_x
            ground = float(sim.course.height(self.start_x))
            normal = sim.course.normal(self.start_x)
            if normal[1] != 0.0:  # a cross-slope: the home pose rolled onto the ground
                roll = math.atan2(-normal[1], normal[2])
                height = float(d.qpos[2])
                d.qpos[1] = -height * math.sin(roll)
                d.qpos[2] = height * math.cos(roll)
                d.qpos[3:7] = (math.cos(0.5 * roll), math.sin(0.5 * roll), 0.0, 0.0)
            d.qpos[2] += ground
            if noise_scale > 0.0:
                rng = rng or np.random.default_rng()
                d.qpos[7:] += rng.uniform(-noise_scale, noise_scale, 12)  # the 12 joints
                d.qvel[6:] += rng.uniform(-noise_scale, noise_scale, 12)
                d.ctrl[:] = d.qpos[7:]
        self.course = sim.course
        self.goal_x = self.course.goal_x
        self.start_distance = float(self.course.arc_length(self.start_x))
        self.goal_distance = float(self.course.arc_length(self.goal_x)) - self.start_distance
        constants = np.zeros(CONSTANTS.size)
        constants[K_START], constants[K_GOAL] = self.start_distance, self.goal_x
        constants[K_FALL_HEIGHT], constants[K_FALL_ANGLE] = FALL_HEIGHT_M, FALL_ANGLE_RAD
        constants[K_CORRIDOR] = CORRIDOR_HALF_WIDTH_M
        self._arrays = TaskArrays(constants, self.course.arrays)
        params = sim.params
        self.tracker = ScoreTracker(
            self.score, params.period_s, sim.config.control_dt, params.start_ramp_s
        )
        self.last_event = None
        self.has_fallen = False

    def on_control_step(self, sim: HunterSim) -> None:
        """Listener: one score sample and the event check, after each control step."""
        x, y, z = sim.trunk_position()
        roll, pitch, yaw = sim.rpy()
        arrays, tracker = self._arrays, self.tracker.arrays
        code = task_sample(arrays, tracker, sim.data.time, sim.unstable, x, y, z, roll, pitch, yaw)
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
        x, y, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        return bool(fallen(*self._arrays, x, y, z, roll, pitch))

    def reached_end(self, sim: HunterSim) -> bool:
        """The trunk passed the course's goal."""
        return sim.trunk_x >= self.goal_x

    def event(self, sim: HunterSim) -> str | None:
        """What ends an episode in ``sim``'s state now: UNSTABLE, FELL, REACHED_END, or None
        (checked in that order: ``sim.unstable``, :meth:`fell`, :meth:`reached_end`)."""
        x, y, z = sim.trunk_position()
        roll, pitch, _ = sim.rpy()
        return EVENTS[event_code(*self._arrays, sim.unstable, x, y, z, roll, pitch)]

    def distance(self, sim: HunterSim) -> float:
        """Distance travelled along the course surface since the start (m)."""
        return self.course.arc_length(sim.trunk_x) - self.start_distance

    def progress(self, distance_m: float) -> float:
        """The share of the start's distance to the goal that ``distance_m`` (along the course
        since the start) covers, in [0, 1]."""
        to_go = self.goal_distance
        return min(1.0, max(0.0, distance_m / to_go)) if to_go > 0.0 else 1.0

    def breakdown(self) -> dict[str, float]:
        """Eq (4) so far, read at the fall if the episode fell; keys
        :data:`hunter_env.names.SCORE_KEYS` (the values Eq (4) used), then
        :data:`hunter_env.names.MEASURED_KEYS` (the measured ones), plain floats
        (:meth:`ScoreTracker.breakdown`)."""
        return self.tracker.breakdown(FALL_ANGLE_DEG if self.has_fallen else None)
