"""evolve reproduce --quick (the quick_report of conftest.py): every table and figure is written,
results.json is all finite."""

import json
import math
import re
import subprocess
import sys

import pytest
from evolve_testutil import numbers

from evolve import cli

EXPERIMENTS = (
    "yaw",
    "impedance",
    "ablation",
    "table2",
    "fig10",
    "slope2",
    "deviations",
    "weights",
    "heldout",
    "convergence",
)


@pytest.mark.slow
def test_every_figure_of_the_report_is_written(quick_report):
    out, _ = quick_report
    report = (out / "report.md").read_text()
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", report)
    assert len(figures) >= 9
    for name in figures:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
    # every table has a header row, a rule and at least one row
    tables = re.findall(r"^\|.*\|\n\|(?:---\|)+\n(?:\|.*\|\n)+", report, flags=re.M)
    assert len(tables) >= 12


@pytest.mark.slow
def test_results_hold_finite_numbers_for_every_experiment(quick_report):
    out, stdout = quick_report
    results = json.loads((out / "results.json").read_text())
    for key in EXPERIMENTS:
        values = numbers(results[key])
        assert len(values) >= 3, key
        assert all(math.isfinite(v) for v in values), key
    claims = results["claims"]
    assert len(claims) == 12
    assert {c["verdict"] for c in claims} <= {"reproduced", "partly", "not reproduced"}
    for c in claims:  # every verdict is printed, and every claim carries its numbers
        assert c["verdict"] in stdout and re.search(r"\d", c["numbers"])
    assert results["meta"]["quick"] is True and results["meta"]["wall_s"] > 0


def test_reproduce_refuses_a_non_empty_output_directory(tmp_path):
    (tmp_path / "x").write_text("keep me")
    run = subprocess.run(
        [sys.executable, "-m", "evolve.cli", "reproduce", "--quick", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 2 and "not empty" in run.stderr
    assert (tmp_path / "x").read_text() == "keep me"


def test_only_yaw_takes_yaw_run_and_refuses_the_other_runs(tmp_path, capsys):
    argv = ["reproduce", "--only", "yaw", "--out", str(tmp_path / "a")]
    assert cli.main([*argv, "--impedance-run", str(tmp_path)]) == 2
    assert "--impedance-run and --robust-run belong to the full report" in capsys.readouterr().err
    # --yaw-run must be a finished run: refused before anything is simulated
    assert cli.main([*argv, "--yaw-run", str(tmp_path)]) == 2
    assert "no best.json" in capsys.readouterr().err


@pytest.mark.slow
def test_only_yaw_quick_runs_the_search_and_judges_figs_4_5(tmp_path):
    out = tmp_path / "yaw"
    run = subprocess.run(
        [sys.executable, "-m", "evolve.cli", "reproduce", "--only", "yaw", "--quick"]
        + ["--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((out / "results.json").read_text())
    assert [c["claim"][:5] for c in results["claims"]] == ["Fig 4", "Fig 5"]
    assert results["yaw"]["tuned_under"] == {"variable_impedance": False}
    assert set(results["yaw"]["settings"]) == {
        "untuned, Sec II conditions",
        "GA-tuned, Sec II conditions",
        "untuned, all controls",
        "GA-tuned, all controls",
    }
    assert (out / "ga-yaw" / "best.json").is_file() and (out / "fig4_5_yaw.png").is_file()
    assert results["meta"]["only"] == "yaw" and results["meta"]["seeds"] == [0]
    assert all(c["verdict"] in run.stdout for c in results["claims"])
