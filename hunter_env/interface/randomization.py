"""The env's domain randomization: one reset's draw (friction, trunk-mass scale, slope angles, then
the course's own levels and seeds) from the env's ``np_random`` and the episode's
:class:`~hunter_env.sim.simulation.SimConfig` made of it; the same draw without an env, for a seed
(:func:`randomization_draw`, what a tuner chooses its scenarios by)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from gymnasium.utils import seeding

from hunter_env.sim.simulation import SimConfig
from hunter_env.world.courses import make_course
from hunter_env.world.ground import Course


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
        for s in getattr(course, "segments", ())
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
    draws are the first it makes). A tuner chooses its scenarios by these
    (evolve/evaluation/scenarios.py)."""
    rng, _ = seeding.np_random(int(seed))
    return draw_randomization(
        rng,
        make_course(course),
        tuple(friction_range) if friction_range else None,
        tuple(trunk_mass_scale_range) if trunk_mass_scale_range else None,
        float(slope_jitter_deg),
    )


def episode_config(
    config: SimConfig,
    course: Course,
    rng: np.random.Generator,
    friction_range: tuple[float, float] | None = None,
    trunk_mass_scale_range: tuple[float, float] | None = None,
    slope_jitter_deg: float = 0.0,
) -> SimConfig:
    """The episode's SimConfig: ``config`` on ``course``, or with this reset's domain-randomized
    draw from ``rng`` (:func:`draw_randomization`), then the course's own draws (its levels
    given as ranges, an open seed: :meth:`~hunter_env.world.ground.Course.realize`)."""
    cfg = config
    draw = draw_randomization(rng, course, friction_range, trunk_mass_scale_range, slope_jitter_deg)
    if draw.friction is not None:
        cfg = replace(cfg, contact=replace(cfg.contact, friction=draw.friction))
    if draw.trunk_mass_scale is not None:
        cfg = replace(cfg, trunk_mass_scale=draw.trunk_mass_scale)
    if slope_jitter_deg > 0:
        course = course.with_angles(draw.slope_angles_deg)
    if course.random:
        course = course.realize(rng)
    if course is not config.course:
        cfg = replace(cfg, course=course)
    return cfg
