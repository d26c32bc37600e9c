"""Sensor read-outs: foot contact forces against MuJoCo's own per-contact sums, the body angles'
signs (roll left side up, pitch nose up, yaw nose left), and the IMU velocities."""

import math

import mujoco
import numpy as np
import pytest
from env_testutil import foot_forces_body

from hunter_env.sim.sensors import CONTACT_THRESHOLD_N, HunterSensors, quat_to_rpy
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.world.model import build_model


def contact_forces_by_loop(model, data, geoms):
    """The reference: sum mj_contactForce over every contact, per geom.

    Returns the world-frame force (len(geoms), 3) that the other geom exerts on each geom.
    """
    out = np.zeros((len(geoms), 3))
    buf = np.zeros(6)
    for i in range(data.ncon):
        con = data.contact[i]
        mujoco.mj_contactForce(model, data, i, buf)
        frame = con.frame.reshape(3, 3)
        # contact-frame force acts from geom1 on geom2 along the normal (frame row 0)
        f_world = frame.T @ buf[:3]
        for k, g in enumerate(geoms):
            if con.geom2 == g:
                out[k] += f_world
            elif con.geom1 == g:
                out[k] -= f_world
    return out


def axis_quat(axis, angle):
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, float), angle)
    return q


def mul(*quats):
    out = quats[0]
    for q in quats[1:]:
        res = np.zeros(4)
        mujoco.mju_mulQuat(res, out, q)
        out = res
    return out


def rotation(q):
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, q)
    return mat.reshape(3, 3)


# -- foot forces -------------------------------------------------------------------------------
def test_foot_forces_equal_mujocos_per_contact_sums_during_a_trot():
    sim = HunterSim(SimConfig(course="flat"))
    geoms = sim.sensors.foot_geoms
    loaded = unloaded = 0
    for k in range(250):  # 2.5 s: the start ramp and a second of full trot
        sim.control_step()
        if k % 3:
            continue
        fast = np.array(sim.sensors.foot_forces_world(sim.data), copy=True)
        ref = contact_forces_by_loop(sim.model, sim.data, geoms)
        scale = max(1.0, float(np.abs(ref).max()))
        np.testing.assert_allclose(fast, ref, rtol=1e-6, atol=1e-6 * scale)
        norm = np.linalg.norm(ref, axis=1)
        loaded += int(np.sum(norm > 50.0))
        unloaded += int(np.sum(norm == 0.0))
    assert sim.warning_count() == 0
    # the comparison saw both stance feet carrying load and swing feet in the air
    assert loaded > 100 and unloaded > 20


def test_standing_feet_carry_the_weight_symmetrically():
    model = build_model("flat")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(1000):  # 2 s
        mujoco.mj_step(model, data)
    sensors = HunterSensors(model)
    f = np.array(sensors.foot_forces_world(data), copy=True)
    weight = model.body_mass.sum() * -model.opt.gravity[2]
    assert f[:, 2].sum() == pytest.approx(weight, rel=1e-4)  # at rest: sum = m g
    assert abs(f[:, 0].sum()) < 1e-3 and abs(f[:, 1].sum()) < 1e-3
    np.testing.assert_allclose(f[0], f[1] * [1, -1, 1], atol=1e-6)  # left = right (mirrored)
    np.testing.assert_allclose(f[2], f[3] * [1, -1, 1], atol=1e-6)
    # the COM lies midway between the hips (model card): fore and hind loads within 2 %
    assert f[0, 2] == pytest.approx(f[2, 2], rel=0.02)
    # a level trunk: body-frame forces equal the world ones; rotation keeps the magnitude
    body = foot_forces_body(sensors, data)
    np.testing.assert_allclose(body, f, atol=1e-2)
    np.testing.assert_allclose(np.linalg.norm(body, axis=1), np.linalg.norm(f, axis=1), rtol=1e-12)
    assert np.all(sensors.contact_flags(data))


