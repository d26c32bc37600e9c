"""The config's ``evaluation`` section: how a genome is scored (K scenarios: courses x
randomization x reset seeds, and how their fitnesses make one), and the env arguments a scenario
runs with. The scenarios themselves are :mod:`evolve.evaluation.scenarios`'."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field

from evolve.config.validation import Flag, Int, Model, Probability, validated

#: how the K fitnesses of a genome make its fitness
AGGREGATES = ("mean", "min", "quantile")
#: the most scenarios a stratified evaluation may have (evolve/evaluation/strata.py: the choice
#: costs K x 64 K distances)
MAX_STRATIFIED = 256


_NonNegative = Annotated[float, Field(strict=True, ge=0.0, allow_inf_nan=False)]
_Positive = Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)]


def _range(value: Any) -> list[float] | None:
    if value is None:
        return None
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or validated(_Positive, value[0]) is None
        or validated(_Positive, value[1]) is None
    ):
        raise ValueError("must be a pair [low, high] of numbers > 0")
    low, high = float(value[0]), float(value[1])
    if not low <= high:
        raise ValueError(f"low ({low:g}) must be <= high ({high:g})")
    return [low, high]


#: [low, high] with 0 < low <= high, or None
_PositiveRange = Annotated[list[float] | None, BeforeValidator(_range)]


class RandomizeConfig(Model):
    """Domain randomization per scenario: the env's own arguments (HunterEnv's docstring,
    "Arguments"), drawn by the env at each reset from the scenario's reset seed; None: off."""

    #: +- jitter on each sloped segment's angle (deg)
    slope_jitter_deg: _NonNegative | None = None
    #: [low, high] foot-ground friction
    friction_range: _PositiveRange = None
    #: [low, high] scale of the trunk's mass and inertia
    trunk_mass_scale_range: _PositiveRange = None
    #: +- uniform noise on the joints' reset position (rad) and velocity (rad/s)
    reset_noise_scale: _NonNegative | None = None

    def env_kwargs(self) -> dict[str, Any]:
        """The arguments set, as env keyword arguments."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class EvaluationConfig(Model):
    """How a genome is scored: on K scenarios (courses x randomization x reset seeds),
    aggregated into one fitness. The default, one episode of the env as configured, is the
    single-episode evaluation."""

    #: K, the episodes per genome
    scenarios: Int(1, 10_000) = 1
    #: course names (the env's ``course`` argument); scenario i runs courses[i % len(courses)];
    #: None: the env's own course
    courses: list[Annotated[str, Field(min_length=1)]] | None = Field(default=None, min_length=1)
    #: how the K fitnesses make one: mean, min, or the ``quantile`` below
    aggregate: Literal[AGGREGATES] = "mean"
    #: with aggregate quantile: which one, in [0, 1] (numpy's linear interpolation)
    quantile: Probability = 0.25
    randomize: RandomizeConfig = Field(default_factory=RandomizeConfig)
    #: choose the K reset seeds to cover (first sloped segment's angle, friction) of the
    #: randomization (evolve/evaluation/strata.py) instead of taking the first K of the seed stream
    stratify: Flag = False
    #: env arguments of each scenario's own (a course, a friction, pushes: one family of a hard
    #: world each); scenario i adds variants[i % len(variants)] to the run's env arguments and
    #: the randomization, so K a multiple of their count gives each the same share
    variants: list[dict[str, Any]] | None = Field(default=None, min_length=1, max_length=1000)


def scenario_kwargs(
    env_kwargs: Mapping[str, Any], randomize: Mapping[str, Any], course: str | None
) -> dict[str, Any]:
    """The env arguments of a scenario: the run's, the randomization, the course."""
    kwargs = {**env_kwargs, **randomize}
    if course is not None:
        kwargs["course"] = course
    return kwargs
