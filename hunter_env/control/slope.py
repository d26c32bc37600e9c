"""Slope recognition from the body pitch (Fig 7).

The paper: "if the pitch angle phi_p exceeds the reference pitch angle phi_p,r, the trajectory
starts to rotate at phi_p", where phi_p = 0 on a horizontal surface. Once the controller bends the
fore legs to level the trunk (Fig 2b), the trunk pitch no longer equals the ground angle, so we
recognise the *ground* angle as what the paper's pitch measures before the posture changes:

    ground estimate = low-pass(IMU pitch + posture angle),

where the posture angle is the angle the controller itself commands between the body x axis and
the line through the fore and hind ellipse centres (zero with the nominal posture, so on flat
ground and before any bending this is exactly the paper's filtered pitch). The sum is filtered,
not the pitch alone: while the legs bend or straighten, the trunk pitch changes by the opposite
of the posture angle, and filtering only one of the two would read that as a change of ground.
Whenever the estimate leaves the current target by more than the reference pitch (on flat) or the
refine deadband (on a slope), the estimate becomes the new target; a target of 0 is the flat
stage, and moving back to it is the recovery of Sec III.D.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hunter_env.compiled.jit import jit

#: the recognizer's state array: its entries
PITCH_FILTERED, GROUND_FILTERED, TARGET, SINCE_CHANGE = range(4)
STATE_SIZE = 4
#: the time since the last change at reset (s): long ago, so the first change is not held
SINCE_CHANGE_AT_RESET_S = 1e9


@jit
def low_pass_coefficient(dt_s, time_constant_s):
    """Weight of the new sample in a first-order low-pass y += a (u - y), a = dt / (tau + dt)."""
    return dt_s / (time_constant_s + dt_s) if time_constant_s > 0.0 else 1.0


@jit
def recognize_slope(
    state,
    pitch_rad,
    posture_angle_rad,
    dt_s,
    a,
    reference_pitch_rad,
    refine_deadband_rad,
    min_hold_s,
):
    """Fig 7, one pitch sample: low-pass the pitch and the ground angle (pitch + posture angle)
    with weight ``a``, and take the ground estimate as the new target when it leaves the current
    one by more than the reference pitch (on flat) or the refine deadband (on a slope), at least
    ``min_hold_s`` after the last change. ``state`` (PITCH_FILTERED, GROUND_FILTERED, TARGET,
    SINCE_CHANGE) is updated in place; True when the target changed."""
    state[PITCH_FILTERED] += a * (pitch_rad - state[PITCH_FILTERED])
    state[GROUND_FILTERED] += a * (pitch_rad + posture_angle_rad - state[GROUND_FILTERED])
    state[SINCE_CHANGE] += dt_s
    ground, target = state[GROUND_FILTERED], state[TARGET]
    band = reference_pitch_rad if target == 0.0 else refine_deadband_rad
    if state[SINCE_CHANGE] >= min_hold_s and abs(ground - target) > band:
        # close to level counts as flat, so that recovery ends exactly at the nominal posture
        state[TARGET] = ground if abs(ground) > reference_pitch_rad else 0.0
        state[SINCE_CHANGE] = 0.0
        return True
    return False


def fresh_state() -> np.ndarray:
    """A recognizer state at reset: nothing filtered yet, flat target."""
    return np.array([0.0, 0.0, 0.0, SINCE_CHANGE_AT_RESET_S])


@dataclass
class SlopeRecognizer:
    """Fig 7 with the posture correction above; angles in rad, pitch positive nose-up.

    The settings are fields; the filter's state is the array ``state`` (entries PITCH_FILTERED,
    GROUND_FILTERED, TARGET, SINCE_CHANGE), its own or a view into the controller's state that
    the control step advances (:func:`recognize_slope`)."""

    reference_pitch_rad: float = math.radians(5.0)
    #: once on a slope, a target is refined when the estimate leaves it by more than this
    refine_deadband_rad: float = math.radians(2.0)
    filter_time_constant_s: float = 0.5
    #: a new target is not taken before the previous transition had this long (s)
    min_hold_s: float = 1.0
    state: np.ndarray = field(default_factory=fresh_state, repr=False, compare=False)

    @property
    def pitch_filtered(self) -> float:
        """Low-passed IMU pitch (rad), what Fig 7 compares and the "pitch" rotation uses."""
        return float(self.state[PITCH_FILTERED])

    @property
    def ground_filtered(self) -> float:
        """Low-passed ground angle, pitch + posture angle (rad)."""
        return float(self.state[GROUND_FILTERED])

    @property
    def target_rad(self) -> float:
        """The ground angle the posture is set for (rad); 0: the flat stage."""
        return float(self.state[TARGET])

    def reset(self) -> None:
        self.state[:] = fresh_state()

    def estimate(self) -> float:
        """The ground angle the robot believes it stands on (rad)."""
        return self.ground_filtered

    def update(self, pitch_rad: float, posture_angle_rad: float, dt_s: float) -> bool:
        """Filter one pitch sample; True when the target ground angle changed."""
        a = low_pass_coefficient(dt_s, self.filter_time_constant_s)
        return recognize_slope(
            self.state,
            pitch_rad,
            posture_angle_rad,
            dt_s,
            a,
            self.reference_pitch_rad,
            self.refine_deadband_rad,
            self.min_hold_s,
        )
