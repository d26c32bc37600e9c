"""Section 10 of the report, on hand-made inputs: the settings grid, what counts as trotting,
the verdicts; and ``--only convergence`` end to end (quick)."""

import json
import subprocess
import sys

import pytest

from evolve.paper import convergence as cv
from evolve.paper.jobs import Settings
from hunter_env.clock import is_whole
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT


def test_every_setting_once_and_every_physics_step_divides_its_control_period():
    for quick in (False, True):
        grid = cv.settings_grid(quick)
        assert len(grid) == len(set(grid))
        for control, physics in grid:
            assert physics <= control and is_whole(control, physics)
    full = cv.settings_grid(False)
    assert {c for c, p in full if p == cv.PHYSICS_FOR_RATES} == set(cv.CONTROL_DTS)
    assert {p for c, p in full if c == DEFAULT_CONTROL_DT} >= {
        p for p in cv.PHYSICS_DTS if is_whole(DEFAULT_CONTROL_DT, p)
    }


def test_the_full_study_runs_ten_seeds_per_setting_and_the_paper_gait_at_its_period():
    jobs = cv.convergence_jobs(Settings())
    per_label = {}
    for job in jobs:
        per_label.setdefault(job.label, []).append(job.seed)
    assert all(seeds == list(range(10)) for seeds in per_label.values())
    assert len(per_label) == len(cv.settings_grid(False)) * 2 + 3
    paper = [j for j in jobs if j.label.startswith("paper|")]
    assert {j.course for j in paper} == {"flat", "slope1", "slope2"}
    assert all(
        dict(j.gait)["period_s"] == 1.0 and dict(j.gait)["foot_height_m"] == 0.08 for j in paper
    )


@pytest.mark.parametrize(
    "course, outcome, reached, expected",
    [
        ("flat", "time", False, True),
        ("flat", "fell", False, False),
        ("slope1", "finished", True, True),
        ("slope1", "time", False, False),
    ],
)
def test_trotted_is_a_whole_upright_run_on_flat_ground_and_the_end_on_a_slope(
    course, outcome, reached, expected
):
    run = {"job": {"course": course}, "outcome": outcome, "reached_end": reached}
    assert cv.trotted(run) is expected


def test_the_verdict_needs_nine_of_ten_everywhere_and_a_yaw_spread_of_two_degrees():
    def row(course, trotted, yaw, study="rates"):
        return {"course": course, "study": study, "trotted": trotted, "runs": 10, "Y_deg": yaw}

    rows = {
        "a": row("slope1", 10, 4.0),
        "b": row("slope1", 9, 5.9),
        "c": row("slope2", 10, 3.0),
        "d": row("slope2", 8, 3.5),
        "e": row("slope1", 0, 40.0, study="paper"),  # the paper gait is not part of it
    }
    v = cv.verdicts(rows)
    assert v["slope1"] == {
        "min_reached_share": 0.9,
        "yaw_spread_deg": pytest.approx(1.9),
        "converged": True,
    }
    assert v["slope2"]["min_reached_share"] == 0.8 and not v["slope2"]["converged"]
    rows["b"]["Y_deg"] = 6.1
    assert not cv.verdicts(rows)["slope1"]["converged"]


@pytest.mark.slow
def test_only_convergence_quick_writes_both_tables_and_prints_the_verdict(tmp_path):
    out = tmp_path / "conv"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "evolve.cli",
            "reproduce",
            "--only",
            "convergence",
            "--quick",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    results = json.loads((out / "results.json").read_text())
    rows = results["convergence"]["rows"]
    assert len(rows) == len(cv.settings_grid(True)) + 1
    assert all(r["runs"] == 1 and 0 <= r["trotted"] <= 1 for r in rows.values())
    assert set(results["convergence"]["verdicts"]) == {"slope1"}
    assert "slope1: fewest reached" in run.stdout
    report = (out / "report.md").read_text()
    assert report.count("| course | control (ms) | physics (ms) |") == 2
