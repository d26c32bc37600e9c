"""The simulation: MuJoCo physics, HUNTER's sensors and the trot controller at its own rate; it
knows no task.

    ``simulation``   the closed loop: physics, read-out and controller, one control step at a time
    ``sensors``      the read-outs from MjData: body angles, rates, velocities, foot forces
    ``pushes``       forces on the trunk over whole control steps, applied before their physics
"""
