"""The ground's seam for every kind: the compiled queries against a Python reference and against
the surface MuJoCo built (ray casts), the normal against the height's slopes, the distance along
the course, the per-reset draws, and the errors for hostile specs."""

import math
import time

import mujoco
import numpy as np
import pytest

from hunter_env.world.courses import NAMED, make_course, names
from hunter_env.world.ground import (
    CORRIDOR_HALF_WIDTH_M,
    GROUND_WIDTH_M,
    LEAD_IN_M,
    MAX_PIECES,
    RUN_OFF_M,
)
from hunter_env.world.model import build_model
from hunter_env.world.rough import GRID_HALF_WIDTH_M, TAPER_M

SPECS = {
    "slope2": "slope2",
    "cross": {"kind": "cross_slope", "lateral_deg": 12.0, "base": "slope1"},
    "cross_mixed": [[1.5, 0.0, 0.0], [1.5, 10.0, 8.0], [2.0, -5.0, -6.0]],
    "stairs": {"kind": "stairs", "rise_m": 0.06, "run_m": 0.3, "count": 3, "down": True},
    "stairs_down_first": {"kind": "stairs", "rise_m": -0.05, "count": 2},
    "rough": {"kind": "rough", "amplitude_m": 0.04, "wavelength_m": 0.3, "seed": 3},
    "rough_slope": {"kind": "rough", "amplitude_m": 0.02, "base": "slope1", "seed": 1},
}


# -- a reference in plain Python, written from the module docstrings, not from the code ------------
def reference_height(course, x, y):
    g = course.arrays
    if g.grid.size:
        x0, y0, dx, dy = g.grid_frame
        u, v = (x - x0) / dx, (y - y0) / dy
        rows, cols = g.grid.shape
        if 0 <= u <= cols - 1 and 0 <= v <= rows - 1:
            c, r = min(int(u), cols - 2), min(int(v), rows - 2)
            fu, fv = u - c, v - r
            h = g.grid
            # MuJoCo's triangles: the diagonal from (r, c) to (r + 1, c + 1)
            if fu >= fv:
                return h[r, c] * (1 - fu) + h[r, c + 1] * (fu - fv) + h[r + 1, c + 1] * fv
            return h[r, c] * (1 - fv) + h[r + 1, c] * (fv - fu) + h[r + 1, c + 1] * fu
    pieces = course.pieces
    if x <= pieces[0].x0:
        return pieces[0].z0 + pieces[0].tan_lateral * y
    if x >= pieces[-1].x1:
        return pieces[-1].z1 + pieces[-1].tan_lateral * y
    for p in pieces:
        if p.x0 <= x < p.x1:
            return p.z0 + (p.z1 - p.z0) * (x - p.x0) / (p.x1 - p.x0) + p.tan_lateral * y
    raise AssertionError("no piece under x")


def reference_distance(course, x):
    if x <= 0.0:
        return x
    s = 0.0
    for p in course.pieces:
        if x < p.x1:
            return s + (x - p.x0) * p.length_m / (p.x1 - p.x0)
        s += p.length_m
    return s + (x - course.pieces[-1].x1)


def points(course, n=300, seed=0):
    rng = np.random.default_rng(seed)
    xs = rng.uniform(-LEAD_IN_M + 0.05, course.end_x + RUN_OFF_M - 0.05, n)
    ys = rng.uniform(-CORRIDOR_HALF_WIDTH_M - 0.5, CORRIDOR_HALF_WIDTH_M + 0.5, n)
    return list(zip(xs.tolist(), ys.tolist(), strict=True))


@pytest.fixture(scope="module", params=sorted(SPECS))
def course(request):
    return make_course(SPECS[request.param])


def test_the_compiled_queries_are_the_reference(course):
    for x, y in points(course):
        assert course.height(x, y) == pytest.approx(reference_height(course, x, y), abs=1e-12)
        assert course.arc_length(x) == pytest.approx(reference_distance(course, x), abs=1e-12)


def test_the_height_is_the_surface_mujoco_built(course):
    model = build_model(course)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    ground_only = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # the robot's geoms: groups 2, 3
    gid = np.zeros(1, dtype=np.int32)
    worst = 0.0
    for x, y in points(course, 200, seed=1):
        top = 5.0
        dist = mujoco.mj_ray(model, data, [x, y, top], [0, 0, -1.0], ground_only, 1, -1, gid)
        assert gid[0] >= 0 and model.geom_bodyid[gid[0]] == 0, (x, y)
        worst = max(worst, abs((top - dist) - course.height(x, y)))
    # meshes and heightfields are stored in float32: micrometres at most
    assert worst < 2e-6


