"""The lateral balance (beyond the paper, control/balance.py): each law against its formula by
hand, the filters exact at every control period, the controller's foot offsets and leg
shortenings as the laws say, and the switch: off, the paper's controller whatever the gains."""

import math

import numpy as np
import pytest

from hunter_env.control import balance
from hunter_env.control import kernel as kn
from hunter_env.control.gait import ControlSwitches, GaitParams, TrotController
from hunter_env.control.kinematics import leg_fk

ON = ControlSwitches(impedance=False, slope_recognition=False, lateral_balance=True)
OFF = ControlSwitches(impedance=False, slope_recognition=False)


# -- the laws, by hand -------------------------------------------------------------------------
@pytest.mark.parametrize(
    "vy, roll, rate, tilt, want",
    [
        (0.1, 0.0, 0.0, 0.0, 0.25 * 0.1),
        (0.0, 0.05, 0.0, 0.0, -0.4 * 0.05),
        (0.0, 0.0, 0.2, 0.0, -0.05 * 0.2),
        (0.0, 0.0, 0.0, 0.1, -0.3 * 0.1),
        (0.1, 0.05, 0.2, 0.1, 0.025 - 0.02 - 0.01 - 0.03),
        (1.0, 0.0, 0.0, 0.0, 0.08),  # clipped at the limit
        (-1.0, 0.0, 0.0, 0.0, -0.08),
    ],
)
def test_placement_is_kv_vy_minus_kr_roll_minus_kw_rate_minus_kg_tilt_clipped(
    vy, roll, rate, tilt, want
):
    got = balance.placement(vy, roll, rate, tilt, 0.25, 0.4, 0.05, 0.3, 0.08)
    assert got == pytest.approx(want, abs=1e-15)


def test_swing_blend_rises_from_0_to_1_with_zero_rate_at_both_ends():
    assert balance.swing_blend(0.0) == 0.0 and balance.swing_blend(1.0) == pytest.approx(1.0)
    assert balance.swing_blend(0.5) == pytest.approx(0.5)
    assert balance.swing_blend(-0.3) == 0.0 and balance.swing_blend(1.7) == pytest.approx(1.0)
    h = 1e-6
    assert balance.swing_blend(h) / h < 1e-5  # (pi^2 / 4) h: zero rate at lift-off
    assert (1.0 - balance.swing_blend(1.0 - h)) / h < 1e-5
    s = np.linspace(0.0, 1.0, 101)
    assert np.all(np.diff([balance.swing_blend(x) for x in s]) > 0.0)


@pytest.mark.parametrize(
    "theta, want",
    [
        (-0.5 * math.pi + 1e-9, 0.0),
        (0.0, 0.5),
        (0.25 * math.pi, 0.75),
        (0.5 * math.pi - 1e-9, 1.0),
        (math.pi, 0.0),  # stance
        (2.0 * math.pi + 0.25 * math.pi, 0.75),  # wrapped
    ],
)
def test_swing_share_is_the_upper_half_of_the_ellipse(theta, want):
    assert balance.swing_share(theta) == pytest.approx(want, abs=1e-8)


def test_level_offset_is_side_times_y_tan_tilt_plus_kz_roll():
    y, tilt, roll, kz = 0.12, math.radians(10.0), 0.02, 0.3
    left = balance.level_offset(1.0, y, tilt, roll, kz)
    assert left == pytest.approx(y * math.tan(tilt) + kz * roll, abs=1e-15)
    assert balance.level_offset(-1.0, y, tilt, roll, kz) == pytest.approx(-left, abs=1e-15)
    # levelling alone: the left feet rise by 2 y tan(tilt) against the right, the slope's rise
    assert left - balance.level_offset(-1.0, y, tilt, 0.0, 0.0) == pytest.approx(
        y * math.tan(tilt) + kz * roll + y * math.tan(tilt), abs=1e-15
    )


@pytest.mark.parametrize("dt", [0.001, 0.002, 0.004, 0.01])
def test_the_lags_are_exact_at_every_control_period(dt):
    """A unit step through the lag for 0.3 s: 1 - exp(-0.3 / tau) at any period."""
    for tau in (balance.VELOCITY_FILTER_S, balance.TILT_FILTER_S):
        a, x = balance.lag_coefficient(dt, tau), 0.0
        for _ in range(round(0.3 / dt)):
            x = balance.low_pass(x, 1.0, a)
        assert x == pytest.approx(1.0 - math.exp(-0.3 / tau), abs=1e-12)
    assert balance.lag_coefficient(dt, 0.0) == 1.0


