"""The frontier benchmark's rules: the families of levels, their scenarios, the adaptive ladders,
the Wilson interval and the frontier of a gait (``evolve frontier`` runs them:
:mod:`evolve.commands.frontier`).

A family is one way the world gets harder (steeper, slipperier, heavier, a higher step, a
cross-slope, a harder push, rougher ground), as a ladder of levels from easy to hard. At each
level a gait runs the same N held-out episodes as every other gait (the same reset seeds, drawn
from :data:`FRONTIER_SEEDS`, a range no tuning scenario and no ``evolve evaluate`` variant uses;
the same seeds at every level), with reset noise and the family's other factors randomized
mildly (:data:`MILD`: friction 0.55-0.65, trunk mass x0.95-1.05, joint noise 0.02; a family's own
factor is its level, never randomized). An episode succeeds when it reaches the end of its
course.

A gait's ladder in a family climbs level by level and stops after two consecutive levels below
:data:`STOP_BELOW` (50 %): the levels beyond are not run (``n`` 0). Its frontier is the hardest
level whose success rate is at least :data:`FRONTIER_RATE` (90 %), or None; each rate comes with
its Wilson 95 % interval (:func:`wilson`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from evolve.config.genome import derive_seed
from evolve.evaluation.scenarios import OUTCOMES

#: the frontier's reset seeds: [2**33, 2**34), beyond the tuning seeds [0, 2**32) and
#: ``evolve evaluate``'s [2**32, 2**33) (evolve/evaluation/scenarios.py)
FRONTIER_SEEDS = (2**33, 2**34)
#: a ladder stops after two consecutive levels below this success rate
STOP_BELOW = 0.5
#: the frontier: the hardest level with a success rate of at least this
FRONTIER_RATE = 0.9
#: the Wilson interval's z (95 %)
Z95 = 1.959963984540054
#: the mild randomization of every family's episodes, less the family's own factor
MILD = {
    "reset_noise_scale": 0.02,
    "friction_range": [0.55, 0.65],
    "trunk_mass_scale_range": [0.95, 1.05],
}
#: the env of every family (its course argument set per level)
ENV_ID = "HunterSlope-v1"


def slope1_shape(angle_deg: float) -> list[list[float]]:
    """Slope 1's profile with another slope angle: flat 1.5 m, ``angle_deg`` for 1.5 m, flat 2 m."""
    return [[1.5, 0.0], [1.5, float(angle_deg)], [2.0, 0.0]]


@dataclass(frozen=True)
class Family:
    """A ladder of levels (easiest first) and the env arguments of each level's episodes:
    ``kwargs(level, episode)`` on top of :data:`MILD` less ``own`` (the mild randomizations the
    level replaces)."""

    name: str
    unit: str
    levels: tuple[float, ...]
    kwargs: Callable[[float, int], dict[str, Any]] = field(repr=False, compare=False)
    own: tuple[str, ...] = ()
    describe: str = ""

    def env_kwargs(self, level: float, episode: int) -> dict[str, Any]:
        """The env arguments of one episode at ``level``."""
        mild = {k: v for k, v in MILD.items() if k not in self.own}
        return {**mild, **self.kwargs(level, episode)}


def _push(level: float, episode: int) -> dict[str, Any]:
    side = 90.0 if episode % 2 == 0 else -90.0  # left and right in turn
    push = {
        "impulse_n_s": float(level),
        "direction_deg": side,
        "duration_ms": 100.0,
        "cycle": 3,
        "phase": [0.0, 1.0],
    }
    return {"course": "flat", "pushes": [push] if level > 0 else None}


def _cross_slope(name: str, base: str, describe: str) -> Family:
    """A cross-slope family: ``base`` (a named profile) tilted sideways by 0-20 deg."""
    return Family(
        name,
        "deg",
        (0.0, 2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0),
        lambda a, _: {"course": {"kind": "cross_slope", "lateral_deg": a, "base": base}},
        describe=describe,
    )


#: the default families, in the order they are reported
FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "slope_up",
            "deg",
            (10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0, 27.5, 30.0),
            lambda a, _: {"course": slope1_shape(a)},
            describe="slope 1's shape, its slope at the level",
        ),
        Family(
            "slope_down",
            "deg",
            (-10.0, -15.0, -20.0, -25.0, -30.0, -35.0, -40.0),
            lambda a, _: {"course": slope1_shape(a)},
            describe="slope 1's shape, downhill at the level",
        ),
        Family(
            "friction",
            "mu",
            (0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.3, 0.25),
            lambda mu, _: {"course": "slope1", "friction": float(mu)},
            own=("friction_range",),
            describe="slope 1 (15 deg), the foot-ground friction at the level",
        ),
        Family(
            "payload",
            "x",
            (1.0, 1.2, 1.4, 1.6, 1.8, 2.0),
            lambda s, _: {"course": "slope1", "trunk_mass_scale_range": [float(s), float(s)]},
            own=("trunk_mass_scale_range",),
            describe="slope 1, the trunk's mass and inertia times the level",
        ),
        Family(
            "step",
            "cm",
            (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0),
            lambda h, _: {"course": {"kind": "stairs", "rise_m": h / 100.0, "count": 1}},
            describe="a single step up of the level, 1.5 m after the start",
        ),
        _cross_slope(
            "cross_slope",
            "flat",
            "flat ground tilted sideways (rising to the robot's left) by the level",
        ),
        _cross_slope("cross_slope_slope1", "slope1", "slope 1 tilted sideways by the level"),
        Family(
            "push",
            "N s",
            (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0),
            _push,
            describe="flat ground; a lateral push of the level over 100 ms at a random phase of "
            "the fourth gait cycle (on the run-up), to the left and right in turn",
        ),
        Family(
            "rough",
            "cm",
            (0.0, 1.0, 2.0, 3.0, 4.0, 5.0),
            lambda h, _: {"course": {"kind": "rough", "amplitude_m": h / 100.0, "base": "flat"}},
            describe="flat ground with bumps up to the level (a new pattern per episode)",
        ),
        Family(
            "combined",
            "",
            (1.0,),
            lambda _, __: {
                "course": slope1_shape(20.0),
                "friction": 0.5,
                "trunk_mass_scale_range": [1.2, 1.2],
            },
            own=("friction_range", "trunk_mass_scale_range"),
            describe="slope 1's shape at 20 deg, friction 0.5, trunk mass x1.2",
        ),
    )
}


