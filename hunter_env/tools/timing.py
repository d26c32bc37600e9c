"""Timings of the closed loop against its physical limit (what ``evolve bench`` reports).

The limit of a workload is MuJoCo alone doing the same physics: an episode of the env is
recorded (:func:`record_episode`: the ``ctrl`` of every control step) and replayed open loop, the
recorded controls fed to ``mj_step`` from the same start state, so that the contacts and the
solver's work are the same (:meth:`Workload.replay_s`; the replay ends in the closed loop's final
state, bit for bit). The closed loop's control step is timed in its three parts
(:meth:`Workload.split`): the controller (:meth:`HunterSim.act`), the physics
(:meth:`HunterSim.advance`) and the read-out (:meth:`HunterSim.sense`), and the task after them,
each called from Python; :meth:`Workload.loop_us` times the three together as the env runs
them, in the compiled episode loop (``hunter_env/task/trot.py``) with the physics taken out.
:func:`parallel_replay_rates` runs the replay in several processes at once, and
:func:`compile_seconds` times the JIT compilation of the controller in a fresh process.
"""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
import time
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np

from hunter_env import loop
from hunter_env.compiled import native
from hunter_env.interface.actions import default_action, gait_of

#: the parts of a control step that :meth:`Workload.split` times, in order
SPLIT_KEYS = ("controller_us", "physics_us", "readout_us", "task_us")


@dataclass(frozen=True)
class Recording:
    """One episode of ``env_id`` (made with ``env_kwargs``) reset with ``seed`` under a constant
    ``action``: the controls of its control steps (n, nu), the push on the trunk in each (n, 6:
    its row of ``xfrc_applied``; None where the episode had no pushes), and its final qpos."""

    env_id: str
    seed: int
    action: tuple[float, ...]
    ctrl: np.ndarray
    final_qpos: np.ndarray
    env_kwargs: tuple = ()
    xfrc: np.ndarray | None = None

    @property
    def control_steps(self) -> int:
        return len(self.ctrl)


class _CtrlRecorder:
    """Listener: the ``ctrl`` each control step applied, and the trunk's ``xfrc_applied``."""

    def __init__(self) -> None:
        self.ctrl: list[np.ndarray] = []
        self.xfrc: list[np.ndarray] = []

    def on_control_step(self, sim) -> None:
        self.ctrl.append(sim.data.ctrl.copy())
        self.xfrc.append(sim.data.xfrc_applied[sim.sensors.trunk].copy())


def record_episode(
    env_id: str = "HunterSlope-v1",
    seed: int = 0,
    action: np.ndarray | None = None,
    env_kwargs: dict | None = None,
) -> Recording:
    """Run one whole episode of ``env_id`` (default gait unless ``action``; the env made with
    ``env_kwargs``) and record it."""
    action = default_action() if action is None else np.asarray(action, dtype=np.float64)
    kwargs = dict(env_kwargs or {})
    env = gym.make(env_id, **kwargs)
    try:
        env.reset(seed=seed)
        sim = env.unwrapped.sim
        recorder = _CtrlRecorder()
        sim.add_listener(recorder)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        sim.remove_listener(recorder)
        return Recording(
            env_id,
            seed,
            tuple(action.tolist()),
            np.array(recorder.ctrl),
            sim.data.qpos.copy(),
            tuple(sorted(kwargs.items())),
            np.array(recorder.xfrc) if sim.pushes else None,
        )
    finally:
        env.close()