# -- in the controller -------------------------------------------------------------------------
def run(ctrl, seconds, dt=0.004, roll=0.0, vy=0.0):
    feet_y, feet_z, swing = [], [], []
    for _ in range(round(seconds / dt)):
        ctrl.step(dt, roll, 0.0, 0.0, np.zeros(4), None, 0.0, vy)
        _, y, z = ctrl.state.feet_xyz
        feet_y.append(y)
        feet_z.append(z)
        swing.append(ctrl.state.in_swing)
    return np.array(feet_y), np.array(feet_z), np.array(swing)


def test_a_steady_lateral_velocity_moves_each_foot_by_kv_vy_over_its_swing_and_holds_it():
    params = GaitParams(level_roll_gain_m_per_rad=0.0)
    ctrl = TrotController(params=params, switches=ON)
    nominal = run(TrotController(params=params, switches=OFF), 0.004)[0][0]
    feet_y, _, swing = run(ctrl, 6.0, vy=0.1)  # the ramp (1 s) and the lag long done
    want = params.balance_velocity_gain_s * 0.1
    last = slice(-200, None)  # the last 0.8 s: one period
    np.testing.assert_allclose(feet_y[-1] - nominal, want, atol=1e-12)
    stance = ~swing[last]
    np.testing.assert_allclose((feet_y[last] - nominal)[stance], want, atol=1e-12)


def test_a_roll_shortens_the_legs_on_the_high_side_by_kz_roll():
    params = GaitParams(balance_velocity_gain_s=0.0)
    on = TrotController(params=params, switches=ON)
    off = TrotController(params=params, switches=OFF)
    roll = 0.05
    _, z_on, _ = run(on, 2.0, roll=roll)
    _, z_off, _ = run(off, 2.0, roll=roll)
    side = np.array([1.0, -1.0, 1.0, -1.0])
    tilt = on.compiled_arrays(0.004).state[kn.S_TILT]
    y = np.abs(np.array(on.state.feet_xyz[1]))
    want = side * (y * math.tan(tilt) + params.level_roll_gain_m_per_rad * roll)
    np.testing.assert_allclose(z_on[-1] - z_off[-1], want, atol=1e-12)


def test_switched_off_the_gains_change_nothing_bit_for_bit():
    a = TrotController(switches=ControlSwitches())
    b = TrotController(
        params=GaitParams(
            balance_velocity_gain_s=0.5,
            balance_roll_gain_m_per_rad=1.0,
            balance_roll_rate_gain_m_s_per_rad=0.1,
            balance_tilt_gain_m_per_rad=1.0,
            level_roll_gain_m_per_rad=0.4,
        ),
        switches=ControlSwitches(),
    )
    rng = np.random.default_rng(0)
    for _ in range(500):
        roll, pitch, yaw, rate, vy = rng.normal(0.0, 0.05, 5)
        force = rng.uniform(0.0, 150.0, 4)
        qa = a.step(0.004, roll, pitch, yaw, force, None, rate, vy)
        qb = b.step(0.004, roll, pitch, yaw, force, None, rate, vy)
        assert qa == qb
    assert a.state.feet_xyz == b.state.feet_xyz


def test_switched_on_the_feet_stay_reachable_at_the_limit():
    ctrl = TrotController(switches=ON)
    for vy in (0.5, -0.5):  # k_v v_y 0.125 m: the offset at its 0.08 m limit
        ctrl.reset()
        qs = []
        for _ in range(1000):
            qs.append(np.array(ctrl.step(0.004, 0.0, 0.0, 0.0, np.zeros(4), None, 0.0, vy)))
        assert np.all(np.isfinite(qs))
        # the IK reaches the commanded points, the lateral offset included
        x, y, z = ctrl.state.feet_xyz
        np.testing.assert_allclose(leg_fk(qs[-1].reshape(4, 3))[:, 1], y, atol=1e-9)
        nominal = np.array([0.15, -0.15, 0.15, -0.15])
        np.testing.assert_allclose(np.array(y) - nominal, math.copysign(0.08, vy), atol=1e-12)
