"""The env's constructor arguments, checked once: what was wrong and what is allowed, naming the
argument (``HunterEnv argument friction must be a finite number > 0, got 0.0``), the
per-episode draw of the domain randomization they switch on (also without an env, for a seed:
:func:`randomization_draw`), and the gait options of a reset
(``reset(options={"gait": {...}})``, names and bounds in :mod:`hunter_env.names`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle, seeding

from hunter_env import _validate as check
from hunter_env import clock
from hunter_env.control.gait import ControlSwitches, GaitParams
from hunter_env.model import ContactParams
from hunter_env.names import GAIT_OPTION_HIGH, GAIT_OPTION_LOW, GAIT_OPTION_NAMES
from hunter_env.score import ScoreParams
from hunter_env.simulation import SimConfig
from hunter_env.task import START_X
from hunter_env.terrain import MAX_ANGLE_DEG, Course

ARG = "HunterEnv argument"
OPTION = "HunterEnv reset option"
#: the keys ``reset(options=...)`` reads
OPTION_KEYS = ("gait",)


def _unit(name: str) -> str:
    return " s" if name.endswith("_s") else ""


def _bounds(name: str, low: float, high: float) -> str:
    return f"[{low:g}, {high:g}]{_unit(name)}"


#: (name, low, high) of each gait option, and what an error message says is allowed
_GAIT_OPTIONS = tuple(zip(GAIT_OPTION_NAMES, GAIT_OPTION_LOW, GAIT_OPTION_HIGH, strict=True))
_ALLOWED = "the gait options are " + ", ".join(f"{n} {_bounds(n, *b)}" for n, *b in _GAIT_OPTIONS)


def render_arguments(
    render_mode: str | None, width: Any, height: Any, modes: list[str]
) -> tuple[str | None, int, int]:
    """The env's rendering arguments, checked: (render_mode, width, height)."""
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"{ARG} render_mode must be None or one of {modes}, got {render_mode!r}")
    return render_mode, check.integer(ARG, "width", width), check.integer(ARG, "height", height)


class PicklesByArguments(EzPickle):
    """Pickling by arguments (``gymnasium.utils.EzPickle``): the copy is made again from the
    constructor's arguments (the MuJoCo objects are rebuilt), the seed generator and the spec
    come along. Call ``PicklesByArguments.__init__(self, **arguments)`` in ``__init__``."""

    def __getstate__(self) -> dict[str, Any]:
        return {
            **EzPickle.__getstate__(self),
            "spec": self.spec,
            "np_random": self._np_random,
            "np_random_seed": self._np_random_seed,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        EzPickle.__setstate__(self, state)
        self.spec = state["spec"]
        self._np_random, self._np_random_seed = state["np_random"], state["np_random_seed"]


@dataclass(frozen=True)
class EnvArguments:
    """What the env's arguments (but rendering) make: the simulation's config, the score, the
    base gait, the gait cycles per step, the reset noise and the domain randomization ranges."""

    course: Course
    config: SimConfig
    score: ScoreParams
    gait: GaitParams
    cycles_per_step: int
    reset_noise_scale: float
    friction_range: tuple[float, float] | None
    trunk_mass_scale_range: tuple[float, float] | None
    slope_jitter_deg: float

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
        )

    def draw_config(self, rng: np.random.Generator) -> SimConfig:
        """This episode's SimConfig: the base one, or a domain-randomized draw from ``rng``
        (:func:`draw_randomization`)."""
        cfg, draw = self.config, draw_randomization(rng, self.course, **self.randomization())
        if draw.friction is not None:
            cfg = replace(cfg, contact=replace(cfg.contact, friction=draw.friction))
        if draw.trunk_mass_scale is not None:
            cfg = replace(cfg, trunk_mass_scale=draw.trunk_mass_scale)
        if self.slope_jitter_deg > 0:
            segs = [
                (s.length_m, angle)
                for s, angle in zip(self.course.segments, draw.slope_angles_deg, strict=True)
            ]
            cfg = replace(cfg, course=Course(segs, name=f"{self.course.name}+jitter"))
        return cfg

    def randomization(self) -> dict[str, Any]:
        """The domain-randomization arguments, as :func:`draw_randomization` takes them."""
        return {
            "friction_range": self.friction_range,
            "trunk_mass_scale_range": self.trunk_mass_scale_range,
            "slope_jitter_deg": self.slope_jitter_deg,
        }

    def control_steps(self, period_s: float) -> int:
        """Control steps per env step: ``cycles_per_step`` gait periods of ``period_s`` (a whole
        number of control periods: the default's is checked by :meth:`parse`, an option's
        rounded by :meth:`episode_gait`)."""
        return self.cycles_per_step * clock.steps_in(period_s, float(self.config.control_dt))

    def episode_gait(self, options: Any) -> GaitParams:
        """The episode's base gait from ``reset``'s ``options``: the env's (``self.gait``) for
        None or without a "gait" key, else with the GaitParams fields of ``options["gait"]`` set
        (:data:`~hunter_env.names.GAIT_OPTION_NAMES`, each a finite number within its bounds;
        the period then rounded by :func:`hunter_env.clock.whole_period`). ValueError naming the
        key and what is allowed otherwise."""
        if options is None:
            return self.gait
        if not isinstance(options, Mapping):
            raise ValueError(
                f"HunterEnv reset options must be None or a mapping with the key(s) "
                f"{list(OPTION_KEYS)}, got {type(options).__name__} {options!r}"
            )
        unknown = sorted(map(repr, set(options) - set(OPTION_KEYS)))
        if unknown:
            raise ValueError(
                f"HunterEnv reset options: unknown key(s) {', '.join(unknown)}; "
                f"the keys are {list(OPTION_KEYS)}"
            )
        gait = options.get("gait")
        if gait is None:
            return self.gait
        if not isinstance(gait, Mapping):
            raise ValueError(
                f"{OPTION} gait must be a mapping {{name: number}}; {_ALLOWED}; "
                f"got {type(gait).__name__} {gait!r}"
            )
        unknown = sorted(map(repr, set(gait) - set(GAIT_OPTION_NAMES)))
        if unknown:
            raise ValueError(f"{OPTION} gait: unknown key(s) {', '.join(unknown)}; {_ALLOWED}")
        values = {}
        for name, low, high in _GAIT_OPTIONS:
            if name in gait:
                try:
                    values[name] = check.number(
                        OPTION, f"gait.{name}", gait[name], low, maximum=high, unit=_unit(name)
                    )
                except ValueError as err:
                    raise ValueError(f"{err}; {_ALLOWED}") from None
        if "period_s" in values:
            values["period_s"] = clock.whole_period(
                values["period_s"], float(self.config.control_dt)
            )
        return replace(self.gait, **values)


