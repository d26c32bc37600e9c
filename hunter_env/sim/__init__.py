"""The simulation: MuJoCo physics, HUNTER's sensors and the trot controller at its own rate
(:mod:`~hunter_env.sim.simulation`), and the read-outs from MjData
(:mod:`~hunter_env.sim.sensors`). It knows no task.
"""
