"""Eq (4) on hand-computed cases: the score functions, the two readings of an episode, the
tracker, and the env's score kwargs; the reading's properties (never slipping back scores the
most S_vmin, a fall never outscores an episode that did not fall) on a grid and on random
readings. Simulated episodes: tests/hunter_env/test_env_score.py."""

import math

import gymnasium as gym
import numpy as np
import pytest

import hunter_env  # noqa: F401  (registers the ids)
from hunter_env.interface.actions import default_action
from hunter_env.names import MEASURED_KEYS, SCORE_KEYS
from hunter_env.task.score import (
    FALL_YAW_DEG,
    FINISH_BONUS,
    SCORE_READINGS,
    Measured,
    Reading,
    ScoreParams,
    ScoreTracker,
    fall_score,
    finish_score,
    max_velocity_score,
    min_velocity_score,
    read_episode,
    score_terms,
    stability_score,
    total_score,
)
from hunter_env.task.trot import FALL_ANGLE_DEG

#: the hand cases below use these gains (the defaults before the weight study; the formulas do
#: not depend on which gains are the defaults)
GAINS = {"alpha1": 0.001, "alpha2": 0.5}
MONO = ScoreParams(**GAINS)  # w 1, 1, 1; alpha1 0.001 m/s; alpha2 0.5 s/m; v_floor 0.01 m/s
PAPER = ScoreParams(score_reading="paper", **GAINS)


def measured(v_min=None, v_max=None, p=0.0, r=0.0, y=0.0):
    return Measured(p, r, y, v_min, v_max)


# -- the functions of Eq (4) ----------------------------------------------------------------------
def test_defaults_and_readings():
    # the weight study's choice (docs/results.md "The weights of Eq (4)")
    d = ScoreParams()
    assert (d.w1, d.w2, d.w3, d.alpha1, d.alpha2, d.v_floor) == (1.0, 1.0, 1.0, 0.003, 0.15, 0.01)
    assert SCORE_READINGS == ("monotone", "paper") and d.score_reading == "monotone"
    assert FALL_ANGLE_DEG == math.degrees(math.radians(50.0)) == 50.0 and FALL_YAW_DEG == 180.0


def test_stability_score_hand_cases():
    assert stability_score(0.0, 0.0, 0.0, MONO) == 100.0
    assert stability_score(1.0, 2.0, 3.0, MONO) == pytest.approx(100.0 / 7.0, rel=1e-15)
    weighted = ScoreParams(w1=2.0, w2=0.5, w3=0.0)
    # 100 / (2 * 1 + 0.5 * 2 + 0 * 3 + 1) = 100 / 4
    assert stability_score(1.0, 2.0, 3.0, weighted) == 25.0


def test_min_velocity_score_hand_cases():
    # 100 * 0.001 / 0.2 = 0.5
    assert min_velocity_score(-0.2, MONO) == pytest.approx(0.5, rel=1e-15)
    # |V1| = 0.001 is under the floor 0.01: 100 * 0.001 / 0.01 = 10, not 100
    assert min_velocity_score(-0.001, MONO) == pytest.approx(10.0, rel=1e-15)
    assert min_velocity_score(-1e-300, MONO) == pytest.approx(10.0, rel=1e-15)
    assert min_velocity_score(0.0, MONO) == pytest.approx(10.0, rel=1e-15)
    assert min_velocity_score(-0.5, ScoreParams(alpha1=0.01, v_floor=0.1)) == pytest.approx(2.0)
    assert min_velocity_score(None, MONO) == 0.0 == min_velocity_score(None, PAPER)


def test_max_velocity_score_hand_cases():
    assert max_velocity_score(0.3, MONO) == pytest.approx(15.0, rel=1e-15)
    assert max_velocity_score(0.0, MONO) == 0.0
    assert max_velocity_score(None, MONO) == 0.0
    assert max_velocity_score(0.3, ScoreParams(alpha2=2.0)) == pytest.approx(60.0, rel=1e-15)


