"""HUNTER trotting on flat ground and slopes: MuJoCo model, the paper's controller, Gymnasium envs.

Importing this package registers the Gymnasium ids below and nothing more (no model is built and
MuJoCo is not imported until an env is made). ``gym.make("hunter_env:HunterSlope-v0")`` imports
it for you.

The episode limits (one step = one gait cycle by default) are the env's own, by its course
(``hunter_env.interface.arguments.course_episode_steps``), so no TimeLimit is registered and a
course given as an argument gets its own: about twice the cycles the paper's gait needs to reach the
goal at no slip, where a cycle advances 2 l_f = 0.164 m whatever the period, plus the start-up ramp,
rounded up to ten: slope1 3.7 m to go = 22.6 cycles -> 50; slope2 5.2 m = 31.7 cycles -> 70; flat
4.7 m = 28.7 cycles -> 60.
"""

from gymnasium.envs.registration import register

#: id -> (course, the env's episode limit in steps)
ENV_IDS = {
    "HunterSlope-v0": ("slope1", 50),
    "HunterCourse-v0": ("slope2", 70),
    "HunterFlat-v0": ("flat", 60),
}

for _id, (_course, _steps) in ENV_IDS.items():
    register(
        id=_id,
        entry_point="hunter_env.env:HunterEnv",
        kwargs={"course": _course},
    )