@dataclass(frozen=True)
class RandomizationDraw:
    """One reset's domain-randomization draw; None where that randomization is off."""

    friction: float | None
    trunk_mass_scale: float | None
    #: every segment's angle as the episode runs it (deg; the course's own without jitter)
    slope_angles_deg: tuple[float, ...]

    @property
    def first_slope_deg(self) -> float | None:
        """The first sloped (non-zero-angle) segment's angle (deg); None on a flat course."""
        return next((a for a in self.slope_angles_deg if a), None)


def draw_randomization(
    rng: np.random.Generator,
    course: Course,
    friction_range: tuple[float, float] | None = None,
    trunk_mass_scale_range: tuple[float, float] | None = None,
    slope_jitter_deg: float = 0.0,
) -> RandomizationDraw:
    """The reset's draws from ``rng``, in this order: friction, then the trunk-mass scale, then
    each sloped segment's angle (uniform in the ranges, +-``slope_jitter_deg``)."""
    friction = float(rng.uniform(*friction_range)) if friction_range else None
    scale = float(rng.uniform(*trunk_mass_scale_range)) if trunk_mass_scale_range else None
    j = slope_jitter_deg
    angles = tuple(
        (s.angle_deg + float(rng.uniform(-j, j)) if s.angle_deg else 0.0) if j > 0 else s.angle_deg
        for s in course.segments
    )
    return RandomizationDraw(friction, scale, angles)


def randomization_draw(
    seed: int,
    course: str | Sequence | Course = "slope1",
    *,
    friction_range: tuple[float, float] | None = None,
    trunk_mass_scale_range: tuple[float, float] | None = None,
    slope_jitter_deg: float = 0.0,
) -> RandomizationDraw:
    """What ``HunterEnv(course, friction_range=..., ...)`` draws at ``reset(seed=seed)``, without
    building anything (the env's ``np_random`` is Gymnasium's ``seeding.np_random(seed)``; the
    draws are the first it makes). A tuner chooses its scenarios by these (evolve/scenarios.py)."""
    rng, _ = seeding.np_random(int(seed))
    return draw_randomization(
        rng,
        Course.from_spec(course),
        tuple(friction_range) if friction_range else None,
        tuple(trunk_mass_scale_range) if trunk_mass_scale_range else None,
        float(slope_jitter_deg),
    )
