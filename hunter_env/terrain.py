"""Terrain courses: a course is a list of segments (length along the surface, angle).

The surface is a 2-D profile z(x) in the world x-z plane, extruded along y. Segment i starts
where segment i-1 ends, so the surface is continuous by construction; in MuJoCo each segment is
one box whose top face is exactly that segment (``hunter_env.model`` builds them).

Angles are in degrees at this user-facing edge (positive climbs in +x) and radians inside.
A flat lead-in behind x = 0 and a flat run-off after the last segment keep a robot that walks
backwards or past the end on the ground; they are not part of the course's length.

Named courses (paper, Fig 3):

- ``flat``: 6 m flat.
- ``slope1`` (Fig 3a): flat 1.5 m, 15 deg for 1.5 m, flat 2.0 m.
- ``slope2`` (Fig 3b): flat 1.5 m, 15 deg 1.0 m, -5 deg 1.0 m, 10 deg 1.0 m, flat 2.0 m.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence, Sized
from dataclasses import dataclass

import numpy as np

from hunter_env.control.jit import jit

MAX_ANGLE_DEG = 40.0
#: a course's segments at most (the paper's have 1 to 5; building the model takes about 0.1 ms
#: per segment, and much more beyond a few thousand)
MAX_SEGMENTS = 1000
#: a segment's length along the surface (m): from 1 mm (a box MuJoCo can build) to 100 m
SEGMENT_LENGTH_M = (1e-3, 100.0)
LEAD_IN_M = 1.0
RUN_OFF_M = 1.5
GOAL_ONTO_FINAL_M = 1.0

COURSES: dict[str, tuple[tuple[float, float], ...]] = {
    "flat": ((6.0, 0.0),),
    "slope1": ((1.5, 0.0), (1.5, 15.0), (2.0, 0.0)),
    "slope2": ((1.5, 0.0), (1.0, 15.0), (1.0, -5.0), (1.0, 10.0), (2.0, 0.0)),
}


# -- the surface queries made at the control rate, compiled (the episode loop, task.py) ----------
@jit
def _segment_of(xb, x):
    """Index i of the segment with xb[i] <= x < xb[i + 1], for xb[0] < x < xb[-1] (what
    ``bisect_right(xb, x) - 1`` gives on the strictly increasing breakpoints)."""
    i = 0
    while xb[i + 1] <= x:
        i += 1
    return i


@jit
def surface_height(xb, zb, x):
    """Surface height z (m) at world x of the profile through the breakpoints (xb, zb); flat
    beyond both ends."""
    if x <= 0.0:
        return zb[0]
    if x >= xb[-1]:
        return zb[-1]
    i = _segment_of(xb, x)
    return zb[i] + (x - xb[i]) * (zb[i + 1] - zb[i]) / (xb[i + 1] - xb[i])


@jit
def surface_distance(xb, sb, cos, x):
    """Distance along the surface (m) from the course start (x = 0) to world x, for breakpoints
    xb, their distances sb and the segments' cosines; one metre per metre beyond both ends."""
    if x <= 0.0:
        return x
    if x >= xb[-1]:
        return sb[-1] + (x - xb[-1])
    i = _segment_of(xb, x)
    return sb[i] + (x - xb[i]) / cos[i]


@dataclass(frozen=True)
class Segment:
    """One straight piece of the course: ``length_m`` along the surface, ``angle_deg`` uphill."""

    length_m: float
    angle_deg: float

    @property
    def angle_rad(self) -> float:
        return math.radians(self.angle_deg)


def validate_segments(segments: Iterable) -> tuple[Segment, ...]:
    """Turn ``[(length_m, angle_deg), ...]`` into Segments; ValueError naming the bad segment."""
    if isinstance(segments, (str, bytes)) or not isinstance(segments, Iterable):
        raise ValueError(
            f"course segments must be a list of (length_m, angle_deg), got {segments!r}"
        )
    out: list[Segment] = []
    for i, seg in enumerate(segments):
        if i == MAX_SEGMENTS:
            given = len(segments) if isinstance(segments, Sized) else "more"
            raise ValueError(f"a course has at most {MAX_SEGMENTS} segments; got {given}")
        if isinstance(seg, Segment):
            length, angle = seg.length_m, seg.angle_deg
        elif isinstance(seg, (str, bytes)):
            raise ValueError(f"course segment {i}: {seg!r} is not a pair (length_m, angle_deg)")
        else:
            try:
                length, angle = (float(v) for v in seg)
            except (TypeError, ValueError):
                raise ValueError(
                    f"course segment {i}: {seg!r} is not a pair (length_m, angle_deg)"
                ) from None
        low, high = SEGMENT_LENGTH_M
        if not low <= length <= high:  # NaN too
            raise ValueError(
                f"course segment {i}: length {length!r} m is not allowed; "
                f"a segment's length must be a number in [{low:g}, {high:g}] m"
            )
        if not math.isfinite(angle) or abs(angle) > MAX_ANGLE_DEG:
            raise ValueError(
                f"course segment {i}: angle {angle!r} deg is not allowed; "
                f"a segment's angle must lie within +-{MAX_ANGLE_DEG:g} deg"
            )
        out.append(Segment(length, angle))
    if not out:
        raise ValueError("a course needs at least one segment; got an empty list")
    return tuple(out)