def test_total_is_the_sum():
    assert total_score(25.0, 0.5, 15.0) == 40.5
    terms = score_terms(Reading(1.0, 2.0, 3.0, -0.2, 0.3), MONO)
    assert terms["S_t"] == terms["S_theta"] + terms["S_vmin"] + terms["S_vmax"]
    assert (terms["S_theta"], terms["S_vmin"], terms["S_vmax"]) == pytest.approx(
        (100.0 / 7.0, 0.5, 15.0), rel=1e-15
    )


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"w1": -1.0}, "w1"),
        ({"alpha2": math.nan}, "alpha2"),
        ({"v_floor": 0.0}, "v_floor"),
        ({"score_reading": "floor"}, "score_reading must be 'monotone' or 'paper', got 'floor'"),
        ({"score_reading": None}, "score_reading"),
    ],
)
def test_score_params_reject_bad_values(bad, match):
    with pytest.raises(ValueError, match=match):
        ScoreParams(**bad)


# -- the readings: V1 ---------------------------------------------------------------------------
#: (the episode's minimum cycle-average velocity, m/s; None: none recorded), in order of
#: increasing backward speed: never backward (twice), then slipping back 1, 5, 20, 100 mm/s
V_MIN_GRID = [None, 0.12, -0.001, -0.005, -0.02, -0.1]


def test_monotone_s_vmin_never_increases_with_the_backward_speed():
    s = [min_velocity_score(read_episode(measured(v), MONO).v1, MONO) for v in V_MIN_GRID]
    # 100 alpha1 / max(|V1|, v_floor): 10 at most, from |V1| = v_floor = 0.01 m/s down
    assert s == pytest.approx([10.0, 10.0, 10.0, 10.0, 5.0, 1.0], rel=1e-15)
    assert s[0] == s[1] == 100.0 * MONO.alpha1 / MONO.v_floor  # never backward: the maximum
    assert (np.diff(s) <= 0.0).all()
    # the V1 read: min(0, minimum)
    assert [read_episode(measured(v), MONO).v1 for v in V_MIN_GRID] == [0.0, 0.0, *V_MIN_GRID[2:]]


def test_paper_s_vmin_rewards_slipping_back():
    s = [min_velocity_score(read_episode(measured(v), PAPER).v1, PAPER) for v in V_MIN_GRID]
    assert s == pytest.approx([0.0, 0.0, 10.0, 10.0, 5.0, 1.0], rel=1e-15)  # the defect
    assert [read_episode(measured(v), PAPER).v1 for v in V_MIN_GRID] == [
        None,
        None,
        *V_MIN_GRID[2:],
    ]


def test_monotone_s_vmin_on_random_velocities():
    rng = np.random.default_rng(0)
    params = ScoreParams(alpha1=0.003, v_floor=0.004)
    v = np.sort(rng.uniform(-0.5, 0.5, 2000))[::-1]  # increasing backward speed
    s = [min_velocity_score(read_episode(measured(float(x)), params).v1, params) for x in v]
    assert (np.diff(s) <= 0.0).all()
    assert max(s) == s[0] == 100.0 * 0.003 / 0.004


def test_v2_readings():
    for v_max, mono, paper in [
        (None, 0.0, None),
        (-0.05, 0.0, None),
        (0.0, 0.0, 0.0),
        (0.3, 0.3, 0.3),
    ]:
        assert read_episode(measured(v_max=v_max), MONO).v2 == mono
        assert read_episode(measured(v_max=v_max), PAPER).v2 == paper
        # either way the same S_vmax
        assert max_velocity_score(mono, MONO) == max_velocity_score(paper, PAPER)


