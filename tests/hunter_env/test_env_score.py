"""The env's score readings on simulated episodes: "paper" gives the recorded numbers bit for bit
(per MuJoCo version), and under "monotone" (the default) a fall scores below an episode that
reaches the goal on the same course and seed, its return still equal to its final S_t."""

import gymnasium as gym
import pytest
from env_testutil import run

from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import MEASURED_KEYS, SCORE_KEYS
from hunter_env.task.score import ScoreParams, fall_score
from hunter_env.task.trot import FALL_ANGLE_DEG

pytestmark = pytest.mark.slow  # whole episodes, about 4 s in all

GAITS = {"default": default_action, "paper": paper_action}

#: Seeded episodes under the paper's reading: env id, gait, reset seed, env kwargs. Their outcome
#: (steps, fell, reached the goal) and final SCORE_KEYS are recorded per MuJoCo version in
#: test_env_score/paper_episode_<i>.mujoco-<version>.yml: a finish, a fall (no impedance), a fall
#: from a noisier start, and a slippery course.
PAPER_EPISODES = [
    ("HunterSlope-v1", "default", 0, {}),
    ("HunterSlope-v1", "paper", 0, {"impedance": False}),
    ("HunterSlope-v1", "paper", 0, {"impedance": False, "reset_noise_scale": 0.05}),
    ("HunterSlope-v1", "default", 0, {"friction": 0.4, "reset_noise_scale": 0.05}),
]


#: the paper's own reading's gains as the episodes above use them (ScoreParams' defaults before the
#: weight study chose alpha1 0.003, alpha2 0.15)
BEFORE_GAINS = {"alpha1": 0.001, "alpha2": 0.5}


def return_of(rewards):
    """The episode return, summed in order as a Gymnasium loop does."""
    ret = 0.0
    for r in rewards:
        ret += r
    return ret


def episode(env_id, gait, seed, **kwargs):
    """(rewards, infos) of the gait held from reset(seed) until the episode ends."""
    env = gym.make(env_id, **kwargs)
    _, rewards, infos, _ = run(env, [GAITS[gait]()] * 200, seed=seed)
    return rewards, infos


@pytest.mark.parametrize("i", range(len(PAPER_EPISODES)))
def test_the_paper_reading_gives_the_recorded_numbers(i, engine_regression):
    env_id, gait, seed, kwargs = PAPER_EPISODES[i]
    rewards, infos = episode(env_id, gait, seed, score_reading="paper", **BEFORE_GAINS, **kwargs)
    final = infos[-1]
    # under any engine: the return is the final score, and the paper reads P, R, Y as measured
    # and the measured velocities where V1, V2 exist
    assert return_of(rewards) == pytest.approx(final["S_t"], rel=1e-14)
    assert (final["max_pitch_deg"], final["max_roll_deg"], final["max_yaw_deg"]) == (
        final["P"],
        final["R"],
        final["Y"],
    )
    if final["V1"] < 0.0:
        assert final["min_velocity_m_s"] == final["V1"]
    assert final["max_velocity_m_s"] == final["V2"]
    # bit for bit, under the MuJoCo version that recorded them
    outcome = {"steps": len(rewards), "fell": final["fell"], "is_success": final["is_success"]}
    score = {k: float(final[k]) for k in SCORE_KEYS}
    engine_regression.check(outcome | score, f"paper_episode_{i}")


#: on slope 1 from reset seed 0: the default gait with all controls reaches the goal; a 60 N s
#: push to the left on the run-up topples it within half a second, under every MuJoCo release
#: tried (4.0.1, 4.2.0). The paper's gait without impedance (Fig 13a's setting), the fall of
#: before, stalls at the slope's foot under 4.2.0 before it falls, which the stall rule ends.
PUSHED = [{"impulse_n_s": 60.0, "direction_deg": 90.0, "time_s": 3.0}]
FINISH = ("default", {})
FALL = ("default", {"pushes": PUSHED})


@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_a_fall_scores_below_a_finish_on_the_same_course_and_seed(noise):
    # the paper's reading with the gains of before, where its defect was measured
    gains = {"monotone": {}, "paper": BEFORE_GAINS}
    final = {
        (case, reading): episode(
            "HunterSlope-v1",
            gait,
            0,
            reset_noise_scale=noise,
            score_reading=reading,
            **gains[reading],
            **kwargs,
        )[1][-1]
        for case, (gait, kwargs) in (("finish", FINISH), ("fall", FALL))
        for reading in ("monotone", "paper")
    }
    finish, fall = final["finish", "monotone"], final["fall", "monotone"]
    assert finish["is_success"] and not finish["fell"] and fall["fell"]
    assert fall["S_t"] == fall_score(ScoreParams(), FALL_ANGLE_DEG) == 100.0 / 281.0
    assert fall["S_t"] < finish["S_t"]
    read = (fall["P"], fall["R"], fall["Y"], fall["V1"], fall["V2"], fall["S_vmin"], fall["S_vmax"])
    assert read == (50.0, 50.0, 180.0, 0.0, 0.0, 0.0, 0.0)
    # the measurements do not depend on the reading; the fall's real roll is past the limit
    for case in ("finish", "fall"):
        assert {k: final[case, "monotone"][k] for k in MEASURED_KEYS} == {
            k: final[case, "paper"][k] for k in MEASURED_KEYS
        }
    assert fall["max_roll_deg"] > FALL_ANGLE_DEG


def test_the_return_of_a_falling_episode_equals_its_final_score():
    gait, kwargs = FALL
    rewards, infos = episode("HunterSlope-v1", gait, 0, reset_noise_scale=0.05, **kwargs)
    final = infos[-1]
    assert final["fell"] and 3 <= len(rewards) < 50
    assert return_of(rewards) == pytest.approx(final["S_t"], rel=1e-14, abs=1e-14)
    assert final["S_t"] == 100.0 / 281.0
    assert rewards[-1] < 0.0 < infos[-2]["S_t"] - final["S_t"]  # S_t drops to the fall's score
    assert rewards[-1] == pytest.approx(final["S_t"] - infos[-2]["S_t"], rel=1e-12)


def test_the_default_gait_finishes_with_the_maximum_s_vmin():
    """slope1 from seed 0 never slips back: the monotone reading gives it S_vmin's maximum and
    otherwise the same terms as the paper's reading."""
    mono = episode("HunterSlope-v1", "default", 0)[1][-1]
    paper = episode("HunterSlope-v1", "default", 0, score_reading="paper")[1][-1]
    # 100 alpha1 / v_floor at the default gains (0.003 m/s, 0.01 m/s)
    assert mono["S_vmin"] == pytest.approx(30.0, rel=1e-15) and mono["min_velocity_m_s"] > 0.0
    assert {k: mono[k] for k in ("S_theta", "S_vmax", "P", "R", "Y", "V1", "V2")} == {
        k: paper[k] for k in ("S_theta", "S_vmax", "P", "R", "Y", "V1", "V2")
    }
