"""The trot controller: ellipse targets through IK, the switches, the expected stance load,
variable impedance wiring, and the stage reporting of Sec III. Pure numpy (no MuJoCo steps)."""

import math

import mujoco
import numpy as np
import pytest

from hunter_env.control import trajectory as tr
from hunter_env.control.gait import (
    TROT_PHASE,
    ControlSwitches,
    GaitParams,
    TrotController,
)
from hunter_env.control.impedance import AdmittanceFilter, critical_damping
from hunter_env.control.kinematics import LEG_SIDE, LegGeometry, leg_fk, leg_ik
from hunter_env.names import STAGES
from hunter_env.world.model import ROBOT_XML

DT = 0.01
GEOM = LegGeometry()
OFF = ControlSwitches(impedance=False, slope_recognition=False)


def nominal_feet(t, prm=None):
    """The paper's ellipse for every leg at time t, written out from Eq (1)-(2) and the
    documented defaults: centre straight below the hip at the initial position (hip to sole),
    stride and height ramped up linearly over start_ramp_s."""
    prm = prm or GaitParams()
    ramp = min(1.0, t / prm.start_ramp_s)
    theta = 2 * math.pi * t / prm.period_s + TROT_PHASE
    x = GEOM.hips[:, 0] + 0.5 * prm.stride_m * ramp * np.sin(theta)
    y = LEG_SIDE * (GEOM.hip_y_m + GEOM.abduction_offset_m)
    z = -(prm.initial_position_m - GEOM.foot_radius_m) + ellipse_z(theta, prm, ramp)
    return np.stack([x, y, z], axis=1)


def ellipse_z(theta, prm, ramp=1.0):
    """Eq (2) with the stance half scaled by ``stance_depth`` (0: a flat stance line)."""
    cos_t = np.cos(theta)
    depth = np.where(cos_t >= 0.0, 1.0, prm.stance_depth)
    return 0.5 * prm.foot_height_m * ramp * depth * cos_t


def run(ctrl, seconds, force=None, yaw=0.0, roll=0.0, pitch=0.0, dt=DT):
    """Step the controller; (times, joint targets, foot targets, offsets) per step."""
    ts, qs, feet, deltas = [], [], [], []
    for _ in range(int(round(seconds / dt))):
        t = ctrl.time_s
        f = np.zeros(4) if force is None else force(ctrl, t)
        qs.append(np.asarray(ctrl.step(dt, roll, pitch, yaw, f), dtype=float))
        ts.append(t)
        feet.append(ctrl.state.foot_target.copy())
        deltas.append(np.array(ctrl.state.delta, copy=True))
    return np.array(ts), np.array(qs), np.array(feet), np.array(deltas)


def expected_load_input(ctrl, t):
    """Foot forces equal to what the controller expects a perfect trot to carry."""
    return ctrl.expected_load(2 * math.pi * t / ctrl.params.period_s + TROT_PHASE)


# -- parameters --------------------------------------------------------------------------------
def test_defaults_are_the_paper_values_with_the_documented_deviations():
    prm = GaitParams()
    assert (prm.stride_m, prm.mass_kg, prm.stiffness_n_per_m) == (0.082, 18.0, 3000.0)
    assert (prm.period_s, prm.foot_height_m) == (0.8, 0.030)  # deviations (docstring)
    # a flat stance line (the lower half less the paper admittance's sag), Eq (5) on the deviation
    assert (prm.stance_depth, prm.admittance_input) == (0.0, "deviation")
    assert prm.damping == pytest.approx(2 * math.sqrt(18.0 * 3000.0), rel=1e-15)
    assert GaitParams(damping_n_s_per_m=300.0).damping == 300.0
    assert prm.no_slip_speed_m_s == pytest.approx(2 * 0.082 / 0.8, rel=1e-15)
    assert 0.44 <= prm.initial_position_m <= 0.45 and 0.11 <= prm.bending_m <= 0.14  # Table I
    assert ControlSwitches.names() == (
        "impedance",
        "position_control",
        "variable_impedance",
        "slope_recognition",
        "lateral_balance",
    )
    assert not ControlSwitches().lateral_balance  # beyond the paper: off by default


@pytest.mark.parametrize(
    "bad, name",
    [
        ({"stride_m": 0.0}, "stride_m"),
        ({"period_s": -1.0}, "period_s"),
        ({"foot_height_m": -0.01}, "foot_height_m"),
        ({"beta": math.nan}, "beta"),
        ({"gamma": math.inf}, "gamma"),
        ({"damping_n_s_per_m": 0.0}, "damping_n_s_per_m"),
        ({"rotation": "body"}, "rotation"),
        ({"stance_depth": -0.1}, "stance_depth"),
        ({"admittance_input": "raw"}, "admittance_input"),
    ],
)
def test_gait_params_reject_bad_values(bad, name):
    with pytest.raises(ValueError, match=name):
        GaitParams(**bad)


