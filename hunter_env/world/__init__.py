"""The world the robot stands on: the ground (:mod:`~hunter_env.world.terrain`: what the model
builds and the compiled queries the task and the controller read) and the MuJoCo model of the
robot on it (:mod:`~hunter_env.world.model`).
"""
