"""The observation for learning (``observation_mode="cycle"``): what one env step (a gait cycle)
did, summarized, beside the state at its end and what the score and the goal depend on.

The layout is :data:`hunter_env.names.CYCLE_OBSERVATION_NAMES` (the table in ``HunterEnv``'s
docstring), float32 in a finite box (:func:`cycle_observation_bounds`; the observation is clipped
to it). The summaries come from :class:`CycleStats`, a listener of the simulation's stepping loop
that adds the body angles and gyro rates of every control step (attached only in the learning
modes; the compiled episode loop fills its array itself, :meth:`CycleStats.loop_summary`). The
score's running maxima are the task's tracker's own (``hunter_env/task/score.py``), read, not
recomputed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hunter_env.interface.actions import to_normalized
from hunter_env.names import ACTION_NAMES, CYCLE_OBSERVATION_NAMES, STAGES
from hunter_env.sim.sensors import SUMMARY_SIZE, Summary, summarize

if TYPE_CHECKING:
    from hunter_env.sim.simulation import HunterSim
    from hunter_env.task.trot import TrotTask

#: the learning observation's dtype
CYCLE_OBS_DTYPE = np.float32
#: bounds of the box (the observation is clipped to them): angles (rad), rates (rad/s),
#: velocities (m/s), the trunk height (m), the progress (share of the start-to-goal distance) and
#: the distance to the goal (m)
ANGLE_BOUND = math.pi
RATE_BOUND_RAD_S = 10.0
VELOCITY_BOUND_M_S = 3.0
HEIGHT_BOUND_M = 1.0
PROGRESS_BOUND = 2.0
GOAL_DISTANCE_BOUND_M = 20.0


class CycleStats:
    """A listener summing and maximizing the body angles (rad) and gyro rates (rad/s) over the
    control steps since :meth:`start`: their means and maxima of the absolute value. Its sums
    live in one array (:func:`hunter_env.sim.sensors.summarize`'s), which the compiled episode loop
    fills itself when this is the only listener beside the task (:meth:`loop_summary`)."""

    def __init__(self) -> None:
        self.summary = np.zeros(SUMMARY_SIZE)

    def start(self) -> None:
        """Start a new summary (at each env step)."""
        self.summary[:] = 0.0

    def on_control_step(self, sim: HunterSim) -> None:
        summarize(self.summary, sim.readout, sim.sensors.angular_velocity(sim.data))

    def loop_summary(self, sim: HunterSim) -> Summary:
        """What the compiled episode loop fills in place of :meth:`on_control_step`: the summary
        array and ``sim``'s gyro read-out (a view into its sensor data)."""
        return Summary(self.summary, sim.sensors.angular_velocity(sim.data))

    def means(self) -> list[float]:
        """The mean of each signal over the summary's control steps (0 before the first)."""
        n = max(self.summary[12], 1.0)
        return [v / n for v in self.summary[:6].tolist()]

    def absmax(self) -> list[float]:
        """The maximum of each signal's absolute value (0 before the first control step)."""
        return self.summary[6:12].tolist()


def cycle_observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Low and high of the learning observation's Box (finite, float32)."""
    half = {"roll": ANGLE_BOUND, "pitch": ANGLE_BOUND, "yaw": ANGLE_BOUND}
    rates = {f"gyro_{a}": RATE_BOUND_RAD_S for a in "xyz"}
    bounds: dict[str, tuple[float, float]] = {}
    for name, b in {**half, **rates}.items():
        bounds[f"{name}_mean"] = (-b, b)
        bounds[f"{name}_absmax"] = (0.0, b)
        bounds[name] = (-b, b)
    for name in ("vel_x", "vel_y", "vel_z", "cycle_velocity", "min_velocity", "max_velocity"):
        bounds[name] = (-VELOCITY_BOUND_M_S, VELOCITY_BOUND_M_S)
    bounds["height_over_terrain"] = (0.0, HEIGHT_BOUND_M)
    bounds["slope_estimate"] = (-0.5 * math.pi, 0.5 * math.pi)
    for name in ("max_pitch", "max_roll", "max_yaw"):
        bounds[name] = (0.0, ANGLE_BOUND)
    bounds["progress"] = (-PROGRESS_BOUND, PROGRESS_BOUND)
    bounds["distance_to_goal"] = (-GOAL_DISTANCE_BOUND_M, GOAL_DISTANCE_BOUND_M)
    for name in ACTION_NAMES:
        bounds[f"previous_{name}"] = (-1.0, 1.0)
    for stage in STAGES:
        bounds[f"stage_{stage}"] = (0.0, 1.0)
    low = np.array([bounds[n][0] for n in CYCLE_OBSERVATION_NAMES], dtype=CYCLE_OBS_DTYPE)
    high = np.array([bounds[n][1] for n in CYCLE_OBSERVATION_NAMES], dtype=CYCLE_OBS_DTYPE)
    return low, high


def goal_distance(task: TrotTask) -> float:
    """The course distance (m) from the start to the goal."""
    return float(task.course.arc_length(task.goal_x)) - task.start_distance


def observe_cycle(
    sim: HunterSim, task: TrotTask, stats: CycleStats, previous_action: np.ndarray
) -> np.ndarray:
    """The learning observation (:data:`~hunter_env.names.CYCLE_OBSERVATION_NAMES`), float64
    and unclipped: the env clips it to :func:`cycle_observation_bounds` and casts it.
    ``previous_action``: the physical action of the last step (the default gait at reset)."""
    tracker = task.tracker
    to_go = goal_distance(task)
    travelled = task.distance(sim)
    stage = np.zeros(len(STAGES))
    stage[sim.controller.state.stage] = 1.0
    extremes = (tracker.v_min, tracker.v_max)
    return np.concatenate(
        [
            stats.means(),
            stats.absmax(),
            sim.rpy(),
            sim.sensors.body_velocity(sim.data),
            [sim.height_over_terrain(), sim.controller.state.slope_estimate_rad],
            [tracker.velocity, tracker.max_pitch, tracker.max_roll, tracker.max_yaw],
            [v if math.isfinite(v) else 0.0 for v in extremes],
            [travelled / to_go, to_go - travelled],
            to_normalized(previous_action),
            stage,
        ]
    )
