"""evolve's tests: make this folder importable (the fake env, the helpers) and register the fake
env before any test runs."""

import sys
from pathlib import Path

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import evolve_fake_env  # noqa: E402, F401  (registers FakeHunter-v0)
import pytest  # noqa: E402
from evolve_testutil import REPO, fake_config, run_evolve, write_config  # noqa: E402

from evolve import cli  # noqa: E402


@pytest.fixture(scope="module")
def fake_run(tmp_path_factory):
    """A finished 2-generation run on the fake env (population 4), one per test module: not to
    be changed (copy it)."""
    folder = tmp_path_factory.mktemp("fake_run")
    path = write_config(folder / "c.yaml", fake_config(ga={"generations": 2, "population": 4}))
    assert cli.main(["run", str(path), "--out", str(folder / "run")]) == 0
    return folder / "run"


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory) -> Path:
    """``evolve run configs/smoke.yaml`` on the real env (the console script; its stdout in
    stdout.txt): the process backend's run that test_cli's and the Dask tests' runs must equal.
    One per session: not to be changed (copy it)."""
    out = tmp_path_factory.mktemp("smoke") / "run"
    proc = run_evolve("run", REPO / "configs" / "smoke.yaml", "--out", out)
    assert proc.returncode == 0, proc.stderr
    (out / "stdout.txt").write_text(proc.stdout)
    return out
