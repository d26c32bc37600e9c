"""The trot task: start, goal, fall limits, the events and their order, the distance, and its
score samples (read at the fall once it fell), on hand-placed trunks (the state is moved
directly, no trot needed)."""

import math

import numpy as np
import pytest

from hunter_env import loop
from hunter_env.control.gait import GaitParams
from hunter_env.names import FITNESS_KEYS, MEASURED_KEYS, SCORE_KEYS
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.score import ScoreParams, fall_score
from hunter_env.task.trot import (
    FALL_ANGLE_DEG,
    FALL_ANGLE_RAD,
    FALL_HEIGHT_M,
    FELL,
    REACHED_END,
    START_X,
    UNSTABLE,
    TrotTask,
)
from hunter_env.world.profile import ProfileCourse


@pytest.fixture(scope="module")
def sim():
    return HunterSim(SimConfig(course="slope1"))


def fresh(sim, **task_kwargs):
    task = TrotTask(**task_kwargs)
    task.initialize_episode(sim)
    return task


def place(sim, x, height_over_terrain=0.445, roll=0.0, pitch=0.0):
    """Put the trunk at world x, that high over the terrain, with that roll / pitch; the read-outs
    follow (as after a control step)."""
    d = sim.data
    d.qpos[0] = x
    d.qpos[2] = sim.course.height(x) + height_over_terrain
    # z-y-x Euler (yaw 0): q = q_y(-pitch) q_x(roll), pitch nose-up positive
    cy, sy = math.cos(-pitch / 2), math.sin(-pitch / 2)
    cx, sx = math.cos(roll / 2), math.sin(roll / 2)
    d.qpos[3:7] = [cy * cx, cy * sx, sy * cx, -sy * sx]
    sim.forward()


def test_the_task_owns_start_goal_and_limits(sim):
    task = fresh(sim)
    assert task.start_x == START_X == sim.trunk_x == 0.30
    assert (
        task.goal_x
        == sim.course.goal_x
        == pytest.approx(1.5 + 1.5 * math.cos(math.radians(15)) + 1.0)
    )
    assert (FALL_HEIGHT_M, FALL_ANGLE_RAD) == (0.22, math.radians(50.0))
    assert FALL_ANGLE_DEG == math.degrees(FALL_ANGLE_RAD) == 50.0
    assert task.distance(sim) == 0.0 and task.event(sim) is None and task.last_event is None
    assert fresh(sim, start_x=1.0).start_distance == 1.0  # flat before 1.5 m


def test_a_trunk_below_the_fall_height_is_fell(sim):
    task = fresh(sim)
    for x in (0.5, 2.2):  # on the flat, and on the 15 deg slope (height over the local terrain)
        place(sim, x, height_over_terrain=FALL_HEIGHT_M + 0.005)
        assert sim.height_over_terrain() > FALL_HEIGHT_M and not task.fell(sim)
        assert task.event(sim) is None
        place(sim, x, height_over_terrain=FALL_HEIGHT_M - 0.005)
        assert task.fell(sim) and task.event(sim) == FELL


@pytest.mark.parametrize("axis", ["roll", "pitch"])
def test_a_trunk_tilted_past_the_fall_angle_is_fell(sim, axis):
    task = fresh(sim)
    for sign in (1.0, -1.0):
        place(sim, 0.5, **{axis: sign * (FALL_ANGLE_RAD - 0.01)})
        assert not task.fell(sim)
        place(sim, 0.5, **{axis: sign * (FALL_ANGLE_RAD + 0.01)})
        roll, pitch, _ = sim.rpy()
        assert abs(roll if axis == "roll" else pitch) == pytest.approx(FALL_ANGLE_RAD + 0.01)
        assert task.event(sim) == FELL


def test_a_trunk_past_the_goal_reached_the_end_and_the_order_is_unstable_fell_reached_end(sim):
    task = fresh(sim)
    place(sim, task.goal_x - 0.01)
    assert not task.reached_end(sim) and task.event(sim) is None
    place(sim, task.goal_x + 0.01)
    assert task.reached_end(sim) and task.event(sim) == REACHED_END
    place(sim, task.goal_x + 0.01, height_over_terrain=0.1)  # fell past the goal: fell
    assert task.event(sim) == FELL
    sim.unstable = True  # and instability comes first
    assert task.event(sim) == UNSTABLE
    task.initialize_episode(sim)
    assert not sim.unstable


def test_distance_is_along_the_surface_from_the_start(sim):
    task = fresh(sim)
    course = sim.course
    x_top = course.x_breaks[2]  # the top of the 15 deg slope
    place(sim, x_top)
    assert task.distance(sim) == pytest.approx(1.5 + 1.5 - START_X, abs=1e-12)
    place(sim, START_X - 0.1)
    assert task.distance(sim) == pytest.approx(-0.1, abs=1e-12)


def test_on_control_step_samples_the_score_and_sets_last_event(sim):
    task = fresh(sim, score=ScoreParams(w1=2.0))
    place(sim, 0.5, pitch=math.radians(10.0), roll=math.radians(-4.0))
    task.on_control_step(sim)
    assert task.last_event is None
    score = task.breakdown()
    assert tuple(score) == SCORE_KEYS + MEASURED_KEYS and set(FITNESS_KEYS) <= set(SCORE_KEYS)
    assert score["S_t"] == score["S_theta"] + score["S_vmin"] + score["S_vmax"]
    assert (score["P"], score["R"]) == pytest.approx((10.0, 4.0), abs=1e-9)
    assert (score["max_pitch_deg"], score["max_roll_deg"]) == (score["P"], score["R"])
    assert score["S_theta"] == pytest.approx(100.0 / (2.0 * 10.0 + 4.0 + score["Y"] + 1.0))
    place(sim, task.goal_x + 0.2)
    task.on_control_step(sim)
    assert task.last_event == REACHED_END
    task.initialize_episode(sim)
    assert task.last_event is None and task.breakdown()["P"] == 0.0


