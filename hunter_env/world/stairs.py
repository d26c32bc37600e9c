"""Steps and stairs: level treads with vertical risers between them.

The course: a flat run-up, ``count`` steps up (each ``rise_m`` higher and ``run_m`` deep), a
landing, ``count`` steps down if ``down``, and a flat final stretch. Each tread is one box (its
top face level, its front face the riser); the height under a point is that of its tread, a step
function of x. Along the course, a staircase counts as its pitch line (the line through the
step edges): each tread adds sqrt(run^2 + rise^2), so the distance, the goal and the score's
velocities measure progress along the stairs, not the horizontal run alone.

Specs (:func:`hunter_env.world.courses.make_course`)::

    {"kind": "stairs", "rise_m": 0.04}                      # one 4 cm step up, then flat
    {"kind": "stairs", "rise_m": 0.05, "run_m": 0.3, "count": 5, "down": true}
    {"kind": "stairs", "rise_m": [0.02, 0.06]}              # the rise drawn at each reset
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hunter_env.world.ground import (
    LEAD_IN_M,
    RUN_OFF_M,
    Course,
    Piece,
    box_geom,
    draw_level,
    level,
)

#: the spec's keys and defaults (run-up, tread depth, steps, landing, final stretch in m)
DEFAULTS = {
    "rise_m": 0.04,
    "run_m": 0.30,
    "count": 1,
    "down": False,
    "run_up_m": 1.5,
    "landing_m": 1.0,
    "final_m": 2.0,
}
#: bounds of the levels (m) and the step count
MAX_RISE_M = 0.25
MIN_RUN_M, MAX_RUN_M = 0.1, 2.0
MAX_COUNT = 50
MIN_FLAT_M, MAX_FLAT_M = 0.5, 20.0


def check_stairs(spec: dict) -> dict:
    """The stairs spec with its defaults, checked; ValueError naming the key and the bounds."""
    unknown = sorted(set(spec) - set(DEFAULTS) - {"kind"})
    if unknown:
        raise ValueError(f"stairs course: unknown keys {unknown}; allowed: {sorted(DEFAULTS)}")
    out = {**DEFAULTS, **{k: v for k, v in spec.items() if k != "kind"}}
    out["rise_m"] = level("stairs course: rise_m", out["rise_m"], -MAX_RISE_M, MAX_RISE_M, "m")
    out["run_m"] = level("stairs course: run_m", out["run_m"], MIN_RUN_M, MAX_RUN_M, "m")
    if isinstance(out["run_m"], tuple):
        raise ValueError("stairs course: run_m must be one number, not a range")
    count = out["count"]
    whole = not isinstance(count, bool) and isinstance(count, (int, np.integer))
    if not (whole and 1 <= int(count) <= MAX_COUNT):
        raise ValueError(
            f"stairs course: count must be a whole number 1..{MAX_COUNT}, got {count!r}"
        )
    out["count"] = int(count)
    if not isinstance(out["down"], bool):
        raise ValueError(f"stairs course: down must be true or false, got {out['down']!r}")
    for key in ("run_up_m", "landing_m", "final_m"):
        out[key] = level(f"stairs course: {key}", out[key], MIN_FLAT_M, MAX_FLAT_M, "m")
        if isinstance(out[key], tuple):
            raise ValueError(f"stairs course: {key} must be one number, not a range")
    return out


def stair_pieces(
    rise: float, run: float, count: int, down: bool, run_up: float, landing: float, final: float
) -> list[Piece]:
    """The pieces: the run-up at z 0, the treads (each ``rise`` above the last), the landing, the
    treads down, the final stretch. A tread's length along the course is its share of the pitch
    line, sqrt(run^2 + rise^2)."""
    pitch = math.hypot(run, rise)
    cosine = run / pitch
    pieces = [Piece(0.0, run_up, 0.0, 0.0, run_up)]
    x, z = run_up, 0.0
    steps = [rise] * count + ([-rise] * count if down else [])
    for k, dz in enumerate(steps):
        if down and k == count:  # the landing between the flights
            pieces.append(Piece(x, x + landing, z, z, landing))
            x += landing
        z += dz
        pieces.append(Piece(x, x + run, z, z, pitch, 0.0, cosine))
        x += run
    if not down:
        pieces.append(Piece(x, x + landing, z, z, landing))
        x += landing
    pieces.append(Piece(x, x + final, z, z, final))
    return pieces


class StairsCourse(Course):
    """A flat run-up, ``count`` steps up, a landing, ``count`` steps down if ``down``, flat."""

    kind = "stairs"

    def __init__(self, spec: dict[str, Any], name: str = "stairs") -> None:
        self._spec = check_stairs(spec)
        s = self._spec
        rise = s["rise_m"]
        #: the rise this course is built with (m; a range's midpoint until :meth:`realize`)
        self.rise_m = 0.5 * (rise[0] + rise[1]) if isinstance(rise, tuple) else rise
        pieces = stair_pieces(
            self.rise_m, s["run_m"], s["count"], s["down"], s["run_up_m"], s["landing_m"],
            s["final_m"],
        )  # fmt: skip
        super().__init__(pieces, name)

    @property
    def random(self) -> bool:
        return isinstance(self._spec["rise_m"], tuple)

    def realize(self, rng: np.random.Generator) -> Course:
        if not self.random:
            return self
        return StairsCourse({**self._spec, "rise_m": draw_level(self._spec["rise_m"], rng)})

    def spec(self) -> dict:
        out = {"kind": self.kind, **self._spec}
        out["rise_m"] = list(out["rise_m"]) if isinstance(out["rise_m"], tuple) else out["rise_m"]
        return out

    def geoms(self) -> list[dict]:
        """One level box per tread and flat stretch, as long as it runs in x; a riser is the
        front (or, down the stairs, the back) face of the higher box, which reaches
        THICKNESS_M > MAX_RISE_M below its tread."""
        last = self.pieces[-1]
        boxes = [box_geom("terrain_lead_in", -LEAD_IN_M, 0.0, 0.0, LEAD_IN_M)]
        for i, p in enumerate(self.pieces):
            boxes.append(box_geom(f"terrain_segment{i}", p.x0, p.z0, 0.0, p.x1 - p.x0))
        boxes.append(box_geom("terrain_run_off", last.x1, last.z1, 0.0, RUN_OFF_M))
        return boxes