# -- the ellipse through IK --------------------------------------------------------------------
def test_ten_periods_without_forces_follow_the_ellipse_through_ik():
    ctrl = TrotController(switches=OFF)
    ts, qs, feet, deltas = run(ctrl, 10 * ctrl.params.period_s)
    assert len(ts) == 800
    for t, q, foot in zip(ts, qs, feet, strict=True):
        want = nominal_feet(t)
        np.testing.assert_allclose(foot, want, atol=1e-15)
        np.testing.assert_allclose(q, leg_ik(want).reshape(12), atol=1e-12)
        np.testing.assert_allclose(leg_fk(q.reshape(4, 3)), want, atol=1e-12)  # IK reaches it
    assert np.all(deltas == 0.0)
    # after the start ramp each foot path spans l_f by h_f in every period (samples hit the
    # extremes because T / 4 is a whole number of control steps)
    last = ts >= 9 * 0.8 - 1e-9
    path = leg_fk_path(qs[last])
    np.testing.assert_allclose(np.ptp(path[:, :, 0], axis=0), 0.082, atol=1e-9)
    depth = ctrl.params.stance_depth
    np.testing.assert_allclose(np.ptp(path[:, :, 2], axis=0), 0.015 * (1 + depth), atol=1e-9)


def leg_fk_path(qs):
    return np.array([leg_fk(q.reshape(4, 3)) for q in qs])


def test_targets_are_finite_and_inside_the_actuator_ranges():
    model = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    lo, hi = model.actuator_ctrlrange.T
    for switches in (ControlSwitches(), OFF):
        ctrl = TrotController(switches=switches)
        for pitch in (0.0, math.radians(15.0)):
            _, qs, _, _ = run(ctrl, 4.0, force=expected_load_input, pitch=pitch)
            assert qs.shape == (400, 12) and np.all(np.isfinite(qs))
            assert np.all((qs >= lo) & (qs <= hi))


def test_swing_report_is_the_upper_half_and_the_trot_pairs():
    ctrl = TrotController(switches=OFF)
    for _ in range(200):
        t = ctrl.time_s
        ctrl.step(DT, 0.0, 0.0, 0.0, np.zeros(4))
        theta = 2 * math.pi * t / 0.8 + TROT_PHASE
        np.testing.assert_array_equal(ctrl.state.swing, np.cos(theta) > 0.0)
        if np.all(np.abs(np.cos(theta)) > 1e-9):
            s = ctrl.state.swing
            assert s[0] == s[3] and s[1] == s[2] and s[0] != s[1]


# -- impedance and the expected stance load ----------------------------------------------------
def test_expected_load_is_half_the_weight_in_stance():
    ctrl = TrotController()
    half = 0.5 * 24.0 * 9.81
    theta = np.array([math.pi, 0.0, math.pi / 2, 3 * math.pi / 2])
    np.testing.assert_allclose(
        ctrl.expected_load(theta), [half, 0.0, half / 2, half / 2], atol=1e-9
    )
    # the blend spans load_blend (10 %) of a half period: full load 0.05 pi past touchdown
    np.testing.assert_allclose(
        ctrl.expected_load(
            np.array([math.pi / 2 + 0.051 * math.pi, math.pi / 2 - 0.051 * math.pi])
        ),
        [half, 0.0],
        atol=1e-9,
    )


def test_the_robot_mass_is_given_once_to_the_controller():
    ctrl = TrotController(robot_mass_kg=30.0)
    assert ctrl.robot_mass_kg == 30.0 and "robot_mass_kg" not in GaitParams.__dataclass_fields__
    assert ctrl.expected_load(math.pi) == pytest.approx(0.5 * 30.0 * 9.81, rel=1e-15)
    ctrl.set_params(GaitParams(stride_m=0.07))  # a new gait keeps the mass
    assert ctrl.expected_load(math.pi) == pytest.approx(0.5 * 30.0 * 9.81, rel=1e-15)
    for bad in (0.0, -1.0, math.nan, "24"):
        with pytest.raises(ValueError, match="robot_mass_kg"):
            TrotController(robot_mass_kg=bad)


