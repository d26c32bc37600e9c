"""The reward readings of an env step (``reward_mode``): the paper's score split over steps (the
default), or progress terms made to learn from.

``"score"``: the step's reward is the increase of S_t (Eq 4) since the previous step, so the
return is the final S_t (``HunterEnv.step``). It depends on the episode's running maxima, so
it is not Markov in the snapshot observation.

``"progress"``: a sum of terms of the step alone (:func:`progress_terms`), Markov in the
learning observation (``observation_mode="cycle"`` holds every input):

    reward_progress  =  progress_reward_weight * (distance gained along the course this step, m)
    reward_stability = -stability_cost_weight * (w1 P_c + w2 R_c + w3 Y_c)
    reward_fall      = -fall_penalty   on the step that falls, else 0
    reward_success   =  success_bonus  on the step that reaches the goal, else 0

with P_c, R_c, Y_c the step's maximum |pitch|, |roll|, |yaw| in rad (the cycle's own angles;
w1, w2, w3 the score's weights of Eq (4)). Each term is in ``info``; they add up to the reward.
"""

from __future__ import annotations

from dataclasses import dataclass

from hunter_env import _validate as check
from hunter_env.names import REWARD_TERMS
from hunter_env.task.score import ScoreParams


@dataclass(frozen=True)
class RewardParams:
    """The progress reading's weights (``reward_mode="progress"``); the one home of their
    defaults. A success (~3.7 m on slope 1) earns ~37 + 20; a fall costs 20."""

    #: reward per metre gained along the course surface
    progress_reward_weight: float = 10.0
    #: cost per rad of the step's weighted maximum |pitch|, |roll|, |yaw|
    stability_cost_weight: float = 1.0
    #: cost of the step that falls
    fall_penalty: float = 20.0
    #: reward of the step that reaches the goal
    success_bonus: float = 20.0

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            check.number(check.ENV_ARGUMENT, name, getattr(self, name))


def progress_terms(
    params: RewardParams,
    score: ScoreParams,
    gained_m: float,
    absmax_rpy: tuple[float, float, float],
    fell: bool,
    success: bool,
) -> dict[str, float]:
    """The progress reading's terms of one step (:data:`~hunter_env.names.REWARD_TERMS`):
    ``gained_m`` the course distance gained (m), ``absmax_rpy`` the step's maximum |roll|,
    |pitch|, |yaw| (rad)."""
    roll, pitch, yaw = absmax_rpy
    angles = score.w1 * pitch + score.w2 * roll + score.w3 * yaw
    values = (
        params.progress_reward_weight * gained_m,
        -params.stability_cost_weight * angles,
        -params.fall_penalty if fell else 0.0,
        params.success_bonus if success else 0.0,
    )
    return {k: float(v) for k, v in zip(REWARD_TERMS, values, strict=True)}


def total_reward(terms: dict[str, float]) -> float:
    """The reward of a step: its terms summed in :data:`~hunter_env.names.REWARD_TERMS` order."""
    reward = 0.0
    for key in REWARD_TERMS:
        reward += terms[key]
    return reward
