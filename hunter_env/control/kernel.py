"""The control step of :class:`~hunter_env.control.gait.TrotController`, compiled.

:func:`control_step` is one step of the controller (its five parts in ``gait.py``'s docstring)
over plain float arrays: the parameters (packed once per gait, :func:`pack_gait`, once per
controller, :func:`pack_fixed`, and once per control period, :func:`pack_period`); the
controller's state; the report (what ``ControllerState`` shows); the four foot forces in; the
12 joint targets out. It allocates nothing and calls the equation functions of
``trajectory.py``, ``impedance.py``, ``kinematics.py`` and ``slope.py`` (compiled with it,
``compiled/jit.py``), and the controller's own pieces below.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import types

from hunter_env.compiled import fastmath as fm
from hunter_env.compiled.jit import jit, jit_disabled
from hunter_env.compiled.layout import Layout
from hunter_env.control import balance
from hunter_env.control import impedance as imp
from hunter_env.control import kinematics as kin
from hunter_env.control import slope as sl
from hunter_env.control import trajectory as tr
from hunter_env.control.kinematics import LEG_END, LEG_SIDE

GRAVITY = 9.81
NOMINAL_SLOPE_RAD = math.radians(15.0)

# -- parameters (float array, packed per gait; flags 1.0 / 0.0; per-leg blocks of 4) ------------
PARAMS = Layout("controller parameters")
# the control period and what follows from it (pack_period)
P_DT = PARAMS.slot("dt_s")
P_LOW_PASS = PARAMS.slot("low_pass")
# the gait (pack_gait)
P_STRIDE = PARAMS.slot("stride_m")
P_HEIGHT = PARAMS.slot("foot_height_m")
P_PERIOD = PARAMS.slot("period_s")
P_Z0 = PARAMS.slot("center_z_m")
P_BENDING = PARAMS.slot("bending_m")
P_MASS = PARAMS.slot("mass_kg")
P_K = PARAMS.slot("stiffness_n_per_m")
P_B_NOMINAL = PARAMS.slot("damping_n_s_per_m")
P_B_FIXED = PARAMS.slot("fixed_damping_n_s_per_m")
P_HAS_B_FIXED = PARAMS.slot("has_fixed_damping")
P_BETA = PARAMS.slot("beta")
P_GAMMA = PARAMS.slot("gamma")
P_TRANSITION = PARAMS.slot("transition_s")
P_RAMP = PARAMS.slot("start_ramp_s")
P_BLEND_RAD = PARAMS.slot("load_blend_rad")
P_HALF_WEIGHT = PARAMS.slot("half_weight_n")
P_STANCE_DEPTH = PARAMS.slot("stance_depth")
P_ROTATE_PITCH = PARAMS.slot("rotate_by_pitch")
# the lateral balance's gains (beyond the paper: control/balance.py)
P_BAL_KV = PARAMS.slot("balance_velocity_gain_s")
P_BAL_KR = PARAMS.slot("balance_roll_gain_m_per_rad")
P_BAL_KW = PARAMS.slot("balance_roll_rate_gain_m_s_per_rad")
P_BAL_KG = PARAMS.slot("balance_tilt_gain_m_per_rad")
P_BAL_KZ = PARAMS.slot("level_roll_gain_m_per_rad")
P_BAL_LIMIT = PARAMS.slot("balance_limit_m")
# fixed for a controller's life (pack_fixed): the switches, the recognizer, the variable
# impedance and the leg geometry
P_IMPEDANCE = PARAMS.slot("impedance")
P_POSITION = PARAMS.slot("position_control")
P_VARIABLE = PARAMS.slot("variable_impedance")
P_RECOGNITION = PARAMS.slot("slope_recognition")
P_BALANCE = PARAMS.slot("lateral_balance")
#: the lateral balance's filters: the lags of the lateral velocity and of the cross-slope
P_VY_LAG = PARAMS.slot("velocity_lag")
P_TILT_LAG = PARAMS.slot("tilt_lag")
P_VY_TAU = PARAMS.slot("velocity_filter_s")
P_TILT_TAU = PARAMS.slot("tilt_filter_s")
P_TAN_NOMINAL = PARAMS.slot("tan_nominal_slope")
P_REF_PITCH = PARAMS.slot("reference_pitch_rad")
P_DEADBAND = PARAMS.slot("refine_deadband_rad")
P_MIN_HOLD = PARAMS.slot("min_hold_s")
P_YAW_REF = PARAMS.slot("yaw_ref_rad")
P_YAW_STEP = PARAMS.slot("yaw_step_rad")
P_ROLL_REF = PARAMS.slot("roll_ref_rad")
P_KAPPA_STEP = PARAMS.slot("kappa_step_n_per_m")
P_LEVELS = PARAMS.slot("levels")
P_THRUST_GAIN = PARAMS.slot("thrust_gain_per_rad")
P_THRUST_MAX = PARAMS.slot("thrust_max_fraction")
P_THIGH = PARAMS.slot("thigh_m")
P_SHANK = PARAMS.slot("shank_m")
P_ABDUCTION = PARAMS.slot("abduction_offset_m")
P_FOOT_RADIUS = PARAMS.slot("foot_radius_m")
# per leg, in leg order FL, FR, HL, HR
P_HIP_X = PARAMS.block("hip_x_m", 4)
P_FOOT_Y_HIP = PARAMS.block("foot_y_in_hip_m", 4)
P_FOOT_Y = PARAMS.block("foot_y_m", 4)
P_SIDE = PARAMS.block("side", 4)
P_END = PARAMS.block("end", 4)
P_PHASE = PARAMS.block("phase_rad", 4)
N_PARAMS = PARAMS.size

# -- state: the clock, the centre movement p(t), the recognizer, the admittance, scratch -------
STATE = Layout("controller state")
S_TIME = STATE.slot("time_s")
S_P_FROM = STATE.slot("p_from_m")
S_P_TO = STATE.slot("p_to_m")
S_P_START = STATE.slot("p_start_s")
S_SLOPE = STATE.block("slope", sl.STATE_SIZE)
#: (2, 8): delta, then delta'; entries 0-3 filter the measured forces, 4-7 the expected loads
S_ADMITTANCE = STATE.block("admittance", 16)
S_CENTER_X = STATE.block("center_x_m", 4)
S_CENTER_Z = STATE.block("center_z_m", 4)
S_LOAD = STATE.block("expected_load_n", 4)
#: the lateral balance: the lateral velocity low-passed (m/s), the cross-slope estimate (rad),
#: each foot's lateral offset now and at its lift-off (m), whether it was in swing
S_VY = STATE.slot("lateral_velocity_m_s")
S_TILT = STATE.slot("tilt_rad")
S_DY = STATE.block("foot_dy_m", 4)
S_DY_LIFT = STATE.block("foot_dy_lift_m", 4)
S_SWUNG = STATE.block("in_swing", 4)
N_STATE = STATE.size

# -- report: ControllerState's values after a step ------------------------------------------------
REPORT = Layout("controller report")
R_STAGE = REPORT.slot("stage")
R_TARGET = REPORT.slot("target_slope_rad")
R_ESTIMATE = REPORT.slot("slope_estimate_rad")
R_POSTURE = REPORT.slot("posture_angle_rad")
R_ROTATION = REPORT.slot("rotation_rad")
R_P = REPORT.slot("p_m")
R_LEVEL = REPORT.slot("impedance_level")
R_PHASE = REPORT.slot("phase_rad")
R_STIFFNESS = REPORT.block("stiffness_n_per_m", 4)
R_OFFSET = REPORT.block("offset_m", 4)
R_SWING = REPORT.block("swing", 4)
R_FEET_X = REPORT.block("foot_x_m", 4)
R_FEET_Y = REPORT.block("foot_y_m", 4)
R_FEET_Z = REPORT.block("foot_z_m", 4)
R_FORCE = REPORT.block("force_n", 4)
#: the lateral balance: each leg's shortening for the roll levelling (m), the cross-slope
#: estimate (rad)
R_LEVEL_DZ = REPORT.block("level_dz_m", 4)
R_TILT = REPORT.slot("tilt_rad")
N_REPORT = REPORT.size


class KernelArrays(NamedTuple):
    """The three arrays :func:`control_step` works on (what compiled callers are handed,
    :meth:`hunter_env.control.gait.TrotController.compiled_arrays`)."""

    #: the parameters, layout :data:`PARAMS`
    prm: np.ndarray
    #: the state, layout :data:`STATE`
    state: np.ndarray
    #: the report of the last step, layout :data:`REPORT`
    report: np.ndarray


def slope_state(state: np.ndarray) -> np.ndarray:
    """The recognizer's part of a controller state (a view)."""
    return state[S_SLOPE : S_SLOPE + sl.STATE_SIZE]