def test_the_expected_load_input_gives_zero_offsets_and_the_ellipse():
    # a trot that carries exactly the expected stance load leaves the ellipse untouched: the
    # admittance of the measured force cancels the pre-compensated sag
    ctrl = TrotController(switches=ControlSwitches(slope_recognition=False))
    ts, qs, feet, deltas = run(ctrl, 8.0, force=expected_load_input)
    np.testing.assert_array_equal(deltas, 0.0)
    for t, q in zip(ts, qs, strict=True):
        np.testing.assert_allclose(q, leg_ik(nominal_feet(t)).reshape(12), atol=1e-12)


def test_without_forces_the_stance_feet_are_lowered_by_the_expected_sag():
    # no measured force: the offset is minus the admittance of the expected load m g / 2.
    # The critically damped impulse response is >= 0 with integral 1 / K, so the sag lies
    # in [0, m g / 2 / K] = [0, 3.9 cm], and it gets close to that in mid-stance
    ctrl = TrotController(switches=ControlSwitches(slope_recognition=False))
    ts, _, feet, deltas = run(ctrl, 8.0)
    bound = 0.5 * 24.0 * 9.81 / 3000.0
    assert np.all(deltas <= 0.0) and np.all(-deltas <= bound * (1 + 1e-9))
    assert -deltas.min() > 0.9 * bound
    want = np.array([nominal_feet(t) for t in ts])
    np.testing.assert_allclose(feet[:, :, 2] - want[:, :, 2], deltas, atol=1e-15)


def test_offsets_are_added_along_body_z_and_vanish_without_impedance():
    def push(ctrl, t):
        return expected_load_input(ctrl, t) + np.array([40.0, -20.0, 0.0, 80.0])

    on = TrotController(switches=ControlSwitches(slope_recognition=False))
    ts, _, feet, deltas = run(on, 3.0, force=push)
    want = np.array([nominal_feet(t) for t in ts])
    np.testing.assert_allclose(feet[:, :, :2], want[:, :, :2], atol=1e-15)
    np.testing.assert_allclose(feet[:, :, 2] - want[:, :, 2], deltas, atol=1e-15)
    # a constant extra force F settles at F / K (admittance is linear in the force)
    np.testing.assert_allclose(deltas[-1], np.array([40.0, -20.0, 0.0, 80.0]) / 3000.0, atol=1e-5)
    off = TrotController(switches=OFF)
    ts, qs, feet, deltas = run(off, 3.0, force=push)
    assert np.all(deltas == 0.0)
    np.testing.assert_allclose(feet, np.array([nominal_feet(t) for t in ts]), atol=1e-15)


def test_variable_impedance_signs_levels_and_critical_damping():
    sw = ControlSwitches(slope_recognition=False)
    for yaw_deg, level in ((3.0, 1), (9.0, 4), (-5.0, 2)):
        ctrl = TrotController(switches=sw)
        run(ctrl, 0.1, yaw=math.radians(yaw_deg))
        kappa = 100.0 * level * math.copysign(1.0, yaw_deg)
        assert ctrl.state.impedance_level == level
        np.testing.assert_array_equal(ctrl.state.stiffness, 3000.0 + kappa * LEG_SIDE)
    # roll leaning toward the yaw adds a level
    ctrl = TrotController(switches=sw)
    run(ctrl, 0.1, yaw=math.radians(3.0), roll=math.radians(-3.0))
    assert ctrl.state.impedance_level == 2
    # switched off: nominal stiffness whatever the yaw
    for switches in (ControlSwitches(variable_impedance=False, slope_recognition=False), OFF):
        ctrl = TrotController(switches=switches)
        run(ctrl, 0.1, yaw=math.radians(9.0))
        assert ctrl.state.impedance_level == 0
        np.testing.assert_array_equal(ctrl.state.stiffness, 3000.0)
    # B_i = 2 sqrt(M K_i): the offset is the measured force's admittance with (K_i, B_i) minus
    # the expected load's with the nominal (K, B)
    ctrl = TrotController(switches=sw)
    force = np.array([100.0, 100.0, 50.0, 50.0])
    measured, expected = AdmittanceFilter(4), AdmittanceFilter(4)
    k_i = 3000.0 + 400.0 * LEG_SIDE
    for _ in range(300):
        theta = 2 * math.pi * ctrl.time_s / 0.8 + TROT_PHASE
        ctrl.step(DT, 0.0, 0.0, math.radians(9.0), force)
        measured.step(force, DT, 18.0, critical_damping(18.0, k_i), k_i)
        expected.step(ctrl.expected_load(theta), DT, 18.0, critical_damping(18.0, 3000.0), 3000.0)
        np.testing.assert_allclose(
            ctrl.state.delta, measured.delta - expected.delta, rtol=0.0, atol=1e-15
        )
    assert np.all(measured.delta <= force / k_i * (1 + 1e-12))  # no overshoot


