"""The ground: one interface for every kind of terrain (:class:`Course`), and the compiled queries
the task and the read-outs make of it at the control rate.

A course is a sequence of *pieces* along world x, each a straight stretch of ground between two
x positions with a height at each end (on the centre line y = 0; a piece may start higher or
lower than the last one ended: a step), a distance along the course per metre of x, and a
cross-slope (dz/dy). The paper's profile, cross-slopes and stairs are pieces only; rough ground
adds a heightfield grid over them. Each kind is one module of ``hunter_env/world/``
(:mod:`~hunter_env.world.profile`, :mod:`~hunter_env.world.cross_slope`,
:mod:`~hunter_env.world.stairs`, :mod:`~hunter_env.world.rough`); what they share is here:

- what the model builds: :meth:`Course.geoms`, plain descriptions of boxes, meshes and
  heightfields (:mod:`hunter_env.world.model` turns them into MuJoCo geoms);
- what the task reads (:class:`GroundArrays`, compiled): :func:`ground_height` (the surface
  under a point), :func:`ground_distance` (the distance along the course, the score's and the
  goal's measure) and :func:`ground_normal`;
- the course's frame: the start (x = 0) and the goal (1 m onto the final piece), a flat lead-in
  behind x = 0 and a run-off after the end, which keep a robot that walks backwards or past the
  end on the ground (not part of the course's length), and the corridor: the ground is
  :data:`GROUND_WIDTH_M` wide, so a robot that wanders sideways stands on ground until its trunk
  leaves the corridor, ``|y| > CORRIDOR_HALF_WIDTH_M``, which ends the episode as its own outcome
  (the task's LEFT_COURSE), never as a fall.

Angles are in degrees at the user-facing edges (course specs) and radians inside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from hunter_env.compiled.jit import jit

#: the steepest piece a course may have, along it and across it (deg)
MAX_ANGLE_DEG = 40.0
LEAD_IN_M = 1.0
RUN_OFF_M = 1.5
GOAL_ONTO_FINAL_M = 1.0
#: the ground's width (m), centred on y = 0: well beyond the corridor
GROUND_WIDTH_M = 12.0
#: the corridor's half width (m): the trunk centre beyond it has left the course (the strip the
#: paper's courses were built as)
CORRIDOR_HALF_WIDTH_M = 2.0
#: how deep the ground's solids reach below their top (m)
THICKNESS_M = 0.3
#: the most pieces a course may have (a 1000-segment course builds in about a second)
MAX_PIECES = 1000
#: the longest course (m of x, start to end)
MAX_LENGTH_M = 100.0


class GroundArrays(NamedTuple):
    """A course as the compiled queries read it (:attr:`Course.arrays`)."""

    #: world x of the pieces' ends (m), strictly increasing: piece i runs from i to i + 1
    x_breaks: np.ndarray
    #: the surface height on y = 0 at each piece's start and end (m)
    z_start: np.ndarray
    z_end: np.ndarray
    #: the distance along the course at each break (m), from x = 0
    s_breaks: np.ndarray
    #: each piece's metres of x per metre along the course (the cosine of its slope)
    cosines: np.ndarray
    #: each piece's cross-slope, dz/dy
    tan_lateral: np.ndarray
    #: a heightfield over the pieces: the surface height at its nodes (m), rows along y, columns
    #: along x (an empty (0, 0) array: none)
    grid: np.ndarray
    #: x and y of node (0, 0) and the spacing along x and y (m)
    grid_frame: np.ndarray


# -- the compiled queries -------------------------------------------------------------------------
@jit
def segment_of(xb, x):
    """Index i of the piece with xb[i] <= x < xb[i + 1], for xb[0] < x < xb[-1] (what
    ``bisect_right(xb, x) - 1`` gives on the strictly increasing breaks)."""
    i = 0
    while xb[i + 1] <= x:
        i += 1
    return i


@jit
def grid_height(grid, frame, x, y):
    """The heightfield's surface at (x, y), as MuJoCo triangulates a cell: the diagonal from node
    (r, c) to (r + 1, c + 1) splits it; NaN outside the grid."""
    u = (x - frame[0]) / frame[2]
    v = (y - frame[1]) / frame[3]
    rows, cols = grid.shape
    if not (0.0 <= u <= cols - 1 and 0.0 <= v <= rows - 1):
        return math.nan
    c = min(int(u), cols - 2)
    r = min(int(v), rows - 2)
    fu, fv = u - c, v - r
    z00 = grid[r, c]
    z11 = grid[r + 1, c + 1]
    if fu >= fv:
        return z00 + fu * (grid[r, c + 1] - z00) + fv * (z11 - grid[r, c + 1])
    return z00 + fv * (grid[r + 1, c] - z00) + fu * (z11 - grid[r + 1, c])


@jit
def ground_height(g, x, y):
    """The surface height (m) under world (x, y): the heightfield where it has one, else the
    piece under x (flat beyond both ends, at the first and last piece's cross-slope)."""
    if g.grid.size > 0:
        z = grid_height(g.grid, g.grid_frame, x, y)
        if z == z:  # not NaN: inside the grid
            return z
    xb = g.x_breaks
    if x <= 0.0:
        z, t = g.z_start[0], g.tan_lateral[0]
    elif x >= xb[-1]:
        z, t = g.z_end[-1], g.tan_lateral[-1]
    else:
        i = segment_of(xb, x)
        z = g.z_start[i] + (x - xb[i]) * (g.z_end[i] - g.z_start[i]) / (xb[i + 1] - xb[i])
        t = g.tan_lateral[i]
    if t != 0.0:
        z += t * y
    return z


@jit
def ground_distance(g, x):
    """The distance along the course (m) from its start (x = 0) to world x; one metre per
    metre beyond both ends."""
    xb = g.x_breaks
    if x <= 0.0:
        return x
    if x >= xb[-1]:
        return g.s_breaks[-1] + (x - xb[-1])
    i = segment_of(xb, x)
    return g.s_breaks[i] + (x - xb[i]) / g.cosines[i]


@jit
def ground_normal(g, x, y, out):
    """The surface's upward unit normal under world (x, y) into ``out`` (3): of the heightfield
    triangle, or of the piece (its slope and cross-slope)."""
    dzdx, dzdy = 0.0, 0.0
    done = False
    if g.grid.size > 0:
        frame, grid = g.grid_frame, g.grid
        u, v = (x - frame[0]) / frame[2], (y - frame[1]) / frame[3]
        rows, cols = grid.shape
        if 0.0 <= u <= cols - 1 and 0.0 <= v <= rows - 1:
            c, r = min(int(u), cols - 2), min(int(v), rows - 2)
            if u - c >= v - r:
                dzdx = (grid[r, c + 1] - grid[r, c]) / frame[2]
                dzdy = (grid[r + 1, c + 1] - grid[r, c + 1]) / frame[3]
            else:
                dzdx = (grid[r + 1, c + 1] - grid[r + 1, c]) / frame[2]
                dzdy = (grid[r + 1, c] - grid[r, c]) / frame[3]
            done = True
    if not done:
        xb = g.x_breaks
        if x <= 0.0:
            dzdy = g.tan_lateral[0]
        elif x >= xb[-1]:
            dzdy = g.tan_lateral[-1]
        else:
            i = segment_of(xb, x)
            dzdx = (g.z_end[i] - g.z_start[i]) / (xb[i + 1] - xb[i])
            dzdy = g.tan_lateral[i]
    n = math.sqrt(dzdx * dzdx + dzdy * dzdy + 1.0)
    out[0], out[1], out[2] = -dzdx / n, -dzdy / n, 1.0 / n


# -- pieces and the course -------------------------------------------------------------------------
@dataclass(frozen=True)
class Piece:
    """A straight stretch of ground: from world x ``x0`` to ``x1`` (m), its height on y = 0 at
    either end, its length along the course (m) and its cross-slope dz/dy."""

    x0: float
    x1: float
    z0: float
    z1: float
    length_m: float
    tan_lateral: float = 0.0
    #: the slope's cosine as the distance query divides by it (``math.cos`` of the piece's
    #: angle where it has one, so a profile's distances are those of its segments exactly)
    cosine: float = 1.0
    #: the slope along x (rad) where it is given exactly (a profile's segment angle), else None:
    #: the angle of the line between its ends
    angle_rad: float | None = None

    @property
    def slope_rad(self) -> float:
        """The piece's slope along x (rad, positive uphill)."""
        if self.angle_rad is not None:
            return self.angle_rad
        return math.atan2(self.z1 - self.z0, self.x1 - self.x0)


def box_geom(name: str, x0: float, z0: float, angle_rad: float, length_m: float) -> dict:
    """A box whose top face runs ``length_m`` from (x0, z0) at ``angle_rad`` uphill in +x, the
    ground's full width, :data:`THICKNESS_M` deep (its centre half the thickness under the top
    face's centre, along the face's normal)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    tx, tz = x0 + 0.5 * length_m * c, z0 + 0.5 * length_m * s
    nx, nz = -s, c
    return {
        "type": "box",
        "name": name,
        "pos": (tx - 0.5 * THICKNESS_M * nx, 0.0, tz - 0.5 * THICKNESS_M * nz),
        "size": (0.5 * length_m, 0.5 * GROUND_WIDTH_M, 0.5 * THICKNESS_M),
        "angle_rad": angle_rad,
    }


class Course:
    """A terrain course: its pieces (built by a kind's constructor), the compiled queries' arrays,
    the geoms the model builds, and the course's frame (start, goal, corridor).

    A kind subclasses it with its own constructor and ``kind``, and may override
    :meth:`geoms` (the default: one box per piece, plus the lead-in and run-off),
    :meth:`grid` (the default: none), :meth:`spec` and :meth:`realize` (a course with random
    levels draws them at each reset)."""

    kind: ClassVar[str] = "course"

    def __init__(self, pieces: Sequence[Piece], name: str) -> None:
        if not pieces:
            raise ValueError("a course needs at least one piece")
        if len(pieces) > MAX_PIECES:
            raise ValueError(
                f"a course has at most {MAX_PIECES} pieces (segments or steps), got {len(pieces)}"
            )
        self.name = name
        self.pieces = tuple(pieces)
        xb = [self.pieces[0].x0] + [p.x1 for p in self.pieces]
        s = [0.0]
        for p in self.pieces:
            s.append(s[-1] + p.length_m)
        if xb[-1] > MAX_LENGTH_M:
            raise ValueError(
                f"a course may run at most {MAX_LENGTH_M:g} m along x, this one runs {xb[-1]:.1f} m"
            )
        #: world x of the pieces' ends: piece i runs from break i to i + 1
        self.x_breaks = np.asarray(xb, dtype=np.float64)
        #: the distance along the course at each break (m)
        self.s_breaks = np.asarray(s, dtype=np.float64)
        #: each piece's cosine, for :func:`ground_distance`
        self.cosines = np.array([p.cosine for p in self.pieces], dtype=np.float64)
        grid, frame = self.grid()
        #: the arrays the compiled queries read
        self.arrays = GroundArrays(
            self.x_breaks,
            np.array([p.z0 for p in self.pieces], dtype=np.float64),
            np.array([p.z1 for p in self.pieces], dtype=np.float64),
            self.s_breaks,
            self.cosines,
            np.array([p.tan_lateral for p in self.pieces], dtype=np.float64),
            grid,
            frame,
        )

    # -- what a kind may override -----------------------------------------------------------------
    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """A heightfield over the pieces: its node heights and frame (:class:`GroundArrays`);
        none by default."""
        return np.zeros((0, 0)), np.zeros(4)

    def geoms(self) -> list[dict]:
        """The geoms the model builds for this ground: boxes whose top faces are the lead-in, the
        pieces and the run-off (:func:`box_geom`); adjacent faces of a continuous profile share
        their edge exactly."""
        first, last = self.pieces[0], self.pieces[-1]
        boxes = [box_geom("terrain_lead_in", -LEAD_IN_M, first.z0, 0.0, LEAD_IN_M)]
        for i, p in enumerate(self.pieces):
            boxes.append(box_geom(f"terrain_segment{i}", p.x0, p.z0, p.slope_rad, p.length_m))
        boxes.append(box_geom("terrain_run_off", last.x1, last.z1, 0.0, RUN_OFF_M))
        return boxes

    def spec(self) -> Any:
        """The course as ``make_course`` takes it back (JSON-able, canonical: the key of the
        compiled-model cache and what records list)."""
        raise NotImplementedError

    def realize(self, rng: np.random.Generator) -> Course:
        """The course of one episode: itself, or, where the spec gives a level as a range or
        leaves a seed open, one drawn from ``rng`` (at each reset)."""
        return self

    @property
    def random(self) -> bool:
        """Whether :meth:`realize` draws anything."""
        return False

    # -- the frame --------------------------------------------------------------------------------
    @property
    def end_x(self) -> float:
        """World x of the end of the last piece."""
        return float(self.x_breaks[-1])

    @property
    def length_m(self) -> float:
        """Length of the course along it (lead-in and run-off excluded)."""
        return float(self.s_breaks[-1])

    @property
    def final_segment_start_x(self) -> float:
        return float(self.x_breaks[-2])

    @property
    def goal_x(self) -> float:
        """World x the trunk must pass to finish: 1 m onto the final piece (for a one-piece
        course, 1 m before its end)."""
        if len(self.pieces) == 1:
            return self.end_x - GOAL_ONTO_FINAL_M
        return min(self.final_segment_start_x + GOAL_ONTO_FINAL_M, self.end_x)

    def segment_index(self, x: float) -> int:
        """Index of the piece under world x (-1 on the lead-in, len on the run-off)."""
        if x < 0.0:
            return -1
        return int(np.searchsorted(self.x_breaks, x, side="right")) - 1

    # -- queries from Python ----------------------------------------------------------------------
    def height(self, x: float | np.ndarray, y: float = 0.0) -> float | np.ndarray:
        """Surface height z (m) at world (x, y) (:func:`ground_height`; arrays of x element by
        element)."""
        if np.ndim(x) == 0:
            return float(ground_height(self.arrays, float(x), float(y)))
        return np.array([ground_height(self.arrays, float(v), float(y)) for v in np.ravel(x)])

    def arc_length(self, x: float | np.ndarray) -> float | np.ndarray:
        """Distance along the course (m) from its start (x = 0) to world x; beyond the ends (the
        lead-in, the run-off: flat) one metre per metre (:func:`ground_distance`)."""
        if np.ndim(x) == 0:
            return float(ground_distance(self.arrays, float(x)))
        return np.array([ground_distance(self.arrays, float(v)) for v in np.ravel(x)])

    def normal(self, x: float, y: float = 0.0) -> np.ndarray:
        """The surface's upward unit normal at world (x, y) (:func:`ground_normal`)."""
        out = np.zeros(3)
        ground_normal(self.arrays, float(x), float(y), out)
        return out

    def angle(self, x: float | np.ndarray) -> float | np.ndarray:
        """The piece's slope along x (rad, positive uphill in +x) at world x; at a join, the next
        piece's; 0 on the lead-in and run-off."""
        slopes = np.array([p.slope_rad for p in self.pieces])
        idx = np.searchsorted(self.x_breaks, x, side="right") - 1
        inside = (idx >= 0) & (idx < len(slopes))
        ang = np.where(inside, slopes[np.clip(idx, 0, len(slopes) - 1)], 0.0)
        return float(ang) if np.ndim(ang) == 0 else ang

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.spec()!r})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.spec() == self.spec()

    def __hash__(self) -> int:
        return hash(repr(self.spec()))


# -- levels: a number, or a range drawn at each reset ---------------------------------------------
def level(
    where: str, value: Any, low: float, high: float, unit: str
) -> float | tuple[float, float]:
    """A course level as given: a number in [low, high], or a [low, high] range of such numbers
    (drawn at each reset); ValueError naming ``where`` and what is allowed."""
    allowed = f"a number in [{low:g}, {high:g}] {unit} or a [low, high] range of such numbers"

    def number(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(f"{where} must be {allowed}, got {value!r}")
        f = float(v)
        if not (math.isfinite(f) and low <= f <= high):
            raise ValueError(f"{where} must be {allowed}, got {value!r}")
        return f

    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ValueError(f"{where} must be {allowed}, got {value!r}")
        a, b = number(value[0]), number(value[1])
        if a > b:
            raise ValueError(f"{where}: the range's low {a:g} is above its high {b:g}")
        return (a, b)
    return number(value)


def draw_level(value: float | tuple[float, float], rng: np.random.Generator) -> float:
    """A level for one episode: the number itself, or a uniform draw from the range."""
    return float(rng.uniform(*value)) if isinstance(value, tuple) else float(value)