def pack_gait(out, params, robot_mass_kg: float) -> None:
    """Write a gait's parameters into ``out`` (a parameter array), and what is derived from them
    (:meth:`TrotController.set_params`)."""
    fixed_b = params.damping_n_s_per_m
    out[P_STRIDE] = params.stride_m
    out[P_HEIGHT] = params.foot_height_m
    out[P_PERIOD] = params.period_s
    out[P_Z0] = -(params.initial_position_m - out[P_FOOT_RADIUS])
    out[P_BENDING] = params.bending_m
    out[P_MASS] = params.mass_kg
    out[P_K] = params.stiffness_n_per_m
    out[P_B_NOMINAL] = params.damping
    out[P_B_FIXED] = 0.0 if fixed_b is None else fixed_b
    out[P_HAS_B_FIXED] = fixed_b is not None
    out[P_BETA] = params.beta
    out[P_GAMMA] = params.gamma
    out[P_TRANSITION] = params.transition_s
    out[P_RAMP] = params.start_ramp_s
    out[P_BLEND_RAD] = math.pi * params.load_blend
    # "force": Eq (5) on the measured force alone, so no expected load is removed
    deviation = params.admittance_input == "deviation"
    out[P_HALF_WEIGHT] = 0.5 * robot_mass_kg * GRAVITY if deviation else 0.0
    out[P_STANCE_DEPTH] = params.stance_depth
    out[P_ROTATE_PITCH] = params.rotation == "pitch"
    out[P_BAL_KV] = params.balance_velocity_gain_s
    out[P_BAL_KR] = params.balance_roll_gain_m_per_rad
    out[P_BAL_KW] = params.balance_roll_rate_gain_m_s_per_rad
    out[P_BAL_KG] = params.balance_tilt_gain_m_per_rad
    out[P_BAL_KZ] = params.level_roll_gain_m_per_rad
    out[P_BAL_LIMIT] = params.balance_limit_m


