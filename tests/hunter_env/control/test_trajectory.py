"""Eq (1)-(3) and (6)-(9): the ellipse, its rotation, the centre-point polynomial p(t) and the
height compensation. Pure numpy; every check is an analytic value, an equality or a bound."""

import math

import numpy as np
import pytest

from hunter_env.control import trajectory as tr
from hunter_env.control.gait import TROT_PHASE

STRIDE = 0.082  # paper, Sec III.E
HEIGHT = 0.080
PERIOD = 1.0
CENTER = 0.013


def one_period(alpha=0.0, n=4000, period=PERIOD):
    """Times 0..T (both ends) and the ellipse angle; n intervals hit theta = k pi/2 exactly
    for alpha = 0 or pi."""
    t = np.linspace(0.0, period, n + 1)
    return t, tr.gait_phase(t, period, alpha)


def shoelace(x, z):
    """Signed area of the closed polygon through (x, z) (last point = first point)."""
    return 0.5 * float(np.sum(x[:-1] * z[1:] - x[1:] * z[:-1]))


# -- Eq (1)-(2): the ellipse -------------------------------------------------------------------
def test_gait_phase_is_eq1_argument():
    assert tr.gait_phase(0.2, 0.8, 0.5) == pytest.approx(math.pi / 2 + 0.5, abs=1e-15)
    assert tr.gait_phase(0.0, 0.8, math.pi) == math.pi
    np.testing.assert_allclose(
        tr.gait_phase(0.4, 0.8, TROT_PHASE),
        [math.pi, 2 * math.pi, 2 * math.pi, math.pi],
        atol=1e-15,
    )


@pytest.mark.parametrize("alpha", [0.0, math.pi])
def test_ellipse_spans_stride_by_height_and_closes(alpha):
    _, theta = one_period(alpha)
    x = tr.ellipse_x(theta, STRIDE, CENTER)
    z = tr.ellipse_z(theta, HEIGHT)
    assert np.ptp(x) == pytest.approx(STRIDE, abs=1e-15)
    assert np.ptp(z) == pytest.approx(HEIGHT, abs=1e-15)
    # centred on (c, 0)
    assert 0.5 * (x.max() + x.min()) == pytest.approx(CENTER, abs=1e-15)
    assert 0.5 * (z.max() + z.min()) == pytest.approx(0.0, abs=1e-15)
    # closes: the point at t = T is the point at t = 0
    assert x[-1] == pytest.approx(x[0], abs=1e-15) and z[-1] == pytest.approx(z[0], abs=1e-15)
    # every sample lies on the ellipse ((x - c) / (l/2))^2 + (z / (h/2))^2 = 1
    np.testing.assert_allclose(
        ((x - CENTER) / (STRIDE / 2)) ** 2 + (z / (HEIGHT / 2)) ** 2, 1.0, atol=1e-12
    )


def test_ellipse_span_with_any_initial_phase():
    # n samples of a period: an extreme is missed by at most pi / n in angle, so the span is
    # short by at most l/2 (1 - cos(pi/n)) at each end
    n = 4000
    bound = STRIDE * (1.0 - math.cos(math.pi / n)) + 1e-15
    for alpha in (0.3, 1.1, -2.0):
        _, theta = one_period(alpha, n)
        x = tr.ellipse_x(theta, STRIDE)
        assert STRIDE - bound <= np.ptp(x) <= STRIDE + 1e-15


def test_swing_is_the_upper_half_moving_forward_and_stance_moves_back():
    t, theta = one_period(0.0, 4000)
    x = tr.ellipse_x(theta, STRIDE, CENTER)
    z = tr.ellipse_z(theta, HEIGHT)
    swing = tr.in_swing(theta)
    # half a period in the air
    assert swing[:-1].mean() == pytest.approx(0.5, abs=2.0 / 4000)
    assert np.all(z[swing] > 0.0) and np.all(z[~swing] <= 1e-15)
    dx = np.diff(x)
    mid_swing = swing[:-1] & swing[1:]
    mid_stance = ~swing[:-1] & ~swing[1:]
    assert np.all(dx[mid_swing] > 0.0)  # forward in the air
    assert np.all(dx[mid_stance] < 0.0)  # backward on the ground (pushes the body forward)
    # swing runs from the rear end (theta = -pi/2) to the front end (theta = pi/2)
    assert tr.ellipse_x(-math.pi / 2, STRIDE, CENTER) == pytest.approx(CENTER - STRIDE / 2)
    assert tr.ellipse_x(math.pi / 2, STRIDE, CENTER) == pytest.approx(CENTER + STRIDE / 2)
    assert bool(tr.in_swing(0.0)) and tr.ellipse_z(0.0, HEIGHT) == HEIGHT / 2  # top, mid-swing
    assert not bool(tr.in_swing(math.pi))


