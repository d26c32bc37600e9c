"""The env in the world beyond the paper's courses: course kinds through ``course=``, pushes and
their record in info, leaving the course, the stall end, determinism per seed in both loops,
hostile push specs, and what a randomized reset does to a hand edit of the model."""

import math

import gymnasium as gym
import numpy as np
import pytest

from hunter_env.interface.actions import default_action
from hunter_env.sim.simulation import HunterSim
from hunter_env.task.trot import LEFT_COURSE, TrotTask

PUSH = {"impulse_n_s": 12.0, "direction_deg": 90.0, "duration_ms": 100.0, "time_s": 2.0}


def episode(steps=8, seed=3, compiled=True, **kwargs):
    """Obs, rewards, infos of a few default-gait steps, the loop compiled or in Python."""
    saved = HunterSim.compiled_loop
    HunterSim.compiled_loop = compiled and saved
    try:
        env = gym.make("HunterSlope-v1", **kwargs)
        out = [env.reset(seed=seed)]
        for _ in range(steps):
            obs, reward, terminated, truncated, info = env.step(default_action())
            out.append((obs.tobytes(), reward, terminated, truncated, info))
            if terminated or truncated:
                break
        env.close()
        return out
    finally:
        HunterSim.compiled_loop = saved


def test_pushes_are_recorded_when_applied_and_the_same_in_both_loops():
    kwargs = {"pushes": [PUSH], "random_pushes": {"rate_hz": 0.5, "impulse_n_s": [2.0, 6.0]}}
    compiled, python = episode(**kwargs), episode(compiled=False, **kwargs)
    assert [repr(x) for x in compiled] == [repr(x) for x in python]  # bit for bit
    infos = [step[-1] for step in compiled[1:]]
    assert infos[0]["pushes"] == []  # the first 0.8 s: none applied yet
    for k, info in enumerate(infos, start=1):  # each step lists the pushes applied by its end
        assert all(p["time_s"] <= 0.8 * k + 1e-9 for p in info["pushes"])
    given = [p for p in infos[2]["pushes"] if p["impulse_n_s"] == 12.0]  # by the end of 2.4 s
    assert [p for p in infos[1]["pushes"] if p["impulse_n_s"] == 12.0] == []  # not by 1.6 s
    assert len(given) == 1 and given[0]["time_s"] == 2.0
    assert given[0]["duration_s"] == pytest.approx(0.1)
    assert given[0]["force_n"][1] == pytest.approx(120.0) and abs(given[0]["force_n"][0]) < 1e-12
    times = [p["time_s"] for p in infos[-1]["pushes"]]
    assert times == sorted(times) and len(times) >= 2  # the random ones too, in time order
    randoms = [p for p in infos[-1]["pushes"] if p["time_s"] != 2.0]
    assert randoms and all(2.0 <= p["impulse_n_s"] <= 6.0 for p in randoms)


def test_a_seed_gives_the_same_pushes_and_another_seed_others():
    kwargs = {"random_pushes": {"rate_hz": 1.0, "impulse_n_s": [5.0, 20.0], "start_s": 0.5}}
    a, b, c = episode(seed=4, **kwargs), episode(seed=4, **kwargs), episode(seed=5, **kwargs)
    assert [repr(x) for x in a] == [repr(x) for x in b]
    assert a[-1][-1]["pushes"] != c[-1][-1]["pushes"]


