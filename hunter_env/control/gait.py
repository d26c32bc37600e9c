"""The trot controller of the paper (Sec II-III): it combines the pieces in one control step.

Per control step, from the IMU angles and the four foot forces:

1. slope recognition (Fig 7, ``slope.py``) updates the ground-angle target;
2. a new target starts the centre-point movement p(t) (Eq (6), (9)) toward the posture that keeps
   the trunk level: the legs on the uphill side bend by ``bending * tan(target) / tan(15 deg)``
   and the downhill legs move downhill by p / gamma; back to 0 on reaching flat (Sec III.D);
3. each foot follows the ellipse of Eq (1)-(2) with the heights of Eq (7)-(8), rotated by Eq (3);
4. the admittance of Eq (5) (variable stiffness, Eq (10)) turns the foot force into an offset
   along the body z axis, added to the desired foot position;
5. analytic inverse kinematics gives the 12 joint targets for the position actuators.

Trot: FL and HR share alpha = 0, FR and HL alpha = pi. Angles: roll about x (left side up
positive), pitch nose-up positive, yaw about z (nose left positive), all rad.

The step itself is compiled (``control/kernel.py``); this module holds its parameters, its
report and the Python API.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from hunter_env import _validate as check
from hunter_env.control import kernel as kn
from hunter_env.control.impedance import VariableImpedance, critical_damping
from hunter_env.control.kinematics import LegGeometry
from hunter_env.control.slope import SlopeRecognizer

#: trot: FL and HR in phase, FR and HL half a period later
TROT_PHASE = np.array([0.0, math.pi, math.pi, 0.0])
#: HUNTER's total mass (kg), the default of the expected stance load m g / 2
ROBOT_MASS_KG = 24.0


@dataclass(frozen=True)
class GaitParams:
    """Trajectory and impedance parameters.

    Defaults: the paper's Sec III.E simulation (l_f 0.082 m, M 18 kg, K 3000 N/m, ...) except
    the period T, 0.8 s, and the foot height h_f, 0.030 m (hunter_env/assets/README.md
    "Deviations").
    """

    stride_m: float = 0.082
    foot_height_m: float = 0.030
    period_s: float = 0.8
    #: vertical hip-to-sole distance at the ellipse centre ("initial position", Table I)
    initial_position_m: float = 0.445
    #: fore/hind leg-height difference on the 15 deg slope ("bending effector", Table I)
    bending_m: float = 0.134
    mass_kg: float = 18.0
    stiffness_n_per_m: float = 3000.0
    #: None: critical, B = 2 sqrt(M K)
    damping_n_s_per_m: float | None = None
    #: Eq (7)-(8) gain
    beta: float = 10.0
    #: Eq (9) gain
    gamma: float = 4.0
    #: duration of one centre-point movement p(t) (s)
    transition_s: float = 1.0
    #: time over which stride and height ramp up from a standing start (s)
    start_ramp_s: float = 1.0
    #: fraction of a half period over which the expected stance load is blended in and out
    load_blend: float = 0.1
    #: "ground": rotate the ellipse by the estimated ground angle relative to the body (default);
    #: "pitch": rotate it by the measured pitch once a slope is recognised (Fig 7 literally)
    rotation: str = "ground"
    #: depth of the stance (lower) half of the ellipse as a fraction of its upper half's height:
    #: 1 is Eq (2) as printed, the stance foot h_f / 2 below the centre at mid-stance;
    #: 0 (default) a flat stance line through the centre, what Eq (2)'s lower half becomes once the
    #: paper's admittance sag m g / (2 K) ~ h_f / 2 is taken out with the expected load (the
    #: reading the evidence favours: docs/paper.md "The foot trajectory (Eq 1-3)")
    stance_depth: float = 0.0
    #: what drives the admittance of Eq (5): "deviation", the foot force minus the expected
    #: stance load m g / 2 (both through Eq (5)); "force", the measured foot force itself, as
    #: Fig 8 draws it (docs/paper.md "Admittance and the expected stance load (Eq 5)")
    admittance_input: str = "deviation"
    #: the lateral balance's gains (beyond the paper, ``ControlSwitches.lateral_balance``;
    #: control/balance.py): the swing foot's lateral offset per m/s of lateral velocity (s), per
    #: rad of roll (m/rad), per rad/s of roll rate (m s/rad), per rad of cross-slope (m/rad), and
    #: its limit (m); the roll levelling's leg shortening per rad of roll (m/rad). The defaults
    #: are docs/balance.md's measured choice: the velocity and levelling terms; the roll, roll
    #: rate and cross-slope terms measured no help (or harm) and are off
    balance_velocity_gain_s: float = 0.25
    balance_roll_gain_m_per_rad: float = 0.0
    balance_roll_rate_gain_m_s_per_rad: float = 0.0
    balance_tilt_gain_m_per_rad: float = 0.0
    level_roll_gain_m_per_rad: float = 0.3
    balance_limit_m: float = 0.08

    def __post_init__(self) -> None:
        positive = (
            "stride_m",
            "period_s",
            "initial_position_m",
            "mass_kg",
            "stiffness_n_per_m",
            "beta",
            "gamma",
        )
        nonneg = (
            "foot_height_m",
            "bending_m",
            "transition_s",
            "start_ramp_s",
            "load_blend",
            "stance_depth",
            "balance_velocity_gain_s",
            "balance_roll_gain_m_per_rad",
            "balance_roll_rate_gain_m_s_per_rad",
            "balance_tilt_gain_m_per_rad",
            "level_roll_gain_m_per_rad",
            "balance_limit_m",
        )
        for name in positive + nonneg:
            check.number("gait parameter", name, getattr(self, name), strict=name in positive)
        if self.damping_n_s_per_m is not None and not self.damping_n_s_per_m > 0:
            raise ValueError(
                f"damping_n_s_per_m must be > 0 or None, got {self.damping_n_s_per_m!r}"
            )
        if self.rotation not in ("ground", "pitch"):
            raise ValueError(f"rotation must be 'ground' or 'pitch', got {self.rotation!r}")
        if self.admittance_input not in ("deviation", "force"):
            raise ValueError(
                f"admittance_input must be 'deviation' or 'force', got {self.admittance_input!r}"
            )

    @property
    def damping(self) -> float:
        if self.damping_n_s_per_m is not None:
            return self.damping_n_s_per_m
        return float(critical_damping(self.mass_kg, self.stiffness_n_per_m))

    @property
    def no_slip_speed_m_s(self) -> float:
        """One stride per half period: the speed of a foot on the stance half of the ellipse."""
        return 2.0 * self.stride_m / self.period_s


@dataclass(frozen=True)
class ControlSwitches:
    """Each part of the controller can be switched off for the paper's ablations."""

    impedance: bool = True
    position_control: bool = True
    variable_impedance: bool = True
    slope_recognition: bool = True
    #: the lateral balance, beyond the paper (control/balance.py); off: the paper's controller
    lateral_balance: bool = False

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


