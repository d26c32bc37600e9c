"""The paper's controller as pure math, no MuJoCo: the foot trajectory (Eq 1-3, 6-9), the
admittance (Eq 5, 10), the leg kinematics, the slope recognition (Fig 7), the trot controller
that combines them (:mod:`~hunter_env.control.gait`) and its compiled control step
(:mod:`~hunter_env.control.kernel`)."""
