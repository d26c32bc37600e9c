"""The weight study's offline part: recorded episodes re-scored under a grid of Eq (4)'s weights,
no simulation.

Each episode is kept as what it measured (:class:`hunter_env.task.score.Measured`), whether it fell
and whether it reached the end; a weight combination is a
:class:`~hunter_env.task.score.ScoreParams` and an episode's terms under it are
``score_terms(read_episode(...))``, the very functions the env scores with, so the study and the env
cannot drift apart (a test re-scores a real episode to the env's S_t bit for bit).

A combination is judged by how its S_t ranks gaits by success: the Spearman rank correlation
between each genome's mean S_t over its courses and its success rate (the share of its courses
whose end it reached), and by each term's share of the summed S_t (:func:`judge`). The pick
(:func:`select`): the largest correlation; among the combinations within :data:`RHO_TOLERANCE`
of it, the one nearest the current defaults in log space (:func:`log_distance`) with every term's
share at least :data:`MIN_SHARE` (none: the nearest of them regardless of shares).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from hunter_env.task.score import Measured, ScoreParams, read_episode, score_terms
from hunter_env.task.trot import FALL_ANGLE_DEG

#: the grid: w = w1 = w2 (per deg), w3 = ratio w, alpha1 (m/s), alpha2 (s/m), v_floor (m/s)
W_GRID = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
W3_RATIOS = (0.3, 1.0, 3.0)
ALPHA1_GRID = (0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2)
ALPHA2_GRID = (0.0, 0.05, 0.15, 0.5, 1.5, 5.0)
V_FLOOR_GRID = (0.01, 0.03, 0.1)
#: the pick's rule (:func:`select`)
RHO_TOLERANCE = 0.005
MIN_SHARE = 0.10
#: the fields of a combination, as the grid's rows and the report name them
FIELDS = ("w1", "w2", "w3", "alpha1", "alpha2", "v_floor")
#: the terms whose shares of S_t are reported, in Eq (4)'s order
TERMS = ("S_theta", "S_vmin", "S_vmax")


@dataclass(frozen=True)
class Episode:
    """One recorded episode: its genome, what it measured, and how it ended."""

    genome: int
    measured: Measured
    fell: bool
    reached_end: bool


# -- statistics ----------------------------------------------------------------------------------
def average_ranks(values: Sequence[float]) -> np.ndarray:
    """Ranks 1..n of ``values``, ties given the mean of the ranks they span."""
    x = np.asarray(values, dtype=np.float64)
    ranks = np.empty(len(x))
    ranks[np.argsort(x, kind="stable")] = np.arange(1, len(x) + 1)
    _, group, counts = np.unique(x, return_inverse=True, return_counts=True)
    return np.bincount(group, ranks)[group] / counts[group]


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman's rank correlation (Pearson's of the average ranks); NaN if either is constant."""
    rx, ry = average_ranks(x), average_ranks(y)
    if len(rx) != len(ry):
        raise ValueError(f"spearman needs two sequences of one length, got {len(rx)}, {len(ry)}")
    if len(rx) < 2 or rx.std() == 0.0 or ry.std() == 0.0:
        return math.nan
    return float(np.corrcoef(rx, ry)[0, 1])


# -- re-scoring ----------------------------------------------------------------------------------
def rescore(episodes: Sequence[Episode], params: ScoreParams) -> np.ndarray:
    """Eq (4) of every episode under ``params``: rows S_theta, S_vmin, S_vmax, S_t."""
    out = np.empty((len(episodes), 4))
    for i, e in enumerate(episodes):
        reading = read_episode(e.measured, params, FALL_ANGLE_DEG if e.fell else None)
        terms = score_terms(reading, params)
        out[i] = terms["S_theta"], terms["S_vmin"], terms["S_vmax"], terms["S_t"]
    return out


class Genomes:
    """The genomes of a set of episodes: each episode's genome index and each genome's success
    rate (the share of its episodes that reached the end)."""

    def __init__(self, episodes: Sequence[Episode]) -> None:
        self.ids = sorted({e.genome for e in episodes})
        where = {g: i for i, g in enumerate(self.ids)}
        self.index = np.array([where[e.genome] for e in episodes], dtype=np.int64)
        self.count = np.bincount(self.index, minlength=len(self.ids))
        reached = [float(e.reached_end) for e in episodes]
        self.success = np.bincount(self.index, reached, len(self.ids)) / self.count

    def mean(self, per_episode: np.ndarray) -> np.ndarray:
        """Each genome's mean of a per-episode value."""
        return np.bincount(self.index, per_episode, len(self.ids)) / self.count


