"""evolve bench: the JSON has exactly the documented keys, all finite, each ratio with its spread,
and no parallel efficiency where it cannot be measured (no timing thresholds but the ones no load
can break)."""

import json
import math
import subprocess
import sys

import pytest

from evolve import cli
from evolve.commands import bench
from evolve.commands.bench import (
    KEYS,
    MAX_EVALS,
    MAX_ROUNDS,
    MAX_SECONDS,
    RATIOS,
    efficiency,
    format_result,
    measurements,
)
from hunter_env.tools import timing


@pytest.mark.slow
def test_bench_json_has_the_keys_and_finite_values():
    # one round (how rounds make each ratio's samples: the next test, on hand-made figures)
    argv = ["bench", "--json", "--seconds", "0.2", "--evals", "2", "--rounds", "1"]
    out = subprocess.run(
        [sys.executable, "-m", "evolve.cli", *argv],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    n = measurements(1)
    assert f"bench: {n}/{n} measurements  elapsed" in out.stderr  # the progress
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
        assert spread["n"] >= 1
    # the open-loop replay is MuJoCo alone: the closed loop cannot be much faster than it
    assert result["limit_ratio"] < 1.5
    # an empty cache compiles, a filled one only loads
    assert result["compile_s"] > result["compile_warm_s"]
    assert {"python", "mujoco", "gymnasium", "deap"} <= set(result["versions"])


class FakeWorkload:
    """A recorded episode's workload whose timings are given, not measured."""

    physics_steps = 1000

    def __init__(self, recording) -> None:
        pass

    def split(self) -> dict[str, float]:
        return dict.fromkeys(timing.SPLIT_KEYS, 5.0)

    def loop_us(self) -> float:
        return 7.0

    def close(self) -> None:
        pass


def test_each_ratio_is_the_median_of_its_rounds_and_its_spread_their_range(monkeypatch):
    """run_bench on hand-made figures, one value per round: the figures, their ratios, the
    spread of the ratios, and the progress of every measurement."""
    raw = iter([100.0, 400.0, 200.0])  # per round; env 50 steps/s: ratios 0.5, 0.125, 0.25
    limits = iter([1.9, 1.2, 2.0])  # the second round's second core was busy
    evals = iter([(10.0, 1.0), (16.0, 2.0), (10.0, 1.0), (19.0, 2.0), (10.0, 1.0), (18.0, 2.0)])
    seconds = []
    monkeypatch.setattr(timing, "record_episode", lambda *args, **kwargs: None)
    monkeypatch.setattr(timing, "Workload", FakeWorkload)
    monkeypatch.setattr(bench, "raw_steps_per_s", lambda s: seconds.append(s) or next(raw))
    monkeypatch.setattr(bench, "env_rates", lambda s: (50.0, 2.0))
    monkeypatch.setattr(bench, "limit_rates", lambda w, s: (60.0, [0.8, 0.9, 1.0]))
    monkeypatch.setattr(bench, "bench_genes", lambda n: (None, [[0.0]] * n))
    monkeypatch.setattr(bench, "evals_per_s", lambda spec, genes, workers: next(evals))
    monkeypatch.setattr(bench, "parallel_limit_once", lambda recording, s: next(limits))
    monkeypatch.setattr(bench, "compile_times", lambda: (20.0, 0.5))
    monkeypatch.setattr(bench, "scenarios_per_s", lambda spec, genes, workers: 30.0)
    shown = []
    meter = type("Meter", (), {"update": lambda self, done: shown.append(done)})()
    result = bench.run_bench(seconds=6.0, evals=4, meter=meter, rounds=3)
    assert seconds == [2.0, 2.0, 2.0]  # --seconds shared by the rounds
    assert shown == list(range(1, measurements(3) + 1))
    assert result["raw_steps_per_s"] == 200.0 and result["ratio"] == 0.25
    assert result["spread"]["ratio"] == {"median": 0.25, "min": 0.125, "max": 0.5, "n": 3}
    assert result["spread"]["limit_ratio"] == {"median": 0.9, "min": 0.8, "max": 1.0, "n": 9}
    assert result["speedup"] == 1.8 and result["spread"]["speedup"]["n"] == 3
    # the efficiency of the two rounds with a free second core only: 1.6 / 1.9, 1.8 / 2.0
    assert result["spread"]["parallel_efficiency"]["n"] == 2
    assert result["parallel_efficiency"] == pytest.approx((1.6 / 1.9 + 0.9) / 2)
    assert result["compile_s"] == 20.0 and result["loop_us"] == 7.0
    assert result["yaw_run_projected_s"] == pytest.approx(bench.YAW_EVALUATIONS / 18.0 + 2.0)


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
        (
            ["--rounds", "0"],
            "argument --rounds: Input should be greater than or equal to 1 (got '0')",
        ),
        (
            ["--rounds", str(MAX_ROUNDS + 1)],
            f"argument --rounds: Input should be less than or equal to {MAX_ROUNDS} "
            f"(got '{MAX_ROUNDS + 1}')",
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
