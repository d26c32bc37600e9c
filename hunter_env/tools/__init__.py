"""Tools on top of the env's pieces: the controller run from the command line
(``python -m hunter_env.tools.demo``) and the timings behind ``evolve bench``
(:mod:`~hunter_env.tools.timing`).
"""
