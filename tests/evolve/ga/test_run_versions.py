"""versions.json records the code each generation range ran under: a resume appends what it runs
with, a run continued under other versions (--force) says so on stderr and in run.log, and a
versions.json that disagrees with the checkpoint stops the resume unless --force."""

from __future__ import annotations

import json
import shutil

import pytest
from evolve_testutil import fake_config

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config
from evolve.ga import run
from evolve.ga.checkpoint import checkpoint_path, prepare_resume
from evolve.records import provenance


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """A 4-generation run of the fake env stopped after generation 2 (copy it to change it)."""
    run_dir = tmp_path_factory.mktemp("versions") / "r"
    run_dir.mkdir()
    run.start(validate_config(fake_config()), run_dir, stop_after=2, progress=lambda line: None)
    return run_dir


@pytest.fixture
def run_dir(stopped, tmp_path):
    shutil.copytree(stopped, tmp_path / "r")
    return tmp_path / "r"


def versions_json(run_dir) -> dict:
    return json.loads((run_dir / "versions.json").read_text())


def resume(capsys, run_dir, *args) -> tuple[int, str]:
    code = cli.main(["resume", str(run_dir), *args])
    return code, capsys.readouterr().err


def test_each_resume_records_the_versions_it_ran_generations_under(run_dir, capsys):
    start = versions_json(run_dir)
    assert resume(capsys, run_dir) == (0, "")
    record = versions_json(run_dir)
    assert {k: v for k, v in record.items() if k != "resumed"} == start  # kept as it was
    (entry,) = record["resumed"]
    assert entry["after_generation"] == 2 and entry["changed"] == {}
    assert entry["versions"] == provenance.versions()
    assert entry["checkpoint_versions"] == provenance.result_versions()
    assert "disagreed" not in entry


def edit_mujoco(run_dir) -> str:
    path = run_dir / "versions.json"
    data = json.loads(path.read_text())
    data["mujoco"] = "9.9.9"
    path.write_text(json.dumps(data))
    return provenance.versions()["mujoco"]


def test_an_edited_versions_json_stops_the_resume_naming_what_differs(run_dir, capsys):
    real = edit_mujoco(run_dir)
    before = (run_dir / "versions.json").read_bytes()
    issue = (
        f"{run_dir / 'versions.json'}: says generations 1-2 ran under mujoco 9.9.9, but "
        f"gen-0002.json was computed with mujoco {real} (versions.json was edited, or is another "
        "run's)"
    )
    code, err = resume(capsys, run_dir)
    assert code == 2
    assert err == (
        f"evolve: resume: 1 error\n  - {issue}; restore it, or resume with --force to record both\n"
    )
    assert (run_dir / "versions.json").read_bytes() == before
    assert not checkpoint_path(run_dir, 3).exists()
    code, err = resume(capsys, run_dir, "--force")
    assert code == 0
    assert err == f"warning: {issue}; --force: it keeps what it says, beside the checkpoint's\n"
    record = versions_json(run_dir)
    assert record["mujoco"] == "9.9.9"  # what the file said stays: nothing is lost
    assert record["resumed"][0]["disagreed"] == {
        "mujoco": {"versions.json": "9.9.9", "checkpoint": real}
    }
    assert issue in (run_dir / "run.log").read_text()


def test_a_run_continued_under_other_versions_says_so_and_records_it(run_dir, capsys, monkeypatch):
    real = provenance.versions()
    monkeypatch.setattr(provenance, "versions", lambda: {**real, "deap": "0.9"})
    with pytest.raises(ConfigError, match=r"other package versions \(deap .* -> now 0\.9\)"):
        prepare_resume(run_dir)
    note = (
        f"--force: checkpoints/gen-0002.json (generations 1-2) was computed with deap "
        f"{real['deap']}; generations 3-4 are run under deap 0.9, so the run's results mix both; "
        "versions.json records which generations ran under which"
    )
    assert prepare_resume(run_dir, force=True).notes == (note,)
    code, err = resume(capsys, run_dir, "--force")
    assert (code, err) == (0, f"warning: {note}\n")
    assert f"WARNING {note}\n" in (run_dir / "run.log").read_text()
    (entry,) = versions_json(run_dir)["resumed"]
    assert entry["changed"] == {"deap": [real["deap"], "0.9"]}
    assert entry["checkpoint_versions"]["deap"] == real["deap"]
    assert entry["versions"]["deap"] == "0.9"


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("[" * 1000 + "]" * 1000, "not a versions.json of evolve: nested more than 32 levels deep"),
        ('{"resumed": 3}', "not a versions.json of evolve (an object of versions, a list resumed)"),
        ("{", "not a versions.json of evolve: Expecting property name"),
    ],
)
def test_a_damaged_versions_json_stops_the_resume(run_dir, capsys, text, problem):
    (run_dir / "versions.json").write_text(text)
    code, err = resume(capsys, run_dir)
    assert code == 2
    assert err.startswith(f"evolve: resume: 1 error\n  - {run_dir / 'versions.json'}: {problem}")


def test_a_missing_versions_json_is_written_again(run_dir, capsys):
    (run_dir / "versions.json").unlink()
    code, err = resume(capsys, run_dir)
    assert (code, err) == (0, "warning: versions.json is missing; it is written again\n")
    (entry,) = versions_json(run_dir)["resumed"]
    assert entry["after_generation"] == 2