def with_levels(family: Family, levels: Sequence[float]) -> Family:
    """``family`` on other levels (easiest first)."""
    return Family(
        family.name, family.unit, tuple(levels), family.kwargs, family.own, family.describe
    )


def quick(family: Family) -> Family:
    """The family for a quick check: its easiest and its middle level."""
    levels = family.levels
    return with_levels(family, sorted({levels[0], levels[len(levels) // 2]}, key=levels.index))


def frontier_seeds(seed: int, n: int) -> list[int]:
    """N distinct reset seeds in :data:`FRONTIER_SEEDS`, derived from ``seed``."""
    start = derive_seed(seed, "frontier")
    span = FRONTIER_SEEDS[1] - FRONTIER_SEEDS[0]
    return [FRONTIER_SEEDS[0] + (start + j) % span for j in range(n)]


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a success rate (successes of n): its low and high end; (0, 1)
    for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)  # exact at the ends
    return low, high


@dataclass
class Ladder:
    """One gait's ladder in one family: the episodes run at each level so far."""

    family: Family
    #: episodes run per level (0: not run)
    n: list[int] = field(default_factory=list)
    #: every outcome's count per level (evolve/evaluation/scenarios.py's OUTCOMES)
    outcomes: dict[str, list[int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        k = len(self.family.levels)
        self.n = [0] * k
        self.outcomes = {name: [0] * k for name in OUTCOMES}

    @property
    def reached(self) -> list[int]:
        """Episodes that reached the end, per level."""
        return self.outcomes["reached_end"]

    @property
    def fell(self) -> list[int]:
        """Episodes that fell, per level."""
        return self.outcomes["fell"]

    @property
    def done(self) -> int:
        """Levels run so far."""
        return sum(1 for n in self.n if n)

    @property
    def stopped(self) -> bool:
        """Every level run, or the last two run below :data:`STOP_BELOW`."""
        if self.done == len(self.family.levels):
            return True
        rates = [r / n for r, n in zip(self.reached, self.n, strict=True) if n]
        return len(rates) >= 2 and rates[-1] < STOP_BELOW and rates[-2] < STOP_BELOW

    def next_level(self) -> int | None:
        """The index of the level to run next, or None when the ladder has stopped."""
        return None if self.stopped else self.done

    def record(self, level: int, outcomes: Sequence[str]) -> None:
        """A level's episodes, by outcome (evolve/evaluation/scenarios.py's names)."""
        self.n[level] = len(outcomes)
        for name in self.outcomes:
            self.outcomes[name][level] = sum(o == name for o in outcomes)

    def frontier(self) -> float | None:
        """The hardest level whose success rate is at least :data:`FRONTIER_RATE`."""
        passed = [
            level
            for level, r, n in zip(self.family.levels, self.reached, self.n, strict=True)
            if n and r / n >= FRONTIER_RATE
        ]
        return passed[-1] if passed else None

    def result(self) -> dict[str, Any]:
        """frontier.json's record of the ladder."""
        intervals = [list(wilson(r, n)) for r, n in zip(self.reached, self.n, strict=True)]
        return {
            "n": list(self.n),
            "reached": list(self.reached),
            "fell": list(self.fell),
            "outcomes": {name: list(counts) for name, counts in self.outcomes.items()},
            "wilson95": intervals,
            "frontier": self.frontier(),
        }


def level_label(unit: str, level: float, single: str = "") -> str:
    """A level as the tables write it: "17.5 deg", "mu 0.4", "x1.2", "24 N s"; a family of one
    level (no unit): ``single``."""
    if unit == "mu":
        return f"mu {level:g}"
    if unit == "x":
        return f"x{level:g}"
    if not unit:
        return single
    return f"{level:g} {unit}"


def scenario_kwargs(
    family: Family, level: float, episode: int, base: Mapping[str, Any]
) -> dict[str, Any]:
    """A gait's env arguments at one episode of a level: ``base`` (its run's, less its course and
    randomization), then the family's."""
    return {**base, **family.env_kwargs(level, episode)}
