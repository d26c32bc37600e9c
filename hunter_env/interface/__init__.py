"""What Gymnasium sees of the env, one module each: the constructor's arguments
(:mod:`~hunter_env.interface.arguments`), the reset's gait options, the domain randomization,
pickling, the action and observation spaces, the observation for learning, the rewards and the
rendering. :class:`hunter_env.env.HunterEnv` assembles them.
"""
