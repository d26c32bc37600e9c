"""Eq (5) and (10): the admittance filter against the analytic critically damped response, and
the variable-impedance levels and signs of Fig 12."""

import math

import numpy as np
import pytest

from hunter_env.control.impedance import (
    AdmittanceFilter,
    VariableImpedance,
    admittance_acceleration,
    critical_damping,
    critically_damped_step,
)
from hunter_env.control.kinematics import LEG_SIDE

M, K = 18.0, 3000.0  # paper, Sec III.A
F = 117.7  # about one trot stance foot's load (N)
W = math.sqrt(K / M)  # natural frequency (rad/s)


def step_response(dt, seconds, force=F, mass=M, stiffness=K, damping=None):
    """Times and delta of one filter driven by a constant force from rest."""
    damping = critical_damping(mass, stiffness) if damping is None else damping
    filt = AdmittanceFilter(1)
    n = int(round(seconds / dt))
    out = np.empty(n)
    for k in range(n):
        out[k] = filt.step(force, dt, mass, damping, stiffness)[0]
    return dt * np.arange(1, n + 1), out


def test_critical_damping_values():
    assert critical_damping(M, K) == pytest.approx(2 * math.sqrt(54000.0), rel=1e-15)
    # the paper's EA result: M 18.43 kg, K 2857.54 N/m -> B 458.97 N s/m
    assert critical_damping(18.43, 2857.54) == pytest.approx(458.97, abs=0.005)
    np.testing.assert_allclose(
        critical_damping(M, np.array([2600.0, 3400.0])),
        2 * np.sqrt(M * np.array([2600.0, 3400.0])),
        rtol=1e-15,
    )


def test_admittance_acceleration_is_eq5():
    # (100 - 400 * 0.1 - 3000 * 0.01) / 18
    assert admittance_acceleration(100.0, 0.01, 0.1, M, 400.0, K) == pytest.approx(30.0 / 18.0)
    assert admittance_acceleration(0.0, 0.0, 0.0, M, 400.0, K) == 0.0


def test_analytic_step_response_solves_eq5():
    b = critical_damping(M, K)
    h = 1e-4
    t = np.linspace(0.01, 2.0, 400)

    def d(x):
        return critically_damped_step(x, F, M, K)

    rate = (d(t + h) - d(t - h)) / (2 * h)
    acc = (d(t + h) - 2 * d(t) + d(t - h)) / h**2
    # central differences err by h^2/12 max|d''''| ~ 1e-8 f/K w^4: residual << 1e-6 f
    residual = M * acc + b * rate + K * d(t) - F
    assert np.abs(residual).max() < 1e-6 * F
    # from rest, and to f / K
    assert d(0.0) == 0.0
    assert (d(h) - d(0.0)) / h == pytest.approx(0.0, abs=W**2 * F / K * h)  # d'(0) = 0
    assert d(10.0) == pytest.approx(F / K, rel=1e-15)


def test_critical_damping_does_not_overshoot():
    t = np.linspace(0.0, 5.0, 20001)
    d = critically_damped_step(t, F, M, K)
    assert np.all(np.diff(d) >= 0.0) and d.max() <= F / K
    # the filter at the control rate does not overshoot either
    _, filt = step_response(0.01, 5.0)
    assert filt.max() <= F / K * (1 + 1e-12)
    # ... while half the critical damping overshoots by exp(-zeta pi / sqrt(1 - zeta^2)) = 16.3 %
    _, under = step_response(1e-4, 0.6, damping=0.5 * critical_damping(M, K))
    assert under.max() / (F / K) - 1 == pytest.approx(
        math.exp(-0.5 * math.pi / math.sqrt(0.75)), abs=2e-3
    )


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 1e-2])
def test_filter_step_response_matches_the_analytic_one(dt):
    # Semi-implicit Euler is first order: the global error is C w dt f/K with C ~ 0.31 for this
    # system (measured; the next test checks that it halves with dt). Bound: C = 0.5, i.e.
    # 0.06 % of f/K at dt 1e-4, 0.6 % at 1e-3, 6 % at the 100 Hz control rate.
    t, d = step_response(dt, 1.0)  # the largest error is near t = 1 / w (0.09 s)
    err = np.abs(d - critically_damped_step(t, F, M, K)).max()
    assert err <= 0.5 * W * dt * F / K
    assert err >= 0.2 * W * dt * F / K  # the bound is tight, not vacuous


