"""Rough ground: a seeded MuJoCo heightfield of smooth bumps over a base profile (flat, a slope).

The bumps are a sum of :data:`WAVES` plane waves of random direction and phase, their wavelengths
within a factor sqrt 2 of ``wavelength_m``, scaled so that the highest bump or deepest dip over
the grid is ``amplitude_m`` from the base surface; they fade in between :data:`TAPER_M` along the
course, so the robot starts on even ground. One heightfield covers the lead-in, the course and
the run-off, :data:`GRID_HALF_WIDTH_M` to either side (beyond the corridor), at ``cell_m``
spacing; its nodes carry the base profile's height plus the bumps, stored as MuJoCo stores them
(float32), and the height query interpolates the grid exactly as MuJoCo's triangles do. The
distance along the course is the base profile's.

Specs (:func:`hunter_env.world.courses.make_course`)::

    {"kind": "rough", "amplitude_m": 0.03}                   # on flat ground, seed drawn per reset
    {"kind": "rough", "amplitude_m": 0.02, "wavelength_m": 0.4, "base": "slope1", "seed": 7}
    {"kind": "rough", "amplitude_m": [0.01, 0.04]}          # the amplitude drawn at each reset

An amplitude of 0 is the base profile itself (its boxes, no heightfield). ``seed`` null (the
default) draws a new pattern at each reset from the env's generator.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hunter_env.world.ground import (
    LEAD_IN_M,
    RUN_OFF_M,
    THICKNESS_M,
    Course,
    draw_level,
    level,
)
from hunter_env.world.profile import check_base, profile_pieces

DEFAULTS = {"amplitude_m": 0.02, "wavelength_m": 0.5, "base": "flat", "seed": None, "cell_m": 0.025}
MAX_AMPLITUDE_M = 0.15
MIN_WAVELENGTH_M, MAX_WAVELENGTH_M = 0.1, 5.0
MIN_CELL_M, MAX_CELL_M = 0.01, 0.1
#: the grid reaches this far to either side of the centre line (m)
GRID_HALF_WIDTH_M = 3.2
#: the plane waves summed
WAVES = 24
#: the bumps grow from none to full over this stretch of x (m): the start stands on even ground
TAPER_M = (0.6, 1.4)
#: the most heightfield nodes (a 100 m course at 1 cm would be 60 million)
MAX_NODES = 2_000_000


def check_rough(spec: dict) -> dict:
    """The rough-ground spec with its defaults, checked; ValueError naming the key and bounds."""
    unknown = sorted(set(spec) - set(DEFAULTS) - {"kind"})
    if unknown:
        raise ValueError(f"rough course: unknown keys {unknown}; allowed: {sorted(DEFAULTS)}")
    out = {**DEFAULTS, **{k: v for k, v in spec.items() if k != "kind"}}
    out["amplitude_m"] = level(
        "rough course: amplitude_m", out["amplitude_m"], 0.0, MAX_AMPLITUDE_M, "m"
    )
    for key, low, high in (
        ("wavelength_m", MIN_WAVELENGTH_M, MAX_WAVELENGTH_M),
        ("cell_m", MIN_CELL_M, MAX_CELL_M),
    ):
        out[key] = level(f"rough course: {key}", out[key], low, high, "m")
        if isinstance(out[key], tuple):
            raise ValueError(f"rough course: {key} must be one number, not a range")
    seed = out["seed"]
    if seed is not None and (
        isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63
    ):
        raise ValueError(f"rough course: seed must be null or a whole number >= 0, got {seed!r}")
    out["base_segments"] = check_base(out["base"])
    return out


def bumps(seed: int, wavelength: float, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """The unscaled bumps at the nodes (rows ``ys``, columns ``xs``): :data:`WAVES` plane waves
    drawn from ``seed``, normalized to a largest magnitude of 1."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.0, 2.0 * math.pi, WAVES)
    lam = wavelength * np.exp(rng.uniform(-0.5 * math.log(2.0), 0.5 * math.log(2.0), WAVES))
    phase = rng.uniform(0.0, 2.0 * math.pi, WAVES)
    x, y = np.meshgrid(xs, ys)
    total = np.zeros_like(x)
    for t, w, p in zip(theta, lam, phase, strict=True):
        total += np.cos(2.0 * math.pi / w * (x * math.cos(t) + y * math.sin(t)) + p)
    return total / np.abs(total).max()