# -- the readings: a fall -----------------------------------------------------------------------
def test_a_fall_is_read_at_the_fall_limit_under_monotone_and_as_measured_under_paper():
    m = measured(-0.2, 0.3, p=13.4, r=50.5, y=3.3)
    fall = read_episode(m, MONO, fall_angle_deg=FALL_ANGLE_DEG)
    assert fall == Reading(50.0, 50.0, 180.0, None, 0.0)
    terms = score_terms(fall, MONO)
    # 100 / (50 + 50 + 180 + 1) = 100 / 281; S_vmin = S_vmax = 0
    assert terms == {"S_theta": 100.0 / 281.0, "S_vmin": 0.0, "S_vmax": 0.0, "S_t": 100.0 / 281.0}
    assert terms["S_t"] == fall_score(MONO, FALL_ANGLE_DEG)
    weighted = ScoreParams(w1=2.0, w2=0.5, w3=0.1)
    assert fall_score(weighted, FALL_ANGLE_DEG) == pytest.approx(100.0 / (100 + 25 + 18 + 1))
    assert read_episode(m, MONO) == Reading(13.4, 50.5, 3.3, -0.2, 0.3)  # no fall: measured
    assert read_episode(m, PAPER, fall_angle_deg=FALL_ANGLE_DEG) == Reading(
        13.4, 50.5, 3.3, -0.2, 0.3
    )


def test_no_reading_that_did_not_fall_scores_below_a_fall():
    """The proof in hunter_env/task/score.py, on random readings of episodes that did not fall
    (P, R in [0, 50], Y in [0, 180], any V1, V2 >= 0) and random weights, edges included."""
    rng = np.random.default_rng(1)
    for trial in range(200):
        w1, w2, w3 = rng.uniform(0.0, 5.0, 3) if trial else (1.0, 1.0, 1.0)
        params = ScoreParams(w1=w1, w2=w2, w3=w3, alpha1=rng.uniform(0, 0.01))
        bound = fall_score(params, FALL_ANGLE_DEG)
        n = 500
        p = rng.uniform(0.0, FALL_ANGLE_DEG, n)
        r = rng.uniform(0.0, FALL_ANGLE_DEG, n)
        y = rng.uniform(0.0, 180.0, n)
        p[:3], r[:3], y[:3] = (
            FALL_ANGLE_DEG,
            FALL_ANGLE_DEG,
            180.0,
        )  # the worst trot short of a fall
        v1 = rng.uniform(-5.0, 0.0, n)
        v2 = rng.uniform(0.0, 2.0, n)
        v2[:2] = 0.0
        for k in range(n):
            reading = Reading(p[k], r[k], y[k], None if k == 0 else v1[k], v2[k])
            assert score_terms(reading, params)["S_t"] >= bound
        assert score_terms(Reading(50.0, 50.0, 180.0, None, 0.0), params)["S_t"] == bound


# -- the tracker: P, R, Y and the cycle-average velocity ---------------------------------------
def feed(tracker: ScoreTracker, distances, dt=0.25, angles=None):
    for k, d in enumerate(distances, start=1):
        roll, pitch, yaw = angles(k) if angles else (0.0, 0.0, 0.0)
        tracker.update(k * dt, d, roll, pitch, yaw)


def test_tracker_hand_case():
    # T = 1 s, control 0.25 s: the window is 4 samples, v_k = (d_k - d_{k-4}) / 1 s, d_0 = 0.
    distances = [0.25, 0.5, 0.75, 1.0, 0.75, 0.25, 0.5, 1.25]
    # v_4..v_8 = 1.0, 0.5, -0.25, -0.25, 0.25  ->  V1 = -0.25, V2 = 1.0

    def angles(k):  # one sample each with pitch 10, roll -5, yaw 2 deg: P 10, R 5, Y 2
        return {
            3: (0.0, math.radians(10.0), 0.0),
            5: (-math.radians(5.0), 0.0, 0.0),
            6: (0.0, 0.0, math.radians(2.0)),
        }.get(k, (0.0, 0.0, 0.0))

    for params in (MONO, PAPER):  # a slip and a forward velocity: both readings agree
        tracker = ScoreTracker(params, period_s=1.0, control_dt_s=0.25, warmup_s=0.0)
        feed(tracker, distances, angles=angles)
        b = tracker.breakdown()
        assert tuple(b) == SCORE_KEYS + MEASURED_KEYS
        assert (b["V1"], b["V2"]) == (-0.25, 1.0)
        assert (b["min_velocity_m_s"], b["max_velocity_m_s"]) == (-0.25, 1.0)
        assert (b["P"], b["R"], b["Y"]) == pytest.approx((10.0, 5.0, 2.0), rel=1e-12)
        assert (b["max_pitch_deg"], b["max_roll_deg"], b["max_yaw_deg"]) == (b["P"], b["R"], b["Y"])
        assert b["S_theta"] == pytest.approx(100.0 / 18.0, rel=1e-12)
        assert b["S_vmin"] == pytest.approx(100 * 0.001 / 0.25, rel=1e-12)  # 0.4
        assert b["S_vmax"] == pytest.approx(100 * 0.5 * 1.0, rel=1e-12)  # 50
        assert b["S_t"] == b["S_theta"] + b["S_vmin"] + b["S_vmax"]


