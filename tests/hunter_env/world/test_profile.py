"""The paper's kind of course, a profile of segments: the named courses (Fig 3), the surface
queries, the MuJoCo boxes whose top faces make one continuous surface, and the errors for bad
segment lists."""

import math

import mujoco
import numpy as np
import pytest

from hunter_env.world.courses import make_course
from hunter_env.world.ground import (
    GOAL_ONTO_FINAL_M,
    GROUND_WIDTH_M,
    LEAD_IN_M,
    MAX_ANGLE_DEG,
    RUN_OFF_M,
)
from hunter_env.world.model import build_model
from hunter_env.world.profile import PROFILES as COURSES
from hunter_env.world.profile import ProfileCourse as Course
from hunter_env.world.profile import Segment, validate_segments

CUSTOM = [(0.7, -12.0), (1.2, 40.0), (0.4, -40.0), (2.0, 3.5)]
ALL = [
    make_course("flat"),
    make_course("slope1"),
    make_course("slope2"),
    Course(CUSTOM),
]


def test_named_courses_are_fig3():
    assert COURSES["slope1"] == ((1.5, 0.0), (1.5, 15.0), (2.0, 0.0))  # Fig 3a
    assert COURSES["slope2"] == ((1.5, 0.0), (1.0, 15.0), (1.0, -5.0), (1.0, 10.0), (2.0, 0.0))
    flat = make_course("flat")
    assert len(flat.segments) == 1 and flat.segments[0].angle_deg == 0.0 and flat.name == "flat"
    s2 = make_course("slope2")
    assert [(s.length_m, s.angle_deg) for s in s2.segments] == list(COURSES["slope2"])
    assert make_course(s2) is s2
    assert make_course([(1.0, 5.0)]).segments == (Segment(1.0, 5.0),)


def test_unknown_course_name_lists_the_named_ones():
    with pytest.raises(
        ValueError,
        match=r"unknown course 'slope3'.*cross_slope.*flat.*rough.*slope1.*slope2.*stairs",
    ):
        make_course("slope3")


def test_breakpoints_heights_and_angles_by_hand():
    c = make_course("slope1")
    c15, s15 = math.cos(math.radians(15)), math.sin(math.radians(15))
    np.testing.assert_allclose(c.x_breaks, [0.0, 1.5, 1.5 + 1.5 * c15, 3.5 + 1.5 * c15], atol=1e-15)
    np.testing.assert_allclose(c.z_breaks, [0.0, 0.0, 1.5 * s15, 1.5 * s15], atol=1e-15)
    assert c.height(1.5 + 0.75 * c15) == pytest.approx(0.75 * s15, abs=1e-15)  # mid-slope
    assert c.height(-0.5) == 0.0 and c.height(100.0) == pytest.approx(1.5 * s15, abs=1e-15)
    assert c.angle(1.0) == 0.0 and c.angle(2.0) == pytest.approx(math.radians(15), abs=1e-15)
    assert c.angle(-0.5) == 0.0 and c.angle(100.0) == 0.0  # lead-in, run-off
    assert c.angle(c.x_breaks[1]) == pytest.approx(math.radians(15))  # at a join: the next one
    assert [c.segment_index(x) for x in (-0.1, 0.0, 1.4, 1.6, 3.0, 10.0)] == [-1, 0, 0, 1, 2, 3]


@pytest.mark.parametrize("course", ALL, ids=lambda c: c.name + str(len(c.segments)))
def test_height_continuous_and_angle_per_segment(course):
    eps = 1e-9
    for xb, zb in zip(course.x_breaks, course.z_breaks, strict=True):
        left, right = course.height(xb - eps), course.height(xb + eps)
        assert left == pytest.approx(zb, abs=2 * eps) and right == pytest.approx(zb, abs=2 * eps)
    for i, seg in enumerate(course.segments):
        x0, x1 = course.x_breaks[i], course.x_breaks[i + 1]
        xs = np.linspace(x0, x1, 11)[1:-1]
        np.testing.assert_allclose(course.angle(xs), seg.angle_rad, atol=1e-15)
        # the surface is the straight segment: slope dz/dx = tan(angle), length along it
        z = course.height(xs)
        np.testing.assert_allclose(np.diff(z) / np.diff(xs), math.tan(seg.angle_rad), atol=1e-9)
        assert math.hypot(x1 - x0, course.z_breaks[i + 1] - course.z_breaks[i]) == pytest.approx(
            seg.length_m, abs=1e-14
        )