def test_run_stops_at_the_tasks_first_event():
    sim = HunterSim(SimConfig(course="flat"))
    task = TrotTask()
    with pytest.raises(ValueError, match="add_listener"):
        loop.run(sim, 5, task)  # a task that does not listen would never see an event
    sim.add_listener(task)
    task.initialize_episode(sim)
    dt = sim.config.control_dt
    assert loop.run(sim, 10, task) is None and sim.time == pytest.approx(10 * dt)
    sim.data.qpos[3:7] = [math.cos(math.radians(40)), math.sin(math.radians(40)), 0.0, 0.0]
    assert loop.run(sim, 100, task) == FELL
    assert sim.time == pytest.approx(11 * dt)  # the first control step after the tilt
    assert task.last_event == FELL and task.has_fallen
    score = task.breakdown()  # read at the fall (monotone), the real roll beside it
    assert (score["R"], score["S_t"]) == (FALL_ANGLE_DEG, fall_score(task.tracker.params, 50.0))
    assert score["max_roll_deg"] > 50.0


@pytest.mark.parametrize("reading", ["monotone", "paper"])
def test_a_fall_is_scored_at_the_fall_until_reset(sim, reading):
    params = ScoreParams(w1=2.0, w3=0.5, score_reading=reading)
    task = fresh(sim, score=params)
    place(sim, 0.5, pitch=math.radians(20.0))
    task.on_control_step(sim)
    before = task.breakdown()
    place(sim, 0.5, roll=math.radians(55.0))
    task.on_control_step(sim)
    assert task.last_event == FELL and task.has_fallen
    fell = task.breakdown()
    assert (fell["max_pitch_deg"], fell["max_roll_deg"]) == pytest.approx((20.0, 55.0), abs=1e-9)
    if reading == "monotone":  # 100 / (2 * 50 + 50 + 0.5 * 180 + 1) = 100 / 241
        assert (fell["P"], fell["R"], fell["Y"], fell["V1"], fell["V2"]) == (50, 50, 180, 0, 0)
        assert (fell["S_vmin"], fell["S_vmax"]) == (0.0, 0.0)
        assert fell["S_t"] == fall_score(params, FALL_ANGLE_DEG) == pytest.approx(100.0 / 241.0)
        assert fell["S_t"] < before["S_t"]
    else:  # as measured
        assert (fell["P"], fell["R"]) == (fell["max_pitch_deg"], fell["max_roll_deg"])
        assert fell["S_t"] == pytest.approx(100.0 / (2.0 * 20.0 + 55.0 + 0.5 * fell["Y"] + 1.0))
    place(sim, 0.6)  # upright again: the episode fell all the same
    task.on_control_step(sim)
    assert task.last_event is None and task.breakdown() == fell
    task.initialize_episode(sim)
    assert not task.has_fallen and task.breakdown()["P"] == 0.0


def test_a_short_course_task_on_its_own_course():
    course = ProfileCourse([(3.0, 0.0)])
    sim = HunterSim(SimConfig(course=course))
    task = TrotTask(ScoreParams(), start_x=0.5)
    task.initialize_episode(sim)
    assert task.goal_x == 2.0 and task.start_distance == 0.5
    assert sim.trunk_x == 0.5 and np.isclose(task.distance(sim), 0.0)


def test_the_task_builds_its_score_window_from_each_episodes_gait_period():
    sim = HunterSim(SimConfig(course="flat"))
    task = TrotTask()
    task.initialize_episode(sim)
    dt = sim.config.control_dt
    assert (task.tracker.window, task.tracker.period_s) == (round(0.8 / dt), 0.8)
    sim.set_params(GaitParams(period_s=0.6431))  # a whole number of control steps: 161 at 4 ms
    task.initialize_episode(sim)
    n = round(0.6431 / dt)
    assert task.tracker.window == n and task.tracker.period_s == n * dt
    assert task.tracker.warmup_s == sim.params.start_ramp_s


def test_reset_noise_is_drawn_from_the_generator_within_its_size():
    sim = HunterSim(SimConfig(course="flat"))
    task = TrotTask()
    task.initialize_episode(sim, np.random.default_rng(5), 0.02)
    first = sim.data.qpos.copy(), sim.data.qvel.copy()
    key = sim.model.key_qpos[0]
    assert 0.0 < np.abs(first[0][7:] - key[7:]).max() <= 0.02
    assert 0.0 < np.abs(first[1][6:]).max() <= 0.02 and not first[1][:6].any()
    assert sim.data.ctrl.tolist() == sim.data.qpos[7:].tolist()
    task.initialize_episode(sim, np.random.default_rng(5), 0.02)
    assert sim.data.qpos.tobytes() == first[0].tobytes()
    task.initialize_episode(sim)  # no noise: the home pose at the start
    assert sim.data.qpos[7:].tolist() == key[7:].tolist()
