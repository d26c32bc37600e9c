"""HUNTER trotting on flat ground and slopes: MuJoCo model, the paper's controller, Gymnasium envs.

Importing this package registers the Gymnasium ids below and nothing more (no model is built and
MuJoCo is not imported until an env is made). ``gym.make("hunter_env:HunterSlope-v1")`` imports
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

The episode limits are the env's own, by its course, in simulated seconds
(``hunter_env.interface.arguments.course_time_limit_s``), so no TimeLimit is registered and a
course given as an argument gets its own: its distance from the start to the goal at a slow
0.05 m/s (a quarter of the default gait's speed) plus the start-up ramp, rounded up to ten
seconds: slope1 3.7 m to go -> 80 s; slope2 5.2 m -> 110 s; flat 4.7 m -> 100 s. An episode that
stops getting anywhere ends sooner (the manual's Episode End).

The ids are versioned as Gymnasium's: the dynamics of the ``-v0`` ids changed without a new
version, so they are gone, and ``gym.make("HunterSlope-v0")`` raises Gymnasium's
``DeprecatedEnv`` naming ``HunterSlope-v1`` (the manual's Version History says what changed).
"""

from gymnasium.envs.registration import register

#: id -> (course, the env's time limit in simulated seconds)
ENV_IDS = {
    "HunterSlope-v1": ("slope1", 80.0),
    "HunterCourse-v1": ("slope2", 110.0),
    "HunterFlat-v1": ("flat", 100.0),
}

for _id, (_course, _seconds) in ENV_IDS.items():
    register(
        id=_id,
        entry_point="hunter_env.env:HunterEnv",
        kwargs={"course": _course},
    )
