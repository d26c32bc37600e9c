"""Pushes on the trunk: forces applied through MuJoCo's ``xfrc_applied`` for whole control steps.

A push is a force on the trunk's centre of mass (world frame, N) held over a run of control
steps; a schedule of them is applied at the start of every control step, before its physics, by
:func:`apply_pushes`, the same compiled function in the Python loop
(:meth:`HunterSim.advance <hunter_env.sim.simulation.HunterSim.advance>`) and in the compiled
episode loop (:mod:`hunter_env.loop`), so the two give the same episode bit for bit. Where the
schedule is empty, ``xfrc_applied`` is never touched (a user's own forces stay as set).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hunter_env.compiled.jit import jit


@dataclass(frozen=True)
class Push:
    """A force on the trunk: ``force_n`` (world x, y, z, N) from control step ``first_step``
    (0: the first step after reset) for ``steps`` control steps."""

    first_step: int
    steps: int
    force_n: tuple[float, float, float]


class PushArrays(NamedTuple):
    """A simulation's push schedule as compiled code applies it (:func:`apply_pushes`)."""

    #: (k, 2): each push's first control step and how many it lasts
    steps: np.ndarray
    #: (k, 3): each push's force (world frame, N)
    force: np.ndarray
    #: the trunk's row of MjData's ``xfrc_applied`` (force, then torque)
    xfrc: np.ndarray
    #: (1,): the control steps run since the reset
    count: np.ndarray


def push_arrays(pushes: tuple[Push, ...], xfrc: np.ndarray) -> PushArrays:
    """The arrays of a schedule, the count at 0."""
    steps = np.array([(p.first_step, p.steps) for p in pushes], dtype=np.int64).reshape(-1, 2)
    force = np.array([p.force_n for p in pushes], dtype=np.float64).reshape(-1, 3)
    return PushArrays(steps, force, xfrc, np.zeros(1, dtype=np.int64))


@jit
def apply_pushes(p):
    """At the start of a control step: the sum of the pushes that act in it into the trunk's
    ``xfrc_applied`` (0 where none does; untouched without a schedule), and the step counted."""
    n = p.count[0]
    if p.steps.shape[0] > 0:
        fx, fy, fz = 0.0, 0.0, 0.0
        for j in range(p.steps.shape[0]):
            if p.steps[j, 0] <= n < p.steps[j, 0] + p.steps[j, 1]:
                fx += p.force[j, 0]
                fy += p.force[j, 1]
                fz += p.force[j, 2]
        p.xfrc[0] = fx
        p.xfrc[1] = fy
        p.xfrc[2] = fz
    p.count[0] = n + 1