def pack_fixed(out, switches, geometry, variable, recognizer, phase) -> None:
    """Write what is fixed for a controller's life into ``out``: the switches, the leg
    geometry, the variable impedance and the recognizer's settings, the legs' phases."""
    scalars = {
        P_IMPEDANCE: switches.impedance,
        P_POSITION: switches.position_control,
        P_VARIABLE: switches.variable_impedance,
        P_RECOGNITION: switches.slope_recognition,
        P_BALANCE: switches.lateral_balance,
        P_VY_TAU: balance.VELOCITY_FILTER_S,
        P_TILT_TAU: balance.TILT_FILTER_S,
        P_TAN_NOMINAL: math.tan(NOMINAL_SLOPE_RAD),
        P_REF_PITCH: recognizer.reference_pitch_rad,
        P_DEADBAND: recognizer.refine_deadband_rad,
        P_MIN_HOLD: recognizer.min_hold_s,
        P_YAW_REF: variable.yaw_ref_rad,
        P_YAW_STEP: variable.yaw_step_rad,
        P_ROLL_REF: variable.roll_ref_rad,
        P_KAPPA_STEP: variable.kappa_step_n_per_m,
        P_LEVELS: variable.levels,
        P_THRUST_GAIN: variable.thrust_gain_per_rad,
        P_THRUST_MAX: variable.thrust_max_fraction,
        P_THIGH: geometry.thigh_m,
        P_SHANK: geometry.shank_m,
        P_ABDUCTION: geometry.abduction_offset_m,
        P_FOOT_RADIUS: geometry.foot_radius_m,
    }
    for index, value in scalars.items():
        out[index] = float(value)
    out[P_HIP_X : P_HIP_X + 4] = geometry.hips[:, 0]
    out[P_FOOT_Y_HIP : P_FOOT_Y_HIP + 4] = LEG_SIDE * geometry.abduction_offset_m
    out[P_FOOT_Y : P_FOOT_Y + 4] = LEG_SIDE * (geometry.hip_y_m + geometry.abduction_offset_m)
    out[P_SIDE : P_SIDE + 4] = LEG_SIDE
    out[P_END : P_END + 4] = LEG_END
    out[P_PHASE : P_PHASE + 4] = phase


