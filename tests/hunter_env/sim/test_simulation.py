"""The physics: standing still and random controls without a MuJoCo warning, the timestep
configuration, and the closed loop's determinism and warning bookkeeping."""

import math

import mujoco
import numpy as np
import pytest
from env_testutil import foot_normal_forces

from hunter_env import loop
from hunter_env.sim.sensors import HunterSensors
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT, HunterSim, SimConfig
from hunter_env.task.trot import START_X, TrotTask
from hunter_env.world.model import DEFAULT_TIMESTEP, build_model


def stand(seconds=5.0, course="flat"):
    """Hold the home pose (ctrl = home joint angles) at the default timestep; per-step trunk
    height and (roll, pitch), and MuJoCo's warning counters."""
    model = build_model(course)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(
        model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    )
    mujoco.mj_forward(model, data)
    sensors = HunterSensors(model)
    z0 = float(data.qpos[2])
    n = int(round(seconds / model.opt.timestep))
    z, rp = np.empty(n), np.empty((n, 2))
    for k in range(n):
        mujoco.mj_step(model, data)
        z[k] = data.qpos[2]
        rp[k] = sensors.rpy(data)[:2]
    return model, data, z - z0, rp


def test_standing_five_seconds_at_the_default_timestep():
    model, data, dz, rp = stand(5.0)
    assert model.opt.timestep == DEFAULT_TIMESTEP
    assert data.warning.number.sum() == 0
    assert np.abs(dz).max() < 0.01  # trunk height drift under 1 cm
    assert np.degrees(np.abs(rp)).max() < 1.0  # |roll|, |pitch| under 1 deg
    # and it has come to rest: the last second moves the trunk by less than 0.1 mm
    last = int(1.0 / model.opt.timestep)
    assert np.ptp(dz[-last:]) < 1e-4
    np.testing.assert_array_equal(data.ctrl, model.key_ctrl[0])


@pytest.mark.parametrize("course", ["flat", "slope2"])
@pytest.mark.parametrize("hold_steps", [1, 5])
def test_random_controls_for_one_second_raise_no_warning(course, hold_steps):
    model = build_model(course)
    data = mujoco.MjData(model)
    lo, hi = model.actuator_ctrlrange.T
    for seed in range(3):
        mujoco.mj_resetDataKeyframe(model, data, 0)
        rng = np.random.default_rng(seed)
        for k in range(int(round(1.0 / model.opt.timestep))):
            if k % hold_steps == 0:
                data.ctrl[:] = rng.uniform(lo, hi)
            mujoco.mj_step(model, data)
        assert data.warning.number.sum() == 0, (seed, data.warning.number)
        assert np.all(np.isfinite(data.qpos)) and data.time == pytest.approx(1.0)
        assert data.qpos[2] > 0.0  # still above the ground (nothing fell through the floor)


# -- configuration -----------------------------------------------------------------------------
def test_sim_config_substeps():
    assert SimConfig().substeps() == round(DEFAULT_CONTROL_DT / DEFAULT_TIMESTEP) == 2
    assert SimConfig(physics_dt=0.002, control_dt=0.006).substeps() == 3  # 2.9999999999999996
    assert SimConfig(physics_dt=0.001, control_dt=0.001).substeps() == 1


@pytest.mark.parametrize(
    "physics_dt, control_dt, pattern",
    [
        (0.002, 0.003, r"control_dt \(0\.003 s\) must be a whole multiple of physics_dt \(0\.002"),
        (0.002, 0.0021, r"whole multiple"),
        (0.002, 0.001, r"whole multiple"),  # a control step shorter than the physics step
        (-0.002, 0.01, r"physics_dt must be a finite number of seconds > 0, got -0\.002"),
        (0.002, -0.01, r"control_dt must be a finite number of seconds > 0"),
        (0.0, 0.01, r"physics_dt"),
        (math.nan, 0.01, r"physics_dt"),
        (0.002, math.inf, r"control_dt"),
    ],
)
def test_sim_config_rejects_bad_timesteps(physics_dt, control_dt, pattern):
    config = SimConfig(course="flat", physics_dt=physics_dt, control_dt=control_dt)
    with pytest.raises(ValueError, match=pattern):
        config.substeps()
    with pytest.raises(ValueError, match=pattern):
        HunterSim(config)


# -- the closed loop ---------------------------------------------------------------------------
def test_reset_is_the_home_keyframe_and_the_task_places_the_robot_at_its_start():
    sim = HunterSim(SimConfig(course="slope2"))
    assert sim.trunk_x == 0.0 and sim.time == 0.0  # the keyframe: the sim knows no start
    assert sim.data.qpos.tolist() == sim.model.key_qpos[0].tolist()
    TrotTask().initialize_episode(sim)
    assert sim.trunk_x == START_X and sim.time == 0.0
    assert sim.height_over_terrain() == pytest.approx(0.445, abs=1e-12)
    assert sim.trunk_position()[0] == START_X
    assert sim.warning_count() == 0 and not sim.unstable
    assert sim.rpy() == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    # the controller's expected stance load uses the model's mass, given once at construction
    assert sim.total_mass == pytest.approx(24.0) and sim.controller.robot_mass_kg == sim.total_mass
    TrotTask(start_x=1.0).initialize_episode(sim)
    assert sim.trunk_x == 1.0 and sim.height_over_terrain() == pytest.approx(0.445, abs=1e-12)
    for k in range(1, 11):
        sim.control_step()
        assert sim.time == pytest.approx(k * DEFAULT_CONTROL_DT, abs=1e-12)


