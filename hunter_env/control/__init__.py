"""The paper's controller as pure math, no MuJoCo (tests/hunter_env/test_structure.py checks):

``gait``         the trot controller (Sec II-III): parameters, switches, report, Python API
``kernel``       its control step, compiled, in five parts, over declared array layouts
``trajectory``   the ellipse and its rotation (Eq 1-3), the centre-point movement (Eq 6, 9),
                 the foot-height compensation (Eq 7-8), the yaw control's thrust
``impedance``    the admittance (Eq 5) and the variable impedance (Eq 10)
``slope``        the slope recognition (Fig 7)
``kinematics``   the legs' forward and inverse kinematics
``balance``      beyond the paper: the lateral foot placement and roll levelling (off by default)
"""