def test_trot_diagonals_in_phase_and_pairs_half_a_period_apart():
    fl, fr, hl, hr = TROT_PHASE
    assert fl == hr and fr == hl
    assert (fr - fl) % (2 * math.pi) == pytest.approx(math.pi)
    t = np.linspace(0.0, 2 * PERIOD, 2001)
    theta = tr.gait_phase(t[:, None], PERIOD, TROT_PHASE[None, :])  # (time, leg)
    swing = tr.in_swing(theta)
    off_switch = np.all(np.abs(np.cos(theta)) > 1e-9, axis=1)  # leave out the touchdown instants
    s = swing[off_switch]
    assert np.array_equal(s[:, 0], s[:, 3]) and np.array_equal(s[:, 1], s[:, 2])
    assert np.array_equal(s[:, 0], ~s[:, 1])  # one pair in the air while the other stands
    # pair B at time t is exactly where pair A was half a period earlier
    xa = tr.ellipse_x(tr.gait_phase(t, PERIOD, fl), STRIDE)
    xb = tr.ellipse_x(tr.gait_phase(t + PERIOD / 2, PERIOD, fr), STRIDE)
    za = tr.ellipse_z(tr.gait_phase(t, PERIOD, fl), HEIGHT)
    zb = tr.ellipse_z(tr.gait_phase(t + PERIOD / 2, PERIOD, fr), HEIGHT)
    np.testing.assert_allclose(xb, xa, atol=1e-15)
    np.testing.assert_allclose(zb, za, atol=1e-15)


# -- Eq (7)-(8): split heights -----------------------------------------------------------------
def test_split_heights_keep_the_curve_continuous():
    h_up, h_low = 0.03, 0.07
    n = 20000
    _, theta = one_period(0.0, n)
    z = tr.ellipse_z(theta, h_up, h_low)
    assert z.max() == pytest.approx(h_up / 2, abs=1e-15)
    assert z.min() == pytest.approx(-h_low / 2, abs=1e-15)
    assert np.ptp(z) == pytest.approx(0.5 * (h_up + h_low), abs=1e-15)
    # Lipschitz bound of a continuous piecewise cosine: |dz/dtheta| <= max(h) / 2, so no sample
    # step may exceed that times the angle step (a jump at cos = 0 would break it)
    dtheta = 2 * math.pi / n
    assert np.abs(np.diff(z)).max() <= 0.5 * max(h_up, h_low) * dtheta * (1 + 1e-9)
    # both halves meet at z = 0 where cos theta = 0, from either side
    for edge in (math.pi / 2, 3 * math.pi / 2):
        for side in (-1e-9, 1e-9):
            assert abs(tr.ellipse_z(edge + side, h_up, h_low)) < 1e-10


def test_ellipse_z_without_lower_height_is_the_symmetric_ellipse():
    _, theta = one_period(0.7, 500)
    np.testing.assert_array_equal(tr.ellipse_z(theta, HEIGHT), tr.ellipse_z(theta, HEIGHT, HEIGHT))


def test_compensated_heights_sign_in_the_z_up_frame():
    # Eq (7)-(8) in our frame: the upper (swing) half flattens, the lower (stance) half deepens
    up, low = tr.compensated_heights(0.08, 0.05, 10.0)
    assert up == pytest.approx(0.075, abs=1e-15) and low == pytest.approx(0.085, abs=1e-15)
    up, low = tr.compensated_heights(0.08, -0.05, 10.0)  # the recovery direction swaps them
    assert up == pytest.approx(0.085, abs=1e-15) and low == pytest.approx(0.075, abs=1e-15)
    # unclipped: the total vertical span of the ellipse stays h_f
    p = np.linspace(-0.3, 0.3, 13)
    up, low = tr.compensated_heights(0.08, p, 10.0)
    np.testing.assert_allclose(0.5 * (up + low), 0.08, atol=1e-15)
    # the lowest point of the moved, compensated ellipse: p - h_low / 2 (below p - h_f / 2)
    theta = np.linspace(0.0, 2 * math.pi, 4001)
    up, low = tr.compensated_heights(0.08, 0.1, 10.0)
    z = tr.ellipse_z(theta, up, low) + tr.center_shift_z(0.1)
    assert z.min() == pytest.approx(0.1 - 0.045, abs=1e-15)


