"""Leg FK / IK against each other and against MuJoCo's kinematics of assets/hunter.xml."""

import math

import mujoco
import numpy as np
import pytest

from hunter_env.control.gait import GaitParams
from hunter_env.control.kinematics import LEG_SIDE, LegGeometry, leg_fk, leg_ik
from hunter_env.names import LEGS
from hunter_env.world.model import ROBOT_XML

GEOM = LegGeometry()


@pytest.fixture(scope="module")
def robot():
    model = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    return model, mujoco.MjData(model)


def joint_ranges(model):
    """(4, 3) lower and upper joint limits in the FK/IK order (FL, FR, HL, HR x abd, hip, knee)."""
    lo, hi = np.empty((4, 3)), np.empty((4, 3))
    for i, leg in enumerate(LEGS):
        for j, part in enumerate(("abduction", "hip", "knee")):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{part}")
            lo[i, j], hi[i, j] = model.jnt_range[jid]
    return lo, hi


def leg_plane_depth(q):
    """Height of the foot below the hip-pitch axis in the (abducted) leg plane (m)."""
    return GEOM.thigh_m * np.cos(q[:, 1]) + GEOM.shank_m * np.cos(q[:, 1] + q[:, 2])


def random_q(model, n, seed):
    lo, hi = joint_ranges(model)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, 4, 3))


def test_geometry_matches_the_mjcf(robot):
    model, _ = robot

    def pos(name):
        return model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)]

    for i, leg in enumerate(LEGS):
        np.testing.assert_allclose(pos(f"{leg}_hip"), GEOM.hips[i], atol=1e-12)
        np.testing.assert_allclose(pos(f"{leg}_thigh"), [0, LEG_SIDE[i] * 0.035, 0], atol=1e-12)
        assert -pos(f"{leg}_shank")[2] == pytest.approx(GEOM.thigh_m, abs=1e-12)
        assert -pos(f"{leg}_foot")[2] == pytest.approx(GEOM.shank_m, abs=1e-12)
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot")
        assert model.geom_size[gid, 0] == pytest.approx(GEOM.foot_radius_m, abs=1e-12)
    assert GEOM.abduction_offset_m == 0.035 and GEOM.hip_spacing_m == 0.5


def test_fk_matches_mujoco_foot_sites(robot):
    model, data = robot
    rng = np.random.default_rng(3)
    trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in LEGS]
    for q in random_q(model, 200, seed=0):
        data.qpos[:3] = rng.uniform(-1, 1, 3)  # any trunk pose: FK is relative to the trunk
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        data.qpos[7:] = q.reshape(12)
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[trunk].reshape(3, 3)
        feet = (data.site_xpos[sites] - data.xpos[trunk]) @ rot  # trunk frame
        np.testing.assert_allclose(leg_fk(q), feet, atol=1e-12)


def test_ik_inverts_fk_over_the_joint_ranges(robot):
    # leg_ik solves for the foot *below* the hip-pitch axis in the leg plane (its depth h >= 0),
    # the whole walking workspace; a margin of 5 cm keeps away from the singular h = 0.
    model, _ = robot
    used = 0
    for q in random_q(model, 1000, seed=1):
        below = leg_plane_depth(q) > 0.05
        q_ik = leg_ik(leg_fk(q))
        np.testing.assert_allclose(q_ik[below], q[below], atol=1e-9)
        used += int(below.sum())
    assert used > 0.75 * 4 * 1000  # most of the joint box is on this branch


def test_fk_of_ik_reproduces_every_reachable_foot(robot):
    model, _ = robot
    for q in random_q(model, 1000, seed=2):
        feet = leg_fk(q)
        np.testing.assert_allclose(leg_fk(leg_ik(feet)), feet, atol=1e-9)


