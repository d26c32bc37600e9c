"""Where a MuJoCo step of HUNTER goes, beside two anchors (docs/performance.md "The physics step").

    python examples/physics_profile.py [--steps N]

Three models, each stepped from Python with its controls recorded or drawn beforehand:

- HUNTER on slope 1: the default gait's episode of ``HunterSlope-v1`` replayed open loop (the
  recorded ``ctrl`` of every control step, as ``evolve bench``'s limit);
- Gymnasium's Ant-v5 model (``ant.xml``, shipped with gymnasium), seeded random controls at 0.3
  of the range held for its frame skip of 5;
- dm_control's quadruped (``suite/quadruped.xml``, the walk task's model: walls, ball, target,
  terrain and rangefinders removed as ``quadruped.make_model`` does), seeded random controls held
  2 steps; skipped unless dm_control is installed (``pip install dm_control --no-deps`` is
  enough: only its XML files are read).

For each: microseconds per ``mj_step`` (thread CPU time, the median of 3 passes, no timers),
milliseconds per simulated second, contacts, constraint rows and solver iterations per step, and
the shares of MuJoCo's own timers (``data.timer``, ``mjTIMER_*``; recorded in a separate pass with
``mjcb_time`` set, which adds its own cost, so only the shares are read from it).
"""

from __future__ import annotations

import argparse
import ctypes
import functools
import importlib.util
import statistics
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import gymnasium
import mujoco
import numba
import numpy as np
from numba import types

T = mujoco.mjtTimer
CLOCK_MONOTONIC = 1


@functools.cache
def timer_callback():
    """MuJoCo's timer callback (``mjcb_time``): a monotonic clock in microseconds, called from
    C; compiled when first asked for, not as the module is imported."""
    clock_gettime = ctypes.CDLL(None).clock_gettime
    clock_gettime.argtypes = [ctypes.c_int, ctypes.c_void_p]
    clock_gettime.restype = ctypes.c_int

    @numba.cfunc(types.float64())
    def now_us():
        ts = np.empty(2, np.int64)
        clock_gettime(CLOCK_MONOTONIC, ts.ctypes.data)
        return ts[0] * 1e6 + ts[1] * 1e-3

    return now_us


def hunter(steps: int):
    from hunter_env.interface.actions import default_action
    from hunter_env.tools import timing

    recording = timing.record_episode("HunterSlope-v1", 0, default_action())
    workload = timing.Workload(recording)
    sim = workload._reset()
    ctrls = np.repeat(recording.ctrl, sim.nsub, axis=0)[:steps]
    return "HUNTER, slope 1 (default gait, replayed)", sim.model, sim.data, ctrls


def random_controls(model, steps: int, hold: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    low, high = model.actuator_ctrlrange.T
    drawn = rng.uniform(low, high, (steps // hold + 1, model.nu))
    return np.repeat(0.3 * drawn, hold, axis=0)[:steps]


def ant(steps: int):
    path = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / "ant.xml"
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    return "Gymnasium Ant-v5 (ant.xml)", model, data, random_controls(model, steps, hold=5)


def quadruped(steps: int):
    spec = importlib.util.find_spec("dm_control")
    if spec is None:
        print("dm_control is not installed: its quadruped is skipped")
        return None
    suite = Path(next(iter(spec.submodule_search_locations))) / "suite"
    root = ET.parse(suite / "quadruped.xml").getroot()
    parents = {child: parent for parent in root.iter() for child in parent}
    for el in list(root.iter()):
        name = el.get("name", "")
        if (
            (el.tag == "geom" and (name.startswith("wall") or name == "terrain"))
            or (el.tag == "body" and name == "ball")
            or (el.tag == "site" and name == "target")
            or el.tag == "rangefinder"
        ):
            parents[el].remove(el)
    assets = {f"./common/{p.name}": p.read_bytes() for p in (suite / "common").glob("*.xml")}
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"), assets)
    data = mujoco.MjData(model)
    return "dm_control quadruped (walk)", model, data, random_controls(model, steps, hold=2)


def profile(name, model, data, ctrls) -> dict:
    start = mujoco.MjData(model)
    mujoco.mj_copyData(start, model, data)
    passes = []
    for _ in range(3):
        mujoco.mj_copyData(data, model, start)
        t0 = time.thread_time()
        for c in ctrls:
            data.ctrl[:] = c
            mujoco.mj_step(model, data)
        passes.append((time.thread_time() - t0) / len(ctrls) * 1e6)
    mujoco.mj_copyData(data, model, start)
    mujoco.set_mjcb_time(timer_callback().ctypes)
    counts = np.zeros(3)
    try:
        for c in ctrls:
            data.ctrl[:] = c
            mujoco.mj_step(model, data)
            counts += (data.ncon, data.nefc, data.solver_niter[0])
    finally:
        mujoco.set_mjcb_time(None)
    total = data.timer[T.mjTIMER_STEP].duration

    def share(*timers):
        return 100.0 * sum(data.timer[t].duration for t in timers) / total

    us = statistics.median(passes)
    position, constraint = share(T.mjTIMER_POSITION), share(T.mjTIMER_CONSTRAINT)
    return {
        "model": name,
        "timestep_ms": model.opt.timestep * 1e3,
        "bodies/dofs/geoms": f"{model.nbody} / {model.nv} / {model.ngeom}",
        "us_per_step": us,
        "ms_per_simulated_s": us / model.opt.timestep / 1e3,
        "contacts/rows/iterations": " / ".join(f"{v:.1f}" for v in counts / len(ctrls)),
        "kinematics+inertia %": share(T.mjTIMER_POS_KINEMATICS, T.mjTIMER_POS_INERTIA),
        "collision %": share(T.mjTIMER_POS_COLLISION),
        "constraints made %": share(T.mjTIMER_POS_MAKE, T.mjTIMER_POS_PROJECT),
        "solver %": constraint,
        "rest %": 100.0 - position - constraint,
    }


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=10000, help="physics steps per model")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    rows = [profile(*m) for m in (hunter(args.steps), ant(args.steps), quadruped(args.steps)) if m]
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for row in rows:
        cells = [f"{v:.1f}" if isinstance(v, float) else str(v) for v in row.values()]
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