def test_compensated_heights_clip_at_zero():
    up, low = tr.compensated_heights(0.03, 0.5, 10.0)  # p / beta = 0.05 > h_f
    assert up == 0.0 and low == pytest.approx(0.08, abs=1e-15)
    up, low = tr.compensated_heights(0.03, -0.5, 10.0)
    assert low == 0.0 and up == pytest.approx(0.08, abs=1e-15)
    up, low = tr.compensated_heights(0.03, np.array([0.0, 0.2, 0.3, 1.0]), 10.0)
    np.testing.assert_allclose(up, [0.03, 0.01, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(low, [0.03, 0.05, 0.06, 0.13], atol=1e-15)


# -- Eq (3): rotation --------------------------------------------------------------------------
def test_rotation_is_eq3_matrix_and_orthonormal():
    phi = math.radians(15.0)
    ex = tr.rotate_trajectory(1.0, 0.0, phi)
    ez = tr.rotate_trajectory(0.0, 1.0, phi)
    r = np.array([[ex[0], ez[0]], [ex[1], ez[1]]])  # columns: images of the unit vectors
    # rows 1 and 3 of Eq (3) on the x-z plane
    c, s = math.cos(phi), math.sin(phi)
    np.testing.assert_allclose(r, [[c, -s], [s, c]], atol=1e-15)
    np.testing.assert_allclose(r.T @ r, np.eye(2), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("phi_deg", [-40.0, -5.0, 10.0, 15.0, 35.0])
def test_rotation_preserves_lengths_and_area(phi_deg):
    phi = math.radians(phi_deg)
    n = 720
    _, theta = one_period(0.0, n)
    x = tr.ellipse_x(theta, STRIDE, CENTER)
    z = tr.ellipse_z(theta, HEIGHT)
    xr, zr = tr.rotate_trajectory(x, z, phi)
    # distances between every sample and the first, and between neighbours, are unchanged
    np.testing.assert_allclose(
        np.hypot(xr - xr[0], zr - zr[0]), np.hypot(x - x[0], z - z[0]), atol=1e-15
    )
    np.testing.assert_allclose(
        np.hypot(np.diff(xr), np.diff(zr)), np.hypot(np.diff(x), np.diff(z)), atol=1e-15
    )
    # the n-gon inscribed at equal parameter steps has area a b (n/2) sin(2 pi / n), exactly
    polygon = (STRIDE / 2) * (HEIGHT / 2) * (n / 2) * math.sin(2 * math.pi / n)
    assert abs(shoelace(x, z)) == pytest.approx(polygon, rel=1e-12)
    assert abs(shoelace(xr, zr)) == pytest.approx(polygon, rel=1e-12)
    assert polygon == pytest.approx(math.pi * STRIDE * HEIGHT / 4, rel=1e-4)  # the ellipse area


@pytest.mark.parametrize("phi_deg", [-5.0, 10.0, 15.0])
def test_rotation_turns_the_stride_by_phi_and_inverts(phi_deg):
    phi = math.radians(phi_deg)
    rear = tr.rotate_trajectory(tr.ellipse_x(-math.pi / 2, STRIDE), 0.0, phi)
    front = tr.rotate_trajectory(tr.ellipse_x(math.pi / 2, STRIDE), 0.0, phi)
    dx, dz = front[0] - rear[0], front[1] - rear[1]
    assert math.atan2(dz, dx) == pytest.approx(phi, abs=1e-14)  # positive phi: front end up
    assert math.hypot(dx, dz) == pytest.approx(STRIDE, abs=1e-15)
    _, theta = one_period(0.4, 200)
    x, z = tr.ellipse_x(theta, STRIDE, CENTER), tr.ellipse_z(theta, HEIGHT)
    xb, zb = tr.rotate_trajectory(*tr.rotate_trajectory(x, z, phi), -phi)
    np.testing.assert_allclose(xb, x, atol=1e-16)
    np.testing.assert_allclose(zb, z, atol=1e-16)
    # rotations compose: phi then 0.1 rad is phi + 0.1 rad
    np.testing.assert_allclose(
        tr.rotate_trajectory(*tr.rotate_trajectory(x, z, phi), 0.1),
        tr.rotate_trajectory(x, z, phi + 0.1),
        atol=1e-16,
    )


# -- Eq (6), (9): the centre-point polynomial p(t) ---------------------------------------------
T0, DUR = 2.0, 1.5


@pytest.mark.parametrize("p0, p1", [(0.0, 0.134), (0.01, 0.134), (0.134, 0.0), (0.05, -0.04)])
def test_center_polynomial_ends_rates_monotone(p0, p1):
    def p(t):
        return tr.center_polynomial(t, T0, DUR, p0, p1)

    delta = p1 - p0
    assert p(T0) == p0 and p(T0 + DUR) == pytest.approx(p1, abs=1e-16)
    assert p(T0 + DUR / 2) == pytest.approx(0.5 * (p0 + p1), abs=1e-16)  # symmetric cubic
    # zero rate at both ends: the one-sided difference of 3 D s^2 - 2 D s^3 is 3 |D| h / DUR^2
    for h in (1e-3, 1e-5):
        assert abs(p(T0 + h) - p(T0)) / h <= 3 * abs(delta) * h / DUR**2 * (1 + 1e-6) + 1e-12
        assert (
            abs(p(T0 + DUR) - p(T0 + DUR - h)) / h
            <= 3 * abs(delta) * h / DUR**2 * (1 + 1e-6) + 1e-12
        )
    # interior rate: central differences match 6 D s (1 - s) / DUR to O(h^2)
    t = np.linspace(T0 + 0.1, T0 + DUR - 0.1, 50)
    h = 1e-5
    s = (t - T0) / DUR
    np.testing.assert_allclose(
        (p(t + h) - p(t - h)) / (2 * h), 6 * delta * s * (1 - s) / DUR, atol=1e-9
    )
    # monotone toward p1, constant outside
    tt = np.linspace(T0 - 1.0, T0 + DUR + 1.0, 4001)
    pp = p(tt)
    assert np.all(np.sign(delta) * np.diff(pp) >= 0.0)
    assert np.all(pp[tt <= T0] == p0)
    np.testing.assert_allclose(pp[tt >= T0 + DUR], p1, rtol=0.0, atol=1e-16)
    # continuous: no step larger than the largest rate 1.5 |D| / DUR times the time step
    assert np.abs(np.diff(pp)).max() <= 1.5 * abs(delta) / DUR * (tt[1] - tt[0]) * (1 + 1e-9)


def test_center_polynomial_is_a_cubic():
    t = np.linspace(T0, T0 + DUR, 31)
    p = tr.center_polynomial(t, T0, DUR, 0.02, 0.134)
    coeffs, residual, *_ = np.polyfit(t - T0, p, 3, full=True)
    assert residual[0] < 1e-28
    # p = p0 + D (3 s^2 - 2 s^3): coefficients of tau = t - T0
    delta = 0.114
    np.testing.assert_allclose(
        coeffs, [-2 * delta / DUR**3, 3 * delta / DUR**2, 0.0, 0.02], atol=1e-12
    )


def test_center_polynomial_zero_duration_is_a_step_to_the_target():
    assert tr.center_polynomial(0.0, 1.0, 0.0, 0.1, 0.2) == 0.2


def test_center_shifts_eq6_and_eq9():
    assert tr.center_shift_z(0.134) == 0.134  # Eq (6): the centre moves toward the body by p
    assert tr.center_shift_x(0.134, 4.0) == pytest.approx(0.0335, abs=1e-16)  # Eq (9): p / gamma
    assert tr.center_shift_x(-0.134, 4.0) == pytest.approx(-0.0335, abs=1e-16)  # backward
    # Eq (6) moves the whole ellipse without changing its shape
    theta = np.linspace(0.0, 2 * math.pi, 801)
    z = tr.ellipse_z(theta, HEIGHT) + tr.center_shift_z(0.05)
    assert np.ptp(z) == pytest.approx(HEIGHT, abs=1e-15)
    assert z.max() == pytest.approx(0.05 + HEIGHT / 2, abs=1e-15)


def test_thrust_stride_lengthens_the_side_the_nose_turned_to_and_is_capped():
    # yaw > 0 (nose left): the left legs (side +1) stride longer, the right legs shorter
    assert tr.thrust_stride(0.08, 0.05, 1.0, 4.0, 0.3) == pytest.approx(0.08 * 1.2)
    assert tr.thrust_stride(0.08, 0.05, -1.0, 4.0, 0.3) == pytest.approx(0.08 * 0.8)
    assert tr.thrust_stride(0.08, -1.0, 1.0, 4.0, 0.3) == pytest.approx(0.08 * 0.7)
    assert tr.thrust_stride(0.08, 0.3, 1.0, 0.0, 0.3) == 0.08


@pytest.mark.parametrize(
    "t, ramp_s, want", [(0.0, 1.0, 0.0), (0.25, 1.0, 0.25), (1.0, 1.0, 1.0), (3.0, 1.0, 1.0),
                        (0.3, 0.6, 0.5), (0.0, 0.0, 1.0), (2.0, 0.0, 1.0)]
)  # fmt: skip
def test_the_start_ramp_rises_linearly_to_one(t, ramp_s, want):
    assert tr.start_ramp(t, ramp_s) == pytest.approx(want, abs=1e-15)