def pack_period(out, dt_s: float, recognizer) -> None:
    """Write the control period and what is derived from it into ``out``."""
    out[P_DT] = dt_s
    out[P_LOW_PASS] = sl.low_pass_coefficient(dt_s, recognizer.filter_time_constant_s)
    out[P_VY_LAG] = balance.lag_coefficient(dt_s, out[P_VY_TAU])
    out[P_TILT_LAG] = balance.lag_coefficient(dt_s, out[P_TILT_TAU])


# -- the controller's pieces (Sec III) -------------------------------------------------------------
@jit
def target_bend(ground_rad, bending_m, tan_nominal):
    """Signed bend for a ground angle: + bends the fore legs (uphill), - the hind legs:
    ``bending_m`` on the nominal 15 deg slope (``tan_nominal`` = tan 15 deg), scaled by
    tan(angle) / tan(15 deg) on others, never more than ``bending_m`` (the bending effector is
    the most the legs bend)."""
    b = bending_m * math.tan(ground_rad) / tan_nominal
    return max(-bending_m, min(bending_m, b))


@jit
def ellipse_centers(p_m, hip_x, end, z0_m, gamma, xs, zs):
    """Ellipse centres (x, z) of the four legs (body frame) for a centre movement p, into xs,
    zs: the uphill side (``end`` * p > 0) bends by |p| (Eq 6), the downhill side moves downhill
    by p / gamma (Eq 9)."""
    for i in range(4):  # element by element: a slice assignment costs seconds of compilation
        xs[i], zs[i] = hip_x[i], z0_m
    if p_m != 0.0:
        bend_z = tr.center_shift_z(abs(p_m))
        shift_x = tr.center_shift_x(-p_m, gamma)
        for i in range(4):
            if end[i] * p_m > 0.0:
                zs[i] += bend_z
            else:
                xs[i] += shift_x


@jit
def posture_angle(xs, zs):
    """Angle (rad) between the body x axis and the line through fore and hind centres."""
    dx = 0.5 * (xs[0] + xs[1]) - 0.5 * (xs[2] + xs[3])
    dz = 0.5 * (zs[0] + zs[1]) - 0.5 * (zs[2] + zs[3])
    return math.atan2(dz, dx)


@jit
def expected_load(theta, blend_rad, half_weight_n):
    """The share of body weight a foot is expected to carry along body z (N): ``half_weight_n``
    (m g / 2) in the stance half of the ellipse, 0 in swing, blended linearly over ``blend_rad``
    (pi times the blend fraction of a half period) around the touchdown and lift-off points."""
    cos_t = fm.cos(theta)
    if blend_rad > 0.0:
        # near the switch points |cos theta| is the phase distance (rad) from them
        w = fm.clip(0.5 - cos_t / blend_rad, 0.0, 1.0)
    else:
        w = fm.where(cos_t < 0.0, 1.0, 0.0)
    return w * half_weight_n


