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
from hunter_env.interface.randomization import episode_config
from hunter_env.interface.rewards import RewardParams
from hunter_env.names import ACTION_MODES, OBSERVATION_MODES, REWARD_MODES
from hunter_env.sim.simulation import SimConfig
from hunter_env.task.score import ScoreParams
from hunter_env.task.trot import START_X
from hunter_env.world.model import ContactParams
from hunter_env.world.terrain import MAX_ANGLE_DEG, Course

ARG = check.ENV_ARGUMENT


def course_episode_steps(course: Course, cycles_per_step: int = 1) -> int:
    """A course's episode limit in env steps: about twice the gait cycles the default gait needs
    from the start to the goal at no slip (a cycle advances 2 l_f), plus the start-up ramp's
    cycles, rounded up to ten cycles, then to whole steps of ``cycles_per_step`` cycles
    (slope1 50, slope2 70, flat 60: ``hunter_env.ENV_IDS``)."""
    gait = GaitParams()
    to_go = float(course.arc_length(course.goal_x) - course.arc_length(START_X))
    cycles = 2.0 * to_go / (2.0 * gait.stride_m) + gait.start_ramp_s / gait.period_s
    return math.ceil(10 * math.ceil(cycles / 10.0) / cycles_per_step)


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
    episode_steps: int

    @classmethod
    def parse(cls, kwargs: Mapping[str, Any]) -> EnvArguments:
        """Check the arguments of ``HunterEnv.__init__`` (by name); ValueError on a bad one."""
        course = check.construct(ARG, "course", Course.from_spec, course=kwargs["course"])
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
        steepest = max(abs(s.angle_deg) for s in course.segments)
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
                course_episode_steps(course, cycles)
                if kwargs["episode_steps"] is None
                else check.integer(ARG, "episode_steps", kwargs["episode_steps"])
            ),
        )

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
