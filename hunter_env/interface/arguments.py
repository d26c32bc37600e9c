"""The env's constructor arguments, checked once: what was wrong and what is allowed, naming the
argument (``HunterEnv argument friction must be a finite number > 0, got 0.0``); what they make
(:class:`EnvArguments`). The reset's gait options are :mod:`hunter_env.interface.reset_options`, the
domain randomization they switch on :mod:`hunter_env.interface.randomization`, pickling by them
:mod:`hunter_env.interface.pickling`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from hunter_env import _validate as check
from hunter_env import clock
from hunter_env.control.gait import ControlSwitches, GaitParams
from hunter_env.interface.pushes import PushSpec, RandomPushes, parse_pushes, parse_random_pushes
from hunter_env.interface.randomization import episode_config
from hunter_env.interface.rewards import RewardParams
from hunter_env.names import ACTION_MODES, OBSERVATION_MODES, REWARD_MODES
from hunter_env.sim.simulation import SimConfig
from hunter_env.task.score import ScoreParams
from hunter_env.task.trot import START_X
from hunter_env.world.courses import make_course
from hunter_env.world.ground import MAX_ANGLE_DEG, Course
from hunter_env.world.model import ContactParams

ARG = check.ENV_ARGUMENT
#: the slow speed along the course an episode's time limit allows for (m/s): a quarter of the
#: default gait's no-slip speed, 2 l_f / T = 0.205 m/s
REFERENCE_SPEED_M_S = 0.05
#: the longest time limit (or stall window) an argument may set (s of simulated time)
MAX_EPISODE_S = 3600.0
MAX_STALL_M = 10.0
#: the stall end's defaults: an episode whose last 10 s gained less than 0.1 m stops
STALL_WINDOW_S, STALL_DISTANCE_M = 10.0, 0.1


def course_time_limit_s(course: Course) -> float:
    """A course's time limit (simulated s): its distance from the start to the goal at
    :data:`REFERENCE_SPEED_M_S`, plus the start-up ramp, rounded up to ten seconds (slope1 80,
    slope2 110, flat 100: ``hunter_env.ENV_IDS``)."""
    to_go = float(course.arc_length(course.goal_x) - course.arc_length(START_X))
    seconds = to_go / REFERENCE_SPEED_M_S + GaitParams().start_ramp_s
    return 10.0 * math.ceil(seconds / 10.0)


def choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    """``value`` if it is one of ``allowed``, else ValueError naming the argument."""
    if value not in allowed:
        options = " or ".join(repr(a) for a in allowed)
        raise ValueError(f"{ARG} {name} must be {options}, got {value!r}")
    return value


def render_arguments(
    render_mode: str | None, width: Any, height: Any, modes: list[str]
) -> tuple[str | None, int, int]:
    """The env's rendering arguments, checked: (render_mode, width, height)."""
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"{ARG} render_mode must be None or one of {modes}, got {render_mode!r}")
    return render_mode, check.integer(ARG, "width", width), check.integer(ARG, "height", height)