def taper(xs: np.ndarray) -> np.ndarray:
    """0 before TAPER_M[0], 1 after TAPER_M[1], a smoothstep between."""
    u = np.clip((xs - TAPER_M[0]) / (TAPER_M[1] - TAPER_M[0]), 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


class RoughCourse(Course):
    """Bumps of ``amplitude_m`` and ``wavelength_m`` over a base profile, a MuJoCo heightfield."""

    kind = "rough"

    def __init__(self, spec: dict[str, Any], name: str = "rough") -> None:
        self._spec = check_rough(spec)
        amp = self._spec["amplitude_m"]
        #: the amplitude this course is built with (m; a range's midpoint until realized)
        self.amplitude_m = 0.5 * (amp[0] + amp[1]) if isinstance(amp, tuple) else amp
        #: the pattern's seed (0 until realized when the spec leaves it open)
        self.seed = 0 if self._spec["seed"] is None else int(self._spec["seed"])
        super().__init__(profile_pieces(self._spec["base_segments"]), name)

    # -- the grid ---------------------------------------------------------------------------------
    def nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid's node positions: x (columns) and y (rows), m."""
        cell = self._spec["cell_m"]
        x0, x1 = -LEAD_IN_M, self.pieces[-1].x1 + RUN_OFF_M
        cols = int(math.ceil((x1 - x0) / cell)) + 1
        rows = int(math.ceil(2.0 * GRID_HALF_WIDTH_M / cell)) + 1
        if rows * cols > MAX_NODES:
            raise ValueError(
                f"rough course: {rows} x {cols} heightfield nodes at cell_m {cell:g} m; at most "
                f"{MAX_NODES} (a coarser cell_m or a shorter base)"
            )
        return np.linspace(x0, x0 + (cols - 1) * cell, cols), np.linspace(
            -GRID_HALF_WIDTH_M, -GRID_HALF_WIDTH_M + (rows - 1) * cell, rows
        )

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        if self.amplitude_m == 0.0:
            return super().grid()
        xs, ys = self.nodes()
        xb = np.array([self.pieces[0].x0] + [p.x1 for p in self.pieces])
        zb = np.array([self.pieces[0].z0] + [p.z1 for p in self.pieces])
        base = np.interp(xs, xb, zb)  # flat beyond both ends
        wavelength = self._spec["wavelength_m"]
        heights = base[None, :] + self.amplitude_m * taper(xs)[None, :] * bumps(
            self.seed, wavelength, xs, ys
        )
        low, high = float(heights.min()), float(heights.max())
        #: the heightfield as MuJoCo takes it: node heights in [0, 1] (float32) over its range
        self.hfield = ((heights - low) / (high - low)).astype(np.float32)
        self.hfield_range = (low, high)
        stored = low + (high - low) * self.hfield.astype(np.float64)
        frame = np.array([xs[0], ys[0], xs[1] - xs[0], ys[1] - ys[0]])
        return stored, frame

    def geoms(self) -> list[dict]:
        """The heightfield (its centre, its half extents, its height range and the solid under
        it); the base profile's boxes where the amplitude is 0."""
        if self.amplitude_m == 0.0:
            return super().geoms()
        xs, ys = self.nodes()
        low, high = self.hfield_range
        return [
            {
                "type": "hfield",
                "name": "terrain_rough",
                "pos": (0.5 * (xs[0] + xs[-1]), 0.5 * (ys[0] + ys[-1]), low),
                "size": (0.5 * (xs[-1] - xs[0]), 0.5 * (ys[-1] - ys[0]), high - low, THICKNESS_M),
                "data": self.hfield,
            }
        ]

    # -- the spec ---------------------------------------------------------------------------------
    @property
    def random(self) -> bool:
        return isinstance(self._spec["amplitude_m"], tuple) or self._spec["seed"] is None

    def realize(self, rng: np.random.Generator) -> Course:
        if not self.random:
            return self
        amplitude = draw_level(self._spec["amplitude_m"], rng)
        seed = self._spec["seed"]
        seed = int(rng.integers(2**31)) if seed is None else seed
        return RoughCourse({**self.spec(), "amplitude_m": amplitude, "seed": seed})

    def spec(self) -> dict:
        s = {k: v for k, v in self._spec.items() if k != "base_segments"}
        if isinstance(s["amplitude_m"], tuple):
            s["amplitude_m"] = list(s["amplitude_m"])
        if not isinstance(s["base"], str):
            s["base"] = [list(seg) for seg in self._spec["base_segments"]]
        return {"kind": self.kind, **s}