def test_tracker_warmup_and_never_backward():
    # warm-up 1 s: velocities count from t = warmup + T = 2 s on, i.e. only v_8 = 0.25
    tracker = ScoreTracker(PAPER, period_s=1.0, control_dt_s=0.25, warmup_s=1.0)
    feed(tracker, [0.25, 0.5, 0.75, 1.0, 0.75, 0.25, 0.5, 1.25])
    b = tracker.breakdown()
    assert b["V1"] == 0.0 and b["V2"] == 0.25  # paper: a missing V1 reads 0.0
    assert b["S_vmin"] == 0.0 and b["S_vmax"] == pytest.approx(12.5, rel=1e-12)
    assert (b["min_velocity_m_s"], b["max_velocity_m_s"]) == (0.25, 0.25)  # measured
    mono = ScoreTracker(MONO, period_s=1.0, control_dt_s=0.25, warmup_s=1.0)
    feed(mono, [0.25, 0.5, 0.75, 1.0, 0.75, 0.25, 0.5, 1.25])
    m = mono.breakdown()
    assert m["V1"] == 0.0 and m["S_vmin"] == pytest.approx(10.0, rel=1e-12)  # the maximum
    assert m["S_t"] == pytest.approx(b["S_t"] + 10.0, rel=1e-12)


def test_tracker_missing_v2_when_never_forward():
    for params in (MONO, PAPER):
        tracker = ScoreTracker(params, period_s=1.0, control_dt_s=0.25, warmup_s=0.0)
        feed(tracker, [-0.25 * k for k in range(1, 9)])  # backward at 1 m/s all along
        b = tracker.breakdown()
        assert b["V1"] == -1.0 and b["V2"] == 0.0  # a missing V2 reads 0.0
        assert b["S_vmax"] == 0.0 and b["S_vmin"] == pytest.approx(0.1, rel=1e-12)
        assert b["max_velocity_m_s"] == -1.0


def test_tracker_floor_guards_a_hair_below_zero():
    tracker = ScoreTracker(MONO, period_s=1.0, control_dt_s=0.25, warmup_s=0.0)
    feed(tracker, [0.0, 0.0, 0.0, 0.0, -1e-9])  # v_5 = -1e-9 m/s
    b = tracker.breakdown()
    assert b["V1"] == pytest.approx(-1e-9) and b["S_vmin"] == pytest.approx(10.0, rel=1e-12)


def test_tracker_reads_a_fall_and_keeps_the_measurements():
    tracker = ScoreTracker(MONO, period_s=1.0, control_dt_s=0.25, warmup_s=0.0)
    feed(tracker, [0.25, 0.5, 0.75, 1.0, 1.2], angles=lambda k: (math.radians(12.0 * k), 0.0, 0.0))
    b = tracker.breakdown(fall_angle_deg=FALL_ANGLE_DEG)
    assert (b["P"], b["R"], b["Y"], b["V1"], b["V2"]) == (50.0, 50.0, 180.0, 0.0, 0.0)
    assert (b["S_vmin"], b["S_vmax"], b["S_t"]) == (0.0, 0.0, 100.0 / 281.0)
    assert b["max_roll_deg"] == pytest.approx(60.0, rel=1e-12)  # the real angle, past the limit
    assert (b["min_velocity_m_s"], b["max_velocity_m_s"]) == pytest.approx((0.95, 1.0))
    assert tracker.breakdown()["R"] == b["max_roll_deg"]  # no fall: as measured


# -- the env passes its score arguments through -------------------------------------------------
def make_flat(**kwargs):
    return gym.make("HunterFlat-v1", max_episode_steps=2, **kwargs)


