"""best.json as a run directory hands it to show, replay and evaluate: capped (size, nesting),
checked against its env (action components and bounds, gait options, an env id that is
registered), and never a reason to import a module it names."""

from __future__ import annotations

import json
import shutil
import sys

import pytest
from evolve_fake_env import ACTION_HIGH, ACTION_LOW, ACTION_NAMES, QUALIFIED_ID

from evolve import cli
from evolve.ga import best as best_module
from evolve.ga.best import read_best

NAMES = ", ".join(ACTION_NAMES)
STRIDE = f"[{ACTION_LOW[0]:g}, {ACTION_HIGH[0]:g}]"


def edited(fake_run, tmp_path, edit=None, text: str | None = None):
    """A copy of the run with its best.json edited (``edit(data)``) or replaced by ``text``."""
    run_dir = tmp_path / "run"
    shutil.copytree(fake_run, run_dir)
    path = run_dir / "best.json"
    if edit is not None:
        data = json.loads(path.read_text())
        edit(data)
        text = json.dumps(data)
    path.write_text(text)
    return run_dir, path


def errors(capsys, *argv) -> tuple[int, list[str]]:
    code = cli.main([str(a) for a in argv])
    return code, capsys.readouterr().err.splitlines()


def first_scenario_gait(data):
    data["scenarios"][0]["gait"] = {"period_s": 0.7}


MISFITS = {
    "an unknown gait option": (
        lambda d: d.update(gait={"zzz": 1}),
        f"gait.zzz: not a gait option of {QUALIFIED_ID} (its options: none)",
    ),
    "a scenario's gait option": (
        first_scenario_gait,
        f"scenarios.0.gait.period_s: not a gait option of {QUALIFIED_ID} (its options: none)",
    ),
    "an extra action key": (
        lambda d: d["action"].update(extra=1.0),
        f"action: unknown component(s) extra; {QUALIFIED_ID}'s action is {NAMES}",
    ),
    "a missing action key": (
        lambda d: d["action"].pop("mass_kg"),
        f"action: no component mass_kg; {QUALIFIED_ID}'s action is {NAMES}",
    ),
    "an action beyond the env's bounds": (
        lambda d: d["action"].update(stride_m=7.5),
        f"action.stride_m: 7.5 is not a number in {QUALIFIED_ID}'s bounds {STRIDE}",
    ),
    "an env without an action contract": (
        lambda d: d["env"].update(id="CartPole-v1"),
        "env.id: 'CartPole-v1': its entry point gymnasium.envs.classic_control.cartpole."
        "CartPoleEnv declares no action contract, so the genes cannot be mapped onto its action; "
        "give the env class a classmethod action_contract() returning an object with .names, "
        ".low and .high (the action's component names and bounds)",
    ),
}


@pytest.mark.parametrize("command", ["replay", "evaluate"])
@pytest.mark.parametrize("case", MISFITS)
def test_a_best_json_that_does_not_fit_its_env_is_refused_before_any_episode(
    fake_run, tmp_path, capsys, command, case
):
    edit, issue = MISFITS[case]
    run_dir, path = edited(fake_run, tmp_path, edit)
    assert errors(capsys, command, run_dir) == (
        2,
        [f"evolve: {command}: 1 error", f"  - {path}: {issue}"],
    )
    assert not (run_dir / "evaluate").exists() and not (run_dir / "body_angles.png").exists()


def test_the_action_is_read_in_the_envs_order(fake_run, tmp_path):
    run_dir, _ = edited(
        fake_run, tmp_path, lambda d: d.update(action=dict(reversed(d["action"].items())))
    )
    data, _ = read_best(run_dir, "replay")
    assert tuple(data["action"]) == ACTION_NAMES
    assert data["action"] == json.loads((fake_run / "best.json").read_text())["action"]


def test_an_env_id_naming_a_module_imports_nothing(fake_run, tmp_path, capsys, monkeypatch):
    marker = tmp_path / "imported"
    (tmp_path / "planted_module_21.py").write_text(
        f"import pathlib\npathlib.Path({str(marker)!r}).touch()\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    run_dir, path = edited(fake_run, tmp_path, lambda d: d["env"].update(id="planted_module_21:X"))
    code, err = errors(capsys, "evaluate", run_dir)
    assert code == 2
    assert err[1] == (
        f"  - {path}: env.id: 'planted_module_21:X' names the module 'planted_module_21', which "
        "evolve does not import for a file (only a module already imported may register an env "
        "named in a file); registered Hunter envs: HunterCourse-v1, HunterFlat-v1, HunterSlope-v1"
    )
    assert not marker.exists() and "planted_module_21" not in sys.modules
    # a registered env under a module not imported: refused the same (the workers would import it)
    run_dir, path = edited(
        fake_run, tmp_path / "b", lambda d: d["env"].update(id="planted_module_21:HunterSlope-v1")
    )
    assert errors(capsys, "replay", run_dir)[0] == 2 and not marker.exists()


@pytest.mark.parametrize("command", ["show", "replay", "evaluate"])
def test_deeply_nested_json_is_refused_not_a_recursion_error(fake_run, tmp_path, capsys, command):
    run_dir, path = edited(fake_run, tmp_path, text="[" * 100_000 + "]" * 100_000)
    assert errors(capsys, command, run_dir) == (
        2,
        [
            f"evolve: {command}: 1 error",
            f"  - {path}: not a best.json of evolve: nested more than 32 levels deep (a file of "
            "evolve nests less)",
        ],
    )
    # 33 levels: refused by the cap, not by the parser's recursion limit
    run_dir, path = edited(fake_run, tmp_path / "b", text='{"a":' * 33 + "1" + "}" * 33)
    assert errors(capsys, command, run_dir)[0] == 2


def test_a_best_json_over_the_size_limit_is_not_read(fake_run, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(best_module, "LIMIT_BYTES", 1000)
    path = fake_run / "best.json"
    assert errors(capsys, "show", fake_run) == (
        2,
        [
            "evolve: show: 1 error",
            f"  - {path}: not a best.json of evolve: {path.stat().st_size} bytes, more than the "
            "1000 bytes that a best.json may be; evolve does not read it",
        ],
    )
