"""Foot trajectory of the paper: the ellipse, its rotation, and the centre-point movement.

Every function is pure, compiled (``compiled/jit.py``), and works on floats (the control step,
per leg) or numpy arrays (tests, plots).
Coordinates are the paper's trajectory frame: x forward, z up (toward the body), origin at the
ellipse's nominal centre, which sits ``initial_position`` below the hip.

Sign conventions where the paper leaves them open, docs/paper.md "The foot trajectory (Eq 1-3)":

- Eq (1)-(2): phase theta = 2 pi t / T + alpha. For -pi/2 < theta < pi/2 the foot is on the upper
  half of the ellipse moving forward (swing); on the lower half it moves backward (stance).
- Eq (6)-(8): p(t) >= 0 is the movement of the centre *toward the body* (the leg bends).
  The paper's Eq (7)-(8) read h_upper = h_f + p/beta, h_lower = h_f - p/beta with its z axis
  pointing to the ground (p < 0 toward the body); the text asks for the effect "the lower height
  gets short -> slip; compensate". In our z-up frame the same law is
  h_upper = h_f - p/beta, h_lower = h_f + p/beta: the stance half deepens as the leg bends.
"""

from __future__ import annotations

import math

from hunter_env.compiled import fastmath as fm
from hunter_env.compiled.jit import jit

TWO_PI = 2.0 * math.pi


@jit
def gait_phase(t, period_s, alpha):
    """Eq (1)-(2): the ellipse angle theta = 2 pi t / T + alpha (rad)."""
    return TWO_PI * t / period_s + alpha


@jit
def start_ramp(t, ramp_s):
    """The start-up ramp's share at time ``t`` (s): t / ``ramp_s`` up to 1 (1 without a ramp):
    the stride and foot height (Sec II's standing start) and the lateral balance grow with it."""
    return min(1.0, t / ramp_s) if ramp_s > 0 else 1.0


@jit
def ellipse_x(theta, stride_m, center_m=0.0):
    """Eq (1): x(t) = l_f / 2 sin(theta) + c."""
    return 0.5 * stride_m * fm.sin(theta) + center_m


@jit
def thrust_stride(stride_m, yaw_rad, side, gain_per_rad, max_fraction):
    """Sec III.C's yaw control by thrust, on the stride: a leg on ``side`` (+1 left, -1 right)
    strides l_f (1 + side u), u = clip(gain yaw, +-max_fraction). Yaw > 0 (nose left) lengthens
    the left legs' stride and shortens the right legs': the left feet push the trunk forward
    faster, which turns the nose right at every control rate (the stride is kinematic; it does
    not pass through the foot force). Continuous in t, as the yaw is."""
    u = fm.clip(gain_per_rad * yaw_rad, -max_fraction, max_fraction)
    return stride_m * (1.0 + side * u)


@jit
def ellipse_z(theta, height_upper_m, height_lower_m=None):
    """Eq (2) with Eq (7)-(8)'s split heights: z(t) = h / 2 cos(theta).

    The upper half (cos theta >= 0) uses ``height_upper_m``, the lower half ``height_lower_m``
    (the same as the upper one when not given), so the curve stays continuous at cos theta = 0.
    """
    cos_t = fm.cos(theta)
    if height_lower_m is None:
        return 0.5 * height_upper_m * cos_t
    return 0.5 * fm.where(cos_t >= 0.0, height_upper_m, height_lower_m) * cos_t


@jit
def in_swing(theta):
    """True on the upper half of the ellipse (foot in the air, moving forward)."""
    return fm.cos(theta) > 0.0


@jit
def rotate_trajectory(x, z, slope_rad):
    """Eq (3): rotate (x, z) by the slope angle phi: x' = x cos phi - z sin phi,
    z' = x sin phi + z cos phi (positive phi tilts the forward end up, for climbing)."""
    c, s = fm.cos(slope_rad), fm.sin(slope_rad)
    return x * c - z * s, x * s + z * c


@jit
def center_polynomial(t, t_start_s, duration_s, p_from_m, p_to_m):
    """p(t) of Eq (6) and (9): the cubic from p_from to p_to over [t_start, t_start + duration]
    with zero rate at both ends (p = p0 + (p1 - p0)(3 s^2 - 2 s^3), s = (t - t0)/D in [0, 1]);
    constant outside. A negative change (p1 < p0) is the recovery of Sec III.D."""
    if duration_s <= 0.0:
        return fm.full_like(t, p_to_m)
    s = fm.clip((t - t_start_s) / duration_s, 0.0, 1.0)
    return p_from_m + (p_to_m - p_from_m) * s * s * (3.0 - 2.0 * s)


@jit
def center_shift_z(p_m):
    """Eq (6): z(t) = h_f / 2 cos(theta) + p(t); the centre moves toward the body by p."""
    return p_m


@jit
def center_shift_x(p_m, gamma):
    """Eq (9): x(t) = l_f / 2 sin(theta) + c + p(t) / gamma; ``p_m`` carries its direction
    (negative moves the ellipse backward)."""
    return p_m / gamma


@jit
def compensated_heights(height_m, p_m, beta):
    """Eq (7)-(8) in our z-up frame: (h_upper, h_lower) = (h_f - p/beta, h_f + p/beta).

    Both stay >= 0 (an excessive compensation is clipped there)."""
    delta = p_m / beta
    return fm.maximum(height_m - delta, 0.0), fm.maximum(height_m + delta, 0.0)