def reset_score(env):
    """The score the env holds at reset (its info has none: no trot yet)."""
    _, info = env.reset(seed=0)
    assert not set(SCORE_KEYS) & set(info)
    return env.unwrapped.task.breakdown()


def test_env_reset_score_is_the_empty_trot():
    with make_flat(score_reading="paper") as env:
        info = reset_score(env)
    # no angle yet: S_theta = 100; no velocity measured yet: V1, V2 missing -> 0.0, terms 0
    assert (info["S_theta"], info["S_vmin"], info["S_vmax"], info["S_t"]) == (
        100.0,
        0.0,
        0.0,
        100.0,
    )
    assert (info["V1"], info["V2"]) == (0.0, 0.0)
    with make_flat() as env:  # monotone: never backward (so far) scores the largest S_vmin
        info = reset_score(env)
    assert (info["S_theta"], info["S_vmax"], info["V1"], info["V2"]) == (100.0, 0.0, 0.0, 0.0)
    assert info["S_vmin"] == pytest.approx(100 * 0.003 / 0.01, rel=1e-15)  # 30
    assert info["S_t"] == 100.0 + info["S_vmin"]
    assert all(info[k] == 0.0 for k in MEASURED_KEYS)


def test_env_never_backward_and_gains():
    with make_flat(alpha1=0.002, v_floor=0.05) as env:
        info = reset_score(env)
    assert info["S_vmin"] == pytest.approx(100 * 0.002 / 0.05, rel=1e-15)  # 4.0
    assert info["S_t"] == 100.0 + info["S_vmin"]


def test_env_weights_reach_the_score():
    with make_flat(w1=0.0, w2=0.0, w3=0.0, alpha2=0.0) as env:
        env.reset(seed=0)
        _, _, _, _, info = env.step(default_action())
    # no weight on the angles: S_theta = 100 whatever the trot did; alpha2 = 0: S_vmax = 0
    assert info["S_theta"] == 100.0 and info["S_vmax"] == 0.0
    assert info["P"] > 0.0  # the angles were measured, only not weighted
    assert info["S_t"] == info["S_theta"] + info["S_vmin"] + info["S_vmax"]


# -- S_finish: a fitness that ranks finishing first (beyond the paper) -------------------------
def test_finish_score_by_hand():
    assert finish_score(False, 0.0, 37.0) == 0.0
    assert finish_score(False, 0.42, 37.0) == pytest.approx(42.0, abs=1e-12)
    assert finish_score(True, 1.0, 37.5) == 100.0 + FINISH_BONUS + 37.5
    assert finish_score(False, -0.3, 10.0) == 0.0 and finish_score(False, 1.7, 10.0) == 100.0


@pytest.mark.parametrize("k", [1, 4, 8, 40])
def test_the_mean_of_k_finish_scores_ranks_more_finishes_first(k):
    """Against the worst case of every other term: the genome with fewer finishes has the best
    S_t (150) and progress just short of the goal, the other the worst (S_t 0, progress 0)."""
    rng = np.random.default_rng(k)
    for _ in range(200):
        more = int(rng.integers(1, k + 1))
        fewer = int(rng.integers(0, more))
        a = [finish_score(True, 1.0, 0.0)] * more + [finish_score(False, 0.0, 150.0)] * (k - more)
        b = [finish_score(True, 1.0, 150.0)] * fewer
        b += [finish_score(False, 1.0 - 1e-9, 150.0)] * (k - fewer)
        assert np.mean(a) > np.mean(b)


def test_finish_score_is_in_the_info_and_matches_its_formula():
    env = gym.make("HunterSlope-v1", course="flat")
    _, info = env.reset(seed=0)
    assert info["S_finish"] == 0.0
    _, _, _, _, info = env.step(default_action())
    share = env.unwrapped.task.progress(info["distance_m"])
    assert 0.0 < share < 1.0
    assert info["S_finish"] == pytest.approx(100.0 * share, abs=1e-12)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(default_action())
        done = terminated or truncated
    assert info["is_success"]  # the default gait reaches the end of the flat course
    assert info["S_finish"] == 100.0 + FINISH_BONUS + info["S_t"]
    env.close()