# -- position control and stages ---------------------------------------------------------------
def levelled_trunk(ctrl, ground_of_t, seconds, dt=DT):
    """Close the loop with an ideal plant: the trunk pitch is the ground angle minus the
    posture the controller commands (a perfectly levelled body)."""
    rows = []
    posture = 0.0
    for _ in range(int(round(seconds / dt))):
        t = ctrl.time_s
        ctrl.step(dt, 0.0, ground_of_t(t) - posture, 0.0, np.zeros(4))
        st = ctrl.state
        posture = st.posture_angle_rad
        rows.append((t, st.stage, st.p_m, st.target_slope_rad, st.slope_estimate_rad))
    return np.array(rows)


def slope_between(t0, t1, deg=15.0):
    return lambda t: math.radians(deg) if t0 <= t < t1 else 0.0


def test_no_position_control_keeps_p_at_zero():
    ctrl = TrotController(switches=ControlSwitches(position_control=False))
    _, _, feet, _ = run(ctrl, 6.0, force=expected_load_input, pitch=math.radians(15.0))
    assert ctrl.state.target_slope_rad > math.radians(5.0)  # the slope was recognised ...
    assert ctrl.state.p_m == 0.0 and ctrl.state.stage == STAGES.index("slope")
    # ... but the ellipse centres never moved: x at the hips, z at the initial position
    centre_x = 0.5 * (feet[:, :, 0].max(axis=0) + feet[:, :, 0].min(axis=0))
    np.testing.assert_allclose(centre_x, GEOM.hips[:, 0], atol=1e-12)


@pytest.mark.parametrize("mode", ["ground", "pitch"])
def test_eq3_rotation_modes(mode):
    # "ground" rotates by the ground angle relative to the body (the commanded posture, 0
    # without position control); "pitch" rotates by the filtered pitch once a slope is
    # recognised (Fig 7 literally)
    prm = GaitParams(rotation=mode)
    sw = ControlSwitches(impedance=False, position_control=False)
    ctrl = TrotController(params=prm, switches=sw)
    pitch = math.radians(15.0)
    ts, _, feet, _ = run(ctrl, 4.0, pitch=pitch)
    st = ctrl.state
    assert st.target_slope_rad != 0.0
    rot = 0.0 if mode == "ground" else ctrl.recognizer.pitch_filtered
    assert st.rotation_rad == rot
    # the last foot targets are the nominal ellipse rotated by that angle about its centre
    t = ts[-1]
    theta = 2 * math.pi * t / prm.period_s + TROT_PHASE
    ex, ez = tr.rotate_trajectory(0.5 * prm.stride_m * np.sin(theta), ellipse_z(theta, prm), rot)
    np.testing.assert_allclose(feet[-1][:, 0], GEOM.hips[:, 0] + ex, atol=1e-15)
    np.testing.assert_allclose(
        feet[-1][:, 2], -(prm.initial_position_m - GEOM.foot_radius_m) + ez, atol=1e-15
    )
    if mode == "pitch":
        assert rot == pytest.approx(pitch, abs=math.radians(0.5))


def test_position_control_bends_the_fore_legs_and_shifts_the_hind_legs():
    ctrl = TrotController(switches=ControlSwitches(impedance=False))
    rows = levelled_trunk(ctrl, slope_between(2.0, 1e9), 12.0)
    prm = ctrl.params
    assert rows[-1, 1] == STAGES.index("slope")  # the last movement has ended
    # the target settles within the refine deadband below 15 deg (the filtered estimate
    # approaches 15 deg from below), and the bend is bending * tan(target) / tan(15 deg)
    target = rows[-1, 3]
    band = ctrl.recognizer.refine_deadband_rad
    assert math.radians(15.0) - band <= target <= math.radians(15.0)
    bend = prm.bending_m * math.tan(target) / math.tan(math.radians(15.0))
    assert rows[-1, 2] == pytest.approx(bend, abs=1e-12)
    x, z = ctrl.centers(rows[-1, 2])
    nominal = -(prm.initial_position_m - GEOM.foot_radius_m)
    np.testing.assert_allclose(z, nominal + np.array([1, 1, 0, 0]) * bend, atol=1e-15)
    np.testing.assert_allclose(
        x - GEOM.hips[:, 0], np.array([0, 0, -1, -1]) * bend / prm.gamma, atol=1e-15
    )
    # the trunk is then level on the slope: the posture is the line through the centres
    assert ctrl.state.posture_angle_rad == pytest.approx(
        math.atan2(bend, 2 * GEOM.hip_x_m + bend / prm.gamma), abs=1e-12
    )
    # p(t) is continuous: no step moves it by more than its largest rate 1.5 |D| / duration
    assert np.abs(np.diff(rows[:, 2])).max() <= 1.5 * prm.bending_m / prm.transition_s * DT