# -- the step: its five parts (gait.py's docstring), then the step itself ------------------------
@jit(inline=True)
def move_center(prm, state, t, pitch, cx, cz):
    """Parts 1-2: the centre-point polynomial p(t) (Eq (6), (9)) and the ellipse centres it
    gives (into ``cx``, ``cz``), the slope recognition (Fig 7), which starts a new movement
    toward the target's bend, and the ellipse's rotation (Eq (3)). Returns (p now, the posture
    angle, the target ground angle, the rotation), rad and m."""
    slope = state[S_SLOPE : S_SLOPE + sl.STATE_SIZE]
    recognition = prm[P_RECOGNITION] != 0.0
    p_now = tr.center_polynomial(
        t, state[S_P_START], prm[P_TRANSITION], state[S_P_FROM], state[S_P_TO]
    )
    ellipse_centers(
        p_now, prm[P_HIP_X : P_HIP_X + 4], prm[P_END : P_END + 4], prm[P_Z0], prm[P_GAMMA], cx, cz
    )
    posture = posture_angle(cx, cz)
    if recognition and t >= prm[P_RAMP]:
        a, ref, band, hold = prm[P_LOW_PASS], prm[P_REF_PITCH], prm[P_DEADBAND], prm[P_MIN_HOLD]
        changed = sl.recognize_slope(slope, pitch, posture, prm[P_DT], a, ref, band, hold)
        if changed and prm[P_POSITION] != 0.0:
            state[S_P_FROM] = p_now
            state[S_P_TO] = target_bend(slope[sl.TARGET], prm[P_BENDING], prm[P_TAN_NOMINAL])
            state[S_P_START] = t
    target = slope[sl.TARGET] if recognition else 0.0
    if prm[P_ROTATE_PITCH] == 0.0:
        rot = posture
    else:
        rot = slope[sl.PITCH_FILTERED] if target != 0.0 else 0.0
    return p_now, posture, target, rot


@jit(inline=True)
def balance_feet(prm, state, report, ramp, base, roll, roll_rate, vy):
    """Part 3a, beyond the paper (control/balance.py): the lateral foot placement of each swing
    foot (blended in over the swing, held through the stance) into the state, the roll
    levelling's leg shortenings and the cross-slope estimate into the report; both ramped in
    with the start-up (``ramp``: :func:`~hunter_env.control.trajectory.start_ramp`; ``base``:
    the gait phase of leg phase 0). Nothing where the balance is switched off (the report's
    entries 0)."""
    if prm[P_BALANCE] == 0.0:
        report[R_TILT] = 0.0
        for i in range(4):
            report[R_LEVEL_DZ + i] = 0.0
        return
    vy_f = balance.low_pass(state[S_VY], vy, prm[P_VY_LAG])
    state[S_VY] = vy_f
    # the lateral posture the legs commanded at the last step, left feet against right
    left = 0.5 * (report[R_LEVEL_DZ] + report[R_LEVEL_DZ + 2])
    right = 0.5 * (report[R_LEVEL_DZ + 1] + report[R_LEVEL_DZ + 3])
    width = prm[P_FOOT_Y] - prm[P_FOOT_Y + 1]
    tilt = balance.tilt_update(
        state[S_TILT], roll, math.atan2(left - right, width), prm[P_TILT_LAG]
    )
    state[S_TILT] = tilt
    report[R_TILT] = tilt
    cmd = ramp * balance.placement(
        vy_f, roll, roll_rate, tilt, prm[P_BAL_KV], prm[P_BAL_KR], prm[P_BAL_KW],
        prm[P_BAL_KG], prm[P_BAL_LIMIT],
    )  # fmt: skip
    for i in range(4):
        s = balance.swing_share(base + prm[P_PHASE + i])
        if s > 0.0:
            if state[S_SWUNG + i] == 0.0:  # lift-off: blend from where the foot stood
                state[S_DY_LIFT + i] = state[S_DY + i]
            lift = state[S_DY_LIFT + i]
            state[S_DY + i] = lift + balance.swing_blend(s) * (cmd - lift)
            state[S_SWUNG + i] = 1.0
        else:
            state[S_SWUNG + i] = 0.0
        side = prm[P_SIDE + i]
        report[R_LEVEL_DZ + i] = ramp * balance.level_offset(
            side, side * prm[P_FOOT_Y + i], tilt, roll, prm[P_BAL_KZ]
        )


