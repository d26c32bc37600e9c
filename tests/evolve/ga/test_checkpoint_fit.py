"""Checkpoints edited and re-signed (the checksum recomputed as the format defines it, so only the
meaning is wrong) are refused by resume against the run's own config, with exit 2, the file and
what is wrong, and nothing changed; a checkpoint larger than its run can write is not read."""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import pytest
from evolve_testutil import fake_config, forge

from evolve import cli
from evolve.config.load import validate_config
from evolve.ga import run
from evolve.ga.checkpoint import checkpoint_path
from evolve.ga.checkpoint_fit import size_limit
from evolve.ga.toolbox import LATER_TIMING_COLUMNS
from evolve.records.safejson import MB

GENES = "stride_m, foot_height_m, initial_position_m, bending_m"
CLOSING = (
    "has a valid checksum but does not fit the run's config.yaml (it was edited and re-signed, "
    "or belongs to another run); nothing was changed: remove it to resume from the checkpoint "
    "before it, or start again with `evolve run "
)


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """A 4-generation run of the fake env (population 8) stopped after generation 2."""
    run_dir = tmp_path_factory.mktemp("fit") / "r"
    run_dir.mkdir()
    config = validate_config(fake_config())
    run.start(config, run_dir, stop_after=2, progress=lambda line: None)
    return run_dir


def files(run_dir: Path) -> dict[str, bytes]:
    """The run's files and their bytes (not the lock resume takes)."""
    return {
        str(p.relative_to(run_dir)): p.read_bytes()
        for p in run_dir.rglob("*")
        if p.is_file() and p.name != ".lock"
    }


def each_individual(edit):
    def apply(content):
        for ind in content["population"]:
            edit(ind)

    return apply


def times_100(ind):
    ind["genes"] = [g * 100 for g in ind["genes"]]


CASES = {
    "genes x100": (each_individual(times_100), None),
    "NaN genes": (
        each_individual(lambda i: i.update(genes=[math.nan] * 4)),
        "population.0.genes.stride_m: nan is not a finite number",
    ),
    "inf genes": (
        each_individual(lambda i: i.update(genes=[math.inf] * 4)),
        "population.0.genes.stride_m: inf is not a finite number",
    ),
    "population of 1": (
        lambda c: c.update(population=c["population"][:1]),
        "population: 1 individuals; the run has 8 (ga.population)",
    ),
    "population of 34": (
        lambda c: c.update(population=(c["population"] * 5)[:34]),
        "population: 34 individuals; the run has 8 (ga.population)",
    ),
    "empty population": (
        lambda c: c.update(population=[]),
        "population: 0 individuals; the run has 8 (ga.population)",
    ),
    "zeroed random state": (
        lambda c: c["random"].update(internal=[0] * 624 + [624]),
        "random.internal: not a Mersenne Twister state (words of 32 bits, not all zero)",
    ),
    "2 genes": (
        each_individual(lambda i: i.update(genes=i["genes"][:2])),
        f"population.0.genes: 2 genes, the run has 4 ({GENES})",
    ),
    "6 genes": (
        each_individual(lambda i: i.update(genes=i["genes"] + i["genes"][:2])),
        f"population.0.genes: 6 genes, the run has 4 ({GENES})",
    ),
    "two fitness values": (
        each_individual(lambda i: i.update(fitness=[1.5, 1.5])),
        "population.0.fitness: [1.5, 1.5]; the run's fitness is 1 finite number",
    ),
    "logbook rows without the columns": (
        lambda c: c["logbook"].update(rows=[{"gen": r["gen"]} for r in c["logbook"]["rows"]]),
        "logbook.rows.0: no column evals, reused, failed, min, mean, max, std, best_stride_m, "
        "best_foot_height_m, best_initial_position_m, best_bending_m, best_reached, best_fell, "
        "wall_s, evals_per_s, simulate_s, wait_s, bookkeeping_s, checkpoint_s",
    ),
    "scenarios 5 where K is 1": (
        each_individual(
            lambda i: i["attributes"].update(scenarios=i["attributes"]["scenarios"] * 5)
        ),
        "population.0.scenarios: 5 scenario records; the run evaluates each genome on "
        "evaluation.scenarios = 1 (none for an evaluation that failed before its episodes)",
    ),
}


