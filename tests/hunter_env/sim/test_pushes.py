"""Pushes on the trunk: the compiled schedule against a hand count, the impulse exact, nothing
touched without a schedule, and a push's momentum in the simulation."""

import mujoco
import numpy as np
import pytest

from hunter_env import loop
from hunter_env.interface.pushes import draw_schedule, parse_pushes, push
from hunter_env.sim.pushes import Push, apply_pushes, push_arrays
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.trot import TrotTask
from hunter_env.world.model import ContactParams


def test_a_schedule_applies_each_push_in_its_steps_and_sums_overlaps():
    xfrc = np.full(6, 7.0)
    pushes = (Push(2, 3, (10.0, 0.0, 0.0)), Push(4, 2, (0.0, -5.0, 1.0)))
    arrays = push_arrays(pushes, xfrc)
    seen = []
    for _ in range(8):
        apply_pushes(arrays)
        seen.append(xfrc[:3].tolist())
    assert seen == [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [10.0, -5.0, 1.0],
        [0.0, -5.0, 1.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
    ]
    assert xfrc[3:].tolist() == [7.0, 7.0, 7.0]  # the torque is never touched
    assert arrays.count[0] == 8


def test_without_a_schedule_xfrc_applied_is_left_as_the_user_set_it():
    xfrc = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0])
    arrays = push_arrays((), xfrc)
    for _ in range(3):
        apply_pushes(arrays)
    assert xfrc.tolist() == [1.0, 2.0, 3.0, 0.0, 0.0, 0.0] and arrays.count[0] == 3


@pytest.mark.parametrize("duration_ms, steps", [(100.0, 25), (10.0, 2), (1.0, 1), (98.0, 24)])
def test_the_impulse_is_exact_over_the_rounded_duration(duration_ms, steps):
    dt = 0.004
    p, record = push(3.0, 24.0, 90.0, duration_ms, dt)
    assert p.first_step == 750 and p.steps == steps
    force = np.array(p.force_n)
    np.testing.assert_allclose(force * p.steps * dt, [0.0, 24.0, 0.0], atol=1e-12)
    assert record["duration_s"] == pytest.approx(steps * dt) and record["time_s"] == 3.0


def test_a_gait_phase_is_a_time_of_the_episodes_period():
    specs = parse_pushes([{"impulse_n_s": 10, "direction_deg": 0, "cycle": 3, "phase": 0.25}])
    pushes, records = draw_schedule(specs, None, np.random.default_rng(0), 0.004, 0.8, 80.0)
    assert records[0]["time_s"] == pytest.approx(3.25 * 0.8) and pushes[0].first_step == 650


def test_a_push_gives_the_robot_its_momentum():
    # on nearly frictionless ground (mu 1e-3) nothing else pushes sideways but a friction force
    # of at most mu m g: the robot's momentum along the push gains the impulse less at most
    # mu m g over the push, as Newton says (mu 1e-6, tried first, is not a contact MuJoCo 4.2.0
    # solves well: the trunk bounces)
    mu = 1e-3
    sim = HunterSim(SimConfig(course="flat", contact=ContactParams(friction=mu)))
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    loop.run(sim, 25, task)  # standing: the start-up ramp barely begun
    mass = float(sim.model.body_subtreemass[0])

    def momentum():
        # the velocities MuJoCo's derived quantities last saw are those before its last step's
        # integration: a forward pass brings them to the state itself
        mujoco.mj_forward(sim.model, sim.data)
        mujoco.mj_subtreeVel(sim.model, sim.data)
        return mass * sim.data.subtree_linvel[0].copy()

    before = momentum()
    impulse, dt = 24.0, 0.004
    p, _ = push(0.0, impulse, 90.0, 100.0, dt)
    sim.set_pushes((p,))  # counted from now
    loop.run(sim, p.steps, task)
    gained = momentum() - before
    friction_bound = mu * mass * 9.81 * p.steps * dt
    assert impulse - friction_bound <= gained[1] <= impulse + 1e-6
    assert abs(gained[0]) <= friction_bound