def test_stage_reporting_flat_slope_flat():
    ctrl = TrotController(switches=ControlSwitches(impedance=False))
    rows = levelled_trunk(ctrl, slope_between(2.0, 8.0), 14.0)
    t, stage, p, target = rows[:, 0], rows[:, 1].astype(int), rows[:, 2], rows[:, 3]
    up = t < 8.0
    # first: flat, then flat -> slope while p grows, then slope; no recovery before it returns
    seq = [int(s) for i, s in enumerate(stage[up]) if i == 0 or s != stage[up][i - 1]]
    assert seq == [STAGES.index(s) for s in ("flat", "flat_to_slope", "slope")]
    assert np.all(stage[t < 2.0] == 0) and np.all(p[t < 2.0] == 0.0)
    # then, once the filtered pitch sees the flat, slope -> flat; by the end flat again with
    # the nominal posture
    down = stage[~up]
    changes = down[1:][down[1:] != down[:-1]]
    assert down[0] == STAGES.index("slope") and changes[0] == STAGES.index("slope_to_flat")
    assert stage[-1] == 0 and p[-1] == 0.0 and target[-1] == 0.0
    # the stage follows p: growing |p| is stage 1, shrinking is 3, still is 0 (p = 0, to the
    # 1e-9 m within which p counts as arrived) or 2 (on a slope)
    dp = np.diff(np.abs(p))
    s = stage[:-1]
    assert np.all(dp[s == 1] >= 0.0) and np.all(dp[s == 3] <= 0.0)
    assert np.all(np.abs(p[:-1][s == 0]) <= 1e-9) and np.all(target[:-1][s == 2] != 0.0)
    assert np.abs(dp[s == 2]).max() <= 1e-9


def test_no_slope_is_recognised_on_flat_ground_after_the_recovery():
    ctrl = TrotController(switches=ControlSwitches(impedance=False))
    rows = levelled_trunk(ctrl, slope_between(2.0, 8.0), 14.0)
    t, target = rows[:, 0], rows[:, 3]
    recovered = np.nonzero((t >= 8.0) & (target == 0.0))[0][0]  # the recovery target, 0
    assert np.all(target[recovered:] == 0.0)


def test_reset_restores_the_start():
    ctrl = TrotController()
    first = np.array(ctrl.step(DT, 0.0, 0.0, 0.0, np.zeros(4)), dtype=float)
    run(ctrl, 5.0, pitch=math.radians(15.0))
    ctrl.reset()
    assert ctrl.time_s == 0.0 and ctrl.state.p_m == 0.0
    np.testing.assert_array_equal(np.asarray(ctrl.step(DT, 0.0, 0.0, 0.0, np.zeros(4))), first)


# -- the stance half and the admittance's input (docs/paper.md) --------------------------------
@pytest.mark.parametrize("depth", [0.0, 0.5, 1.0])
def test_stance_depth_scales_the_lower_half_only(depth):
    # 1 is Eq (2) as printed (h_f / 2 below the centre at mid-stance), 0 a flat stance line
    prm = GaitParams(foot_height_m=0.08, stance_depth=depth)
    ctrl = TrotController(params=prm, switches=OFF)
    ts, _, feet, _ = run(ctrl, 10 * prm.period_s)
    z = feet[ts >= 2.0][:, :, 2] + (prm.initial_position_m - GEOM.foot_radius_m)
    np.testing.assert_allclose(z.max(axis=0), 0.04, atol=1e-12)
    np.testing.assert_allclose(z.min(axis=0), -0.04 * depth, atol=1e-12)
    for t, foot in zip(ts, feet, strict=True):
        np.testing.assert_allclose(foot, nominal_feet(t, prm), atol=1e-15)


def test_the_force_input_is_eq5_on_the_measured_force_alone():
    # "force" (Fig 8 literally): no expected load is removed, so without forces the offsets
    # stay 0 and a held force f sags the foot by f / K
    prm = GaitParams(admittance_input="force")
    ctrl = TrotController(params=prm, switches=ControlSwitches(slope_recognition=False))
    assert ctrl.expected_load(math.pi) == 0.0
    _, _, _, deltas = run(ctrl, 4.0)
    np.testing.assert_array_equal(deltas, 0.0)
    _, _, _, deltas = run(ctrl, 4.0, force=lambda c, t: np.full(4, 117.72))
    np.testing.assert_allclose(deltas[-1], 117.72 / 3000.0, rtol=1e-6)
