"""The paper's kind of course: a 2-D profile of straight segments (length along the surface,
angle), extruded along y.

Segment i starts where segment i-1 ends, so the surface is continuous by construction; in MuJoCo
each segment is one box whose top face is exactly that segment (:meth:`Course.geoms
<hunter_env.world.ground.Course.geoms>`). Angles are in degrees at this user-facing edge
(positive climbs in +x) and radians inside.

Named courses (paper, Fig 3; :data:`PROFILES`):

- ``flat``: 6 m flat.
- ``slope1`` (Fig 3a): flat 1.5 m, 15 deg for 1.5 m, flat 2.0 m.
- ``slope2`` (Fig 3b): flat 1.5 m, 15 deg 1.0 m, -5 deg 1.0 m, 10 deg 1.0 m, flat 2.0 m.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hunter_env.world.ground import MAX_ANGLE_DEG, MAX_PIECES, Course, Piece

PROFILES: dict[str, tuple[tuple[float, float], ...]] = {
    "flat": ((6.0, 0.0),),
    "slope1": ((1.5, 0.0), (1.5, 15.0), (2.0, 0.0)),
    "slope2": ((1.5, 0.0), (1.0, 15.0), (1.0, -5.0), (1.0, 10.0), (2.0, 0.0)),
}
#: the shortest segment (m): a box MuJoCo can build (5e-324 m fails inside MuJoCo)
MIN_SEGMENT_M = 1e-3
#: the longest segment (m)
MAX_SEGMENT_M = 50.0


@dataclass(frozen=True)
class Segment:
    """One straight piece of the course: ``length_m`` along the surface, ``angle_deg`` uphill."""

    length_m: float
    angle_deg: float

    @property
    def angle_rad(self) -> float:
        return math.radians(self.angle_deg)


def _pair(i: int, seg, width: int = 2) -> tuple[float, ...]:
    """Segment ``i`` as ``width`` floats, or ValueError naming it."""
    what = "a pair (length_m, angle_deg)" if width == 2 else "(length_m, angle_deg, lateral_deg)"
    if isinstance(seg, (str, bytes)):
        raise ValueError(f"course segment {i}: {seg!r} is not {what}")
    try:
        values = tuple(float(v) for v in seg)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"course segment {i}: {seg!r} is not {what}") from None
    if len(values) != width:
        raise ValueError(f"course segment {i}: {seg!r} is not {what}")
    return values


def check_segment(i: int, length: float, angle: float) -> None:
    """ValueError naming segment ``i`` unless its length and angle are allowed."""
    if not MIN_SEGMENT_M <= length <= MAX_SEGMENT_M:  # NaN too
        raise ValueError(
            f"course segment {i}: length {length!r} m is not allowed; a segment's length must "
            f"be a number in [{MIN_SEGMENT_M:g}, {MAX_SEGMENT_M:g}] m"
        )
    if not math.isfinite(angle) or abs(angle) > MAX_ANGLE_DEG:
        raise ValueError(
            f"course segment {i}: angle {angle!r} deg is not allowed; "
            f"a segment's angle must lie within +-{MAX_ANGLE_DEG:g} deg"
        )


def validate_segments(segments: Iterable, width: int = 2) -> tuple[tuple[float, ...], ...]:
    """``[(length_m, angle_deg), ...]`` (``width`` 3: with a lateral angle, deg) checked, as
    tuples of floats; ValueError naming the bad segment, or the count if there are too many."""
    if isinstance(segments, (str, bytes)) or not isinstance(segments, Iterable):
        raise ValueError(
            f"course segments must be a list of (length_m, angle_deg), got {segments!r}"
        )
    out = []
    for i, seg in enumerate(segments):
        if i >= MAX_PIECES:
            raise ValueError(f"a course has at most {MAX_PIECES} segments")
        if isinstance(seg, Segment):
            seg = (seg.length_m, seg.angle_deg)
        values = _pair(i, seg, width)
        check_segment(i, values[0], values[1])
        out.append(values)
    if not out:
        raise ValueError("a course needs at least one segment; got an empty list")
    return tuple(out)


def profile_pieces(
    segments: Sequence[tuple[float, float]], tan_lateral: Sequence[float] | None = None
) -> list[Piece]:
    """The pieces of a continuous profile: segment i from where segment i - 1 ended, rising
    length sin(angle) over length cos(angle); with ``tan_lateral``, each its cross-slope."""
    pieces, x, z = [], 0.0, 0.0
    for i, (length, angle_deg) in enumerate(segments):
        a = math.radians(angle_deg)
        x1, z1 = x + length * math.cos(a), z + length * math.sin(a)
        t = 0.0 if tan_lateral is None else tan_lateral[i]
        pieces.append(Piece(x, x1, z, z1, length, t, math.cos(a), a))
        x, z = x1, z1
    return pieces


class ProfileCourse(Course):
    """A course of straight segments (length along the surface, angle uphill in deg)."""

    kind = "profile"

    def __init__(self, segments: Iterable, name: str = "custom") -> None:
        pairs = validate_segments(segments)
        #: the segments as given
        self.segments = tuple(Segment(length, angle) for length, angle in pairs)
        super().__init__(profile_pieces(pairs), name)
        #: world z of the joins (a continuous profile: break i is where segment i starts)
        self.z_breaks = np.concatenate(([self.pieces[0].z0], self.arrays.z_end))

    def spec(self) -> list[list[float]]:
        if self.name in PROFILES and PROFILES[self.name] == tuple(
            (s.length_m, s.angle_deg) for s in self.segments
        ):
            return self.name
        return [[s.length_m, s.angle_deg] for s in self.segments]

    @classmethod
    def named(cls, name: str) -> ProfileCourse:
        return cls(PROFILES[name], name=name)

    def with_angles(self, angles_deg: Sequence[float]) -> ProfileCourse:
        """The same segments at other angles (deg; the slope jitter of a reset)."""
        segments = [(s.length_m, a) for s, a in zip(self.segments, angles_deg, strict=True)]
        return ProfileCourse(segments, name=f"{self.name}+jitter")


def check_base(base: Any) -> tuple[tuple[float, float], ...]:
    """A base profile other kinds build on (a cross-slope, rough ground): a named one
    (:data:`PROFILES`) or a segment list; ValueError saying which are allowed."""
    if isinstance(base, str):
        if base not in PROFILES:
            raise ValueError(
                f"unknown base profile {base!r}; the named ones are {sorted(PROFILES)}, or give "
                "a list of (length_m, angle_deg) segments"
            )
        return PROFILES[base]
    return validate_segments(base)
