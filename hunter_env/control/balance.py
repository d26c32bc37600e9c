"""Lateral balance, beyond the paper: the swing feet placed sideways and the legs' lengths set to
level the trunk across a slope.

The paper's controller acts in the x-z plane; only Eq (10) reacts to roll, through stiffness.
These laws add the y direction, through the abduction joints (the leg's inverse kinematics
realises a foot target moved sideways) and the legs' lengths:

- **Lateral foot placement** (Raibert's foot placement for balance, *Legged Robots That
  Balance*, MIT Press 1986, ch. 2-3, in its lateral form as the MIT Cheetah 3 uses it: Bledt et
  al., IROS 2018; Di Carlo et al., IROS 2018): each swing foot lands ``dy`` to the side of its
  nominal point, ``dy = clip(k_v v_y - k_r roll - k_w roll rate - k_g tilt, +-limit)``
  (:func:`placement`): toward where the trunk moves (``v_y``, its lateral velocity, low-passed),
  toward the side it leans and rolls to (``roll`` > 0 lifts the left side, so the trunk falls
  right: the feet go right), and downhill on a cross-slope (``tilt``). The offset is blended in
  over the swing by (1 - cos(pi s)) / 2 from where the foot lifted off (``s`` the swing's share
  done, :func:`swing_blend`) and held through the stance, so a stance foot never slides.
- **Roll levelling** (the centre-point movement of Eq (6), sideways): each leg shortens by
  ``side * (y tan(tilt) + k_z roll)`` (:func:`level_offset`), ``side`` +1 left and -1 right:
  across a slope that tilts up to the left by ``tilt`` the left legs shorten by y tan(tilt) (y
  the foot's lateral distance from the centre line), which levels the trunk; ``k_z roll`` is the
  feedback that levels what remains.
- **The cross-slope** (:func:`tilt_update`): the low-passed sum of the trunk's roll and the
  lateral posture the legs command (the angle of the line through the left and right feet in
  the body's y-z plane), as Fig 7's slope recognition sums pitch and the posture angle: once the
  legs level the trunk, the roll alone no longer measures the ground.

Every law is continuous in time and its filters are exact discretizations of first-order lags,
so the balance converges with the control period as the rest of the controller does.
"""

from __future__ import annotations

import math

from hunter_env.compiled import fastmath as fm
from hunter_env.compiled.jit import jit

#: the time constants of the lateral velocity's low-pass (s: a quarter of a default stance, the
#: trot's ripple damped while a push's velocity still reaches the feet in the same swing;
#: docs/balance.md measures 0.05-0.2 s) and of the cross-slope estimate's (s: Fig 7's filter is
#: 0.5 s; a cross-slope changes no faster than a slope's length)
VELOCITY_FILTER_S = 0.1
TILT_FILTER_S = 1.0


@jit
def placement(vy, roll, roll_rate, tilt, kv, kr, kw, kg, limit):
    """The lateral foot offset a swing foot lands at (m, +y left): k_v v_y - k_r roll - k_w roll
    rate - k_g tilt, clipped to +-``limit``. Units: v_y m/s, k_v s; roll, tilt rad, k_r, k_g
    m/rad; roll rate rad/s, k_w m s/rad."""
    return fm.clip(kv * vy - kr * roll - kw * roll_rate - kg * tilt, -limit, limit)


@jit
def swing_blend(s):
    """(1 - cos(pi s)) / 2 for the swing's share done ``s`` in [0, 1]: 0 at lift-off, 1 at
    touchdown, with zero rate at both."""
    return 0.5 * (1.0 - fm.cos(math.pi * fm.clip(s, 0.0, 1.0)))


@jit
def swing_share(theta):
    """The share of the swing done at ellipse angle ``theta`` (Eq 1-2: the swing is
    -pi/2 < theta < pi/2), in [0, 1]; 0 in stance."""
    c = math.atan2(fm.sin(theta), fm.cos(theta))  # wrapped to (-pi, pi]
    if -0.5 * math.pi < c < 0.5 * math.pi:
        return (c + 0.5 * math.pi) / math.pi
    return 0.0


@jit
def level_offset(side, foot_y_m, tilt, roll, kz):
    """How much a leg shortens to level the trunk (m, along body z): side (y tan(tilt) + k_z
    roll), side +1 left, -1 right, ``foot_y_m`` the foot's distance from the centre line."""
    return side * (foot_y_m * math.tan(tilt) + kz * roll)


@jit
def low_pass(previous, value, a):
    """One step of a first-order lag: previous + a (value - previous), ``a`` = 1 - exp(-dt/tau)
    (:func:`lag_coefficient`)."""
    return previous + a * (value - previous)


def lag_coefficient(dt_s: float, tau_s: float) -> float:
    """The exact discrete coefficient of a first-order lag of time constant ``tau_s`` sampled
    every ``dt_s``: 1 - exp(-dt/tau) (1 with tau 0: no lag)."""
    return 1.0 if tau_s <= 0.0 else 1.0 - math.exp(-dt_s / tau_s)


@jit
def tilt_update(tilt, roll, posture_roll, a):
    """The cross-slope estimate after one control step: the lag of roll + posture roll (rad)."""
    return low_pass(tilt, roll + posture_roll, a)
