"""The trot task (dm_control style): its episode start, goal, falls and events
(:mod:`~hunter_env.task.trot`) and the paper's score, Eq (4), tracked at the control rate
(:mod:`~hunter_env.task.score`).
"""
