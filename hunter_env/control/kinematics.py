"""Leg forward and inverse kinematics, analytic, vectorised over the four legs.

Body frame: x forward, y left, z up. Each leg: hip abduction q0 about x at the hip point, a
lateral offset ``abduction_offset_m`` (outwards) to the hip-pitch axis, hip pitch q1 about y,
thigh ``thigh_m`` down, knee q2 about y, shank ``shank_m`` down to the foot point (the centre of
the foot sphere). Positive q1 swings the foot backward; the knee works with q2 < 0 (knee points
backward). Arrays are shaped (4, ...) in leg order FL, FR, HL, HR.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hunter_env.compiled import fastmath as fm
from hunter_env.compiled.jit import jit

#: +1 for left legs, -1 for right legs
LEG_SIDE = np.array([1.0, -1.0, 1.0, -1.0])
#: +1 for fore legs, -1 for hind legs
LEG_END = np.array([1.0, 1.0, -1.0, -1.0])


@dataclass(frozen=True)
class LegGeometry:
    """Dimensions of HUNTER's legs (match assets/hunter.xml; a test checks FK against MuJoCo)."""

    hip_x_m: float = 0.25
    hip_y_m: float = 0.115
    abduction_offset_m: float = 0.035
    thigh_m: float = 0.25
    shank_m: float = 0.25
    foot_radius_m: float = 0.02
    hips: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        hips = np.stack([LEG_END * self.hip_x_m, LEG_SIDE * self.hip_y_m, np.zeros(4)], axis=1)
        object.__setattr__(self, "hips", hips)

    @property
    def hip_spacing_m(self) -> float:
        """Fore-hind distance between the hips."""
        return 2.0 * self.hip_x_m

    @property
    def max_reach_m(self) -> float:
        return self.thigh_m + self.shank_m


@jit
def foot_in_hip(q0, q1, q2, side, thigh_m, shank_m, abduction_offset_m):
    """Forward kinematics of one leg (floats) or of many (arrays): the foot point relative to
    the abduction axis's hip point, (x, y, z), from (abduction, hip pitch, knee); side +1 left,
    -1 right; the leg's dimensions as in :class:`LegGeometry` (m)."""
    l1, l2 = thigh_m, shank_m
    # in the leg plane (after abduction): x forward, z down the leg
    x = -l1 * fm.sin(q1) - l2 * fm.sin(q1 + q2)
    z = -l1 * fm.cos(q1) - l2 * fm.cos(q1 + q2)
    y = side * abduction_offset_m
    c0, s0 = fm.cos(q0), fm.sin(q0)
    return x, y * c0 - z * s0, y * s0 + z * c0


@jit
def joints_for_foot(px, py, pz, side, thigh_m, shank_m, abduction_offset_m):
    """Inverse kinematics of one leg (floats) or of many (arrays): (abduction, hip pitch, knee)
    that put the foot at (px, py, pz) relative to the hip point; side +1 left, -1 right; the
    leg's dimensions as in :class:`LegGeometry` (m).

    The solution keeps the foot below the hip-pitch axis and the knee behind (q2 < 0): every gait
    target is below the hip; for a point above it the flipped leg-plane solution is returned,
    which reaches the point but may lie outside the joint ranges. Targets
    beyond reach are pulled in to 99.9% of the full leg length (the leg stays just short of
    straight) rather than producing NaN.
    """
    ya = side * abduction_offset_m
    l1, l2 = thigh_m, shank_m
    # abduction: the foot lies at lateral offset ya and depth h in the rotated leg plane
    h = fm.sqrt(fm.maximum(py * py + pz * pz - ya * ya, 1e-12))
    q0 = fm.atan2(py, -pz) - fm.atan2(ya, h)
    # sagittal two-link problem for (px, -h)
    r2 = px * px + h * h
    r_max = 0.999 * (l1 + l2)
    scale = fm.where(r2 > r_max * r_max, r_max / fm.sqrt(r2), 1.0)
    px, h = px * scale, h * scale
    r2 = px * px + h * h
    cos_knee = fm.clip((r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0)
    q2 = -fm.acos(cos_knee)
    a = l1 + l2 * fm.cos(q2)
    b = l2 * fm.sin(q2)
    q1 = fm.atan2(-px, h) - fm.atan2(b, a)
    return q0, q1, q2


def leg_fk(q: np.ndarray, geom: LegGeometry = LegGeometry()) -> np.ndarray:
    """Foot points in the body frame (4, 3) from joint angles q (4, 3) = (abduction, hip, knee)."""
    q = np.asarray(q, dtype=float)
    x, y, z = foot_in_hip(
        q[:, 0], q[:, 1], q[:, 2], LEG_SIDE, geom.thigh_m, geom.shank_m, geom.abduction_offset_m
    )
    return np.stack([x, y, z], axis=1) + geom.hips


def leg_ik(foot: np.ndarray, geom: LegGeometry = LegGeometry()) -> np.ndarray:
    """Joint angles (4, 3) that put the foot points (4, 3, body frame) where asked
    (:func:`joints_for_foot` for each leg)."""
    p = np.asarray(foot, dtype=float) - geom.hips
    q0, q1, q2 = joints_for_foot(
        p[:, 0], p[:, 1], p[:, 2], LEG_SIDE, geom.thigh_m, geom.shank_m, geom.abduction_offset_m
    )
    return np.stack([q0, q1, q2], axis=1)