@dataclass(frozen=True)
class EnvArguments:
    """What the env's arguments (but rendering) make: the simulation's config, the score, the
    base gait, the gait cycles per step, the reset noise, the domain randomization ranges, the
    modes of the observation, action and reward, the progress reward's weights and the episode
    limit."""

    course: Course
    config: SimConfig
    score: ScoreParams
    gait: GaitParams
    cycles_per_step: int
    reset_noise_scale: float
    friction_range: tuple[float, float] | None
    trunk_mass_scale_range: tuple[float, float] | None
    slope_jitter_deg: float
    observation_mode: str
    action_mode: str
    reward_mode: str
    reward: RewardParams
    #: env steps before truncation, or None: from the time limit at each reset
    episode_steps: int | None
    #: the episode's time limit (simulated s)
    time_limit_s: float
    #: the stall end: truncate when the last ``stall_window_s`` gained less than
    #: ``stall_distance_m`` along the course (window None: never)
    stall_window_s: float | None
    stall_distance_m: float
    pushes: tuple[PushSpec, ...]
    random_pushes: RandomPushes | None

    @classmethod
    def parse(cls, kwargs: Mapping[str, Any]) -> EnvArguments:
        """Check the arguments of ``HunterEnv.__init__`` (by name); ValueError on a bad one."""
        course = check.construct(ARG, "course", make_course, spec=kwargs["course"])
        if course.goal_x <= START_X:
            raise ValueError(
                f"{ARG} course: the course is too short; its goal (x = {course.goal_x:.2f} m) "
                f"is not ahead of the start (x = {START_X:.2f} m). A one-segment course must be "
                "longer than 1.3 m."
            )
        switches = ControlSwitches(
            **{name: check.boolean(ARG, name, kwargs[name]) for name in ControlSwitches.names()}
        )
        friction = check.number(ARG, "friction", kwargs["friction"], strict=True)
        contact = check.construct(ARG, "friction", ContactParams, friction=friction)
        score = check.construct(
            ARG, "score", ScoreParams, **{f.name: kwargs[f.name] for f in fields(ScoreParams)}
        )
        control_dt = kwargs["control_dt"]
        config = SimConfig(
            course=course,
            contact=contact,
            physics_dt=kwargs["physics_dt"],
            control_dt=control_dt,
            switches=switches,
        )
        check.construct(ARG, "physics_dt / control_dt", config.substeps)
        gait = check.construct(
            ARG, "damping_n_s_per_m", GaitParams, damping_n_s_per_m=kwargs["damping_n_s_per_m"]
        )
        cycles = check.integer(ARG, "cycles_per_step", kwargs["cycles_per_step"])
        if not clock.is_whole(gait.period_s, float(control_dt)):
            raise ValueError(
                f"{ARG} control_dt ({control_dt} s) must divide the gait "
                f"period ({gait.period_s} s) into whole control steps"
            )

        friction_range = check.positive_range(ARG, "friction_range", kwargs["friction_range"])
        for end in friction_range or ():
            check.construct(ARG, "friction_range", ContactParams, friction=end)
        jitter = check.number(ARG, "slope_jitter_deg", kwargs["slope_jitter_deg"])
        if jitter > 0 and not hasattr(course, "with_angles"):
            raise ValueError(
                f"{ARG} slope_jitter_deg applies to courses of segments (profile, cross_slope), "
                f"not to a {course.kind} course; its level is randomized by a range in its spec"
            )
        steepest = max((abs(s.angle_deg) for s in getattr(course, "segments", ())), default=0.0)
        if jitter > 0 and steepest + jitter > MAX_ANGLE_DEG:
            raise ValueError(
                f"{ARG} slope_jitter_deg: {jitter:g} deg on this course's steepest segment "
                f"({steepest:g} deg) passes the {MAX_ANGLE_DEG:g} deg limit"
            )
        return cls(
            course=course,
            config=config,
            score=score,
            gait=gait,
            cycles_per_step=cycles,
            reset_noise_scale=check.number(ARG, "reset_noise_scale", kwargs["reset_noise_scale"]),
            friction_range=friction_range,
            trunk_mass_scale_range=check.positive_range(
                ARG, "trunk_mass_scale_range", kwargs["trunk_mass_scale_range"]
            ),
            slope_jitter_deg=jitter,
            **cls._modes(kwargs),
            reward=RewardParams(**{f.name: kwargs[f.name] for f in fields(RewardParams)}),
            episode_steps=(
                None
                if kwargs["episode_steps"] is None
                else check.integer(ARG, "episode_steps", kwargs["episode_steps"])
            ),
            **cls._limits(kwargs, course),
            pushes=parse_pushes(kwargs["pushes"]),
            random_pushes=parse_random_pushes(kwargs["random_pushes"]),
        )

    @staticmethod
    def _limits(kwargs: Mapping[str, Any], course: Course) -> dict[str, Any]:
        """The time limit and the stall end, checked."""
        seconds = {"strict": True, "maximum": MAX_EPISODE_S, "unit": " s"}
        limit = kwargs["max_episode_s"]
        if limit is None:
            limit = course_time_limit_s(course)
        else:
            limit = check.number(ARG, "max_episode_s", limit, **seconds)
        window = kwargs["stall_window_s"]
        if window is not None:
            window = check.number(ARG, "stall_window_s", window, **seconds)
        distance = check.number(
            ARG, "stall_distance_m", kwargs["stall_distance_m"], maximum=MAX_STALL_M, unit=" m"
        )
        return {"time_limit_s": limit, "stall_window_s": window, "stall_distance_m": distance}

    @staticmethod
    def _modes(kwargs: Mapping[str, Any]) -> dict[str, str]:
        """The observation, action and reward modes, checked."""
        allowed = {
            "observation_mode": OBSERVATION_MODES,
            "action_mode": ACTION_MODES,
            "reward_mode": REWARD_MODES,
        }
        return {name: choice(name, kwargs[name], modes) for name, modes in allowed.items()}

    def draw_config(self, rng: np.random.Generator) -> SimConfig:
        """This episode's SimConfig: the base one, or a domain-randomized draw from ``rng``
        (:func:`hunter_env.interface.randomization.episode_config`)."""
        return episode_config(self.config, self.course, rng, **self.randomization())

    def randomization(self) -> dict[str, Any]:
        """The domain-randomization arguments, as
        :func:`hunter_env.interface.randomization.draw_randomization` takes them."""
        return {
            "friction_range": self.friction_range,
            "trunk_mass_scale_range": self.trunk_mass_scale_range,
            "slope_jitter_deg": self.slope_jitter_deg,
        }

    def control_steps(self, period_s: float) -> int:
        """Control steps per env step: ``cycles_per_step`` gait periods of ``period_s`` (a whole
        number of control periods: the default's is checked by :meth:`parse`, an option's
        rounded by :func:`hunter_env.interface.reset_options.episode_gait`)."""
        return self.cycles_per_step * clock.steps_in(period_s, float(self.config.control_dt))
