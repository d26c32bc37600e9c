"""evolve reproduce --quick (the quick_report of conftest.py): every table and figure is written,
results.json is all finite."""

import json
import math
import re
import subprocess
import sys

import pytest
from evolve_testutil import numbers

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