class ControllerState:
    """What the controller reports about itself after each step (for observations and plots).

    A live view of the control step's report: read at any time, it gives the last step's values
    as plain Python values (per-leg values as lists in leg order FL, FR, HL, HR); the properties
    ``stiffness``, ``delta``, ``swing`` and ``foot_target`` give numpy arrays.
    """

    def __init__(self, report: np.ndarray) -> None:
        self._report = report

    def _legs(self, start: int) -> list:
        return self._report[start : start + 4].tolist()

    @property
    def stage(self) -> int:
        """Index into ``names.STAGES``: 0 flat, 1 flat_to_slope, 2 slope, 3 slope_to_flat."""
        return int(self._report[kn.R_STAGE])

    @property
    def target_slope_rad(self) -> float:
        return float(self._report[kn.R_TARGET])

    @property
    def slope_estimate_rad(self) -> float:
        return float(self._report[kn.R_ESTIMATE])

    @property
    def posture_angle_rad(self) -> float:
        return float(self._report[kn.R_POSTURE])

    @property
    def rotation_rad(self) -> float:
        return float(self._report[kn.R_ROTATION])

    @property
    def p_m(self) -> float:
        return float(self._report[kn.R_P])

    @property
    def impedance_level(self) -> int:
        return int(self._report[kn.R_LEVEL])

    @property
    def phase_rad(self) -> float:
        """The ellipse angle theta of FL and HR (rad, Eq (1)-(2), alpha = 0) at the controller's
        clock: after a step, the time of the state that step's targets lead to."""
        return float(self._report[kn.R_PHASE])

    @property
    def stiffness_n_per_m(self) -> list[float]:
        return self._legs(kn.R_STIFFNESS)

    @property
    def offsets_m(self) -> list[float]:
        return self._legs(kn.R_OFFSET)

    @property
    def in_swing(self) -> list[bool]:
        return [v != 0.0 for v in self._legs(kn.R_SWING)]

    @property
    def feet_xyz(self) -> tuple[list[float], list[float], list[float]]:
        """The desired foot points' x, y, z (three lists of four, body frame, m)."""
        return self._legs(kn.R_FEET_X), self._legs(kn.R_FEET_Y), self._legs(kn.R_FEET_Z)

    @property
    def foot_force_n(self) -> list[float]:
        """The foot forces along the trunk z axis the step was given (N, the admittance's
        input)."""
        return self._legs(kn.R_FORCE)

    @property
    def stiffness(self) -> np.ndarray:
        """Each leg's impedance stiffness K_i (N/m)."""
        return np.array(self.stiffness_n_per_m)

    @property
    def delta(self) -> np.ndarray:
        """Each foot's admittance offset along body z (m), expected-load sag removed."""
        return np.array(self.offsets_m)

    @property
    def swing(self) -> np.ndarray:
        return np.array(self.in_swing, dtype=bool)

    @property
    def foot_target(self) -> np.ndarray:
        """Desired foot points (4, 3) in the body frame, offsets included (m)."""
        return np.array(self.feet_xyz).T