def test_pushes_change_nothing_else_the_episode_draws():
    # the pushes are drawn after every other draw: without them the same seed is the same
    # episode until the first push
    plain = episode(steps=2, reset_noise_scale=0.02, friction_range=(0.5, 0.9))
    pushed = episode(
        steps=2, reset_noise_scale=0.02, friction_range=(0.5, 0.9), pushes=[{**PUSH, "time_s": 9}]
    )
    assert [s[0] for s in plain[1:]] == [s[0] for s in pushed[1:]]


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        ({"pushes": {"impulse_n_s": 1}}, r"pushes must be a list of push mappings"),
        ({"pushes": [{"impulse_n_s": 1, "direction_deg": 0}]}, r"needs either time_s, or cycle"),
        ({"pushes": [{**PUSH, "cycle": 2}]}, r"needs either time_s, or cycle"),
        ({"pushes": [{**PUSH, "impulse_n_s": 1e6}]}, r"impulse_n_s must be a number in \[0, 500\]"),
        ({"pushes": [{**PUSH, "duration_ms": 0}]}, r"duration_ms must be a number in \[1, 2000\]"),
        ({"pushes": [{**PUSH, "when": 1}]}, r"unknown keys \['when'\]"),
        ({"pushes": [PUSH] * 1001}, r"at most 1000 pushes"),
        ({"random_pushes": {"impulse_n_s": 1}}, r"random_pushes needs rate_hz"),
        ({"random_pushes": {"rate_hz": 100, "impulse_n_s": 1}}, r"rate_hz must be a number"),
        ({"random_pushes": [1]}, r"random_pushes must be a mapping"),
        ({"max_episode_s": 1e9}, r"max_episode_s must be a finite number in \(0, 3600\] s"),
        ({"stall_window_s": 0}, r"stall_window_s must be a finite number in \(0, 3600\] s"),
        ({"course": {"kind": "stairs"}, "slope_jitter_deg": 2}, r"slope_jitter_deg applies to"),
    ],
)
def test_hostile_world_arguments_are_refused_at_make(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        gym.make("HunterSlope-v1", **kwargs)


def test_every_kind_runs_through_course_and_its_draws_are_per_seed():
    for course in ("cross_slope", "stairs", "rough", {"kind": "rough", "amplitude_m": [0, 0.02]}):
        env = gym.make("HunterFlat-v1", course=course)
        env.reset(seed=1)
        first = env.unwrapped.sim.course
        obs, *_ = env.step(default_action())
        assert np.isfinite(obs).all()
        env.reset(seed=1)
        assert env.unwrapped.sim.course == first
    rough = gym.make("HunterFlat-v1", course="rough")
    rough.reset(seed=1)
    one = rough.unwrapped.sim.course.spec()["seed"]
    rough.reset(seed=2)
    assert rough.unwrapped.sim.course.spec()["seed"] != one  # a new pattern per episode


def test_a_cross_slope_start_stands_on_the_tilt():
    env = gym.make("HunterFlat-v1", course={"kind": "cross_slope", "lateral_deg": 10.0})
    obs, _ = env.reset(seed=0)
    assert obs[0] == pytest.approx(math.radians(10.0), abs=1e-9)  # rolled with the ground
    sim = env.unwrapped.sim
    feet = sim.data.site_xpos[[sim.model.site(f"{leg}_foot").id for leg in ("FL", "FR")]]
    for x, y, z in feet:  # the sole 2 cm under each foot centre, on the tilted ground
        assert z - 0.02 == pytest.approx(sim.course.height(x, y), abs=2e-3)


def test_leaving_the_corridor_is_its_own_outcome_not_a_fall():
    sim = HunterSim()
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    with sim.reset_context() as d:
        d.qpos[0], d.qpos[1] = 1.0, 2.05
        d.qpos[2] += float(sim.course.height(1.0))
    task.on_control_step(sim)
    assert task.last_event == LEFT_COURSE and not task.has_fallen
    assert task.breakdown() == task.tracker.breakdown()  # scored as measured, not as a fall


def test_a_stalled_episode_ends_once_a_window_gained_too_little():
    env = gym.make("HunterSlope-v1", impedance=False)  # stalls at the slope's foot
    env.reset(seed=0)
    times, distances, infos = [0.0], [0.0], []
    for _ in range(200):
        *_, terminated, truncated, info = env.step(default_action())
        times.append(env.unwrapped.sim.time)
        distances.append(info["distance_m"])
        infos.append(info)
        if terminated or truncated:
            break
    assert truncated and info["stalled"] and not terminated

    def gained_over_window(k):
        since = times[k] - 10.0
        then = max(i for i in range(k + 1) if times[i] <= since + 1e-9)
        return distances[k] - distances[then]

    last = len(times) - 1
    assert gained_over_window(last) < 0.1
    earlier = [k for k in range(1, last) if times[k] - 10.0 >= 1.0 - 1e-9]
    assert earlier and all(gained_over_window(k) >= 0.1 for k in earlier)
    assert not any(i["stalled"] for i in infos[:-1])
    # the stall end off: the time limit decides
    env = gym.make("HunterSlope-v1", impedance=False, stall_window_s=None, max_episode_s=20.0)
    env.reset(seed=0)
    steps = 0
    while True:
        *_, terminated, truncated, info = env.step(default_action())
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not info["stalled"] and steps == math.ceil(20.0 / 0.8)


def test_a_randomized_reset_rebuilds_the_model_and_drops_a_hand_edit():
    # as the manual says: edits survive resets that draw nothing, a randomized reset rebuilds
    env = gym.make("HunterFlat-v1")
    env.reset(seed=0)
    env.unwrapped.sim.model.opt.gravity[:] = (0.0, 1.0, -9.81)
    env.reset(seed=1)
    assert env.unwrapped.sim.model.opt.gravity.tolist() == [0.0, 1.0, -9.81]
    env = gym.make("HunterFlat-v1", friction_range=(0.5, 0.9))
    env.reset(seed=0)
    env.unwrapped.sim.model.opt.gravity[:] = (0.0, 1.0, -9.81)
    env.reset(seed=1)
    assert env.unwrapped.sim.model.opt.gravity.tolist() == [0.0, 0.0, -9.81]
