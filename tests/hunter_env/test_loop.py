"""The compiled episode loop (hunter_env/loop.py ``run_episode_steps``): the same episode as
the Python loop, bit for bit, for every way an episode ends; the Python loop wherever the compiled
one cannot serve (other listeners, no C step)."""

import math
import sys
import threading
import time

import numpy as np
import pytest

from hunter_env import loop
from hunter_env.compiled import native
from hunter_env.control.gait import GaitParams
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.trot import FELL, REACHED_END, UNSTABLE, TrotTask

pytestmark = pytest.mark.skipif(
    native.MJ_STEP is None and not sys.platform.startswith("linux"),
    reason="no libmujoco of the bindings' release found beside them",
)


def test_the_c_step_is_found_where_the_wheels_ship_it():
    # the Linux wheels ship libmujoco.so.X beside the bindings: losing it (a renamed file) would
    # silently send every episode through the Python loop
    assert native.MJ_STEP is not None and native.NO_PHYSICS is not None


def episode(compiled: bool, course="slope2", start_x=None, steps=400, poke=None, chunks=3):
    """Reset with noise, run ``chunks`` calls of ``steps`` control steps (changing the gait in
    between, as the env does), ``poke(sim)`` before the last; everything the loop touches."""
    sim = HunterSim(SimConfig(course=course))
    sim.compiled_loop = compiled
    task = TrotTask() if start_x is None else TrotTask(start_x=start_x)
    sim.add_listener(task)
    task.initialize_episode(sim, np.random.default_rng(5), 0.02)
    events = []
    for k, gait in enumerate([GaitParams(), GaitParams(stride_m=0.07), GaitParams()][:chunks]):
        sim.set_params(gait)
        if poke is not None and k == chunks - 1:
            poke(sim)
        events.append(loop.run(sim, steps, task))
        if events[-1] is not None:
            break
    d, st = sim.data, sim.controller
    return {
        "events": events,
        "time": d.time,
        "state": (d.qpos.tobytes(), d.qvel.tobytes(), d.ctrl.tobytes(), d.qacc_warmstart.tobytes()),
        "controller": (st._state.tobytes(), st._report.tobytes()),
        "readout": (sim.rpy(), sim.foot_force_n),
        "unstable": sim.unstable,
        "tracker": (task.tracker.state.tobytes(), task.tracker.ring.tobytes()),
        "score": task.breakdown(),
        "has_fallen": task.has_fallen,
    }


def both(**kwargs):
    compiled, python = episode(True, **kwargs), episode(False, **kwargs)
    assert compiled == python  # every byte of the state, every float of the score
    return compiled


def test_an_episode_that_runs_out_of_steps_is_the_python_loops_bit_for_bit():
    run = both()
    assert run["events"] == [None, None, None]
    assert run["time"] == pytest.approx(3 * 400 * 0.004)
    assert run["score"]["S_t"] > 30.0  # it trotted


def test_an_episode_that_reaches_the_goal_stops_at_the_same_step():
    course = HunterSim(SimConfig(course="flat")).course
    run = both(course="flat", start_x=course.goal_x - 0.12, steps=300)
    assert run["events"][-1] == REACHED_END and run["time"] < 2 * 300 * 0.004


def test_an_episode_that_falls_is_read_at_the_fall_in_both_loops():
    def drop(sim):  # the trunk 15 cm over the ground: below the fall height at once
        sim.data.qpos[2] = sim.course.height(float(sim.data.qpos[0])) + 0.15
        sim.forward()

    run = both(poke=drop)
    assert run["events"][-1] == FELL and run["has_fallen"]
    assert run["time"] == pytest.approx(2 * 400 * 0.004 + 0.004)  # the first step of the third


def test_a_diverged_state_ends_the_episode_as_unstable_in_both_loops():
    def diverge(sim):
        sim.data.qvel[2] = math.nan

    run = both(poke=diverge)
    assert run["events"][-1] == UNSTABLE and run["unstable"]


def test_another_listener_runs_the_steps_in_python_with_the_same_result():
    class Clock:
        def __init__(self):
            self.times = []

        def on_control_step(self, sim):
            self.times.append(sim.data.time)

    sim = HunterSim(SimConfig(course="slope1"))
    task, clock = TrotTask(), Clock()
    sim.add_listener(task)
    sim.add_listener(clock)
    task.initialize_episode(sim, np.random.default_rng(5), 0.02)
    loop.run(sim, 250, task)
    assert len(clock.times) == 250  # the listener saw every step: the Python loop ran
    alone = HunterSim(SimConfig(course="slope1"))
    other = TrotTask()
    alone.add_listener(other)
    other.initialize_episode(alone, np.random.default_rng(5), 0.02)
    loop.run(alone, 250, other)
    assert alone.data.qpos.tobytes() == sim.data.qpos.tobytes()
    assert other.breakdown() == task.breakdown()