@pytest.mark.parametrize("course", ALL, ids=lambda c: c.name + str(len(c.segments)))
def test_arc_length(course):
    total = sum(s.length_m for s in course.segments)
    assert course.length_m == pytest.approx(total, abs=1e-14)
    assert course.arc_length(course.end_x) == pytest.approx(total, abs=1e-14)
    np.testing.assert_allclose(
        course.arc_length(course.x_breaks),
        np.cumsum([0.0] + [s.length_m for s in course.segments]),
        atol=1e-14,
    )
    # flat beyond both ends: one metre of surface per metre of x
    assert course.arc_length(-0.4) == pytest.approx(-0.4, abs=1e-15)
    assert course.arc_length(course.end_x + 0.7) == pytest.approx(total + 0.7, abs=1e-14)
    # inside a segment: s = s_i + (x - x_i) / cos(angle)
    i = len(course.segments) - 1 if len(course.segments) < 2 else 1
    x = 0.5 * (course.x_breaks[i] + course.x_breaks[i + 1])
    want = course.s_breaks[i] + (x - course.x_breaks[i]) / math.cos(course.segments[i].angle_rad)
    assert course.arc_length(float(x)) == pytest.approx(want, abs=1e-14)
    # scalar and array queries agree
    xs = np.linspace(-1.0, course.end_x + 1.0, 101)
    np.testing.assert_allclose(
        [course.arc_length(float(v)) for v in xs], course.arc_length(xs), atol=1e-14
    )
    assert np.all(np.diff(course.arc_length(xs)) > 0.0)


def test_goal_x_rule():
    s1 = make_course("slope1")
    assert s1.goal_x == pytest.approx(s1.x_breaks[-2] + GOAL_ONTO_FINAL_M, abs=1e-15)
    s2 = make_course("slope2")
    assert s2.goal_x == pytest.approx(s2.x_breaks[-2] + 1.0, abs=1e-15)
    flat = make_course("flat")  # one segment: 1 m before its end
    assert flat.goal_x == pytest.approx(flat.end_x - 1.0, abs=1e-15)
    short = Course([(2.0, 0.0), (0.6, 0.0)])  # final segment shorter than 1 m: its end
    assert short.goal_x == pytest.approx(2.6, abs=1e-15)