@jit(inline=True)
def place_feet(prm, report, ramp, base, yaw, p_now, rot, cx, cz, loads):
    """Part 3, per leg: the ellipse (Eq 1-2) with the heights of Eq (7)-(8), rotated (Eq 3),
    about its centre; the yaw control's thrust (Sec III.C) lengthens one side's stride. The
    desired foot points and the swing flags into ``report``, the expected loads into ``loads``;
    ``ramp`` and ``base`` as :func:`balance_feet` takes them."""
    yaw_control = prm[P_IMPEDANCE] != 0.0 and prm[P_VARIABLE] != 0.0
    thrust_gain = prm[P_THRUST_GAIN] if yaw_control else 0.0
    stride = prm[P_STRIDE] * ramp
    h_nominal = prm[P_HEIGHT] * ramp
    h_up, h_low = tr.compensated_heights(prm[P_HEIGHT], abs(p_now), prm[P_BETA])
    # the stance half's depth (GaitParams.stance_depth: 0 a flat stance line, 1 Eq (2) as printed)
    h_up, h_low = h_up * ramp, h_low * ramp * prm[P_STANCE_DEPTH]
    h_stance = h_nominal * prm[P_STANCE_DEPTH]
    for i in range(4):
        theta = base + prm[P_PHASE + i]
        if prm[P_END + i] * p_now > 0.0:  # a bending leg carries the compensated heights
            ez = tr.ellipse_z(theta, h_up, h_low)
        else:
            ez = tr.ellipse_z(theta, h_nominal, h_stance)
        stride_i = tr.thrust_stride(stride, yaw, prm[P_SIDE + i], thrust_gain, prm[P_THRUST_MAX])
        ex, ez = tr.rotate_trajectory(tr.ellipse_x(theta, stride_i), ez, rot)
        report[R_FEET_X + i] = cx[i] + ex
        report[R_FEET_Z + i] = cz[i] + ez
        if prm[P_BALANCE] != 0.0:  # the roll levelling shortens the leg
            report[R_FEET_Z + i] += report[R_LEVEL_DZ + i]
        loads[i] = expected_load(theta, prm[P_BLEND_RAD], prm[P_HALF_WEIGHT])
        report[R_SWING + i] = tr.in_swing(theta)


@jit(inline=True)
def comply(prm, state, report, roll, yaw, force, loads):
    """Part 4: the admittance along body z (Eq 5) with the variable stiffness of Eq (10): each
    leg's stiffness and offset into ``report``, the offset added to its desired foot height.
    Returns the impedance level (0 with fixed impedance or none)."""
    k_nom, level = prm[P_K], 0
    for i in range(4):
        report[R_STIFFNESS + i] = k_nom
        report[R_OFFSET + i] = 0.0
    if prm[P_IMPEDANCE] == 0.0:
        return level
    if prm[P_VARIABLE] != 0.0:
        level = imp.impedance_level(
            yaw, roll, prm[P_YAW_REF], prm[P_YAW_STEP], prm[P_ROLL_REF], int(prm[P_LEVELS])
        )
        for i in range(4):
            report[R_STIFFNESS + i] = imp.leg_stiffness(
                k_nom, prm[P_KAPPA_STEP], level, yaw, prm[P_SIDE + i]
            )
    mass, dt = prm[P_MASS], prm[P_DT]
    delta = state[S_ADMITTANCE : S_ADMITTANCE + 8]
    rate = state[S_ADMITTANCE + 8 : S_ADMITTANCE + 16]
    for i in range(4):
        k_i = report[R_STIFFNESS + i]
        b_i = prm[P_B_FIXED] if prm[P_HAS_B_FIXED] != 0.0 else imp.critical_damping(mass, k_i)
        delta[i], rate[i] = imp.admittance_step(delta[i], rate[i], force[i], dt, mass, b_i, k_i)
        j = i + 4
        delta[j], rate[j] = imp.admittance_step(
            delta[j], rate[j], loads[i], dt, mass, prm[P_B_NOMINAL], k_nom
        )
    for i in range(4):
        report[R_OFFSET + i] = delta[i] - delta[i + 4]
        report[R_FEET_Z + i] += report[R_OFFSET + i]
    return level