@pytest.mark.parametrize("dt", [1e-3, 1e-2])
def test_filter_settles_at_f_over_k(dt):
    # f / K is the fixed point of the discrete update; after 8 s (w t = 100) it is reached
    _, d = step_response(dt, 8.0)
    assert d[-1] == pytest.approx(F / K, rel=1e-12)


def test_filter_error_is_first_order_in_dt():
    errs = []
    for dt in (2e-3, 1e-3, 5e-4):
        t, d = step_response(dt, 2.0)
        errs.append(np.abs(d - critically_damped_step(t, F, M, K)).max())
    assert errs[0] / errs[1] == pytest.approx(2.0, abs=0.05)
    assert errs[1] / errs[2] == pytest.approx(2.0, abs=0.05)


def test_filter_is_per_foot_and_resets():
    forces = np.array([117.7, 0.0, 50.0, -20.0])
    stiff = np.array([3000.0, 3100.0, 2600.0, 3400.0])
    damp = critical_damping(M, stiff)
    filt = AdmittanceFilter(4)
    dt = 1e-4
    for _ in range(3000):
        out = filt.step(forces, dt, M, damp, stiff)
    np.testing.assert_array_equal(np.asarray(out, dtype=float), filt.delta)  # the new state
    expected = critically_damped_step(0.3, forces, M, stiff)
    np.testing.assert_allclose(
        filt.delta, expected, rtol=0.0, atol=0.5 * math.sqrt(3400.0 / M) * dt * 117.7 / 2600.0
    )
    assert filt.delta[1] == 0.0
    filt.reset()
    assert np.all(filt.delta == 0.0) and np.all(filt.rate == 0.0)


# -- Eq (10): variable impedance ---------------------------------------------------------------
DEG = math.radians


@pytest.mark.parametrize(
    "yaw_deg, level",
    [
        (0.0, 0),
        (1.9, 0),
        (2.5, 1),
        (3.9, 1),
        (4.5, 2),
        (6.5, 3),
        (8.5, 4),
        (30.0, 4),
        (-2.5, 1),
        (-4.5, 2),
        (-6.5, 3),
        (-8.5, 4),
        (-30.0, 4),
    ],
)
def test_levels_follow_the_yaw_error(yaw_deg, level):
    assert VariableImpedance().level(DEG(yaw_deg), 0.0) == level


def test_kappa_100_to_400_with_the_documented_sign_per_side():
    vi = VariableImpedance()
    left = LEG_SIDE > 0
    for yaw_deg, i in ((2.5, 1), (4.5, 2), (6.5, 3), (8.5, 4)):
        k = vi.stiffness(K, DEG(yaw_deg), 0.0, LEG_SIDE)  # nose left: left legs stiffer
        np.testing.assert_array_equal(k[left], K + 100.0 * i)
        np.testing.assert_array_equal(k[~left], K - 100.0 * i)
        k = vi.stiffness(K, -DEG(yaw_deg), 0.0, LEG_SIDE)  # mirrored
        np.testing.assert_array_equal(k[left], K - 100.0 * i)
        np.testing.assert_array_equal(k[~left], K + 100.0 * i)
    np.testing.assert_array_equal(vi.stiffness(K, DEG(1.0), DEG(-10.0), LEG_SIDE), K)
    # kappa_i never leaves 100..400 N/m
    kappas = {
        abs(vi.stiffness(K, DEG(y), DEG(r), LEG_SIDE)[0] - K)
        for y in np.linspace(-40, 40, 161)
        for r in (-10.0, 0.0, 10.0)
    }
    assert kappas == {0.0, 100.0, 200.0, 300.0, 400.0}


def test_roll_adds_a_level_when_it_leans_toward_the_yaw():
    vi = VariableImpedance()
    assert vi.level(DEG(3.0), DEG(-3.0)) == 2  # yaw > 0 with roll < 0 (the paper's slope case)
    assert vi.level(DEG(-3.0), DEG(3.0)) == 2  # mirrored
    assert vi.level(DEG(3.0), DEG(3.0)) == 1  # roll to the other side: no extra level
    assert vi.level(DEG(3.0), DEG(-1.5)) == 1  # roll within its reference
    assert vi.level(DEG(1.0), DEG(-10.0)) == 0  # roll alone does not start the variable impedance
    assert vi.level(DEG(8.5), DEG(-3.0)) == 4  # capped at the number of levels
    for y in np.linspace(-12, 12, 49):
        for r in (-4.0, -1.0, 0.0, 1.0, 4.0):
            assert vi.level(DEG(y), DEG(r)) == vi.level(-DEG(y), -DEG(r))
