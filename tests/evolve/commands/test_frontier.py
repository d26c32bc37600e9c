"""evolve frontier: the gaits it accepts, its bad input (one line, exit 2, before any episode),
the same held-out episodes for every gait, results independent of the worker count, and
frontier.json in the issue's shape with the ladder's rule applied."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from evolve_testutil import REPO, requires_real_env

from evolve import cli
from evolve.commands import frontier
from evolve.config.errors import ConfigError
from evolve.config.load import load_config
from evolve.evaluation import frontier as fr
from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import ACTION_NAMES


# -- inputs: no episodes -----------------------------------------------------------------------
def test_words_are_the_default_and_paper_gaits_with_an_optional_period():
    gaits = frontier.resolve_gaits(["default", "paper@1.0", "paper"], {})
    assert [g.name for g in gaits] == ["default", "paper@1.0", "paper"]
    assert gaits[0].action == default_action().tolist() and gaits[0].options is None
    assert gaits[1].action == paper_action().tolist()
    assert gaits[1].options == {"gait": {"period_s": 1.0}}
    assert [g.name for g in frontier.resolve_gaits([], {})] == ["default", "paper"]
    balanced = frontier.word_gait("default+balance@0.9")
    assert balanced.env_kwargs == {"lateral_balance": True}
    assert balanced.options == {"gait": {"period_s": 0.9}}
    repeated = frontier.resolve_gaits(["default", "default"], {})
    assert [g.name for g in repeated] == ["default", "default#2"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--families", "slope_up,cliff"], "--families 'slope_up,cliff': give distinct names"),
        (["--families", "push,push"], "--families 'push,push': give distinct names"),
        (["default@2.0"], "gait 'default@2.0': the period after @ is 0.5-1.0 s"),
        (["paper@x"], "gait 'paper@x': the period after @ is 0.5-1.0 s"),
        (["paper+yaw"], "gait 'paper+yaw': after + only 'balance'"),
        (["--episodes", "0"], "--episodes"),
        (["--episodes", "1001"], "--episodes"),
        (["no/such/run"], "no/such/run"),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_any_episode(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    try:
        code = cli.main(["frontier", *argv, "--out", str(out)])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.startswith(("evolve: frontier: 1 error\n  - ", "evolve frontier: error: "))
    assert err.count("\n") <= 2  # the command's one error (argparse's: one line)
    assert not (out / frontier.JSON_FILE).exists()


def test_a_policy_file_is_refused_without_trust(tmp_path, capsys):
    model = tmp_path / "model.zip"
    model.write_bytes(b"PK")
    argv = ["frontier", "--policy", str(model), "--out", str(tmp_path / "o")]
    assert cli.main(argv) == 2
    assert "--trust-policy" in capsys.readouterr().err


# -- the run -----------------------------------------------------------------------------------
def ladders(result, family):
    return result["families"][family]["gaits"]


@pytest.fixture(scope="module")
def quick_runs():
    """slope_up's quick ladder (10 and 20 deg), one episode a level: the default gait twice on
    one worker, then once on two workers."""
    gaits = frontier.resolve_gaits(["default", "default"], {})
    one = frontier.FrontierRequest(families=("slope_up",), episodes=1, quick=True, workers=1)
    two = frontier.FrontierRequest(families=("slope_up",), episodes=1, quick=True, workers=2)
    return frontier.run_frontier(gaits, one), frontier.run_frontier(gaits[:1], two)


@requires_real_env
@pytest.mark.slow
def test_every_gait_meets_the_same_episodes_and_workers_do_not_matter(quick_runs):
    first, second = quick_runs
    a = ladders(first, "slope_up")
    assert a["default"] == a["default#2"]  # same reset seeds, same levels: the same episodes
    assert ladders(second, "slope_up")["default"] == a["default"]
    assert first["episodes"] == 4 and second["episodes"] == 2


@requires_real_env
@pytest.mark.slow
def test_frontier_json_has_the_issues_shape(quick_runs):
    result = quick_runs[0]
    fam = result["families"]["slope_up"]
    assert fam["unit"] == "deg" and fam["levels"] == list(fr.quick(fr.FAMILIES["slope_up"]).levels)
    lad = fam["gaits"]["default"]
    assert set(lad) >= {"n", "reached", "fell", "frontier", "wilson95"}
    for i, n in enumerate(lad["n"]):
        assert n == 1 and lad["reached"][i] + lad["fell"][i] <= n
        low, high = lad["wilson95"][i]
        assert low <= lad["reached"][i] / n <= high
    runs = zip(fam["levels"], lad["reached"], lad["n"], strict=True)
    passed = [level for level, r, n in runs if n and r == n]
    assert lad["frontier"] == (passed[-1] if passed else None)
    assert result["episodes_per_level"] == 1
    assert "[2**33, 2**34)" in result["seeds"]
    assert {"mujoco", "numpy"} <= set(result["versions"])
    json.dumps(result, allow_nan=False)  # frontier.json is strict JSON


@requires_real_env
@pytest.mark.slow
def test_the_command_writes_its_outputs(tmp_path, capsys, monkeypatch):
    calls = []
    real = frontier.run_frontier

    def recorded(gaits, request, progress=None):
        calls.append(request)
        return real(gaits, request, progress)

    monkeypatch.setattr(frontier, "run_frontier", recorded)
    out = tmp_path / "out"
    argv = ["frontier", "default", "--quick", "--families", "step", "--episodes", "1"]
    assert cli.main([*argv, "--workers", "1", "--out", str(out)]) == 0
    assert calls == [
        frontier.FrontierRequest(families=("step",), episodes=1, quick=True, workers=1)
    ]
    text = capsys.readouterr().out
    for name in ("frontier.json", "frontier.md", "frontier_step.png"):
        assert (out / name).stat().st_size > 0 and f"wrote {out / name}" in text
    result = json.loads((out / "frontier.json").read_text())
    assert list(result["families"]) == ["step"]
    assert (out / "frontier.md").read_text().startswith("Frontier: the hardest level")


def test_the_shipped_hard_best_is_a_gait_by_path_and_by_name():
    by_path = frontier.file_gait(str(REPO / "configs" / "hard_best.json"))
    by_name = frontier.file_gait("hard_best")
    assert by_name == replace(by_path, name=by_name.name)
    best = json.loads((REPO / "configs" / "hard_best.json").read_text())
    assert by_path.env_kwargs == {"lateral_balance": True}
    assert by_path.options == {"gait": best["gait"]}
    assert by_path.action == [best["action"][k] for k in ACTION_NAMES]
    assert {"mujoco", "numpy", "gymnasium", "deap"} <= set(best["versions"])


def test_the_hard_config_validates_against_the_env():
    config = load_config(REPO / "configs" / "hard.yaml", probe=True)
    assert config.fitness == "S_finish" and len(config.evaluation.variants) == 10
    assert config.evaluation.scenarios == 10 and config.env.kwargs == {"lateral_balance": True}
    assert config.ga.strategy == "cma" and config.ga.population == 16
    best = json.loads((REPO / "configs" / "hard_best.json").read_text())
    assert best["config_fingerprint"] == config.fingerprint()  # the shipped best is its run's


def test_a_scheduler_with_the_process_backend_is_refused_as_evaluate_refuses_it(tmp_path, capsys):
    argv = ["frontier", "--backend", "process", "--scheduler", "tcp://10.0.0.5:8786"]
    assert cli.main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--scheduler is an option of the dask backend, not of --backend process" in err


@pytest.mark.parametrize(
    "changes, named",
    [
        ({"episodes": 0}, "episodes: "),  # no episodes: the ladders would never climb
        ({"episodes": 1001}, "episodes: "),
        ({"seed": -1}, "seed: "),
        ({"workers": 0}, "workers: "),
        ({"backend": "mpi"}, "backend: "),
        ({"families": ("cliff",)}, "families ('cliff',): give distinct names from slope_up"),
        ({"families": ()}, "families (): give distinct names"),
        ({"families": ("push", "push")}, "families ('push', 'push'): give distinct names"),
    ],
)
def test_a_request_from_python_is_checked_as_the_command_line_is(changes, named):
    with pytest.raises(ConfigError) as info:
        frontier.FrontierRequest(**changes)
    assert len(info.value.issues) == 1 and str(info.value.issues[0]).startswith(named)
    assert frontier.FrontierRequest() == frontier.FrontierRequest(families=tuple(fr.FAMILIES))
