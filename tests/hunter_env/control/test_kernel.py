"""The compiled control step and episode loop: the same episode as plain Python
(NUMBA_DISABLE_JIT=1), no allocation inside the step, the parameter layout, and where the
compiled code is cached."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest
from numba.core.runtime import _nrt_python, rtsys

from hunter_env import loop
from hunter_env.compiled import jit
from hunter_env.control import kernel as kn
from hunter_env.control.gait import GaitParams
from hunter_env.sim.sensors import trunk_readout
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.trot import TrotTask

PACKAGE = Path(jit.__file__).resolve().parents[1]

# a short noisy trot on slope 2 with a non-default gait, ending in JSON on stdout
EPISODE = """
import json, numpy as np
from hunter_env import loop
from hunter_env.control.gait import GaitParams
from hunter_env.compiled.jit import jit_disabled
from hunter_env.sim.sensors import trunk_readout
from hunter_env.sim.simulation import HunterSim, SimConfig
from hunter_env.task.trot import TrotTask
sim = HunterSim(SimConfig(course="slope2"), GaitParams(foot_height_m=0.05, mass_kg=12.0))
task = TrotTask()
sim.add_listener(task)  # the only listener: the steps run in the episode loop (loop.py)
task.initialize_episode(sim, np.random.default_rng(7), 0.02)
for gait in (GaitParams(foot_height_m=0.05, mass_kg=12.0), GaitParams(stride_m=0.07)):
    sim.set_params(gait)
    loop.run(sim, 150, task)
st = sim.controller.state
print(json.dumps({"jit_disabled": jit_disabled(), "score": task.breakdown(),
    "time": sim.data.time, "qpos": sim.data.qpos.tolist(),
    "ctrl": sim.data.ctrl.tolist(), "rpy": sim.rpy(), "force": sim.foot_force_n,
    "feet": st.feet_xyz, "stiffness": st.stiffness_n_per_m, "p": st.p_m, "stage": st.stage}))
