"""Scenarios: the episodes a genome is scored on, and how their fitnesses make one.

A scenario is one episode's setting: the env (its id, keyword arguments and time limit, with the
scenario's course and the domain randomization of ``evaluation.randomize``) and the reset seed
from which the env draws the randomization. A run's config section ``evaluation`` (schema:
:class:`evolve.config.evaluation.EvaluationConfig`) gives K scenarios; every genome of the run is
scored on the same K (common random numbers), and its fitness is their ``mean``, ``min`` or a
``quantile`` (:func:`aggregate`).

The reset seeds, all derived from a seed by :func:`evolve.config.genome.derive_seed`:

- tuning, scenario i of a run with seed s: ``derive_seed(s, "evaluation")`` for i = 0 (the one
  reset seed of a run before scenarios existed, so that K = 1 is that run), and
  ``derive_seed(s, f"evaluation/{i}")`` for i >= 1; all in [0, 2**32) (:data:`TUNING_SEEDS`).
  A larger K keeps the scenarios of a smaller one and adds to them.
- stratified tuning (``evaluation.stratify: true``): K of the first 64 K tuning seeds above,
  chosen by their randomization draws to cover (the first sloped segment's angle, the
  friction) (:mod:`evolve.evaluation.strata` states the rule); scenario i's seed is the one chosen
  for the i-th target of its course.
- held out (``evolve evaluate --seed S``): episode j of every course
  ``2**32 + (derive_seed(S, "held-out") + j) mod 2**32``, in [2**32, 2**33)
  (:data:`HELD_OUT_SEEDS`): never a tuning seed, whatever either seed is, and the N seeds of one
  evaluation are distinct.

The outcome of an episode (:func:`outcome`): ``reached_end`` (info ``is_success``), ``fell``,
``left_course`` (the trunk left the course's corridor sideways), ``stalled`` (truncated: it had
stopped getting anywhere), ``time_limit`` (truncated at the limit), ``unstable``
(``sim_unstable``) or ``failed`` (an exception, a non-finite fitness, a lost worker).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from evolve.config.envs import configured_course, env_info, episode_limit, own_course
from evolve.config.evaluation import AGGREGATES, scenario_kwargs
from evolve.config.genome import derive_seed
from evolve.evaluation import strata

#: the tuning reset seeds lie in [low, high); the held-out ones in the next 2**32 integers
TUNING_SEEDS = (0, 2**32)
HELD_OUT_SEEDS = (2**32, 2**33)
#: the randomization of ``evolve evaluate`` when the run had none: every sloped segment's angle
#: +-5 deg, friction 0.5-0.9, trunk mass x0.9-1.1, joint reset noise 0.02
DEFAULT_HELD_OUT_RANDOMIZE = {
    "slope_jitter_deg": 5.0,
    "friction_range": [0.5, 0.9],
    "trunk_mass_scale_range": [0.9, 1.1],
    "reset_noise_scale": 0.02,
}
#: an episode's outcome, as :func:`outcome` names it
OUTCOMES = ("reached_end", "fell", "left_course", "stalled", "time_limit", "unstable", "failed")


# -- scenarios -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """One episode's setting (an :class:`evolve.evaluation.workers.EnvSpec`: a worker builds its
    env)."""

    env_id: str
    env_kwargs: Mapping[str, Any] = field(hash=False)
    max_episode_steps: int | None
    reset_seed: int
    #: the course's name, for reports (None: unknown, the env's own)
    course: str | None = None
    #: a stratified scenario's draw, (name, value) pairs: first_slope_deg, friction
    draw: tuple[tuple[str, float | None], ...] = ()


def tuning_seeds(seed: int, k: int) -> list[int]:
    """The reset seeds of a run's K scenarios (module docstring)."""
    return [derive_seed(seed, "evaluation" if i == 0 else f"evaluation/{i}") for i in range(k)]


def held_out_seeds(seed: int, n: int) -> list[int]:
    """N distinct held-out reset seeds in [2**32, 2**33) (module docstring)."""
    start = derive_seed(seed, "held-out")
    span = HELD_OUT_SEEDS[1] - HELD_OUT_SEEDS[0]
    return [HELD_OUT_SEEDS[0] + (start + j) % span for j in range(n)]


def make_scenarios(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    max_episode_steps: int | None,
    randomize: Mapping[str, Any],
    courses: Sequence[str | None],
    seeds: Sequence[int],
) -> tuple[Scenario, ...]:
    """Scenario i: ``courses[i % len(courses)]`` (None: the env's own) with ``seeds[i]``."""
    out = []
    for i, seed in enumerate(seeds):
        course = courses[i % len(courses)]
        out.append(
            Scenario(
                env_id,
                scenario_kwargs(env_kwargs, randomize, course),
                episode_limit(env_id, course, max_episode_steps),
                int(seed),
                course if course is not None else own_course(env_id, env_kwargs),
            )
        )
    return tuple(out)


def tuning_scenarios(config) -> tuple[Scenario, ...]:
    """The K scenarios of a run (a :class:`evolve.config.schema.RunConfig`). With K = 1, no courses
    and no randomization: the env as configured with ``derive_seed(seed, "evaluation")``."""
    ev = config.evaluation
    if ev.variants:
        return variant_scenarios(config)
    courses = ev.courses or [None]
    if not ev.stratify:
        seeds = tuning_seeds(config.seed, ev.scenarios)
        draws: list[tuple] = [()] * ev.scenarios
    else:
        seeds, draws = stratified_seeds(config, courses)
    scenarios = make_scenarios(
        config.env.id,
        dict(config.env.kwargs),
        config.env.max_episode_steps,
        ev.randomize.env_kwargs(),
        courses,
        seeds,
    )
    return tuple(replace(sc, draw=d) for sc, d in zip(scenarios, draws, strict=True))