def test_the_normal_is_the_slope_of_the_height(course):
    eps, checked = 1e-6, 0
    for x, y in points(course, 100, seed=2):
        n = course.normal(x, y)
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12) and n[2] > 0
        # inside a piece or a grid triangle the height is a plane: its slopes are -n_x/n_z, -n_y/n_z
        hx = (course.height(x + eps, y) - course.height(x - eps, y)) / (2 * eps)
        hy = (course.height(x, y + eps) - course.height(x, y - eps)) / (2 * eps)
        same = (
            course.normal(x + eps, y) @ n > 1 - 1e-12 and course.normal(x - eps, y) @ n > 1 - 1e-12
        )
        same_y = (
            course.normal(x, y + eps) @ n > 1 - 1e-12 and course.normal(x, y - eps) @ n > 1 - 1e-12
        )
        if same and same_y:  # not at a join, a riser or a triangle's edge
            assert hx == pytest.approx(-n[0] / n[2], abs=1e-5)
            assert hy == pytest.approx(-n[1] / n[2], abs=1e-5)
            checked += 1
    assert checked > 50


def test_the_distance_runs_along_the_course(course):
    xs = np.linspace(-LEAD_IN_M, course.end_x + RUN_OFF_M, 400)
    s = course.arc_length(xs)
    assert np.all(np.diff(s) > 0.0)
    assert course.arc_length(0.0) == 0.0 and course.arc_length(course.end_x) == pytest.approx(
        course.length_m, abs=1e-12
    )
    assert course.arc_length(course.end_x + 0.5) == pytest.approx(course.length_m + 0.5)


def test_the_ground_is_wider_than_the_corridor(course):
    for g in course.geoms():
        if g["type"] == "box":
            assert 2 * g["size"][1] == GROUND_WIDTH_M
        elif g["type"] == "mesh":
            assert np.ptp(g["vertices"][:, 1]) == GROUND_WIDTH_M
        else:
            assert g["size"][1] == pytest.approx(GRID_HALF_WIDTH_M, abs=0.03)
    assert GRID_HALF_WIDTH_M > CORRIDOR_HALF_WIDTH_M + 1.0


# -- the kinds' geometry, by hand ------------------------------------------------------------------
def test_a_cross_slope_rises_to_the_left_by_its_angle_and_its_prisms_meet():
    c = make_course({"kind": "cross_slope", "lateral_deg": 12.0, "base": "slope1"})
    t = math.tan(math.radians(12.0))
    for x in (0.5, 2.0, 4.0):
        assert c.height(x, 1.0) - c.height(x, 0.0) == pytest.approx(t, abs=1e-12)
    assert c.height(2.0, 0.0) == pytest.approx(make_course("slope1").height(2.0), abs=1e-12)
    prisms = [g["vertices"] for g in c.geoms()]
    for a, b in zip(prisms[:-1], prisms[1:], strict=True):
        np.testing.assert_allclose(a[[3, 2]], b[[0, 1]], atol=1e-12)  # the shared edge
    # level segments keep the profile's boxes
    mixed = make_course(SPECS["cross_mixed"])
    assert [g["type"] for g in mixed.geoms()] == ["box", "box", "mesh", "mesh", "mesh"]


def test_stairs_are_treads_with_risers_and_count_their_pitch_line():
    c = make_course({"kind": "stairs", "rise_m": 0.06, "run_m": 0.3, "count": 3, "down": True})
    # run-up, 3 up, landing, 3 down, final
    assert len(c.pieces) == 9
    heights = [p.z0 for p in c.pieces]
    assert heights == pytest.approx([0, 0.06, 0.12, 0.18, 0.18, 0.12, 0.06, 0.0, 0.0])
    assert all(p.z0 == p.z1 for p in c.pieces)  # level treads
    assert c.height(1.5 - 1e-9) == 0.0 and c.height(1.5 + 1e-9) == pytest.approx(0.06)  # riser
    pitch = math.hypot(0.3, 0.06)
    assert c.length_m == pytest.approx(1.5 + 6 * pitch + 1.0 + 2.0, abs=1e-12)
    boxes = c.geoms()
    for b, p in zip(boxes[1:-1], c.pieces, strict=True):
        assert b["angle_rad"] == 0.0
        assert b["pos"][0] - b["size"][0] == pytest.approx(p.x0, abs=1e-12)
        assert b["pos"][2] + b["size"][2] == pytest.approx(p.z0, abs=1e-12)  # the tread on top