"""


def run_python(code: str, **env: str) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    environ.update(env)
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environ, timeout=600
    )


def test_the_plain_python_path_gives_the_same_episode_bit_for_bit():
    compiled = run_python(EPISODE)
    python = run_python(EPISODE, NUMBA_DISABLE_JIT="1")
    assert compiled.returncode == 0, compiled.stderr
    assert python.returncode == 0, python.stderr
    a, b = json.loads(compiled.stdout), json.loads(python.stdout)
    assert (a.pop("jit_disabled"), b.pop("jit_disabled")) == (False, True)
    assert a == b  # every float, exactly
    assert a["stage"] != 0 or a["p"] != 0.0 or max(a["force"]) > 10.0  # the trot did something


def test_the_control_step_allocates_nothing_and_compiles_once():
    sim = HunterSim(SimConfig(course="slope1"))
    task = TrotTask()
    sim.add_listener(task)
    task.initialize_episode(sim)
    loop.run(sim, 300, task)
    signatures = (len(kn.control_step.signatures), len(trunk_readout.signatures))
    c = sim.controller
    args = (
        c._prm,
        c._state,
        c._report,
        0.01,
        -0.02,
        0.03,
        np.full(4, 60.0),
        np.zeros(12),
        0.1,
        0.02,
    )
    many_steps(1, *args)  # compiled before counting
    _nrt_python.memsys_enable_stats()
    try:
        before = rtsys.get_allocation_stats()
        many_steps(500, *args)
        after = rtsys.get_allocation_stats()
    finally:
        _nrt_python.memsys_disable_stats()
    # argument passing aside (counted once for the loop), 500 steps allocate nothing
    assert after.alloc - before.alloc <= len(args)
    sim.set_params(GaitParams(stride_m=0.07))  # a new gait: re-packed, not re-compiled
    loop.run(sim, 100, task)
    assert (len(kn.control_step.signatures), len(trunk_readout.signatures)) == signatures


@numba.njit
def many_steps(n, prm, state, report, roll, pitch, yaw, force, q, rate, vy):
    for _ in range(n):
        kn.control_step(prm, state, report, roll, pitch, yaw, force, q, rate, vy)


def test_the_layouts_cover_their_arrays_once():
    def blocks(prefix, sizes):
        names = [n for n in dir(kn) if n.startswith(prefix) and not n.startswith("N_")]
        cover = np.zeros(max(getattr(kn, n) + sizes.get(n, 1) for n in names), dtype=int)
        for n in names:
            cover[getattr(kn, n) : getattr(kn, n) + sizes.get(n, 1)] += 1
        return cover

    legs = ("P_HIP_X", "P_FOOT_Y_HIP", "P_FOOT_Y", "P_SIDE", "P_END", "P_PHASE")
    params = blocks("P_", dict.fromkeys(legs, 4))
    assert len(params) == kn.N_PARAMS and np.all(params == 1)
    per_leg = (
        "R_STIFFNESS", "R_OFFSET", "R_SWING", "R_FEET_X", "R_FEET_Y", "R_FEET_Z", "R_LEVEL_DZ"
    )  # fmt: skip
    report = blocks("R_", dict.fromkeys((*per_leg, "R_FORCE"), 4))
    assert len(report) == kn.N_REPORT and np.all(report == 1)
    state = blocks(
        "S_",
        {"S_SLOPE": 4, "S_ADMITTANCE": 16, "S_CENTER_X": 4, "S_CENTER_Z": 4, "S_LOAD": 4}
        | dict.fromkeys(("S_DY", "S_DY_LIFT", "S_SWUNG"), 4),
    )
    assert len(state) == kn.N_STATE and np.all(state == 1)


def test_the_packed_parameters_are_the_gaits():
    sim = HunterSim(SimConfig(course="flat"))
    prm = sim.controller._prm
    gait = GaitParams(stride_m=0.07, mass_kg=12.0, damping_n_s_per_m=300.0, load_blend=0.0)
    sim.set_params(gait)
    assert (prm[kn.P_STRIDE], prm[kn.P_MASS], prm[kn.P_B_FIXED]) == (0.07, 12.0, 300.0)
    assert prm[kn.P_HAS_B_FIXED] == 1.0 and prm[kn.P_BLEND_RAD] == 0.0
    assert prm[kn.P_HALF_WEIGHT] == 0.5 * sim.total_mass * 9.81
    sim.control_step()
    assert prm[kn.P_DT] == sim.config.control_dt
    dt = sim.config.control_dt  # the recognizer's first-order filter, tau 0.5 s
    assert prm[kn.P_LOW_PASS] == pytest.approx(dt / (0.5 + dt), rel=1e-15)


# -- the cache ------------------------------------------------------------------------------------
CACHE_PROBE = """
from hunter_env.compiled import jit
from hunter_env.control import trajectory as tr
assert tr.center_shift_x(0.134, 4.0) == 0.0335
print(jit.CACHE_DIR)
"""


def index_files(directory: Path) -> list[Path]:
    return list(directory.rglob("*.nbi"))


def test_the_cache_goes_to_the_user_cache_dir_by_default(tmp_path):
    before = set(index_files(PACKAGE))
    proc = run_python(CACHE_PROBE, XDG_CACHE_HOME=str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    cache = Path(proc.stdout.strip())
    assert cache.parent == tmp_path / "hunter_env" / "numba"
    assert cache.name == jit.sources_digest() and index_files(cache)
    assert set(index_files(PACKAGE)) == before  # nothing written into the package


def test_numba_cache_dir_is_respected(tmp_path):
    proc = run_python(CACHE_PROBE, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    assert proc.returncode == 0, proc.stderr
    assert Path(proc.stdout.strip()) == tmp_path / "numba" / jit.sources_digest()
    assert index_files(tmp_path / "numba")


@pytest.mark.parametrize(
    "edited", ["control/trajectory.py", "task/trot.py", "world/ground.py", "loop.py"]
)
def test_the_cache_key_follows_every_source_of_the_package(tmp_path, edited):
    # compiled functions live in control/ and beside it (the read-out, course look-ups, the
    # score tracker, the episode loop): an edit of any of them must start a fresh cache
    copy = tmp_path / "hunter_env"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert jit.sources_digest(copy) == jit.sources_digest()
    assert (copy / edited).is_file()  # a source that exists, edited
    with open(copy / edited, "a") as f:
        f.write("\n# an edit\n")
    assert jit.sources_digest(copy) != jit.sources_digest()


# an env made and stepped (every compiled function of an episode loaded or compiled)
STEP = """
import gymnasium as gym
import hunter_env
from hunter_env.compiled import jit
env = gym.make("HunterSlope-v1")
env.reset(seed=0)
env.step(env.action_space.sample())
print(jit.CACHE_DIR)
"""


def test_a_damaged_cache_is_compiled_again_with_one_warning(tmp_path):
    filled = run_python(STEP)  # the user's cache, filled if it was not
    assert filled.returncode == 0, filled.stderr
    copy = tmp_path / "numba" / jit.sources_digest()
    shutil.copytree(filled.stdout.strip(), copy)
    damaged = sorted(copy.rglob("*.nbc")) + sorted(copy.rglob("*.nbi"))
    assert len(damaged) > 20
    rng = np.random.default_rng(0)
    for i, path in enumerate(damaged):  # every other file cut to 7 bytes, the rest garbled
        size = path.stat().st_size
        path.write_bytes(path.read_bytes()[:7] if i % 2 else rng.bytes(size))
    repaired = run_python(STEP, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    assert repaired.returncode == 0, repaired.stderr
    assert repaired.stderr.count("DamagedCacheWarning") == 1
    assert f"the compiled-code cache {copy} holds damaged files" in repaired.stderr
    again = run_python(STEP, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    assert again.returncode == 0 and "Damaged" not in again.stderr  # the entries were rewritten


def test_a_cache_dir_that_cannot_be_used_compiles_in_memory_not_into_the_package(tmp_path):
    in_the_way = tmp_path / "numba"
    in_the_way.write_text("a file where the cache directory would be")
    before = set(index_files(PACKAGE))
    proc = run_python(CACHE_PROBE, NUMBA_CACHE_DIR=str(in_the_way))
    assert proc.returncode == 0, proc.stderr
    assert set(index_files(PACKAGE)) == before  # numba's fallback, the package's __pycache__
