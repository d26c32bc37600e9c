"""The compiled HUNTER model: the paper's dimensions and mass, Menagerie conventions, the home
keyframe, the contact parameters of feet and ground, and build_model's copies."""

import math

import mujoco
import numpy as np
import pytest

from hunter_env.names import LEGS
from hunter_env.sim.sensors import HunterSensors
from hunter_env.world.model import DEFAULT_TIMESTEP, ROBOT_XML, ContactParams, build_model


def gid(model, name):
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)


def home(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(
        model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    )
    mujoco.mj_kinematics(model, data)
    return data


def world_boxes(model, data, geoms):
    """Exact world bounds (lo, hi) of spheres and axis-aligned boxes."""
    lo, hi = [], []
    for g in geoms:
        centre = data.geom_xpos[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            half = np.full(3, model.geom_size[g, 0])
        else:
            assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
            half = np.abs(data.geom_xmat[g].reshape(3, 3)) @ model.geom_size[g]
        lo.append(centre - half)
        hi.append(centre + half)
    return np.array(lo).min(axis=0), np.array(hi).max(axis=0)


@pytest.fixture(scope="module")
def flat():
    return build_model("flat")


def robot_geoms(model):
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]


def colliding(model, g):
    return model.geom_contype[g] != 0 or model.geom_conaffinity[g] != 0


def test_total_mass_is_24_kg(flat):
    assert flat.body_mass.sum() == pytest.approx(24.0, abs=0.1)
    assert build_model("flat", trunk_mass_scale=1.1).body_mass.sum() == pytest.approx(
        25.56, abs=1e-9
    )


def test_dimensions_at_the_home_pose(flat):
    data = home(flat)
    trunk = gid(flat, "trunk_collision")
    lo, hi = world_boxes(flat, data, [trunk])
    assert hi[0] - lo[0] == pytest.approx(0.6, abs=1e-12)  # head to tail
    # standing height: ground (top of the flat course, z = 0) to the trunk's top
    assert hi[2] == pytest.approx(0.5, abs=0.03)
    assert hi[2] == pytest.approx(0.5, abs=1e-9)
    collision = [g for g in robot_geoms(flat) if colliding(flat, g)]
    lo, hi = world_boxes(flat, data, collision)
    assert hi[1] - lo[1] == pytest.approx(0.35, abs=0.01)  # width: the knees' outer faces
    assert lo[2] == pytest.approx(0.0, abs=1e-4)  # the feet rest on the ground
    ground_top = (
        data.geom_xpos[gid(flat, "terrain_segment0")][2]
        + flat.geom_size[gid(flat, "terrain_segment0")][2]
    )
    assert ground_top == pytest.approx(0.0, abs=1e-12)


def test_compiler_reads_radians(flat):
    # in degrees the hip's upper limit of 2.2 would compile to 0.038 rad
    hip = mujoco.mj_name2id(flat, mujoco.mjtObj.mjOBJ_JOINT, "FL_hip")
    assert flat.jnt_range[hip, 1] == pytest.approx(2.2, abs=1e-12) and flat.jnt_range[hip, 1] > 2
    knee = mujoco.mj_name2id(flat, mujoco.mjtObj.mjOBJ_JOINT, "FL_knee")
    np.testing.assert_allclose(flat.jnt_range[knee], [-2.7, -0.2], atol=1e-12)
    assert np.all(flat.jnt_limited[1:] == 1)


def test_collision_geoms_in_their_own_group(flat):
    robot = robot_geoms(flat)
    coll = [g for g in robot if colliding(flat, g)]
    vis = [g for g in robot if not colliding(flat, g)]
    assert len(coll) == 1 + 4 * 2 and len(vis) > 0  # trunk box, knee and foot spheres
    assert {int(flat.geom_group[g]) for g in coll} == {3}
    assert 3 not in {int(flat.geom_group[g]) for g in vis}
    # the robot never collides with itself: collision geoms have contype 1, conaffinity 0
    assert all(flat.geom_conaffinity[g] == 0 for g in coll)
    # the ground collides with the robot
    terrain = [g for g in range(flat.ngeom) if flat.geom_bodyid[g] == 0]
    assert terrain and all(flat.geom_conaffinity[g] == 1 for g in terrain)


def test_home_key_ctrl_is_its_joint_qpos(flat):
    key = mujoco.mj_name2id(flat, mujoco.mjtObj.mjOBJ_KEY, "home")
    # actuator i drives joint i + 1 (after the free joint), so ctrl[i] matches qpos[7 + i]
    assert list(flat.actuator_trnid[:, 0]) == list(range(1, 13))
    assert list(flat.jnt_qposadr[1:]) == list(range(7, 19))
    # position servos: ctrl is an angle target (gain kp, bias -kp q - kv q')
    np.testing.assert_array_equal(flat.actuator_gainprm[:, 0], -flat.actuator_biasprm[:, 1])
    np.testing.assert_array_equal(flat.key_ctrl[key], flat.key_qpos[key, 7:])
    lo, hi = flat.actuator_ctrlrange.T
    assert np.all((flat.key_ctrl[key] > lo) & (flat.key_ctrl[key] < hi))


def test_default_timestep(flat):
    assert DEFAULT_TIMESTEP == 0.002 and flat.opt.timestep == DEFAULT_TIMESTEP
    assert build_model("flat", timestep=0.001).opt.timestep == 0.001
    for bad in (0.0, -0.002, math.nan):
        with pytest.raises(ValueError, match="timestep"):
            build_model("flat", timestep=bad)


# -- contact -----------------------------------------------------------------------------------
def test_xml_contact_equals_contact_params_defaults():
    robot = mujoco.MjModel.from_xml_path(str(ROBOT_XML))  # the robot file alone
    cp = ContactParams()
    coll = [g for g in robot_geoms(robot) if colliding(robot, g)]
    assert {gid(robot, f"{leg}_foot") for leg in LEGS} <= set(coll)
    for g in coll:  # feet, knees, trunk
        np.testing.assert_allclose(robot.geom_solref[g], cp.solref, rtol=1e-15)
        np.testing.assert_allclose(robot.geom_solimp[g], cp.solimp, rtol=1e-15)
        np.testing.assert_allclose(robot.geom_friction[g], cp.geom_friction, rtol=1e-15)
    assert cp.friction == 0.6  # the paper's dynamic coefficient
    assert cp.solref[0] > 0 and cp.solref[1] > 0  # the same (positive) solref form everywhere


def test_scene_floor_takes_the_robots_contact_class():
    # the standalone scene (robot + floor) has one copy of the contact numbers: hunter.xml's
    # collision class, which the floor uses too
    scene = mujoco.MjModel.from_xml_path(str(ROBOT_XML.with_name("scene.xml")))
    cp, floor = ContactParams(), gid(scene, "floor")
    np.testing.assert_allclose(scene.geom_solref[floor], cp.solref, rtol=1e-15)
    np.testing.assert_allclose(scene.geom_solimp[floor], cp.solimp, rtol=1e-15)
    np.testing.assert_allclose(scene.geom_friction[floor], cp.geom_friction, rtol=1e-15)
    assert (
        scene.geom_group[floor],
        scene.geom_contype[floor],
        scene.geom_conaffinity[floor],
        scene.geom_condim[floor],
    ) == (0, 0, 1, 3)
    assert "solref" not in ROBOT_XML.with_name("scene.xml").read_text()


@pytest.mark.parametrize(
    "contact",
    [
        ContactParams(),
        ContactParams(friction=0.9, stiffness_n_per_m=5.0e5, dampratio=0.7, impedance=0.95),
    ],
)
def test_robot_and_terrain_share_the_contact_parameters(contact):
    model = build_model("slope2", contact=contact)
    robot = [g for g in robot_geoms(model) if colliding(model, g)]  # feet, knees, trunk
    terrain = [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0]
    assert len(robot) == 9 and len(terrain) == 5 + 2
    for g in robot + terrain:
        np.testing.assert_array_equal(model.geom_solref[g], contact.solref)
        np.testing.assert_array_equal(model.geom_solimp[g], contact.solimp)
        np.testing.assert_array_equal(model.geom_friction[g], contact.geom_friction)


def test_every_robot_geom_touching_the_ground_uses_the_ground_contact(flat):
    # kneel: the knee spheres (not the feet) on the ground
    data = home(flat)
    data.qpos[2] = 0.23
    data.qpos[7:] = [0.0, 0.5548, -2.6] * 4
    mujoco.mj_forward(flat, data)
    knees = {gid(flat, f"{leg}_knee_collision") for leg in LEGS}
    touching = [
        data.contact[i]
        for i in range(data.ncon)
        if {data.contact[i].geom1, data.contact[i].geom2} & knees
    ]
    assert len(touching) == 4
    cp = ContactParams()
    for c in touching:
        np.testing.assert_allclose(c.solref, cp.solref, rtol=1e-12)
        assert c.friction[0] == pytest.approx(cp.friction)


@pytest.mark.parametrize(
    "contact, rtol",
    [(ContactParams(stiffness_n_per_m=5.0e5), 0.03), (ContactParams(impedance=0.95), 0.10)],
)
def test_static_contact_stiffness_follows_the_requested_one(contact, rtol):
    # the calibration constant carries over to other stiffnesses and impedances
    model = build_model("flat", contact=contact)
    data = home(model)
    for _ in range(1500):
        mujoco.mj_step(model, data)
    sensors = HunterSensors(model)
    load = np.array(sensors.foot_forces_world(data)[:, 2])
    pen = np.array([-data.contact[i].dist for i in range(data.ncon)])
    assert data.ncon == 4 and np.all(load > 50.0)
    np.testing.assert_allclose(load.sum() / pen.sum(), contact.stiffness_n_per_m, rtol=rtol)


def test_static_contact_stiffness_is_the_papers_spring(flat):
    # the model card's mapping: timeconst chosen so that a standing foot's static penetration
    # equals the paper's 2000 kN/m spring under its load
    data = home(flat)
    for _ in range(1500):  # 3 s: settled
        mujoco.mj_step(flat, data)
    sensors = HunterSensors(flat)
    load = np.array(sensors.foot_forces_world(data)[:, 2])
    pen = np.zeros(4)
    for i in range(data.ncon):
        c = data.contact[i]
        for k, g in enumerate(sensors.foot_geoms):
            if g in (c.geom1, c.geom2):
                pen[k] = -c.dist
    assert np.all(load > 50.0) and np.all(pen > 0.0)
    np.testing.assert_allclose(load / pen, ContactParams().stiffness_n_per_m, rtol=0.02)


def test_contact_stiffness_in_paper_units_reaches_the_model():
    soft = build_model("flat", contact=ContactParams(stiffness_n_per_m=2.0e5))
    stiff = build_model("flat", contact=ContactParams())
    g = gid(stiff, "FL_foot")
    assert not np.array_equal(soft.geom_solref[g], stiff.geom_solref[g])


@pytest.mark.parametrize(
    "bad, name",
    [
        ({"friction": 0.0}, "friction"),
        ({"stiffness_n_per_m": -1.0}, "stiffness_n_per_m"),
        ({"dampratio": math.nan}, "dampratio"),
        ({"impedance": 1.0}, "impedance"),
        ({"impedance": 0.0}, "impedance"),
    ],
)
def test_contact_params_reject_bad_values(bad, name):
    with pytest.raises(ValueError, match=name):
        ContactParams(**bad)


# -- copies ------------------------------------------------------------------------------------
def test_build_model_returns_independent_copies():
    a = build_model("slope1")
    b = build_model("slope1")
    assert a is not b
    foot = gid(a, "FL_foot")
    a.geom_friction[foot, 0] = 2.5
    a.opt.timestep = 0.0005
    a.body_mass[1] = 99.0
    c = build_model("slope1")
    assert b.geom_friction[foot, 0] == 0.6 and c.geom_friction[foot, 0] == 0.6
    assert c.opt.timestep == DEFAULT_TIMESTEP and c.body_mass.sum() == pytest.approx(24.0)
    # the course is part of the model
    assert build_model("slope2").ngeom == build_model("slope1").ngeom + 2