def test_a_loop_clock_that_is_not_mujocos_is_refused(monkeypatch):
    # the loop counts data.time itself (timestep per mj_step) to feed the tracker; should a
    # MuJoCo release advance it otherwise, the run must stop rather than score on a wrong clock
    real = loop.run_episode_steps

    def drifting(*args):
        steps, code, t_s = real(*args)
        return steps, code, t_s + 1e-12

    sim = HunterSim(SimConfig(course="flat"))
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    assert loop.run(sim, 10, task) is None and sim.data.time == pytest.approx(0.04)
    monkeypatch.setattr(loop, "run_episode_steps", drifting)
    with pytest.raises(RuntimeError, match="counted time .* MuJoCo 0.08"):
        loop.run(sim, 10, task)


def test_the_loop_allocates_nothing_per_step():
    from numba.core.runtime import _nrt_python, rtsys

    sim = HunterSim(SimConfig(course="slope1"))
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    loop.run(sim, 5, task)  # compiled (or loaded) before counting

    def allocations(steps):
        _nrt_python.memsys_enable_stats()
        try:
            before = rtsys.get_allocation_stats().alloc
            assert loop.run(sim, steps, task) is None
            return rtsys.get_allocation_stats().alloc - before
        finally:
            _nrt_python.memsys_disable_stats()

    assert allocations(500) == allocations(5)  # what a call costs, not a step


def attached(course="slope1", task=None):
    sim = HunterSim(SimConfig(course=course))
    task = task or TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim, np.random.default_rng(5), 0.02)
    return sim, task


def test_a_subclass_that_overrides_the_sample_gets_every_step_in_python():
    class Counting(TrotTask):
        def __init__(self):
            super().__init__()
            self.samples = 0

        def on_control_step(self, sim):
            self.samples += 1
            super().on_control_step(sim)

    sim, task = attached(task=Counting())
    assert not loop.compiles(task) and loop.compiles(TrotTask())
    loop.run(sim, 100, task)
    assert task.samples == 100


def test_no_steps_and_fractional_steps_behave_as_in_python():
    for compiled in (True, False):
        sim, task = attached()
        sim.compiled_loop = compiled
        task.last_event = FELL  # what a finished episode leaves
        assert loop.run(sim, 0, task) is None and task.last_event == FELL
        with pytest.raises(TypeError):
            loop.run(sim, 2.7, task)


def test_the_loop_lets_other_threads_run():
    # one call runs a whole env step: holding the GIL through it would stall the process's
    # other threads (Dask's, a progress meter) for as long
    sim, task = attached()
    loop.run(sim, 5, task)  # compiled (or loaded) first: numba's compiler lets threads run
    ticks, stop = [], threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        time.sleep(0.01)
        start = time.perf_counter()
        loop.run(sim, 3000, task)
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    assert len(during) >= 10, (len(during), end - start)


def learning_episode(compiled: bool, monkeypatch=None):
    import gymnasium as gym

    HunterSim.compiled_loop = compiled
    try:
        env = gym.make(
            "HunterSlope-v1",
            observation_mode="cycle",
            action_mode="normalized",
            reward_mode="progress",
        )
        obs, _ = env.reset(seed=3)
        rng = np.random.default_rng(3)
        out, done = [obs.tobytes()], False
        while not done and len(out) < 12:
            obs, reward, terminated, truncated, info = env.step(
                rng.uniform(-0.3, 0.3, 6).astype(np.float32)
            )
            out.append((obs.tobytes(), reward, sorted(info.items())))
            done = terminated or truncated
        env.close()
        return out
    finally:
        HunterSim.compiled_loop = native.MJ_STEP is not None


def test_the_learning_modes_cycle_summary_rides_in_the_loop_bit_for_bit(monkeypatch):
    calls = []
    real = loop.run_compiled

    def counted(sim, task, n, summary):
        calls.append(summary is not loop.NO_SUMMARY)
        return real(sim, task, n, summary)

    monkeypatch.setattr(loop, "run_compiled", counted)
    compiled = learning_episode(True)
    assert calls and all(calls)  # every env step in the loop, the summary with it
    calls.clear()
    assert learning_episode(False) == compiled and not calls  # the Python loop: the same bytes
