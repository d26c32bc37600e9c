"""What the paper reports, where the report sets our numbers beside it (one home each).

The gait of the paper's Sec III.E simulation (M 18 kg, K 3000 N/m, ...) is the env's
:data:`hunter_env.names.PAPER_ACTION`; the courses are :data:`hunter_env.world.profile.PROFILES`.
"""

from __future__ import annotations

import math

from hunter_env.names import ACTION_NAMES, PAPER_ACTION
from hunter_env.world.profile import PROFILES as COURSES

#: the paper's Sec II.C trajectory ("l_f is 0.75 m, h_f is 0.5 m": read as 0.075 m and 0.05 m)
UNTUNED = {"stride_m": 0.075, "foot_height_m": 0.05}
#: the paper's Table II: body pitch (rad) at these times (s), rotating at the measured pitch
TABLE2_TIMES = (8.0, 8.5, 9.0, 9.5, 10.0)
TABLE2_PAPER = (0.3088, 0.3186, 0.3313, 0.3364, 0.3399)
#: Sec III.A: what the paper's impedance GA found
PAPER_IMPEDANCE = {"mass_kg": 18.43, "stiffness_n_per_m": 2857.54, "damping_n_s_per_m": 458.97}
#: the paper's gait period T (s), Sec III.E
PAPER_PERIOD_S = 1.0
#: Sec III.E's gait by name; its M and K are those of the paper's K sweep (Sec III.A)
PAPER_GAIT = dict(zip(ACTION_NAMES, PAPER_ACTION, strict=True))
#: Sec III.A: the K sweep (N/m, ends included; step 100) at M = PAPER_GAIT["mass_kg"], and the
#: K it chose, PAPER_GAIT["stiffness_n_per_m"]
K_SWEEP_N_PER_M = (2600.0, 3400.0)
K_SWEEP_STEP_N_PER_M = 100.0
#: slope 1's slope (rad): its second segment
SLOPE_RAD = math.radians(COURSES["slope1"][1][1])


def slope_angles_deg(course: str) -> list[float]:
    """The angles (deg) of a named course's sloped segments, in order."""
    return [angle for _, angle in COURSES[course] if angle != 0.0]


def describe_course(course: str) -> str:
    """A named course in words: "flat 1.5 m, 15 deg 1.0 m, ..."."""
    return ", ".join(
        f"flat {length} m" if angle == 0.0 else f"{angle:g} deg {length} m"
        for length, angle in COURSES[course]
    )
