"""evolve bench: the JSON has exactly the documented keys, all finite (no timing thresholds but
the ones no load can break)."""

import json
import math
import subprocess
import sys

import pytest

from evolve.commands.bench import KEYS


@pytest.mark.slow
def test_bench_json_has_the_keys_and_finite_values():
    out = subprocess.run(
        [sys.executable, "-m", "evolve.cli", "bench", "--json", "--seconds", "0.6", "--evals", "2"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert set(result) == {*KEYS, "versions", "cpu"}
    for key in KEYS:
        assert isinstance(result[key], float) and math.isfinite(result[key]) and result[key] > 0
    assert result["speedup"] == pytest.approx(result["evals_per_s_2"] / result["evals_per_s_1"])
    assert result["parallel_efficiency"] == pytest.approx(
        result["speedup"] / result["parallel_limit"]
    )
    # the open-loop replay is MuJoCo alone: the closed loop cannot be much faster than it
    assert result["limit_ratio"] < 1.5
    # an empty cache compiles, a filled one only loads
    assert result["compile_s"] > result["compile_warm_s"]
    assert {"python", "mujoco", "gymnasium", "deap"} <= set(result["versions"])


def test_bench_rejects_bad_arguments():
    for args in (["--seconds", "0"], ["--evals", "1"]):
        out = subprocess.run(
            [sys.executable, "-m", "evolve.cli", "bench", *args],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert out.returncode == 2 and "must be" in out.stderr
