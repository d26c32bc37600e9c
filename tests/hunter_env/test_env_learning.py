"""The env's modes for learning: the normalized gait action, the cycle observation, the progress
reward, and the episode limit of a course passed as an argument."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from env_testutil import bits, run

from hunter_env.interface.actions import (
    default_action,
    from_normalized,
    normalized_action_space,
    paper_action,
    to_normalized,
)
from hunter_env.interface.arguments import course_time_limit_s
from hunter_env.interface.learning import CycleStats, cycle_observation_bounds, goal_distance
from hunter_env.interface.rewards import RewardParams, progress_terms, total_reward
from hunter_env.names import (
    ACTION_HIGH,
    ACTION_LOW,
    CYCLE_OBSERVATION_NAMES,
    CYCLE_SIGNALS,
    REWARD_TERMS,
    STAGES,
)
from hunter_env.task.score import ScoreParams
from hunter_env.world.courses import make_course

LEARNING = {"observation_mode": "cycle", "action_mode": "normalized", "reward_mode": "progress"}
IDX = {name: i for i, name in enumerate(CYCLE_OBSERVATION_NAMES)}


# -- the normalized action ---------------------------------------------------------------------
def test_zero_is_the_default_gait_and_one_the_bounds_exactly():
    n = len(ACTION_LOW)
    assert bits(from_normalized(np.zeros(n))) == bits(default_action())
    assert bits(from_normalized(np.ones(n))) == bits(ACTION_HIGH)
    assert bits(from_normalized(-np.ones(n))) == bits(ACTION_LOW)
    assert bits(to_normalized(default_action())) == bits(np.zeros(n))
    assert bits(to_normalized(ACTION_HIGH)) == bits(np.ones(n))
    assert bits(to_normalized(ACTION_LOW)) == bits(-np.ones(n))


def test_the_mapping_is_piecewise_linear_and_round_trips():
    rng = np.random.default_rng(0)
    u = rng.uniform(-1.0, 1.0, (1000, len(ACTION_LOW)))
    a = from_normalized(u)
    d = default_action()
    # analytic: the default plus u times the half-span on u's side
    expected = np.where(u >= 0, d + u * (ACTION_HIGH - d), d + u * (d - ACTION_LOW))
    assert a == pytest.approx(expected, rel=1e-14)
    assert ((a >= ACTION_LOW) & (a <= ACTION_HIGH)).all()
    assert to_normalized(a) == pytest.approx(u, rel=1e-12, abs=1e-12)
    assert from_normalized(to_normalized(a)) == pytest.approx(a, rel=1e-14)
    # monotone in each component
    grid = np.linspace(-1.0, 1.0, 201)[:, None] * np.ones(len(ACTION_LOW))
    assert (np.diff(from_normalized(grid), axis=0) > 0).all()


def test_the_normalized_space_is_float32_without_a_precision_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        box = normalized_action_space()
    assert box.dtype == np.float32 and box.shape == (len(ACTION_LOW),)
    assert (box.low == -1.0).all() and (box.high == 1.0).all()


def test_a_normalized_step_is_the_physical_step_bit_for_bit():
    physical = gym.make("HunterFlat-v1", max_episode_steps=2)
    normalized = gym.make("HunterFlat-v1", max_episode_steps=2, action_mode="normalized")
    assert normalized.action_space == normalized_action_space()
    u = to_normalized(paper_action())
    for a, b in ((default_action(), np.zeros(6)), (paper_action(), u)):
        ref = run(physical, [a], seed=3)
        got = run(normalized, [b], seed=3)
        assert bits(got[0]) == bits(ref[0]) and bits(got[1]) == bits(ref[1])
        assert bits(got[2]) == bits(ref[2])
    # out of [-1, 1] is clipped to it
    assert bits(run(normalized, [np.full(6, 3.0)], seed=3)) == bits(
        run(normalized, [np.ones(6)], seed=3)
    )


# -- the cycle observation -----------------------------------------------------------------------
class FakeSensors:
    def __init__(self, gyro):
        self.gyro = gyro

    def angular_velocity(self, data):
        return np.asarray(self.gyro, dtype=np.float64)


class FakeSim:
    """What CycleStats reads: the read-out (its body angles) and the gyro."""

    def __init__(self):
        self.data, self.sensors, self._rpy = None, FakeSensors([0.0] * 3), (0.0, 0.0, 0.0)

    @property
    def readout(self):
        return np.array([*self._rpy, 0.0, 0.0, 0.0, 0.0])


def test_cycle_stats_are_the_means_and_absolute_maxima():
    sim, stats = FakeSim(), CycleStats()
    samples = [((0.1, -0.2, 0.3), (1.0, -2.0, 0.5)), ((-0.3, 0.0, 0.1), (-4.0, 1.0, 0.5))]
    for rpy, gyro in samples:
        sim._rpy, sim.sensors.gyro = rpy, gyro
        stats.on_control_step(sim)
    values = np.array([[*rpy, *gyro] for rpy, gyro in samples])
    assert stats.means() == pytest.approx(values.mean(axis=0).tolist(), rel=1e-15)
    assert stats.absmax() == np.abs(values).max(axis=0).tolist()
    stats.start()
    assert stats.means() == stats.absmax() == [0.0] * len(CYCLE_SIGNALS)


def test_the_cycle_observation_box_is_finite_float32():
    low, high = cycle_observation_bounds()
    assert low.dtype == high.dtype == np.float32
    assert low.shape == (len(CYCLE_OBSERVATION_NAMES),) == (38,)
    assert np.isfinite(low).all() and np.isfinite(high).all() and (low < high).all()


def test_the_cycle_observation_reads_the_step_the_score_and_the_goal():
    env = gym.make("HunterSlope-v1", **LEARNING)
    assert env.observation_space.dtype == np.float32
    obs, info = env.reset(seed=0)
    assert "S_t" not in info  # no score before the first step
    assert obs.dtype == np.float32 and obs in env.observation_space
    summaries = [IDX[f"{s}_mean"] for s in CYCLE_SIGNALS] + [IDX["max_pitch"]]
    assert (obs[summaries] == 0.0).all() and obs[IDX["progress"]] == 0.0
    task = env.unwrapped.task
    assert obs[IDX["distance_to_goal"]] == np.float32(goal_distance(task)) == np.float32(3.7)
    previous = [IDX[f"previous_{n}"] for n in ("stride_m", "mass_kg")]
    assert (obs[previous] == 0.0).all()
    stage = [IDX[f"stage_{s}"] for s in STAGES]
    for step in range(3):
        u = np.full(6, 0.25 * step)
        obs, _, _, _, info = env.step(u)
        assert obs in env.observation_space
        assert obs[stage].sum() == 1.0 and STAGES[int(np.argmax(obs[stage]))] == info["stage"]
        assert obs[previous] == pytest.approx(u[[0, 4]], abs=1e-7)
        for s in CYCLE_SIGNALS:
            assert obs[IDX[f"{s}_absmax"]] >= abs(obs[IDX[f"{s}_mean"]])
        # the score's running maxima, in rad
        for name, key in (("max_pitch", "max_pitch_deg"), ("max_yaw", "max_yaw_deg")):
            assert obs[IDX[name]] == np.float32(math.radians(info[key]))
        assert obs[IDX["max_pitch"]] >= obs[IDX["pitch_absmax"]]
        to_go = goal_distance(task)
        assert obs[IDX["progress"]] == np.float32(info["distance_m"] / to_go)
        assert obs[IDX["distance_to_goal"]] == np.float32(to_go - info["distance_m"])


def test_the_cycle_observation_is_deterministic():
    kwargs = {**LEARNING, "reset_noise_scale": 0.02, "friction_range": (0.5, 0.9)}
    first, second = (gym.make("HunterFlat-v1", **kwargs) for _ in range(2))
    actions = [np.full(6, 0.1), np.full(6, -0.2)]
    assert bits(run(first, actions, seed=5)) == bits(run(second, actions, seed=5))


# -- the progress reward ---------------------------------------------------------------------------
def test_progress_terms_on_hand_made_inputs():
    params = RewardParams(
        progress_reward_weight=2.0, stability_cost_weight=0.5, fall_penalty=7.0, success_bonus=3.0
    )
    score = ScoreParams(w1=1.0, w2=2.0, w3=4.0)
    terms = progress_terms(params, score, 0.25, (0.1, 0.2, 0.05), fell=True, success=False)
    assert list(terms) == list(REWARD_TERMS)
    assert terms == pytest.approx(
        {
            "reward_progress": 0.5,
            "reward_stability": -0.5 * (0.2 + 2.0 * 0.1 + 4.0 * 0.05),
            "reward_fall": -7.0,
            "reward_success": 0.0,
        },
        rel=1e-15,
    )
    success = progress_terms(params, score, 0.0, (0.0, 0.0, 0.0), fell=False, success=True)
    assert total_reward(success) == 3.0


@pytest.mark.slow
@pytest.mark.parametrize(
    "gait, kwargs, ending",
    [
        (default_action, {}, "is_success"),
        # a 60 N s push on the run-up topples it under every MuJoCo release tried
        (
            default_action,
            {"pushes": [{"impulse_n_s": 60.0, "direction_deg": 90.0, "time_s": 3.0}]},
            "fell",
        ),
    ],
)
def test_the_terms_add_up_to_the_reward(gait, kwargs, ending):
    env = gym.make("HunterSlope-v1", observation_mode="cycle", reward_mode="progress", **kwargs)
    _, rewards, infos, _ = run(env, [gait()] * 60, seed=0)
    previous = 0.0
    for reward, info in zip(rewards, infos[1:], strict=True):
        assert reward == total_reward({k: info[k] for k in REWARD_TERMS})
        gained = info["distance_m"] - previous
        assert info["reward_progress"] == 10.0 * gained
        assert info["reward_stability"] <= 0.0
        previous = info["distance_m"]
    final = infos[-1]
    assert final[ending]
    if ending == "fell":
        assert final["reward_fall"] == -20.0 and final["reward_success"] == 0.0
    else:
        assert final["reward_success"] == 20.0 and final["reward_fall"] == 0.0
    assert all(i["reward_fall"] == i["reward_success"] == 0.0 for i in infos[1:-1])


def test_the_default_reward_has_no_terms_in_info():
    env = gym.make("HunterFlat-v1", max_episode_steps=1)
    env.reset(seed=0)
    _, reward, *_, info = env.step(default_action())
    assert not set(REWARD_TERMS) & set(info) and reward == info["S_t"]


# -- the episode limit ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "env_id, course, seconds",
    [
        ("HunterSlope-v1", "slope2", 110.0),
        ("HunterCourse-v1", "slope1", 80.0),
        ("HunterSlope-v1", "flat", 100.0),
        # 1.5 + 3.0 + 1.0 m - 0.30 m to go = 5.2 m: 5.2 / 0.05 + 1 = 105 -> 110 s
        ("HunterSlope-v1", [(1.5, 0.0), (3.0, 10.0), (2.0, 0.0)], 110.0),
        # 1.5 + 1.0 - 0.30 = 2.2 m: 2.2 / 0.05 + 1 = 45 -> 50 s
        ("HunterFlat-v1", [(1.5, 0.0), (2.0, 0.0)], 50.0),
    ],
)
def test_a_course_argument_gets_its_own_time_limit(env_id, course, seconds):
    env = gym.make(env_id, course=course)
    assert course_time_limit_s(make_course(course)) == seconds
    env.reset(seed=0)
    # as whole env steps of the episode's period, rounded up: 0.8 s by default, 0.5 s an option
    assert env.unwrapped._step_limit == math.ceil(seconds / 0.8)
    env.reset(seed=0, options={"gait": {"period_s": 0.5}})
    assert env.unwrapped._step_limit == math.ceil(seconds / 0.5)
    env = gym.make(env_id, course=course, cycles_per_step=3)
    env.reset(seed=0)
    assert env.unwrapped._step_limit == math.ceil(seconds / 2.4)


def test_the_env_truncates_at_its_limit():
    env = gym.make("HunterFlat-v1", episode_steps=2)
    env.reset(seed=0)
    flags = [env.step(default_action())[2:4] for _ in range(2)]
    assert flags == [(False, False), (False, True)]
    # gym.make's max_episode_steps adds a TimeLimit: the shorter one ends the episode
    env = gym.make("HunterFlat-v1", max_episode_steps=1)
    env.reset(seed=0)
    assert env.step(default_action())[2:4] == (False, True)