@pytest.mark.parametrize("case", CASES)
def test_a_resigned_checkpoint_that_does_not_fit_the_run_is_refused(
    stopped, tmp_path, capsys, case
):
    run_dir = tmp_path / "r"
    shutil.copytree(stopped, run_dir)
    edit, issue = CASES[case]
    path = checkpoint_path(run_dir, 2)
    forge(path, edit)
    if issue is None:  # the genes x100: the message gives the value found
        stride = json.loads(path.read_text())["content"]["population"][0]["genes"][0]
        issue = (
            f"population.0.genes.stride_m: {stride!r} is outside its bounds [0.065, 0.085] "
            "(genes.stride_m)"
        )
    before = files(run_dir)
    assert cli.main(["resume", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("evolve: resume: ")
    assert f"  - {path}: {issue}\n" in err
    assert f"  - {path} {CLOSING}{run_dir}/config.yaml --out NEW_DIR`\n" in err
    assert "Traceback" not in err
    assert files(run_dir) == before  # nothing written, nothing removed


def test_a_checkpoint_past_the_runs_end_is_refused_not_complete(stopped, tmp_path, capsys):
    run_dir = tmp_path / "r"
    shutil.copytree(stopped, run_dir)
    path = checkpoint_path(run_dir, 99)
    checkpoint_path(run_dir, 2).rename(path)
    forge(path, lambda c: c.update(generation=99))
    assert cli.main(["resume", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert f"  - {path}: generation: 99; the run has generations 1-4 (ga.generations)\n" in err
    assert f"  - {path}: logbook: 2 rows for 99 generations\n" in err
    assert "already complete" not in err


def test_the_size_limit_grows_with_the_run_it_is_for():
    small = validate_config(fake_config())
    large = validate_config(fake_config(ga={"generations": 40, "population": 64}))
    # 1 MB + (population x (generations + 1) + hall of fame) x (K + 1) records of 16 KB
    assert size_limit(small) == MB + (8 * 5 + 3) * 2 * 16 * 1024
    assert size_limit(large) == MB + (64 * 41 + 3) * 2 * 16 * 1024


def test_a_checkpoint_over_its_runs_size_is_skipped_unread(stopped, tmp_path, capsys):
    run_dir = tmp_path / "r"
    shutil.copytree(stopped, run_dir)
    path = checkpoint_path(run_dir, 2)
    pad = "x" * (3 * MB)
    forge(path, lambda c: c["population"][0]["attributes"].update(pad=pad))
    size = path.stat().st_size
    assert cli.main(["resume", str(run_dir)]) == 0
    err = capsys.readouterr().err
    limit = size_limit(validate_config(fake_config()))
    assert (
        f"warning: skipped checkpoints/gen-0002.json: {size / MB:.3g} MB, more than the "
        f"{limit / MB:.3g} MB that a checkpoint may be; evolve does not read it; resuming from "
        "checkpoints/gen-0001.json\n"
    ) in err


def test_an_older_evolves_checkpoint_without_the_later_timing_columns_resumes(stopped, tmp_path):
    # checkpoints written before the logbook had simulate_s, wait_s, bookkeeping_s and
    # checkpoint_s still resume: the old rows keep those cells empty, the new rows fill them
    run_dir = tmp_path / "r"
    shutil.copytree(stopped, run_dir)

    def older(content):
        book = content["logbook"]
        book["header"] = [c for c in book["header"] if c not in LATER_TIMING_COLUMNS]
        book["rows"] = [
            {k: v for k, v in row.items() if k not in LATER_TIMING_COLUMNS} for row in book["rows"]
        ]

    forge(checkpoint_path(run_dir, 2), older)
    assert cli.main(["resume", str(run_dir)]) == 0
    with open(run_dir / "logbook.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["gen"] for r in rows] == ["1", "2", "3", "4"]
    assert [r["simulate_s"] for r in rows[:2]] == ["", ""]
    assert all(float(r["simulate_s"]) > 0 for r in rows[2:])
    assert cli.main(["show", str(run_dir)]) == 0
