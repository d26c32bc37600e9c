"""The episode loop: control steps of a simulation until its task's event, compiled where it can.

    event = run(sim, control_steps, task)   # UNSTABLE, FELL, REACHED_END or None

:func:`run` is the one stepping loop (the env, the demo, the recordings and the paper studies all
use it). Where the task is the simulation's only listener but for at most one cycle summary that
the loop fills itself (a listener with ``loop_summary(sim)``,
:class:`hunter_env.interface.learning.CycleStats`), and MuJoCo's C step was found
(:mod:`hunter_env.compiled.native`), the steps run in :func:`run_episode_steps`: the controller,
MuJoCo's C ``mj_step``, the read-out, the summary and the task's sample in one compiled call per
env step, bit for bit what :meth:`HunterSim.control_step
<hunter_env.sim.simulation.HunterSim.control_step>` and the listeners do in Python; otherwise
the steps run one by one through them.

The loop sits above the simulation and the task and is called by the env: neither of them
imports it. Its seam with them is named fields, each defined by its owner and compiled by numba
as named tuples: the simulation's :class:`~hunter_env.sim.simulation.Physics` and
:class:`~hunter_env.sim.simulation.SimArrays` (the controller's
:class:`~hunter_env.control.kernel.KernelArrays`, the read-out's
:class:`~hunter_env.sim.sensors.ReadoutArrays`), the task's
:class:`~hunter_env.task.trot.TaskArrays` and its tracker's
:class:`~hunter_env.task.score.TrackerArrays`, and a :class:`~hunter_env.sim.sensors.Summary`.
"""

from __future__ import annotations

import operator
from typing import Any

import numpy as np

from hunter_env.compiled import native
from hunter_env.compiled.jit import jit
from hunter_env.control.kernel import control_step
from hunter_env.sim.pushes import apply_pushes
from hunter_env.sim.sensors import R_ROLL_RATE, R_VY, Summary, read_trunk, summarize
from hunter_env.sim.simulation import HunterSim
from hunter_env.task.trot import EVENTS, TrotTask, task_sample

#: the summary argument when no listener asks for one (an empty array: none)
NO_SUMMARY = Summary(np.zeros(0), np.zeros(3))


@jit(nogil=True)
def run_episode_steps(n, mj_step, physics, t_s, sim, task, tracker, summary):
    """Up to ``n`` control steps in one compiled call, each what
    :meth:`~hunter_env.sim.simulation.HunterSim.control_step` and
    :meth:`~hunter_env.task.trot.TrotTask.on_control_step` do in Python: the controller on the
    last read-out, the pushes of the step (:func:`hunter_env.sim.pushes.apply_pushes`),
    ``physics.nsub`` MuJoCo steps (``mj_step`` on the ``mjModel*`` and ``mjData*``
    of ``physics``, a :class:`~hunter_env.sim.simulation.Physics`), the read-out, the task's
    sample; stops at the first event. ``sim``: the simulation's
    :class:`~hunter_env.sim.simulation.SimArrays`; ``task``, ``tracker``: the task's arrays
    (:meth:`~hunter_env.task.trot.TrotTask.arrays`); ``summary``: a cycle summary the step's
    read-out is added to (:func:`hunter_env.sim.sensors.summarize`; an empty array: none);
    ``t_s``: data.time at the start.

    Returns (steps run, event code, data.time as the loop counted it). Code -1: MuJoCo warned in
    the last step's physics; that step's task sample is left to the caller (MuJoCo resets a
    diverged state, and data.time with it, which the loop cannot see)."""
    c, r, qpos = sim.controller, sim.readout, sim.qpos
    readout = r.out
    force = readout[3:7]
    for i in range(n):
        control_step(
            c.prm, c.state, c.report, readout[0], readout[1], readout[2], force, sim.ctrl,
            readout[R_ROLL_RATE], readout[R_VY],
        )  # fmt: skip
        apply_pushes(sim.pushes)
        for _ in range(physics.nsub):
            mj_step(physics.model, physics.data)
            t_s += physics.timestep  # what mj_step does to data.time (checked after the loop)
        read_trunk(r)
        summarize(summary.array, readout, summary.gyro)
        for w in sim.warnings:
            if w > 0:
                return i + 1, -1, t_s
        code = task_sample(
            task, tracker, t_s, False, qpos[0], qpos[1], qpos[2], readout[0], readout[1], readout[2]
        )
        if code != 0:
            return i + 1, code, t_s
    return n, 0, t_s