def test_body_frame_forces_and_contact_flags_on_a_tilted_trunk():
    model = build_model("flat")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(500):
        mujoco.mj_step(model, data)
    sensors = HunterSensors(model)
    world = np.array(sensors.foot_forces_world(data), copy=True)
    # rotate the trunk (and the legs with it) without stepping: the same contact forces seen
    # from a trunk pitched 0.3 rad nose-up
    rot = rotation(axis_quat([0, 1, 0], -0.3))
    data.xmat[sensors.trunk] = rot.reshape(9)
    body = foot_forces_body(sensors, data)
    np.testing.assert_allclose(body, world @ rot, atol=1e-12)
    # seen from a nose-up trunk the ground's upward push leans forward: (F sin, 0, F cos)
    np.testing.assert_allclose(body[:, 0], math.sin(0.3) * world[:, 2], rtol=0.01)
    np.testing.assert_allclose(body[:, 2], math.cos(0.3) * world[:, 2], rtol=0.01)
    # flags: a foot lifted off the ground reads no contact
    data.qpos[2] += 0.05
    mujoco.mj_forward(model, data)
    assert not np.any(sensors.contact_flags(data))
    assert np.all(np.linalg.norm(sensors.foot_forces_world(data), axis=1) < CONTACT_THRESHOLD_N)


# -- angles ------------------------------------------------------------------------------------
@pytest.mark.parametrize("angle", [0.3, -0.7, 1.4])
def test_quat_to_rpy_pure_rotations_and_their_signs(angle):
    # roll: positive rotation about body x raises the left side (body +y)
    q = axis_quat([1, 0, 0], angle)
    assert quat_to_rpy(*q) == pytest.approx((angle, 0.0, 0.0), abs=1e-12)
    assert rotation(q)[2, 1] == pytest.approx(math.sin(angle), abs=1e-15)  # left side's z
    # pitch nose-up positive: a rotation by -angle about y lifts the nose (body +x)
    q = axis_quat([0, 1, 0], -angle)
    assert quat_to_rpy(*q) == pytest.approx((0.0, angle, 0.0), abs=1e-12)
    assert rotation(q)[2, 0] == pytest.approx(math.sin(angle), abs=1e-15)  # the nose's z
    # yaw: positive rotation about z turns the nose left (toward +y)
    q = axis_quat([0, 0, 1], angle)
    assert quat_to_rpy(*q) == pytest.approx((0.0, 0.0, angle), abs=1e-12)
    assert rotation(q)[1, 0] == pytest.approx(math.sin(angle), abs=1e-15)


def test_quat_to_rpy_inverts_the_zyx_composition():
    rng = np.random.default_rng(5)
    for _ in range(200):
        roll, pitch, yaw = rng.uniform([-3.1, -1.5, -3.1], [3.1, 1.5, 3.1])
        q = mul(axis_quat([0, 0, 1], yaw), axis_quat([0, 1, 0], -pitch), axis_quat([1, 0, 0], roll))
        assert quat_to_rpy(*q) == pytest.approx((roll, pitch, yaw), abs=1e-9)
        assert quat_to_rpy(*(-q)) == pytest.approx((roll, pitch, yaw), abs=1e-9)  # same rotation


def test_quat_to_rpy_at_the_gimbal_pole_stays_finite():
    q = axis_quat([0, 1, 0], -math.pi / 2) * (1 + 1e-12)  # nose straight up, a hair off unit
    roll, pitch, yaw = quat_to_rpy(*q)
    assert pitch == pytest.approx(math.pi / 2, abs=1e-5)
    assert all(math.isfinite(v) for v in (roll, pitch, yaw))


def test_imu_angles_and_velocities_from_mjdata():
    model = build_model("flat")
    data = mujoco.MjData(model)
    sensors = HunterSensors(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.qpos[2] = 1.0  # in the air: no contact
    data.qpos[3:7] = mul(
        axis_quat([0, 0, 1], 0.25), axis_quat([0, 1, 0], -0.1), axis_quat([1, 0, 0], 0.05)
    )
    mujoco.mj_forward(model, data)
    assert sensors.rpy(data) == pytest.approx((0.05, 0.1, 0.25), abs=1e-9)
    # velocities in the trunk frame: turned 90 deg left, a world +x velocity is body -y
    data.qpos[3:7] = axis_quat([0, 0, 1], math.pi / 2)
    data.qvel[:] = 0.0
    data.qvel[0] = 1.0
    data.qvel[3:6] = [0.1, 0.2, 0.3]  # the free joint's angular velocity is in the body frame
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(sensors.body_velocity(data), [0.0, -1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(sensors.angular_velocity(data), [0.1, 0.2, 0.3], atol=1e-12)