class TrotController:
    """Stateful trot controller; call :meth:`reset`, then :meth:`step` at the control rate.

    The step is :func:`hunter_env.control.kernel.control_step`, compiled, on three float arrays:
    the parameters (the fixed ones packed at construction, the gait's by :meth:`set_params`, the
    period's when the control period changes), the state and the report (:attr:`state`). The
    admittance filters of the four feet are 8 filter states in the kernel (the
    :class:`~hunter_env.control.impedance.AdmittanceFilter` recursion, Eq (5)): entries
    0-3 filter the measured foot forces with each leg's K_i, entries 4-7 the expected stance
    loads with the nominal K (their difference is the offset added to the foot target). The
    switches, geometry, variable impedance, recognizer settings and robot mass are fixed at
    construction.
    """

    def __init__(
        self,
        params: GaitParams | None = None,
        switches: ControlSwitches | None = None,
        geometry: LegGeometry | None = None,
        variable_impedance: VariableImpedance | None = None,
        recognizer: SlopeRecognizer | None = None,
        robot_mass_kg: float = ROBOT_MASS_KG,
    ) -> None:
        self._robot_mass_kg = check.number(
            "TrotController", "robot_mass_kg", robot_mass_kg, strict=True
        )
        self._switches = switches or ControlSwitches()
        self._geometry = geometry or LegGeometry()
        self._variable = variable_impedance or VariableImpedance()
        self._prm = np.zeros(kn.N_PARAMS)
        self._state = np.zeros(kn.N_STATE)
        self._report = np.zeros(kn.N_REPORT)
        self._q = np.zeros(12)
        self._arrays = kn.KernelArrays(self._prm, self._state, self._report)
        #: the slope recognizer (its settings, and a view of this controller's state)
        self.recognizer = replace(
            recognizer or SlopeRecognizer(), state=kn.slope_state(self._state)
        )
        #: the report of the last step
        self.state = ControllerState(self._report)
        kn.pack_fixed(
            self._prm, self._switches, self._geometry, self._variable, self.recognizer, TROT_PHASE
        )
        self._dt_s = 0.0
        kn.pack_period(self._prm, self._dt_s, self.recognizer)
        self.set_params(params or GaitParams())
        self.reset()
        kn.compile_step()

    # -- settings ---------------------------------------------------------------------------------
    @property
    def params(self) -> GaitParams:
        return self._params

    @property
    def switches(self) -> ControlSwitches:
        return self._switches

    @property
    def robot_mass_kg(self) -> float:
        """The robot's total mass, for the expected stance load m g / 2 (kg)."""
        return self._robot_mass_kg

    def set_params(self, params: GaitParams) -> None:
        """Change the gait parameters between steps (the env's action); state is kept."""
        self._params = params
        kn.pack_gait(self._prm, params, self._robot_mass_kg)

    def reset(self) -> None:
        self._state[:] = 0.0
        self.recognizer.reset()
        self._report[:] = 0.0
        self._report[kn.R_STIFFNESS : kn.R_STIFFNESS + 4] = self._params.stiffness_n_per_m

    @property
    def time_s(self) -> float:
        """The controller's clock (s): 0 at reset, + dt per step."""
        return float(self._state[kn.S_TIME])

    # -- pieces --------------------------------------------------------------------------------
    def centers(self, p: float) -> tuple[np.ndarray, np.ndarray]:
        """Ellipse centres (x, z) per leg in the body frame for a signed centre movement p."""
        xs, zs, prm = np.zeros(4), np.zeros(4), self._prm
        kn.ellipse_centers(
            float(p),
            prm[kn.P_HIP_X : kn.P_HIP_X + 4],
            prm[kn.P_END : kn.P_END + 4],
            prm[kn.P_Z0],
            prm[kn.P_GAMMA],
            xs,
            zs,
        )
        return xs, zs

    @staticmethod
    def posture_angle(x, z) -> float:
        """Angle (rad) between the body x axis and the line through fore and hind centres."""
        return kn.posture_angle(np.asarray(x, dtype=float), np.asarray(z, dtype=float))

    def expected_load(self, theta):
        """The share of body weight a foot is expected to carry along body z (N): m g / 2 in the
        stance half of the ellipse, 0 in swing, blended linearly over ``load_blend`` of a half
        period around the touchdown and lift-off points (floats or arrays)."""
        return kn.expected_load(theta, self._prm[kn.P_BLEND_RAD], self._prm[kn.P_HALF_WEIGHT])

    # -- the control step -----------------------------------------------------------------------
    def compiled_arrays(self, dt_s: float) -> kn.KernelArrays:
        """The arrays for compiled code that calls :func:`kernel.control_step` itself (the
        episode loop, :mod:`hunter_env.loop`), with the control period ``dt_s`` packed as
        :meth:`step` packs it."""
        if dt_s != self._dt_s:
            self._dt_s = dt_s
            kn.pack_period(self._prm, dt_s, self.recognizer)
        return self._arrays

    def step(
        self,
        dt_s: float,
        roll: float,
        pitch: float,
        yaw: float,
        foot_force_z,
        out: np.ndarray | None = None,
        roll_rate: float = 0.0,
        lateral_velocity: float = 0.0,
    ):
        """One control step; the 12 joint targets (FL, FR, HL, HR x abduction, hip, knee).

        Angles in rad (floats); ``foot_force_z``: the four feet's contact force along the trunk z
        axis (N; a float64 array is used as it is); ``roll_rate`` (rad/s) and
        ``lateral_velocity`` (m/s, body frame): the lateral balance's inputs. Returns a list of
        12 floats, or, with ``out`` (a float64 array of 12, e.g. MuJoCo's ``data.ctrl``), writes
        them there and returns ``out``.
        """
        prm, state, report = self.compiled_arrays(dt_s)
        if type(foot_force_z) is not np.ndarray:
            foot_force_z = np.asarray(foot_force_z, dtype=np.float64)
        q = self._q if out is None else out
        kn.control_step(
            prm, state, report, roll, pitch, yaw, foot_force_z, q, roll_rate, lateral_velocity
        )
        return q.tolist() if out is None else out
