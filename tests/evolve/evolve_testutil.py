"""Helpers for evolve's tests: the fake env, config files, running the `evolve` command.

(A uniquely named module rather than conftest.py, so that `import` finds it whatever other test
folders hold.)"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))  # evolve_fake_env, here and in spawned workers

import evolve_fake_env  # noqa: E402  (registers FakeHunter-v0)

from evolve.config.load import validate_config  # noqa: E402
from evolve.evaluation.fitness import EvalSpec, evaluate  # noqa: E402

#: a small valid config on the fake env
FAKE_CONFIG = {
    "name": "fake",
    "env": {"id": evolve_fake_env.QUALIFIED_ID, "kwargs": {}},
    "genes": {
        "stride_m": {"low": 0.065, "high": 0.085},
        "foot_height_m": {"low": 0.03, "high": 0.06},
        "initial_position_m": {"low": 0.44, "high": 0.45},
        "bending_m": {"low": 0.11, "high": 0.14},
    },
    "fixed": {"mass_kg": 18.0, "stiffness_n_per_m": 3000.0},
    "fitness": "S_t",
    "ga": {
        "generations": 4,
        "population": 8,
        "crossover_prob": 0.9,
        "mutation_prob": 0.3,
        "tournament_size": 2,
        "elitism": 1,
        "hall_of_fame": 3,
    },
    "seed": 3,
    "workers": 2,
}


def fake_config(**changes) -> dict:
    """FAKE_CONFIG with top-level keys replaced and nested ones merged (one level)."""
    out = copy.deepcopy(FAKE_CONFIG)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key].update(value)
        else:
            out[key] = value
    return out


def write_config(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def evolve_command() -> list[str]:
    """The installed console script, as a user runs it."""
    script = Path(sys.executable).parent / "evolve"
    if not script.exists():
        found = shutil.which("evolve")
        if found is None:
            pytest.skip("the evolve console script is not installed (pip install -e .)")
        script = Path(found)
    return [str(script)]


def subprocess_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(HERE), env.get("PYTHONPATH")]))
    env.setdefault("MUJOCO_GL", "egl")
    return env


def run_evolve(*args: str, timeout: float = 120, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        evolve_command() + [str(a) for a in args],
        cwd=cwd,
        env=subprocess_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def real_env_available() -> bool:
    try:
        import hunter_env.env  # noqa: F401
    except Exception:  # noqa: BLE001
        return False
    return True


requires_real_env = pytest.mark.skipif(
    not real_env_available(), reason="hunter_env.env does not import yet"
)


# -- shared by the backend tests ------------------------------------------------------------------
def spec_for(**kwargs) -> EvalSpec:
    """The evaluation spec of the fake config with these env kwargs."""
    return EvalSpec.from_config(validate_config(fake_config(env={"kwargs": kwargs})))


def without_sleep(spec: EvalSpec) -> EvalSpec:
    """``spec`` with the fake env's ``step_sleep_s`` taken out of its env and its scenarios:
    the same episodes (the sleep makes a step slow and changes nothing of it,
    test_fitness.py), without the wait."""

    def awake(kwargs):
        return {k: v for k, v in kwargs.items() if k != "step_sleep_s"}

    scenarios = tuple(replace(sc, env_kwargs=awake(sc.env_kwargs)) for sc in spec.scenarios)
    return replace(spec, env_kwargs=awake(spec.env_kwargs), scenarios=scenarios)


def reference(spec, genomes) -> list[float]:
    """Fitnesses evaluated in this process, one by one (without the fake env's sleep: a
    backend's test waits for its workers, not for this)."""
    return [evaluate(without_sleep(spec), g).fitness for g in genomes]


def process_worker_pids(backend) -> list[int]:
    """The pids of a ProcessBackend's worker processes alive now."""
    pool = backend._pool
    return sorted(w.pid for w in pool.workers if w.process.is_alive()) if pool is not None else []


def run_with_timeout(fn, timeout_s: float):
    """fn() in a thread; fails the test instead of hanging it."""
    box: dict = {}

    def target():
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(timeout_s)
    assert not thread.is_alive(), f"did not finish within {timeout_s} s (hung?)"
    if "error" in box:
        raise box["error"]
    return box["value"]


def numbers(value):
    """Every number among the leaves of a JSON value."""
    if isinstance(value, bool):
        return []
    if isinstance(value, (int, float)):
        return [value]
    if isinstance(value, dict):
        return [n for v in value.values() for n in numbers(v)]
    if isinstance(value, list):
        return [n for v in value for n in numbers(v)]
    return []


# -- checkpoints edited and re-signed ----------------------------------------------------------
def content_checksum(text: str) -> str:
    """The checksum of a checkpoint file's text by the documented rule, computed here
    independently of the writer."""
    content = json.loads(text)["content"]
    body = json.dumps(content, separators=(",", ":"), ensure_ascii=True, allow_nan=True)
    return "sha256:" + hashlib.sha256(body.encode()).hexdigest()


def forge(path: Path, edit) -> None:
    """Rewrite a checkpoint after ``edit(content)``, with a valid checksum (re-signed)."""
    data = json.loads(path.read_text())
    edit(data["content"])
    data["checksum"] = content_checksum(json.dumps(data))
    path.write_text(json.dumps(data, separators=(",", ":")))
