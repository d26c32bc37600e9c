"""The ground floor: what compiled code needs, used by the controller, the world, the simulation
and the task alike; imports nothing of hunter_env.

    ``jit``        numba's ``njit`` with the package's cache, and the switch to plain Python
    ``fastmath``   math functions that compile for floats and arrays alike
    ``native``     MuJoCo's C ``mj_step`` as a function pointer compiled code can call
    ``layout``     named slots of a flat float64 array (the controller's, the tracker's, the task's)
"""