class Workload:
    """A recorded episode and one env to run it again: closed loop (:meth:`closed_loop_s`),
    open loop (:meth:`replay_s`) or timed in its parts (:meth:`split`); every run starts from
    the recording's reset."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording
        self.env = gym.make(recording.env_id, **dict(recording.env_kwargs))
        self._action = np.array(recording.action)
        self._ctrl = list(recording.ctrl)
        self.physics_steps = recording.control_steps * self._reset().nsub

    def _reset(self):
        self.env.reset(seed=self.recording.seed)
        return self.env.unwrapped.sim

    def _check(self, sim, what: str) -> None:
        if not np.array_equal(sim.data.qpos, self.recording.final_qpos):
            raise ValueError(f"the {what} left the recorded episode")

    def closed_loop_s(self, check: bool = True) -> float:
        """Wall seconds of the episode through the env (reset excluded)."""
        sim, env, action = self._reset(), self.env, self._action
        t0 = time.perf_counter()
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        seconds = time.perf_counter() - t0
        if check:
            self._check(sim, "closed loop")
        return seconds

    def replay_s(self, check: bool = True) -> float:
        """Wall seconds of the open-loop replay: the recorded controls fed to ``mj_step``."""
        sim = self._reset()
        m, d, nsub, step = sim.model, sim.data, sim.nsub, mujoco.mj_step
        t0 = time.perf_counter()
        if self.recording.xfrc is None:
            for c in self._ctrl:
                d.ctrl[:] = c
                step(m, d, nstep=nsub)
        else:  # the pushes too, as the closed loop applied them
            pushed = d.xfrc_applied[sim.sensors.trunk]
            for c, f in zip(self._ctrl, self.recording.xfrc, strict=True):
                d.ctrl[:] = c
                pushed[:] = f
                step(m, d, nstep=nsub)
        seconds = time.perf_counter() - t0
        if check:
            self._check(sim, "open-loop replay")
        return seconds

    def split(self) -> dict[str, float]:
        """The episode in the closed loop, each control step timed in its parts: mean
        microseconds of ``controller_us`` (act), ``physics_us`` (advance), ``readout_us``
        (sense) and ``task_us`` (the task's score and event check), :data:`SPLIT_KEYS`."""
        sim = self._reset()
        task = self.env.unwrapped.task
        sim.set_params(gait_of(self._action, sim.params))
        clock = time.perf_counter
        totals = np.zeros(4)
        for _ in range(self.recording.control_steps):
            t0 = clock()
            sim.act()
            t1 = clock()
            sim.advance()
            t2 = clock()
            sim.sense()
            t3 = clock()
            task.on_control_step(sim)
            t4 = clock()
            totals += (t1 - t0, t2 - t1, t3 - t2, t4 - t3)
        us = 1e6 * totals / self.recording.control_steps
        return dict(zip(SPLIT_KEYS, us.tolist(), strict=True))

    def loop_us(self) -> float | None:
        """Microseconds per control step of the compiled episode loop with the physics taken
        out (:data:`hunter_env.compiled.native.NO_PHYSICS` in place of ``mj_step``, the state
        frozen at the reset): the controller, the read-out and the task together, as the env runs
        them (:func:`hunter_env.loop.run_episode_steps`); None where the loop cannot run
        (MuJoCo's C library not found: the env runs its steps in Python)."""
        if native.NO_PHYSICS is None:
            return None
        sim = self._reset()
        task = self.env.unwrapped.task
        sim.set_params(gait_of(self._action, sim.params))
        steps = self.recording.control_steps
        args = loop.loop_arguments(sim, task, steps, native.NO_PHYSICS, loop.NO_SUMMARY)
        t0 = time.perf_counter()
        steps, _, _ = loop.run_episode_steps(*args)
        return 1e6 * (time.perf_counter() - t0) / steps

    def close(self) -> None:
        self.env.close()


def replay_rate(recording: Recording, seconds: float) -> float:
    """Physics steps per wall second of the open-loop replay, repeated for at least
    ``seconds`` (the first replay checked against the recording)."""
    workload = Workload(recording)
    passes, wall = 0, 0.0
    while wall < seconds or passes == 0:
        wall += workload.replay_s(check=passes == 0)
        passes += 1
    workload.close()
    return passes * workload.physics_steps / wall


def _replay_worker(recording: Recording, seconds: float, barrier, results) -> None:
    workload = Workload(recording)
    workload.replay_s()  # env built, the replay checked: then all start together
    barrier.wait()
    passes, wall = 0, 0.0
    while wall < seconds or passes == 0:
        wall += workload.replay_s(check=False)
        passes += 1
    results.put(passes * workload.physics_steps / wall)


def parallel_replay_rates(recording: Recording, seconds: float, processes: int = 2) -> list[float]:
    """The replay's physics steps per second in each of ``processes`` processes replaying at the
    same time (forked; they start together once each has built its env)."""
    context = multiprocessing.get_context("fork")
    barrier, results = context.Barrier(processes), context.Queue()
    workers = [
        context.Process(target=_replay_worker, args=(recording, seconds, barrier, results))
        for _ in range(processes)
    ]
    for w in workers:
        w.start()
    rates = [results.get(timeout=600) for _ in workers]
    for w in workers:
        w.join()
    return rates


_FIRST_STEPS = """
import time
from hunter_env import loop
from hunter_env.sim.simulation import HunterSim
from hunter_env.task.trot import TrotTask
times = []
for _ in range(2):
    t0 = time.perf_counter()
    sim, task = HunterSim(), TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    loop.run(sim, 1, task)  # the episode loop, which inlines the control step
    times.append(time.perf_counter() - t0)
print(times[0] - times[1])
"""


def compile_seconds(cache_dir: str) -> float:
    """In a fresh Python with the numba cache in ``cache_dir``: how much longer the first
    simulation's construction and first step of the episode loop take than the second's (the
    JIT's compilation of the controller and the loop, or their loading from the cache)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run(
        [sys.executable, "-c", _FIRST_STEPS],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        timeout=900,
    )
    return float(out.stdout.strip().splitlines()[-1])
