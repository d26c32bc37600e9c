"""The ground floor: compilation with numba (:mod:`~hunter_env.compiled.jit`), the math
functions that compile for floats and arrays alike (:mod:`~hunter_env.compiled.fastmath`) and
MuJoCo's C step for compiled code (:mod:`~hunter_env.compiled.native`). Used by the controller,
the world, the simulation and the task alike; imports nothing of hunter_env.
"""
