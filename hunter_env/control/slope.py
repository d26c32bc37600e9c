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
from dataclasses import dataclass


def low_pass_coefficient(dt_s: float, time_constant_s: float) -> float:
    """Weight of the new sample in a first-order low-pass y += a (u - y), a = dt / (tau + dt)."""
    return dt_s / (time_constant_s + dt_s) if time_constant_s > 0.0 else 1.0


@dataclass
class SlopeRecognizer:
    """Fig 7 with the posture correction above; angles in rad, pitch positive nose-up."""

    reference_pitch_rad: float = math.radians(5.0)
    #: once on a slope, a target is refined when the estimate leaves it by more than this
    refine_deadband_rad: float = math.radians(2.0)
    filter_time_constant_s: float = 0.5
    #: a new target is not taken before the previous transition had this long (s)
    min_hold_s: float = 1.0
    #: low-passed IMU pitch (rad), what Fig 7 compares and the "pitch" rotation uses
    pitch_filtered: float = 0.0
    #: low-passed ground angle, pitch + posture angle (rad)
    ground_filtered: float = 0.0
    target_rad: float = 0.0
    _since_change_s: float = 1e9

    def reset(self) -> None:
        self.pitch_filtered = 0.0
        self.ground_filtered = 0.0
        self.target_rad = 0.0
        self._since_change_s = 1e9

    def estimate(self) -> float:
        """The ground angle the robot believes it stands on (rad)."""
        return self.ground_filtered

    def update(self, pitch_rad: float, posture_angle_rad: float, dt_s: float) -> bool:
        """Filter one pitch sample; True when the target ground angle changed."""
        a = low_pass_coefficient(dt_s, self.filter_time_constant_s)
        self.pitch_filtered += a * (pitch_rad - self.pitch_filtered)
        self.ground_filtered += a * (pitch_rad + posture_angle_rad - self.ground_filtered)
        self._since_change_s += dt_s
        ground = self.ground_filtered
        band = self.reference_pitch_rad if self.target_rad == 0.0 else self.refine_deadband_rad
        if self._since_change_s >= self.min_hold_s and abs(ground - self.target_rad) > band:
            # close to level counts as flat, so that recovery ends exactly at the nominal posture
            self.target_rad = ground if abs(ground) > self.reference_pitch_rad else 0.0
            self._since_change_s = 0.0
            return True
        return False