@jit(inline=True)
def solve_joints(prm, state, report, q):
    """Part 5: the 12 joint targets of the desired foot points (analytic inverse kinematics)
    into ``q``; with the lateral balance, each foot moved sideways by its offset."""
    thigh, shank, abduction = prm[P_THIGH], prm[P_SHANK], prm[P_ABDUCTION]
    for i in range(4):
        px = report[R_FEET_X + i] - prm[P_HIP_X + i]
        py, pz = prm[P_FOOT_Y_HIP + i], report[R_FEET_Z + i]
        if prm[P_BALANCE] != 0.0:
            py += state[S_DY + i]
        q[3 * i], q[3 * i + 1], q[3 * i + 2] = kin.joints_for_foot(
            px, py, pz, prm[P_SIDE + i], thigh, shank, abduction
        )


@jit(inline=True)
def write_report(prm, state, report, target, posture, rot, p_now, level, force):
    """What :class:`~hunter_env.control.gait.ControllerState` shows after the step: the stage,
    the slope's target and estimate, the posture, the rotation, p, the impedance level, the
    feet's y, the forces given, and the phase at the advanced clock."""
    p_from, p_to = state[S_P_FROM], state[S_P_TO]
    if abs(p_to - p_now) > 1e-9:
        report[R_STAGE] = 1 if abs(p_to) > abs(p_from) else 3
    else:
        report[R_STAGE] = 2 if target != 0.0 else 0
    report[R_TARGET] = target
    report[R_ESTIMATE] = state[S_SLOPE + sl.GROUND_FILTERED]
    report[R_POSTURE] = posture
    report[R_ROTATION] = rot
    report[R_P] = p_now
    report[R_LEVEL] = level
    for i in range(4):
        report[R_FEET_Y + i] = prm[P_FOOT_Y + i]
        if prm[P_BALANCE] != 0.0:
            report[R_FEET_Y + i] += state[S_DY + i]
        report[R_FORCE + i] = force[i]
    report[R_PHASE] = tr.gait_phase(state[S_TIME], prm[P_PERIOD], 0.0)


@jit
def control_step(prm, state, report, roll, pitch, yaw, force, q, roll_rate, vy):
    """One control step (``gait.py``'s docstring, parts 1-5): the 12 joint targets into ``q``;
    ``state`` advanced by prm[P_DT]; ``report`` rewritten. Angles in rad, ``force``: the four
    foot forces along the trunk z axis (N); ``roll_rate`` (rad/s) and ``vy`` (the trunk's
    lateral velocity, body frame, m/s): the lateral balance's inputs."""
    t = state[S_TIME]
    cx = state[S_CENTER_X : S_CENTER_X + 4]
    cz = state[S_CENTER_Z : S_CENTER_Z + 4]
    loads = state[S_LOAD : S_LOAD + 4]
    p_now, posture, target, rot = move_center(prm, state, t, pitch, cx, cz)
    ramp = tr.start_ramp(t, prm[P_RAMP])
    base = tr.gait_phase(t, prm[P_PERIOD], 0.0)
    balance_feet(prm, state, report, ramp, base, roll, roll_rate, vy)
    place_feet(prm, report, ramp, base, yaw, p_now, rot, cx, cz, loads)
    level = comply(prm, state, report, roll, yaw, force, loads)
    solve_joints(prm, state, report, q)
    state[S_TIME] = t + prm[P_DT]
    write_report(prm, state, report, target, posture, rot, p_now, level, force)


#: the argument types :meth:`TrotController.step` passes: float64 arrays and float angles
STEP_SIGNATURE = (
    (types.float64[::1],) * 3 + (types.float64,) * 3 + (types.float64[::1],) * 2
    + (types.float64,) * 2
)  # fmt: skip


def compile_step() -> None:
    """Compile :func:`control_step` for :data:`STEP_SIGNATURE` now (or load it from the cache):
    a process that builds a controller before it forks workers hands them compiled code."""
    if not jit_disabled():
        control_step.compile(STEP_SIGNATURE)