def run_sim(seed, steps=120, noise=0.02):
    sim = HunterSim(SimConfig(course="flat"))
    TrotTask().initialize_episode(sim, np.random.default_rng(seed), noise)
    start = sim.data.qpos.copy()
    for _ in range(steps):
        sim.control_step()
    return start, sim.data.qpos.copy(), sim


def test_same_seed_gives_bit_identical_states():
    start_a, end_a, sim = run_sim(11)
    start_b, end_b, _ = run_sim(11)
    assert start_a.tobytes() == start_b.tobytes()
    assert end_a.tobytes() == end_b.tobytes()
    assert sim.warning_count() == 0
    # the seed matters (the noise was applied), and the robot moved
    start_c, end_c, _ = run_sim(12)
    assert not np.array_equal(start_a, start_c) and not np.array_equal(end_a, end_c)
    key = sim.model.key_qpos[0, 7:]
    assert 0.0 < np.abs(start_a[7:] - key).max() <= 0.02
    assert np.abs(end_a - start_a).max() > 1e-3
    # a sim reset with the same seed repeats its own run exactly
    TrotTask().initialize_episode(sim, np.random.default_rng(11), 0.02)
    for _ in range(120):
        sim.control_step()
    assert sim.data.qpos.tobytes() == end_a.tobytes()


def test_a_diverged_state_is_flagged_and_reset_clears_it():
    sim = HunterSim(SimConfig(course="flat"))
    sim.control_step()
    assert not sim.unstable and sim.warning_count() == 0
    sim.data.qvel[2] = math.nan
    sim.control_step()
    assert sim.unstable and sim.warning_count() >= 1
    sim.reset()
    assert not sim.unstable and sim.warning_count() == 0
    sim.control_step()
    assert not sim.unstable and sim.warning_count() == 0


# -- listeners -----------------------------------------------------------------------------------
class Counter:
    """Counts the calls it gets and records the time of each."""

    def __init__(self, physics=True, control=True):
        self.physics, self.control = [], []
        if not physics:
            self.on_physics_step = None
        if not control:
            self.on_control_step = None

    def on_physics_step(self, sim):
        self.physics.append(sim.data.time)

    def on_control_step(self, sim):
        self.control.append(sim.data.time)


def trot(sim, steps=150):
    TrotTask().initialize_episode(sim, np.random.default_rng(3), 0.02)
    loop.run(sim, steps)
    return sim.data.qpos.tobytes(), sim.data.qvel.tobytes(), sim.rpy(), sim.foot_force_n


def test_listeners_are_called_per_physics_and_per_control_step():
    sim = HunterSim(SimConfig(course="flat", physics_dt=0.002, control_dt=0.01))
    both, control_only = Counter(), Counter(physics=False)
    sim.add_listener(both)
    sim.add_listener(control_only)
    assert sim.listeners == (both, control_only)
    with pytest.raises(ValueError, match="already"):
        sim.add_listener(both)
    loop.run(sim, 7)
    assert sim.nsub == 5 and len(both.physics) == 7 * 5 and len(both.control) == 7
    np.testing.assert_allclose(both.physics, 0.002 * np.arange(1, 36), atol=1e-12)
    np.testing.assert_allclose(both.control, 0.01 * np.arange(1, 8), atol=1e-12)
    assert control_only.control == both.control and control_only.physics == []
    sim.remove_listener(both)
    loop.run(sim, 2)
    assert len(both.control) == 7 and len(control_only.control) == 9
    with pytest.raises(ValueError, match="not a listener"):
        sim.remove_listener(both)


def test_a_physics_listener_leaves_the_run_bit_identical():
    fast = HunterSim(SimConfig(course="slope2"))
    assert fast._on_physics == ()  # no listener: the one-call mj_step path
    slow = HunterSim(SimConfig(course="slope2"))
    counter = Counter()
    slow.add_listener(counter)
    assert len(slow._on_physics) == 1
    assert trot(slow) == trot(fast)
    assert len(counter.physics) == 150 * slow.nsub


def test_the_controller_gets_the_sims_one_force_read_out():
    sim = HunterSim(SimConfig(course="flat"))
    for _ in range(120):
        before = sim.foot_force_n
        sim.control_step()
        # the very values, bit for bit: the step used the sim's one read-out
        assert sim.controller.state.foot_force_n == before
    assert sim.foot_force_n == foot_normal_forces(sim.sensors, sim.data)
    assert sum(sim.foot_force_n) > 100.0  # the feet carry the robot