class Course:
    """A terrain course: its segments, breakpoints, and surface queries at any world x."""

    def __init__(self, segments: Iterable, name: str = "custom") -> None:
        self.name = name
        self.segments = validate_segments(segments)
        xs, zs = [0.0], [0.0]
        for seg in self.segments:
            xs.append(xs[-1] + seg.length_m * math.cos(seg.angle_rad))
            zs.append(zs[-1] + seg.length_m * math.sin(seg.angle_rad))
        #: world x and z of the joins: segment i runs from breakpoint i to i+1
        self.x_breaks = np.asarray(xs)
        self.z_breaks = np.asarray(zs)
        self.s_breaks = np.concatenate(([0.0], np.cumsum([s.length_m for s in self.segments])))
        self._angles = np.asarray([s.angle_rad for s in self.segments])
        #: each segment's cosine, for :func:`surface_distance` (libm's, as math.cos gives)
        self.cosines = np.array([math.cos(a) for a in self._angles.tolist()])

    @classmethod
    def from_spec(cls, course: str | Sequence | Course) -> Course:
        """A named course (``flat``, ``slope1``, ``slope2``), a segment list, or a Course."""
        if isinstance(course, Course):
            return course
        if isinstance(course, str):
            if course not in COURSES:
                raise ValueError(
                    f"unknown course {course!r}; named courses are {sorted(COURSES)}, "
                    "or pass a list of (length_m, angle_deg) segments"
                )
            return cls(COURSES[course], name=course)
        return cls(course)

    # -- geometry ---------------------------------------------------------------------------
    @property
    def end_x(self) -> float:
        """World x of the end of the last segment."""
        return float(self.x_breaks[-1])

    @property
    def length_m(self) -> float:
        """Length of the course along its surface (lead-in and run-off excluded)."""
        return float(self.s_breaks[-1])

    @property
    def final_segment_start_x(self) -> float:
        return float(self.x_breaks[-2])

    @property
    def goal_x(self) -> float:
        """World x the trunk must pass to finish: 1 m onto the final segment (for a one-segment
        course, 1 m before its end)."""
        if len(self.segments) == 1:
            return self.end_x - GOAL_ONTO_FINAL_M
        return min(self.final_segment_start_x + GOAL_ONTO_FINAL_M, self.end_x)

    def segment_index(self, x: float) -> int:
        """Index of the segment under world x (-1 on the lead-in, len on the run-off)."""
        if x < 0.0:
            return -1
        return int(np.searchsorted(self.x_breaks, x, side="right")) - 1

    def height(self, x: float | np.ndarray) -> float | np.ndarray:
        """Surface height z (m) at world x; flat beyond both ends."""
        if isinstance(x, float):
            return self._height_scalar(x)
        return np.interp(x, self.x_breaks, self.z_breaks)

    def angle(self, x: float | np.ndarray) -> float | np.ndarray:
        """Surface angle (rad, positive uphill in +x) at world x; at a join, the next segment's."""
        idx = np.searchsorted(self.x_breaks, x, side="right") - 1
        inside = (idx >= 0) & (idx < len(self._angles))
        ang = np.where(inside, self._angles[np.clip(idx, 0, len(self._angles) - 1)], 0.0)
        return float(ang) if np.ndim(ang) == 0 else ang

    def arc_length(self, x: float | np.ndarray) -> float | np.ndarray:
        """Distance along the surface (m) from the course start (x = 0) to world x; beyond the
        ends (lead-in, run-off: flat) it continues at one metre per metre."""
        if isinstance(x, float):
            return self._arc_length_scalar(x)
        return np.interp(x, self.x_breaks, self.s_breaks) + (
            np.minimum(x, 0.0) + np.maximum(np.asarray(x) - self.end_x, 0.0)
        )

    def _arc_length_scalar(self, x: float) -> float:
        return surface_distance(self.x_breaks, self.s_breaks, self.cosines, x)

    def _height_scalar(self, x: float) -> float:
        return surface_height(self.x_breaks, self.z_breaks, x)

    def box_geoms(self, width_m: float = 4.0, thickness_m: float = 0.3) -> list[dict]:
        """Boxes whose top faces are the lead-in, the segments and the run-off.

        Each dict has ``name``, ``pos`` (box centre), ``size`` (half sizes) and ``angle_rad``
        (rotation about world y that tilts the box uphill). Adjacent top faces share their
        edge exactly, so there is no step or gap at a join.
        """
        pieces = [(-LEAD_IN_M, 0.0, 0.0, 0.0, LEAD_IN_M)]  # x0, z0, angle, s0, length
        for i, seg in enumerate(self.segments):
            pieces.append((self.x_breaks[i], self.z_breaks[i], seg.angle_rad, 0.0, seg.length_m))
        pieces.append((self.end_x, float(self.z_breaks[-1]), 0.0, 0.0, RUN_OFF_M))
        names = ["lead_in"] + [f"segment{i}" for i in range(len(self.segments))] + ["run_off"]
        boxes = []
        for name, (x0, z0, ang, _, length) in zip(names, pieces, strict=True):
            c, s = math.cos(ang), math.sin(ang)
            # centre of the top face, then half the thickness down along the face normal
            tx, tz = x0 + 0.5 * length * c, z0 + 0.5 * length * s
            nx, nz = -s, c
            boxes.append(
                {
                    "name": f"terrain_{name}",
                    "pos": (tx - 0.5 * thickness_m * nx, 0.0, tz - 0.5 * thickness_m * nz),
                    "size": (0.5 * length, 0.5 * width_m, 0.5 * thickness_m),
                    "angle_rad": ang,
                }
            )
        return boxes