def test_rough_ground_bumps_up_to_its_amplitude_and_starts_even():
    c = make_course({"kind": "rough", "amplitude_m": 0.04, "wavelength_m": 0.3, "seed": 3})
    xs, ys = c.nodes()
    bumps = c.arrays.grid  # on flat ground: the bumps themselves
    assert np.abs(bumps).max() == pytest.approx(0.04, abs=1e-7)
    assert np.abs(bumps[:, xs < TAPER_M[0]]).max() < 1e-8  # the start is even
    # a wavelength of 0.3 m: the height changes sign within a few tenths of a metre
    row = bumps[len(ys) // 2, xs > TAPER_M[1]]
    crossings = np.count_nonzero(np.diff(np.sign(row)))
    assert 0.5 * (xs[-1] - TAPER_M[1]) / 0.3 < crossings < 4 * (xs[-1] - TAPER_M[1]) / 0.3
    # amplitude 0 is the base profile itself
    smooth = make_course({"kind": "rough", "amplitude_m": 0.0})
    assert smooth.arrays.grid.size == 0 and [g["type"] for g in smooth.geoms()] == ["box"] * 3


# -- per-reset draws -------------------------------------------------------------------------------
def test_levels_given_as_ranges_are_drawn_at_each_reset_deterministically():
    for spec in (
        {"kind": "cross_slope", "lateral_deg": [5.0, 15.0], "base": "flat"},
        {"kind": "stairs", "rise_m": [0.02, 0.06]},
        {"kind": "rough", "amplitude_m": [0.01, 0.03]},
        {"kind": "rough", "amplitude_m": 0.02},  # the seed open
    ):
        course = make_course(spec)
        assert course.random
        a = course.realize(np.random.default_rng(7))
        b = course.realize(np.random.default_rng(7))
        c = course.realize(np.random.default_rng(8))
        assert a == b and a.spec() == b.spec() and not a.random
        assert a != c
        assert np.array_equal(a.arrays.grid, b.arrays.grid)
        assert make_course(a.spec()) == a  # a realized course rebuilds from its spec
    fixed = make_course({"kind": "rough", "amplitude_m": 0.02, "seed": 5})
    assert not fixed.random and fixed.realize(np.random.default_rng(0)) is fixed


def test_every_named_course_builds():
    assert set(NAMED) <= set(names()) and {"flat", "slope1", "slope2"} <= set(names())
    for name in names():
        course = make_course(name)
        assert course.name == name and course.goal_x > 0.3
        build_model(course)


# -- hostile specs ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "spec, pattern",
    [
        ({"kind": "maze"}, r"a course mapping needs a kind, one of \['profile'"),
        ({"lateral_deg": 5}, r"needs a kind"),
        ({"kind": "cross_slope"}, r"give segments .* or lateral_deg"),
        (
            {"kind": "cross_slope", "lateral_deg": 31},
            r"lateral_deg must be a number in \[-30, 30\]",
        ),
        ({"kind": "cross_slope", "lateral_deg": [10, 5]}, r"low 10 is above its high 5"),
        ({"kind": "cross_slope", "lateral_deg": "10"}, r"lateral_deg must be a number"),
        ({"kind": "cross_slope", "lateral_deg": 5, "base": "hill"}, r"unknown base profile 'hill'"),
        ([[1.0, 0.0, 35.0]], r"segment 0: lateral angle 35\.0 deg .*\+-30 deg"),
        ({"kind": "stairs", "rise_m": 0.3}, r"rise_m must be a number in \[-0\.25, 0\.25\] m"),
        ({"kind": "stairs", "count": 51}, r"count must be a whole number 1\.\.50"),
        ({"kind": "stairs", "count": 2.5}, r"count must be a whole number"),
        ({"kind": "stairs", "count": True}, r"count must be a whole number"),
        ({"kind": "stairs", "down": "yes"}, r"down must be true or false"),
        ({"kind": "stairs", "run_m": [0.2, 0.3]}, r"run_m must be one number"),
        ({"kind": "stairs", "height": 1}, r"unknown keys \['height'\]"),
        ({"kind": "rough", "amplitude_m": 0.2}, r"amplitude_m must be a number in \[0, 0\.15\]"),
        ({"kind": "rough", "amplitude_m": math.nan}, r"amplitude_m must be a number"),
        ({"kind": "rough", "wavelength_m": 0.01}, r"wavelength_m must be a number in \[0\.1, 5\]"),
        ({"kind": "rough", "seed": -1}, r"seed must be null or a whole number >= 0"),
        ({"kind": "rough", "cell_m": 0.01, "base": [[40, 0], [40, 0]]}, r"heightfield nodes"),
        ([(0.01, 0.0)] * (MAX_PIECES + 5), r"at most 1000 segments"),
        (42, r"a course is a name, a list of \(length_m, angle_deg\) segments or a mapping"),
        ("slope9", r"unknown course 'slope9'"),
    ],
)
def test_a_hostile_spec_is_refused_saying_what_is_allowed(spec, pattern):
    with pytest.raises(ValueError, match=pattern):
        make_course(spec)


def test_an_endless_segment_list_is_refused_at_once():
    def endless():
        while True:
            yield (0.01, 0.0)

    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="at most 1000 segments"):
        make_course(endless())
    with pytest.raises(ValueError, match="at most 1000 segments"):
        make_course([(0.01, 0.0)] * 100_000)
    assert time.perf_counter() - t0 < 5.0  # refused before anything is built
