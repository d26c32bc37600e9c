"""Cross-slopes: a profile whose segments also tilt sideways, ground a robot walks along a hill on.

Each segment has a lateral angle phi (deg, positive: the ground rises toward +y, the robot's
left): its surface is the plane z = z(x) + tan(phi) y, so two segments with the same lateral angle
meet along the line x = x_join exactly, as the profile's boxes do. A tilted segment is a convex
mesh (its top face a parallelogram in that plane, its sides vertical), a level one the
profile's box; the lead-in and the run-off take the first and last segment's tilt. The robot
starts standing on the tilted ground (the task rolls its home pose onto it).

Specs (:func:`hunter_env.world.courses.make_course`)::

    {"kind": "cross_slope", "lateral_deg": 10, "base": "slope1"}   # every segment tilted 10 deg
    {"kind": "cross_slope", "lateral_deg": [5, 15], "base": "flat"}  # drawn at each reset
    {"kind": "cross_slope", "segments": [[1.5, 0, 5], [2.0, 10, 10], [2.0, 0, 5]]}
    [[1.5, 0, 5], [2.0, 10, 10], [2.0, 0, 5]]                       # the same: triples
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from hunter_env.world.ground import (
    GROUND_WIDTH_M,
    LEAD_IN_M,
    RUN_OFF_M,
    THICKNESS_M,
    Course,
    draw_level,
    level,
)
from hunter_env.world.profile import Segment, profile_pieces, validate_segments

#: the most a segment may tilt sideways (deg)
MAX_LATERAL_DEG = 30.0


def prism_vertices(x0: float, x1: float, z0: float, z1: float, tan_lateral: float) -> np.ndarray:
    """The 8 corners of a tilted segment's solid: the top face between x0 and x1 across the
    ground's width in the plane through (x0, 0, z0) and (x1, 0, z1) with dz/dy = ``tan_lateral``,
    the bottom face :data:`THICKNESS_M` under it."""
    half = 0.5 * GROUND_WIDTH_M
    top = [
        (x0, -half, z0 - tan_lateral * half),
        (x0, half, z0 + tan_lateral * half),
        (x1, half, z1 + tan_lateral * half),
        (x1, -half, z1 - tan_lateral * half),
    ]
    return np.array(top + [(x, y, z - THICKNESS_M) for x, y, z in top])


class CrossSlopeCourse(Course):
    """Segments (length along x's surface, angle uphill, lateral angle; deg)."""

    kind = "cross_slope"

    def __init__(
        self,
        segments: Sequence[Sequence[float]],
        name: str = "cross_slope",
        lateral: float | tuple[float, float] | None = None,
        base: Any = None,
    ) -> None:
        triples = validate_segments(segments, width=3)
        for i, (_, _, lat) in enumerate(triples):
            if not math.isfinite(lat) or abs(lat) > MAX_LATERAL_DEG:
                raise ValueError(
                    f"course segment {i}: lateral angle {lat!r} deg is not allowed; a "
                    f"segment's lateral angle must lie within +-{MAX_LATERAL_DEG:g} deg"
                )
        #: (length_m, angle_deg, lateral_deg) of each segment
        self.segments3 = triples
        #: the along-course profile's segments (length, angle), as a profile's
        self.segments = tuple(Segment(length, angle) for length, angle, _ in triples)
        #: the spec's form, when given as a level over a base profile (else None)
        self._lateral, self._base = lateral, base
        pairs = [(length, angle) for length, angle, _ in triples]
        tans = [math.tan(math.radians(lat)) for _, _, lat in triples]
        super().__init__(profile_pieces(pairs, tans), name)

    @classmethod
    def over(cls, base: Any, lateral: Any, base_segments: Sequence[tuple[float, float]]):
        """Every segment of ``base_segments`` (the base profile ``base``, as named or given)
        tilted by ``lateral`` (deg; a number, or a range drawn at each reset: the course is
        then its range's midpoint until :meth:`realize`)."""
        where = "cross_slope course: lateral_deg"
        lat = level(where, lateral, -MAX_LATERAL_DEG, MAX_LATERAL_DEG, "deg")
        value = 0.5 * (lat[0] + lat[1]) if isinstance(lat, tuple) else lat
        triples = [(length, angle, value) for length, angle in base_segments]
        name = f"{base if isinstance(base, str) else 'custom'}+cross{value:g}"
        return cls(triples, name=name, lateral=lat, base=base)

    @property
    def random(self) -> bool:
        return isinstance(self._lateral, tuple)

    def with_angles(self, angles_deg: Sequence[float]) -> CrossSlopeCourse:
        """The same segments at other angles along the course (deg; the slope jitter of a
        reset), their lateral angles (or level) kept."""
        triples = [
            (length, a, lat) for (length, _, lat), a in zip(self.segments3, angles_deg, strict=True)
        ]
        base = None if self._base is None else [(length, a) for length, a, _ in triples]
        return CrossSlopeCourse(triples, f"{self.name}+jitter", self._lateral, base)

    def realize(self, rng: np.random.Generator) -> Course:
        if not self.random:
            return self
        value = draw_level(self._lateral, rng)
        base = [(length, angle) for length, angle, _ in self.segments3]
        return CrossSlopeCourse.over(self._base, value, base)

    def spec(self) -> dict:
        if self._lateral is not None:
            lat = list(self._lateral) if isinstance(self._lateral, tuple) else self._lateral
            base = self._base
            if not isinstance(base, str):
                base = [[length, angle] for length, angle, _ in self.segments3]
            return {"kind": self.kind, "lateral_deg": lat, "base": base}
        return {"kind": self.kind, "segments": [list(t) for t in self.segments3]}

    def geoms(self) -> list[dict]:
        """A box where a segment is level sideways, a convex prism where it tilts (so that
        every join is the line x = x_join exactly); the lead-in and run-off likewise."""
        first, last = self.pieces[0], self.pieces[-1]
        parts = [("terrain_lead_in", -LEAD_IN_M, 0.0, first.z0, first.z0, first.tan_lateral)]
        for i, p in enumerate(self.pieces):
            parts.append((f"terrain_segment{i}", p.x0, p.x1, p.z0, p.z1, p.tan_lateral))
        parts.append(
            ("terrain_run_off", last.x1, last.x1 + RUN_OFF_M, last.z1, last.z1, last.tan_lateral)
        )
        level = super().geoms()  # the profile's boxes, for the parts that do not tilt
        geoms = []
        for k, (name, x0, x1, z0, z1, t) in enumerate(parts):
            if t == 0.0:
                geoms.append(level[k])
            else:
                geoms.append(
                    {"type": "mesh", "name": name, "vertices": prism_vertices(x0, x1, z0, z1, t)}
                )
        return geoms
