"""What Gymnasium sees of the env, one module each; :class:`hunter_env.env.HunterEnv` assembles
them:

    ``arguments``       the constructor's arguments, checked once (what was wrong, what is allowed)
    ``reset_options``   the reset's gait options (period, beta, gamma)
    ``randomization``   the domain randomization of a reset (friction, trunk mass, slope angles)
    ``pushes``          the ``pushes`` and ``random_pushes`` keywords and an episode's schedule
    ``pickling``        pickling and copying an env by its arguments
    ``actions``         the action: the gait, its space, the default and the paper's gaits
    ``observation``     the snapshot observation
    ``learning``        the observation for learning (``observation_mode="cycle"``)
    ``rewards``         the progress reward (``reward_mode="progress"``)
    ``render``          offscreen frames and the human viewer
    ``display``         whether a window can be opened here
"""
