"""Stratified scenarios: K reset seeds, chosen from a pool of candidates, that cover the
randomization in (the first sloped segment's angle, the friction) instead of falling where K
random draws happen to.

The rule (deterministic; pure numpy on the candidates' draws, nothing simulated):

1. Each candidate seed's draw is read without building an env (the env's
   ``randomization_draw``, :mod:`evolve.config.envs`), giving a point (angle, friction); a
   coordinate the randomization leaves constant (no slope jitter, no friction range, a flat course)
   is the same for every candidate.
2. Each coordinate becomes the candidate's rank in the pool scaled to [0, 1]
   ((rank) / (P - 1), ties by pool order); a constant coordinate is 0.5 for all.
3. The targets are the cell midpoints of a grid in that rank (quantile) space: with both
   coordinates varying and K >= 2, 2 friction levels (quantiles 0.25, 0.75: slippery, grippy)
   times ceil(K / 2) angle levels (quantiles (i + 0.5) / ceil(K / 2)); with one varying, K levels
   of it; ordered angle by angle (shallow first), slippery before grippy, the first K taken (odd
   K: the steepest level keeps its slippery target). K = 4 over slope1 with +-5 deg and friction
   0.5-0.9: about (12.5 deg, 0.6), (12.5, 0.8), (17.5, 0.6), (17.5, 0.8), the steep and
   slippery corner where the default gait fails among them.
4. Target by target, in that order, the nearest candidate not yet chosen (Euclidean distance in
   rank space; a tie goes to the earlier candidate in the pool).

The pool is the first :data:`POOL_PER_SCENARIO` x K seeds of the run's tuning seed stream
(:func:`evolve.evaluation.scenarios.tuning_seeds`), so it and the choice follow from the run's seed
alone and are the same for every genome (common random numbers).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: candidates per stratified scenario: the pool is the first 64 K tuning seeds
POOL_PER_SCENARIO = 64
#: the friction quantiles of the grid's two levels (slippery, grippy)
FRICTION_LEVELS = 2


def ranks(values: Sequence[float | None]) -> np.ndarray:
    """Each value's rank among ``values`` scaled to [0, 1] (ties by order); all 0.5 when the
    values are all equal (or None: the coordinate is not randomized)."""
    n = len(values)
    if n == 0:
        return np.zeros(0)
    known = [v for v in values if v is not None]
    if len(known) < n or n == 1 or min(known) == max(known):
        return np.full(n, 0.5)
    order = np.argsort(np.asarray(values, dtype=np.float64), kind="stable")
    out = np.empty(n)
    out[order] = np.arange(n) / (n - 1)
    return out


def grid_targets(k: int, angle_varies: bool, friction_varies: bool) -> list[tuple[float, float]]:
    """The K (angle, friction) quantile targets of the rule (module docstring, step 3)."""
    if k < 1:
        raise ValueError("need at least one target")
    if angle_varies and friction_varies and k >= 2:
        n_friction = FRICTION_LEVELS
    elif friction_varies and not angle_varies:
        n_friction = k
    else:
        n_friction = 1
    n_angle = math.ceil(k / n_friction)
    grid = [
        ((i + 0.5) / n_angle, (j + 0.5) / n_friction)
        for i in range(n_angle)
        for j in range(n_friction)
    ]
    return grid[:k]


def choose(
    points: Sequence[tuple[float | None, float | None]], k: int, exclude: Sequence[int] = ()
) -> list[int]:
    """The pool indices of the K stratified candidates among ``points`` (angle, friction), in
    target order; candidates in ``exclude`` are never chosen (module docstring, steps 2-4)."""
    available = len(points) - len(set(exclude))
    if k > available:
        raise ValueError(f"cannot choose {k} of {available} candidates")
    angle = ranks([p[0] for p in points])
    friction = ranks([p[1] for p in points])
    xy = np.column_stack([angle, friction])
    varies = (bool(np.ptp(angle) > 0), bool(np.ptp(friction) > 0))
    taken = np.zeros(len(points), dtype=bool)
    taken[list(exclude)] = True
    chosen = []
    for target in grid_targets(k, *varies):
        distance = np.sum((xy - np.asarray(target)) ** 2, axis=1)
        distance[taken] = np.inf
        best = int(np.argmin(distance))  # the first of equal distances
        taken[best] = True
        chosen.append(best)
    return chosen
