"""The bundled configs: found by name from any directory, listed when a name is unknown, shipped
by the package list in pyproject.toml."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from evolve_testutil import REPO, requires_real_env, run_evolve

from evolve import cli
from evolve.config import bundled
from evolve.config.errors import ConfigError

SHIPPED = sorted(p.stem for p in (REPO / "configs").glob("*.yaml"))


def test_the_bundled_names_are_the_files_of_configs():
    assert SHIPPED == ["course", "hard", "impedance", "robust", "smoke", "yaw"]
    assert bundled.names() == SHIPPED


@pytest.mark.parametrize("name", ["yaw", "yaw.yaml"])
def test_a_name_gives_the_bundled_file(name):
    path = bundled.config_path(name)
    assert path.name == "yaw.yaml"
    assert path.read_text() == (REPO / "configs" / "yaw.yaml").read_text()


def test_a_path_is_taken_as_given(tmp_path, monkeypatch):
    mine = tmp_path / "yaw.yaml"
    mine.write_text("name: mine\n")
    assert bundled.config_path(str(mine)) == mine
    monkeypatch.chdir(tmp_path)  # a file in the working directory wins over the bundled one
    assert bundled.config_path("yaw.yaml") == Path("yaw.yaml")
    missing = tmp_path / "sub" / "nope.yaml"  # reported when read ("cannot read")
    assert bundled.config_path(str(missing)) == missing


def test_an_unknown_name_lists_the_bundled_ones(capsys):
    with pytest.raises(ConfigError) as info:
        bundled.config_path("yawn")
    message = str(info.value)
    assert "did you mean 'yaw'" in message
    assert "bundled configs: course, hard, impedance, robust, smoke, yaw" in message
    assert cli.main(["run", "yawn"]) == 2
    assert "bundled configs: course, hard, impedance, robust, smoke, yaw" in capsys.readouterr().err


def test_pyproject_lists_every_package():
    """The package list is explicit (so that configs/ can ship as evolve.config.files): a package
    directory missing from it would be left out of a wheel."""
    tomllib = pytest.importorskip("tomllib")
    setuptools = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {
        ".".join(p.parent.relative_to(REPO).parts)
        for root in ("hunter_env", "evolve")
        for p in (REPO / root).rglob("__init__.py")
    }
    assert set(setuptools["packages"]) == found | {"evolve.config.files"}
    assert setuptools["package-dir"] == {"evolve.config.files": "configs"}
    assert setuptools["package-data"]["evolve.config.files"] == ["*.yaml", "*.json"]


@requires_real_env
def test_evolve_run_smoke_by_name_from_another_directory(tmp_path):
    out = tmp_path / "run"
    proc = run_evolve("run", "smoke", "--out", out, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    best = json.loads((out / "best.json").read_text())
    assert best["run"] == "smoke" and best["env"]["id"] == "HunterSlope-v1"
    assert (out / "fitness.png").is_file()