def compiles(task: Any) -> bool:
    """Whether the compiled loop can take ``task``'s samples: MuJoCo's C step was found, and it
    is a TrotTask's own sample, not a subclass's override of ``on_control_step`` (the loop would
    skip it) nor a task with an ``on_physics_step``."""
    return (
        native.MJ_STEP is not None
        and isinstance(task, TrotTask)
        and type(task).on_control_step is TrotTask.on_control_step
        and getattr(task, "on_physics_step", None) is None
    )


def loop_summary(sim: HunterSim, task: Any) -> Summary | None:
    """The summary the compiled loop fills in place of ``sim``'s listeners other than ``task``
    (:data:`NO_SUMMARY` without any), or None where they cannot be left to it (more than one, or
    one without ``loop_summary``, or one with ``on_physics_step``)."""
    others = [x for x in sim.listeners if x is not task]
    if len(others) > 1 or any(
        not hasattr(x, "loop_summary") or hasattr(x, "on_physics_step") for x in others
    ):
        return None
    return others[0].loop_summary(sim) if others else NO_SUMMARY


def loop_arguments(sim: HunterSim, task: TrotTask, n: int, mj_step, summary: Summary) -> tuple:
    """The arguments of :func:`run_episode_steps` for ``n`` control steps of ``sim`` from its
    state now, each stepping the physics with ``mj_step`` (:mod:`hunter_env.compiled.native`)."""
    task_arrays, tracker = task.arrays()
    return (
        n,
        mj_step,
        sim.physics(),
        sim.data.time,
        sim.loop_arrays(),
        task_arrays,
        tracker,
        summary,
    )


def run_compiled(sim: HunterSim, task: TrotTask, n: int, summary: Summary) -> str | None:
    """``n`` control steps of ``sim`` in :func:`run_episode_steps`, then what the Python loop
    would have left: the simulation's read-out and instability flag, the task's event."""
    d = sim.data
    start = d.time
    steps, code, t_s = run_episode_steps(*loop_arguments(sim, task, n, native.MJ_STEP, summary))
    sim.after_loop()
    if code == -1:  # MuJoCo warned: the state is not trustworthy, nor the loop's clock
        task.on_control_step(sim)  # (the summary took the step: it reads no clock)
        return task.last_event
    if t_s != d.time:  # the loop's clock fed the tracker: it must be MuJoCo's
        raise RuntimeError(
            f"the compiled loop counted time {t_s!r} s, MuJoCo {d.time!r} s after {steps} "
            f"control steps from {start!r} s: this MuJoCo release advances data.time "
            "differently; run the steps in Python (sim.compiled_loop = False)"
        )
    task.record_event(EVENTS[code])
    return task.last_event


def run(sim: HunterSim, control_steps: int, task: Any = None) -> str | None:
    """Up to ``control_steps`` control steps of ``sim``, stopping at the first event of ``task``
    (a listener of ``sim`` with a ``last_event``, e.g. a TrotTask); returns that event, or None
    when the steps ran out (or without a task). Compiled where :func:`compiles` says so, the
    other listeners allow it (:func:`loop_summary`) and ``sim.compiled_loop`` is on; otherwise
    one by one in Python, bit for bit the same."""
    control_steps = operator.index(control_steps)  # a TypeError for 2.7, as range() gives
    if task is None:
        for _ in range(control_steps):
            sim.control_step()
        return None
    if not any(x is task for x in sim.listeners):
        raise ValueError(
            "the task is not a listener of this simulation: sim.add_listener(task) first"
        )
    if control_steps <= 0:
        return None
    summary = loop_summary(sim, task) if sim.compiled_loop and compiles(task) else None
    if summary is not None:
        return run_compiled(sim, task, control_steps, summary)
    for _ in range(control_steps):
        sim.control_step()
        event = task.last_event
        if event is not None:
            return event
    return None