def test_ik_above_the_hip_still_reaches_the_point(robot):
    # documented limitation: leg_ik solves with the foot below the hip-pitch axis (every gait
    # target is); for a point above it, it returns the flipped-plane solution, which still
    # reaches the point but may leave the joint ranges
    model, _ = robot
    qs = [q for q in random_q(model, 500, seed=4) if np.any(leg_plane_depth(q) < -0.05)]
    assert len(qs) > 0
    for q in qs:
        feet = leg_fk(q)
        np.testing.assert_allclose(leg_fk(leg_ik(feet)), feet, atol=1e-9)


def test_home_keyframe_feet_are_0425_below_the_hips(robot):
    model, data = robot
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    q = model.key_qpos[key, 7:].reshape(4, 3)
    rel = leg_fk(q) - GEOM.hips
    # the keyframe's angles are rounded to 1e-4 rad: 0.25 m x 1e-4 rad per link
    np.testing.assert_allclose(rel[:, 2], -0.425, atol=5e-5)
    np.testing.assert_allclose(rel[:, 0], 0.0, atol=5e-5)  # straight below the hip
    np.testing.assert_allclose(rel[:, 1], LEG_SIDE * GEOM.abduction_offset_m, atol=1e-12)
    # the sole is 0.445 m below the hip: Table I's initial position, the gait's nominal height
    assert -rel[0, 2] + GEOM.foot_radius_m == pytest.approx(
        GaitParams().initial_position_m, abs=5e-5
    )
    # IK of the nominal foot points gives the keyframe's angles
    nominal = GEOM.hips + np.stack([np.zeros(4), LEG_SIDE * 0.035, np.full(4, -0.425)], axis=1)
    np.testing.assert_allclose(leg_ik(nominal), q, atol=2e-4)
    # and in MuJoCo, on the keyframe, the foot sites sit 0.425 m below the hip bodies
    mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_kinematics(model, data)
    for leg in LEGS:
        hip = data.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_hip")]
        foot = data.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot")]
        assert hip[2] - foot[2] == pytest.approx(0.425, abs=5e-5)


@pytest.mark.parametrize(
    "direction", [(0, 0, -1), (1, 0, -1), (-1, 0.3, -1), (0.5, 0, 1), (0, 1, 0), (1, 0, 0)]
)
def test_out_of_reach_targets_give_a_near_straight_leg_toward_them(direction):
    d = np.asarray(direction, float)
    target = GEOM.hips + 2.0 * GEOM.max_reach_m * d / np.linalg.norm(d)
    q = leg_ik(target)
    assert np.all(np.isfinite(q))
    feet = leg_fk(q)
    # the sagittal reach is pulled in to 99.9 % of the leg length (documented), measured from
    # the hip-pitch axis point of the leg plane the IK chose
    c0, s0 = np.cos(q[:, 0]), np.sin(q[:, 0])
    ya = LEG_SIDE * GEOM.abduction_offset_m
    pitch_axis = GEOM.hips + np.stack([np.zeros(4), ya * c0, ya * s0], axis=1)
    reach = np.linalg.norm(feet - pitch_axis, axis=1)
    np.testing.assert_allclose(reach, 0.999 * GEOM.max_reach_m, rtol=1e-9)
    # the leg plane holds the target: the foot lies on the line from the axis to the target
    # projected into that plane, so the two directions agree
    want = target - pitch_axis
    normal = np.stack([np.zeros(4), c0, s0], axis=1)  # the leg plane's normal (rotated y axis)
    want -= np.sum(want * normal, axis=1, keepdims=True) * normal
    got = feet - pitch_axis
    cos = np.sum(want * got, axis=1) / np.linalg.norm(want, axis=1) / reach
    np.testing.assert_allclose(cos, 1.0, atol=1e-9)


def test_degenerate_targets_do_not_produce_nan():
    for target in (GEOM.hips, GEOM.hips + [0.0, 0.0, -1e-9], GEOM.hips + [0.3, 0.0, 0.0]):
        q = leg_ik(target)
        assert np.all(np.isfinite(q)) and np.all(np.isfinite(leg_fk(q)))
    assert math.isfinite(float(leg_ik(np.full((4, 3), 1e6)).sum()))
