"""HUNTER trotting on flat ground and slopes: MuJoCo model, the paper's controller, Gymnasium envs.

Importing this package registers the Gymnasium ids below and nothing more (no model is built and
MuJoCo is not imported until an env is made). ``gym.make("hunter_env:HunterSlope-v0")`` imports
it for you. The entry point is :class:`hunter_env.env.HunterEnv`, whose docstring is the manual.

The module map, one tier a line, lowest first; a module imports only from its own tier or below,
never from a sibling of its tier, and the imports have no cycle, function-local ones included
(tests/hunter_env/test_structure.py):

    tools/        the controller from the command line (``python -m hunter_env.tools.demo``), the
                  timings behind ``evolve bench``
    ``env``       the Gymnasium env: the simulation, the task, the loop and the interface together
    interface/    what Gymnasium sees, one module each: the constructor's arguments, the reset's
                  gait options, domain randomization, pickling, the action, the observation (and
                  the one for learning), the rewards, rendering
    ``loop``      the episode loop: control steps until the task's event, compiled where it can
    task/         the trot task (start, goal, falls, events) and the paper's score, Eq (4)
    sim/          the simulation: MuJoCo physics, the sensors' read-outs, the controller at its rate
    control/      the paper's controller, pure math | world/   the ground and the MuJoCo model on it
    ``names``, ``_validate``, ``clock``, compiled/
                  the shared vocabulary (legs, action and observation names, score keys), argument
                  checks, time arithmetic, and the compiled helpers (numba, fastmath, the C step,
                  array layouts) everything above uses

The episode limits (one step = one gait cycle by default) are the env's own, by its course
(``hunter_env.interface.arguments.course_episode_steps``), so no TimeLimit is registered and a
course given as an argument gets its own: about twice the cycles the paper's gait needs to reach
the goal at no slip, where a cycle advances 2 l_f = 0.164 m whatever the period, plus the start-up
ramp, rounded up to ten: slope1 3.7 m to go = 22.6 cycles -> 50; slope2 5.2 m = 31.7 cycles -> 70;
flat 4.7 m = 28.7 cycles -> 60.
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
