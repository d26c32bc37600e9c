"""evolve bench: the JSON has exactly the documented keys, all finite, each ratio with its spread,
and no parallel efficiency where it cannot be measured (no timing thresholds but the ones no load
can break)."""

import json
import math
import subprocess
import sys

import pytest

from evolve import cli
from evolve.commands.bench import (
    KEYS,
    MAX_EVALS,
    MAX_SECONDS,
    MEASUREMENTS,
    RATIOS,
    ROUNDS,
    efficiency,
    format_result,
)


@pytest.mark.slow
def test_bench_json_has_the_keys_and_finite_values():
    out = subprocess.run(
        [sys.executable, "-m", "evolve.cli", "bench", "--json", "--seconds", "0.6", "--evals", "2"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert f"bench: {MEASUREMENTS}/{MEASUREMENTS} measurements  elapsed" in out.stderr  # progress
    result = json.loads(out.stdout)
    assert set(result) == {*KEYS, "parallel_efficiency_reason", "spread", "versions", "cpu"}
    for key in KEYS:
        if key == "parallel_efficiency" and result[key] is None:  # no round had two free cores
            assert "a second core was not free" in result[f"{key}_reason"]
            assert key not in result["spread"]
            continue
        assert isinstance(result[key], float) and math.isfinite(result[key]) and result[key] > 0
    for key in RATIOS:  # every ratio from interleaved rounds, its spread around its median
        if key == "parallel_efficiency" and result[key] is None:
            continue
        spread = result["spread"][key]
        assert spread["min"] <= result[key] == spread["median"] <= spread["max"]
        assert spread["n"] >= (1 if key == "parallel_efficiency" else ROUNDS)
    # the open-loop replay is MuJoCo alone: the closed loop cannot be much faster than it
    assert result["limit_ratio"] < 1.5
    # an empty cache compiles, a filled one only loads
    assert result["compile_s"] > result["compile_warm_s"]
    assert {"python", "mujoco", "gymnasium", "deap"} <= set(result["versions"])


@pytest.mark.parametrize(
    "args, message",
    [
        (["--seconds", "0"], "argument --seconds: Input should be greater than 0 (got '0')"),
        (["--seconds", "inf"], "argument --seconds: Input should be a finite number (got 'inf')"),
        (
            ["--seconds", "1e9"],
            f"argument --seconds: Input should be less than or equal to {MAX_SECONDS:g} "
            "(got '1e9')",
        ),
        (
            ["--evals", "1"],
            "argument --evals: Input should be greater than or equal to 2 (got '1')",
        ),
        (  # the genomes would be drawn as one array of 30 GB first
            ["--evals", "1000000000"],
            f"argument --evals: Input should be less than or equal to {MAX_EVALS} "
            "(got '1000000000')",
        ),
    ],
)
def test_bench_rejects_bad_arguments_before_any_measurement(args, message, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["bench", *args])
    assert info.value.code == 2
    assert capsys.readouterr().err == f"evolve bench: error: {message} (see evolve bench --help)\n"


def test_no_parallel_efficiency_is_reported_against_a_busy_core():
    samples, reason = efficiency([1.9, 1.8, 1.95], [0.98, 1.02, 1.1])
    assert samples == [] and "1.02 times" in reason and "(< 1.5 in every round)" in reason
    samples, reason = efficiency([1.8, 1.9, 1.6], [1.9, 2.0, 1.6])
    assert reason is None and samples == pytest.approx([1.8 / 1.9, 0.95, 1.0])
    # a round whose own limit shows a busy core gives no sample, even if the others do
    samples, reason = efficiency([1.80, 1.78, 1.79], [1.95, 1.90, 1.02])
    assert reason is None and samples == pytest.approx([1.80 / 1.95, 1.78 / 1.90])


def test_the_table_says_why_a_figure_is_missing():
    result = {k: 1.0 for k in KEYS} | {"parallel_efficiency": None, "cpu": "x (2 logical CPUs)"}
    result["parallel_efficiency_reason"] = "not measurable: because"
    result["spread"] = {"ratio": {"median": 1.0, "min": 0.9, "max": 1.1, "n": 3}}
    table = format_result(result)
    assert (
        "n/a (a core was busy)" in table and "parallel efficiency not measurable: because" in table
    )
    assert "ratio 0.900-1.100 (3)" in table