def top_face_ends(pos, size, angle):
    """World (x, z) of the rear and front edges of a box's top face, from its centre, half sizes
    and the rotation about y that tilts the +x end up by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    ends = []
    for sx in (-size[0], size[0]):
        # body point (sx, 0, +size_z) rotated by R_y(-angle): x' = x c - z s, z' = x s + z c
        ends.append((pos[0] + sx * c - size[2] * s, pos[2] + sx * s + size[2] * c))
    return np.array(ends)


@pytest.mark.parametrize("course", ALL, ids=lambda c: c.name + str(len(c.segments)))
def test_box_top_faces_meet_at_the_joins(course):
    boxes = course.geoms()
    assert len(boxes) == len(course.segments) + 2
    ends = [top_face_ends(b["pos"], b["size"], b["angle_rad"]) for b in boxes]
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        np.testing.assert_allclose(a[1], b[0], atol=1e-14)  # no step, no gap
    joins = np.array([e[0] for e in ends[1:]])
    np.testing.assert_allclose(joins[:, 0], course.x_breaks, atol=1e-14)
    np.testing.assert_allclose(joins[:, 1], course.z_breaks, atol=1e-14)
    assert ends[0][0][0] == pytest.approx(-LEAD_IN_M, abs=1e-14)
    assert ends[-1][1][0] == pytest.approx(course.end_x + RUN_OFF_M, abs=1e-14)
    for b, seg in zip(boxes[1:-1], course.segments, strict=True):
        assert b["angle_rad"] == seg.angle_rad and 2 * b["size"][0] == pytest.approx(seg.length_m)
    assert all(2 * b["size"][1] == GROUND_WIDTH_M for b in boxes)  # beyond the 4 m corridor


@pytest.mark.parametrize("name", ["slope1", "slope2"])
def test_compiled_terrain_matches_the_course(name):
    course = make_course(name)
    model = build_model(name)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    ends = []
    for b in course.geoms():
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, b["name"])
        rot = data.geom_xmat[gid].reshape(3, 3)
        size = model.geom_size[gid]
        # the box's +x axis climbs at the segment angle
        assert math.atan2(rot[2, 0], rot[0, 0]) == pytest.approx(b["angle_rad"], abs=1e-12)
        pts = [
            data.geom_xpos[gid] + rot @ np.array([sx, 0.0, size[2]]) for sx in (-size[0], size[0])
        ]
        ends.append(np.array(pts)[:, [0, 2]])
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        np.testing.assert_allclose(a[1], b[0], atol=1e-14)
    np.testing.assert_allclose(
        [e[0] for e in ends[1:]], np.stack([course.x_breaks, course.z_breaks], axis=1), atol=1e-14
    )


def test_valid_edges_are_accepted():
    segs = validate_segments([(1e-3, MAX_ANGLE_DEG), [2, -MAX_ANGLE_DEG], Segment(1.0, 0.0)])
    assert segs == ((1e-3, 40.0), (2.0, -40.0), (1.0, 0.0))
    assert validate_segments(iter([(1.0, 0.0)])) == ((1.0, 0.0),)
    assert Course([(50.0, 0.0)] * 2).length_m == 100.0  # the longest segment, twice


@pytest.mark.parametrize(
    "segments, pattern",
    [
        ([(1.0, 0.0), (0.0, 5.0)], r"segment 1: length 0\.0 m .*a number in \[0\.001, 50\] m"),
        ([(50.5, 0.0)], r"segment 0: length 50\.5 m .*\[0\.001, 50\] m"),
        ([(1e-4, 0.0)], r"segment 0: length 0\.0001 m .*\[0\.001, 50\] m"),
        ([(0.001, 0.0)] * 1001, r"at most 1000 segments"),
        ([(40.0, 0.0)] * 3, r"at most 100 m along x, this one runs 120\.0 m"),
        ([(-1.5, 0.0)], r"segment 0: length -1\.5 m .*\[0\.001, 50\] m"),
        ([(1.0, 0.0), (1.0, 0.0), (math.nan, 0.0)], r"segment 2: length nan m is not allowed"),
        ([(0.5, 0.0)] * 100_000, r"^a course has at most 1000 segments$"),
        ((s for s in iter(lambda: (0.5, 0.0), None)), r"^a course has at most 1000 segments$"),
        ([(1.0, 40.5)], r"segment 0: angle 40\.5 deg .*within \+-40 deg"),
        ([(1.0, 0.0), (1.0, -41.0)], r"segment 1: angle -41\.0 deg .*within \+-40 deg"),
        ([(1.0, math.inf)], r"segment 0: angle inf"),
        ([], r"at least one segment"),
        ([(1.0, 0.0), (1.0,)], r"segment 1: .* is not a pair \(length_m, angle_deg\)"),
        ([(1.0, 2.0, 3.0)], r"segment 0: .* is not a pair"),
        ([(1.0, 0.0), 5.0], r"segment 1: 5\.0 is not a pair"),
        ([("a", "b")], r"segment 0: .* is not a pair"),
        ([None], r"segment 0: None is not a pair"),
        ("slope1", r"must be a list of \(length_m, angle_deg\)"),
        (None, r"must be a list of \(length_m, angle_deg\), got None"),
        (123, r"must be a list of \(length_m, angle_deg\), got 123"),
    ],
)
def test_bad_segments_raise_value_error_naming_segment_and_rule(segments, pattern):
    with pytest.raises(ValueError, match=pattern):
        Course(segments)


def test_a_string_segment_is_not_a_pair():
    with pytest.raises(ValueError, match="segment 0"):
        validate_segments(["15"])