def variant_label(variant: Mapping[str, Any], j: int) -> str:
    """A variant scenario's name for reports: its course's name if it names one, else
    ``variant J``."""
    course = variant.get("course")
    return course if isinstance(course, str) else f"variant {j}"


def variant_scenarios(config) -> tuple[Scenario, ...]:
    """The K scenarios of a run with ``evaluation.variants``: scenario i adds variant
    ``i % len(variants)`` to the run's env arguments and randomization, with tuning seed i."""
    ev = config.evaluation
    base = scenario_kwargs(dict(config.env.kwargs), ev.randomize.env_kwargs(), None)
    out = []
    for i, seed in enumerate(tuning_seeds(config.seed, ev.scenarios)):
        j = i % len(ev.variants)
        variant = ev.variants[j]
        course = variant.get("course")
        limit = episode_limit(config.env.id, course, config.env.max_episode_steps)
        label = variant_label(variant, j)
        out.append(Scenario(config.env.id, {**base, **variant}, limit, int(seed), label))
    return tuple(out)


#: the randomization arguments that a ``randomization_draw`` takes (the reset noise is no draw)
DRAW_ARGUMENTS = ("slope_jitter_deg", "friction_range", "trunk_mass_scale_range")


def stratified_seeds(config, courses: Sequence[str | None]) -> tuple[list[int], list[tuple]]:
    """The K reset seeds of a stratified run and their draws (evolve/evaluation/strata.py):
    scenario i runs ``courses[i % len(courses)]``; each course's scenarios get the candidates
    chosen for its targets, from the pool less those that earlier courses took."""
    ev, env_kwargs = config.evaluation, dict(config.env.kwargs)
    draw = env_info(config.env.id).randomization_draw
    dr = {k: v for k, v in ev.randomize.env_kwargs().items() if k in DRAW_ARGUMENTS}
    pool = tuning_seeds(config.seed, strata.POOL_PER_SCENARIO * ev.scenarios)
    seeds: list[int] = [0] * ev.scenarios
    draws: list[tuple] = [()] * ev.scenarios
    taken: list[int] = []
    for c, course in enumerate(courses):
        slots = list(range(c, ev.scenarios, len(courses)))
        if not slots:
            continue
        where = course if course is not None else configured_course(config.env.id, env_kwargs)
        args = {**dr, **({"course": where} if where is not None else {})}
        points = [_point(draw(seed, **args)) for seed in pool]
        chosen = strata.choose(points, len(slots), exclude=taken)
        taken += chosen
        for slot, index in zip(slots, chosen, strict=True):
            seeds[slot] = pool[index]
            draws[slot] = (("first_slope_deg", points[index][0]), ("friction", points[index][1]))
    return seeds, draws


def _point(draw: Any) -> tuple[float | None, float | None]:
    """(first sloped segment's angle, friction) of a randomization draw."""
    angle, friction = draw.first_slope_deg, draw.friction
    return (
        None if angle is None else float(angle),
        None if friction is None else float(friction),
    )


# -- aggregation and outcomes ---------------------------------------------------------------------
def aggregate(values: Sequence[float], how: str = "mean", quantile: float = 0.25) -> float:
    """One fitness from a genome's K: their mean, minimum or ``quantile`` (numpy's linear
    interpolation between order statistics). One value is itself, exactly."""
    if not values:
        raise ValueError("no values to aggregate")
    if len(values) == 1:
        return float(values[0])
    if how == "mean":
        return float(np.mean(values))
    if how == "min":
        return float(min(values))
    if how == "quantile":
        return float(np.quantile(np.asarray(values, dtype=np.float64), quantile))
    raise ValueError(f"unknown aggregate {how!r}; allowed: {', '.join(AGGREGATES)}")


def outcome(status: str, score: Mapping[str, Any]) -> str:
    """What happened in an episode (:data:`OUTCOMES`), from its status and score breakdown."""
    if status == "unstable":
        return "unstable"
    if status != "ok":
        return "failed"
    for key, name in (
        ("is_success", "reached_end"),
        ("fell", "fell"),
        ("left_course", "left_course"),
        ("stalled", "stalled"),
    ):
        if score.get(key):
            return name
    return "time_limit"


def outcome_counts(records: Iterable[Mapping[str, Any]]) -> tuple[int, int]:
    """(reached the end, fell) among per-scenario records (each with an ``outcome``)."""
    outcomes = [r.get("outcome") for r in records]
    return outcomes.count("reached_end"), outcomes.count("fell")


def mean_breakdown(scores: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The score breakdown of K episodes: each number's mean, each flag's share (0..1), over the
    episodes that report it; the keys in the first report's order, names (strings) left out."""
    keys = list(dict.fromkeys(k for s in scores for k in s))
    out: dict[str, Any] = {}
    for key in keys:
        values = [s[key] for s in scores if key in s and not isinstance(s[key], str)]
        values = [float(v) for v in values if v is not None]
        if values and all(np.isfinite(values)):
            out[key] = float(np.mean(values))
    return out