def judge(
    episodes: Sequence[Episode], genomes: Genomes, params: ScoreParams
) -> tuple[dict[str, Any], np.ndarray]:
    """A combination's row (its fields, ``rho``, ``share_<term>``) and the genomes' mean S_t."""
    terms = rescore(episodes, params)
    mean_s_t = genomes.mean(terms[:, 3])
    total = terms[:, 3].sum()
    row: dict[str, Any] = {k: getattr(params, k) for k in FIELDS}
    row["score_reading"] = params.score_reading
    row["rho"] = spearman(mean_s_t, genomes.success)
    for j, term in enumerate(TERMS):
        row[f"share_{term}"] = float(terms[:, j].sum() / total) if total > 0 else math.nan
    return row, mean_s_t


# -- the grid and the pick -----------------------------------------------------------------------
def grid(
    base: ScoreParams,
    ws: Iterable[float] = W_GRID,
    ratios: Iterable[float] = W3_RATIOS,
    alpha1s: Iterable[float] = ALPHA1_GRID,
    alpha2s: Iterable[float] = ALPHA2_GRID,
    v_floors: Iterable[float] = V_FLOOR_GRID,
) -> Iterator[ScoreParams]:
    """Every combination, as ``base`` (its reading) with w1 = w2 = w, w3 = ratio w; with
    alpha1 = 0 v_floor does not matter, so only the first v_floor is kept."""
    v_floors = tuple(v_floors)
    for w, ratio, a1, a2, vf in itertools.product(ws, ratios, alpha1s, alpha2s, v_floors):
        if a1 == 0.0 and vf != v_floors[0]:
            continue
        yield replace(base, w1=w, w2=w, w3=w * ratio, alpha1=a1, alpha2=a2, v_floor=vf)


def study(episodes: Sequence[Episode], combinations: Iterable[ScoreParams]) -> list[dict]:
    """The row of every combination (:func:`judge`)."""
    genomes = Genomes(episodes)
    return [judge(episodes, genomes, params)[0] for params in combinations]


def log_distance(row: dict[str, Any], reference: ScoreParams) -> float:
    """Euclidean distance of log10 of the fields from the reference's; a field that is 0 in one
    and not in the other is infinitely far."""
    total = 0.0
    for key in FIELDS:
        a, b = float(row[key]), float(getattr(reference, key))
        if a == b:
            continue
        if a <= 0.0 or b <= 0.0:
            return math.inf
        total += math.log10(a / b) ** 2
    return math.sqrt(total)


def shares_at_least(row: dict[str, Any], share: float) -> bool:
    return all(row[f"share_{t}"] >= share for t in TERMS)


def select(
    rows: Sequence[dict[str, Any]],
    reference: ScoreParams,
    tolerance: float = RHO_TOLERANCE,
    min_share: float = MIN_SHARE,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the pick, the row of largest correlation) by the module's rule; ties in distance go to
    the larger correlation, then to the earlier row (and among equal largest correlations the
    nearest is "the largest"). ValueError if no row has a correlation."""
    finite = [r for r in rows if math.isfinite(r["rho"])]
    if not finite:
        raise ValueError("no combination has a finite rank correlation (success never varies?)")
    order = {id(r): i for i, r in enumerate(finite)}

    def nearest(r: dict[str, Any]) -> tuple[float, float, int]:
        return log_distance(r, reference), -r["rho"], order[id(r)]

    top = max(r["rho"] for r in finite)
    best = min((r for r in finite if r["rho"] == top), key=nearest)
    near = [r for r in finite if r["rho"] >= top - tolerance]
    pool = [r for r in near if shares_at_least(r, min_share)] or near
    return min(pool, key=nearest), best


def params_of(row: dict[str, Any], base: ScoreParams) -> ScoreParams:
    """The ScoreParams of a grid row (``base``'s reading unless the row names one)."""
    fields = {k: float(row[k]) for k in FIELDS}
    return replace(base, **fields, score_reading=row.get("score_reading", base.score_reading))
