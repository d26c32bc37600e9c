"""evolve evaluate on tiny cases: the table's numbers are those of the episodes (shares = counts /
N, mean and 5th percentile), the held-out seeds lie outside the run's tuning seeds and are the
same for every gait, the randomization is the run's or the default, the files and the JSON, bad
input exits 2 naming the file."""

from __future__ import annotations

import base64
import contextlib
import dataclasses
import importlib.util
import json
import pickle
import sys
import zipfile

import evolve_fake_env as fake
import numpy as np
import pytest
from evolve_fake_env import GAIT_QUALIFIED_ID
from evolve_testutil import fake_config, requires_real_env

from evolve import cli
from evolve.commands import evaluate
from evolve.commands.evaluate import COLUMNS, HeldOutRequest, evaluate_gaits, read_best
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config
from evolve.evaluation import scenarios
from evolve.evaluation.policy import Hold, Policy
from evolve.ga import run

FAKE = {"noise": 20.0, "goal_steps": 2, "fall_below": 40.0}
RANDOMIZE = {"friction_range": [0.5, 0.9], "reset_noise_scale": 0.01}


def make_run(tmp_path, name: str, **changes):
    changes = {"env": {"kwargs": FAKE}, **changes}
    config = validate_config(fake_config(ga={"generations": 2}, **changes))
    run_dir = tmp_path / name
    run_dir.mkdir()
    run.start(config, run_dir, progress=lambda line: None)
    return run_dir


def evaluate_json(capsys, *args) -> dict:
    assert cli.main(["evaluate", *map(str, args), "--json"]) == 0
    captured = capsys.readouterr()
    assert "episodes  elapsed" in captured.err  # progress on stderr, JSON alone on stdout
    return json.loads(captured.out)


@pytest.fixture(scope="module")
def k2_run(tmp_path_factory):
    return make_run(
        tmp_path_factory.mktemp("eval"),
        "k2",
        evaluation={"scenarios": 2, "randomize": RANDOMIZE},
    )


def test_the_command_line_makes_the_request_its_defaults_say():
    def parse(*argv):
        return cli.build_parser(argv).parse_args(argv)

    assert HeldOutRequest.from_args(parse("evaluate", "runs/r")) == HeldOutRequest()
    assert HeldOutRequest() == HeldOutRequest(
        courses=("slope1", "slope2"), episodes_per_course=50, seed=0
    )
    argv = ["evaluate", "runs/r", "--course", "slope2", "--courses", "3", "--seed", "7"]
    argv += ["--workers", "4", "--scheduler", "local", "--max-episode-steps", "9"]
    assert HeldOutRequest.from_args(parse(*argv)) == HeldOutRequest(
        ("slope2",), 3, 7, workers=4, scheduler="local", max_episode_steps=9
    )
    # one type per field, the command line's
    assert list(evaluate._REQUEST_TYPES) == [f.name for f in dataclasses.fields(HeldOutRequest)]


def test_a_request_is_frozen_and_holds_its_courses_as_a_tuple():
    request = HeldOutRequest(courses=["slope2", "slope1"])
    assert request.courses == ("slope2", "slope1") and hash(request) == hash(request)
    with pytest.raises(dataclasses.FrozenInstanceError):
        request.seed = 1


def test_a_bad_request_lists_every_wrong_field_in_the_command_lines_words():
    with pytest.raises(ConfigError) as info:
        HeldOutRequest(courses="slope1", episodes_per_course=0, seed=True, workers=1000)
    assert str(info.value) == (
        "evaluate: 4 errors\n"
        "  - courses: Input should be a valid tuple (got 'slope1')\n"
        "  - episodes_per_course: Input should be greater than or equal to 1 (got 0)\n"
        "  - seed: Input should be a valid integer (got True)\n"
        "  - workers: Input should be less than or equal to 512 (got 1000)"
    )
    with pytest.raises(ConfigError) as info:
        HeldOutRequest(backend="frob", scheduler="tcp://nowhere", max_episode_steps=0, courses=())
    assert [str(i) for i in info.value.issues] == [
        "courses: Tuple should have at least 1 item after validation, not 0 (got ())",
        "backend: unknown backend 'frob'; allowed: process, dask (got 'frob')",
        "scheduler: not a scheduler address: allowed [tcp|tls|ws|wss|ucx://]host:port (the port "
        "is required, 1-65535), e.g. tcp://10.0.0.5:8786, or null / 'local' for a LocalCluster on "
        "this machine (got 'tcp://nowhere')",
        "max_episode_steps: Input should be greater than or equal to 1 (got 0)",
    ]
    with pytest.raises(ConfigError, match="--course slope1: given 2 times; give each course once"):
        HeldOutRequest(courses=("slope1", "slope2", "slope1"))


def test_the_table_is_computed_from_the_episodes(k2_run, capsys):
    result = evaluate_json(capsys, k2_run, "--courses", 6, "--workers", 2)
    assert result["courses"] == ["slope1", "slope2"] and result["episodes_per_course"] == 6
    episodes = result["episodes"]
    assert len(episodes) == 3 * 2 * 6  # best, default, paper x 2 courses x 6 variants
    outcomes = {e["outcome"] for e in episodes}
    assert outcomes == {"reached_end", "fell"}  # the fake env's fall line splits them
    for course in ("slope1", "slope2"):
        for gait in ("best", "default", "paper"):
            rows = [e for e in episodes if e["course"] == course and e["gait"] == gait]
            s = result["summary"][course][gait]
            reached = sum(e["outcome"] == "reached_end" for e in rows)
            fell = sum(e["outcome"] == "fell" for e in rows)
            assert (s["episodes"], s["reached_end"], s["fell"]) == (6, reached, fell)
            assert s["reached_pct"] == 100.0 * reached / 6 and s["fell_pct"] == 100.0 * fell / 6
            st = sorted(e["S_t"] for e in rows)
            assert s["S_t_mean"] == pytest.approx(sum(st) / 6, rel=1e-12)
            # the 5th percentile of 6, numpy's linear rule: 0.05 * 5 = 0.25 of the way up
            assert s["S_t_p5"] == pytest.approx(st[0] + 0.25 * (st[1] - st[0]), rel=1e-12)
            assert s["max_pitch_deg"] == pytest.approx(np.mean([e["max_pitch_deg"] for e in rows]))
            assert s["slip_m_s"] == pytest.approx(
                np.mean([min(0.0, e["score"]["min_velocity_m_s"]) for e in rows])
            )
            assert [e["S_t"] for e in rows] == [e["score"]["S_t"] for e in rows]
    best = json.loads((k2_run / "best.json").read_text())
    assert result["gaits"]["best"] == best["action"]
    assert result["gaits"]["default"]["foot_height_m"] == 0.03
    assert result["gaits"]["paper"]["foot_height_m"] == 0.08


def test_held_out_seeds_are_disjoint_from_tuning_and_shared_by_the_gaits(k2_run, capsys):
    result = evaluate_json(capsys, k2_run, "--courses", 4, "--seed", 5, "--course", "slope2")
    tuning = scenarios.tuning_seeds(3, 2)
    assert result["tuning_seeds"] == sorted(tuning)
    seeds = {
        g: [e["reset_seed"] for e in result["episodes"] if e["gait"] == g]
        for g in "best default paper".split()
    }
    assert seeds["best"] == seeds["default"] == seeds["paper"] == scenarios.held_out_seeds(5, 4)
    assert all(2**32 <= s < 2**33 for s in seeds["best"]) and not set(seeds["best"]) & set(tuning)
    assert {e["course"] for e in result["episodes"]} == {"slope2"}
    # the run's randomization, and the S_t of the best reproduces on a replay of its seed
    assert (result["randomize"], result["randomize_from"]) == (RANDOMIZE, "run")
    again = evaluate_json(capsys, k2_run, "--courses", 4, "--seed", 5, "--course", "slope2")
    assert [e["S_t"] for e in again["episodes"]] == [e["S_t"] for e in result["episodes"]]


def test_files_and_the_default_randomization(tmp_path, capsys):
    run_dir = make_run(tmp_path, "k1")
    out = tmp_path / "held"
    assert cli.main(["evaluate", str(run_dir), "--courses", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "the default randomization" in text
    assert f"wrote {out / 'evaluate.json'}" in text
    result = json.loads((out / "evaluate.json").read_text())
    assert result["randomize"] == scenarios.DEFAULT_HELD_OUT_RANDOMIZE
    assert result["randomize_from"] == "default"
    assert (out / "evaluate.png").read_bytes()[:4] == b"\x89PNG"
    md = (out / "evaluate.md").read_text()
    assert "### slope1: 2 held-out variants" in md and "### slope2: 2 held-out variants" in md
    s = result["summary"]["slope1"]["default"]
    row = "| default | " + " | ".join(f"{s[k]:.{d}f}" for k, _, d in COLUMNS) + " |"
    assert row in md
    # a best.json alone (no run directory around it) evaluates the same
    alone = tmp_path / "alone"
    alone.mkdir()
    (alone / "best.json").write_text((run_dir / "best.json").read_text())
    other = evaluate_json(capsys, alone / "best.json", "--courses", 2)
    assert other["summary"] == result["summary"]
    assert (alone / "evaluate" / "evaluate.json").is_file()


def test_bad_input_exits_2_naming_the_file(tmp_path, capsys):
    assert cli.main(["evaluate", str(tmp_path)]) == 2
    assert f"{tmp_path / 'best.json'}: no such file" in capsys.readouterr().err
    damaged = tmp_path / "best.json"
    damaged.write_text('{"env": {"id": "HunterSlope-v1"}, "action": ')
    assert cli.main(["evaluate", str(damaged)]) == 2
    err = capsys.readouterr().err
    assert f"{damaged}: not a best.json of evolve, not valid JSON (truncated?)" in err
    damaged.write_text('{"env": {"id": "HunterSlope-v1"}}')
    assert cli.main(["evaluate", str(damaged)]) == 2
    assert f"{damaged}: action: required key is missing" in capsys.readouterr().err


def test_an_unknown_course_is_bad_input(k2_run, capsys):
    assert cli.main(["evaluate", str(k2_run), "--course", "slope9", "--courses", "1"]) == 2
    assert "course slope9: gym.make" in capsys.readouterr().err


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    """A one-generation run of 2 individuals on HunterSlope-v1, 2-cycle episodes."""
    config = validate_config(
        fake_config(
            env={"id": "HunterSlope-v1", "max_episode_steps": 2, "kwargs": {}},
            ga={"generations": 1, "population": 2, "tournament_size": 2, "hall_of_fame": 1},
        )
    )
    run_dir = tmp_path_factory.mktemp("real") / "real"
    run_dir.mkdir()
    run.start(config, run_dir, progress=lambda line: None)
    return run_dir


@requires_real_env
def test_real_env_tiny_held_out_test(real_run, capsys):
    run_dir = real_run
    result = evaluate_json(capsys, run_dir, "--courses", 2, "--max-episode-steps", 2)
    assert len(result["episodes"]) == 12
    assert all(e["status"] == "ok" and e["steps"] == 2 for e in result["episodes"])
    assert {e["outcome"] for e in result["episodes"]} == {"time_limit"}  # 2 cycles: no end yet
    for course, by_gait in result["summary"].items():
        for gait, s in by_gait.items():
            rows = [e for e in result["episodes"] if e["course"] == course and e["gait"] == gait]
            assert s["S_t_mean"] == pytest.approx(np.mean([e["S_t"] for e in rows]), rel=1e-12)
            assert s["max_roll_deg"] == pytest.approx(
                np.mean([e["score"]["max_roll_deg"] for e in rows]), rel=1e-12
            )
    default = [e["S_t"] for e in result["episodes"] if e["gait"] == "default"]
    assert len(set(default)) == 4  # every variant is another draw


@requires_real_env
def test_a_policy_is_judged_on_the_same_scenarios_as_the_gaits(real_run):
    from hunter_env.interface.actions import default_action  # the real env's

    run_dir = real_run
    request = HeldOutRequest(
        episodes_per_course=2, workers=2, backend="process", max_episode_steps=2
    )
    # the default gait held as a policy, in physical units and normalized (0): the default's rows
    learning = {"observation_mode": "cycle", "action_mode": "normalized"}
    policies = {
        "held": Policy(Hold(default_action())),
        "zero": Policy(Hold(np.zeros(6, dtype=np.float32)), learning, "zeros"),
    }
    result = evaluate_gaits(read_best(run_dir), request, only=("default",), policies=policies)
    rows = {g: [e for e in result["episodes"] if e["gait"] == g] for g in ("default", *policies)}
    assert len(rows["default"]) == 4
    for name in policies:
        assert [(e["course"], e["reset_seed"], e["S_t"]) for e in rows[name]] == [
            (e["course"], e["reset_seed"], e["S_t"]) for e in rows["default"]
        ]
        assert result["summary"]["slope2"][name] == result["summary"]["slope2"]["default"]
    assert result["policies"]["zero"] == {"source": "zeros", "env_kwargs": learning}


@requires_real_env
def test_an_sb3_model_file_is_judged_from_the_command_line(real_run, tmp_path, capsys):
    sb3 = pytest.importorskip("stable_baselines3")  # the [rl] extra; CI has no torch
    import gymnasium as gym

    learning = {"observation_mode": "cycle", "action_mode": "normalized"}
    model = sb3.PPO("MlpPolicy", gym.make("HunterFlat-v1", **learning), n_steps=8, batch_size=8)
    model.save(tmp_path / "model.zip")
    run_dir = real_run
    result = evaluate_json(
        capsys, run_dir, "--courses", 1, "--max-episode-steps", 2, "--workers", 1,
        "--policy", tmp_path / "model.zip", "--trust-policy", "--policy-env", json.dumps(learning),
    )  # fmt: skip
    rows = [e for e in result["episodes"] if e["gait"] == "policy"]
    assert [(e["course"], e["status"], e["steps"]) for e in rows] == [
        ("slope1", "ok", 2),
        ("slope2", "ok", 2),
    ]
    assert result["policies"]["policy"]["env_kwargs"] == learning


def test_a_missing_policy_file_is_bad_input(k2_run, capsys):
    assert cli.main(["evaluate", str(k2_run), "--policy", "nowhere.zip", "--courses", "1"]) == 2
    assert "nowhere.zip does not exist" in capsys.readouterr().err


class _Marker:
    """Unpickled, it creates the file ``path`` (what any code in a pickle could do instead)."""

    def __init__(self, path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def crafted_model(path, marker) -> None:
    """A zip in Stable-Baselines3's format whose ``data`` entry holds pickles (as SB3 writes its
    policy class and learning-rate schedule) that create ``marker`` when they are loaded."""
    payload = base64.b64encode(pickle.dumps(_Marker(marker))).decode()
    data = {
        "policy_class": {":type:": "<class 'abc.ABCMeta'>", ":serialized:": payload},
        "lr_schedule": {":type:": "<class 'function'>", ":serialized:": payload},
    }
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("data", json.dumps(data))
        zf.writestr("_stable_baselines3_version", "2.9.2")


def test_a_policy_file_is_code_and_is_refused_unless_trusted(k2_run, tmp_path, capsys):
    model, marker = tmp_path / "model.zip", tmp_path / "MARKER"
    crafted_model(model, marker)
    args = ["evaluate", k2_run, "--policy", model, "--courses", 1, "--out", tmp_path / "out"]
    assert cli.main([str(a) for a in args]) == 2
    assert capsys.readouterr().err == (
        f"evolve: evaluate: 1 error\n  - --policy {model}: a Stable-Baselines3 model file holds "
        "pickles, which run code as the file is loaded; evolve loads one only when told to: "
        "add --trust-policy if you made the file or trust where it came from\n"
    )
    assert not marker.exists() and not (tmp_path / "out").exists()  # nothing ran, nothing written


def test_the_crafted_policy_file_does_run_code_when_stable_baselines3_loads_it(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")  # what the test above keeps from happening
    model, marker = tmp_path / "model.zip", tmp_path / "MARKER"
    crafted_model(model, marker)
    with contextlib.suppress(Exception):  # what the pickles build is no model
        sb3.PPO.load(model, device="cpu")
    assert marker.exists()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--policy-env", "[1,2]"], "argument --policy-env: not a JSON object of env arguments, "
         "e.g. '{\"observation_mode\": \"cycle\"}' (got '[1,2]')"),
        (["--policy-env", "{x"], "argument --policy-env: not JSON: Expecting property name "
         "enclosed in double quotes: line 1 column 2 (char 1) (got '{x')"),
    ],
)  # fmt: skip
def test_policy_env_arguments_are_a_json_object(argv, message, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["evaluate", "runs/R", "--policy", "m.zip", *argv])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err == f"evolve evaluate: error: {message} (see evolve evaluate --help)\n"


def policy_refused(capsys, run_dir, tmp_path, *argv) -> str:
    """evaluate with a trusted --policy (any file: it is refused before it is read) and
    ``argv``: exits 2 before the episodes; its message."""
    model = tmp_path / "model.zip"
    model.write_bytes(b"not read")
    out = tmp_path / "out"
    args = ["evaluate", run_dir, "--policy", model, "--trust-policy", "--out", out, *argv]
    assert cli.main([str(a) for a in args]) == 2
    assert not (out / "evaluate.json").exists()
    return capsys.readouterr().err


def test_a_policy_whose_env_arguments_the_env_refuses_is_bad_input(k2_run, tmp_path, capsys):
    err = policy_refused(capsys, k2_run, tmp_path, "--policy-env", '{"frob": 1}')
    assert err.startswith(
        f"evolve: evaluate: 1 error\n  - policy 'policy' ({tmp_path / 'model.zip'}): gym.make("
        f"'{fake.QUALIFIED_ID}', ...) with its env arguments {{\"frob\": 1}} failed: TypeError: "
    )


def test_a_policy_without_stable_baselines3_is_bad_input(k2_run, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # as if it were not installed
    err = policy_refused(capsys, k2_run, tmp_path)
    assert err == (
        f"evolve: evaluate: 1 error\n  - policy 'policy' ({tmp_path / 'model.zip'}): cannot be "
        f"run: ImportError: loading {tmp_path / 'model.zip'} needs stable-baselines3: "
        "pip install -e '.[rl]'\n"
    )


def test_an_unknown_policy_algorithm_is_bad_input(k2_run, tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    err = policy_refused(capsys, k2_run, tmp_path, "--policy-algorithm", "__import__")
    assert err.endswith(
        "cannot be run: ValueError: '__import__' is not an algorithm of stable-baselines3; its "
        "algorithms: A2C, DDPG, DQN, PPO, SAC, TD3\n"
    )


def test_a_policy_whose_action_does_not_fit_the_env_is_refused_before_the_episodes(k2_run):
    request = HeldOutRequest(episodes_per_course=2, workers=1, backend="process")
    short = {"short": Policy(Hold(np.zeros(3)), source="three numbers")}
    with pytest.raises(ConfigError) as info:
        evaluate_gaits(read_best(k2_run), request, policies=short)
    assert str(info.value) == (
        "evaluate: 1 error\n  - policy 'short' (three numbers): its action has shape (3,), "
        f"{fake.QUALIFIED_ID}'s action space (6,)"
    )


def test_the_tuned_gait_runs_with_its_gait_options_the_others_with_the_envs(tmp_path, capsys):
    run_dir = make_run(
        tmp_path,
        "gait",
        env={"id": GAIT_QUALIFIED_ID, "kwargs": FAKE},
        genes={**fake_config()["genes"], "gait.period_s": {"low": 0.6, "high": 0.9}},
        fixed={**fake_config()["fixed"], "gait.beta": 9.0},
        evaluation={"scenarios": 2, "randomize": RANDOMIZE},
    )
    best = json.loads((run_dir / "best.json").read_text())
    gait = {"period_s": best["genes"]["gait.period_s"], "beta": 9.0}
    result = evaluate_json(capsys, run_dir, "--courses", 3)
    assert result["gait_options"] == {"best": gait, "default": None, "paper": None}
    # each episode's S_theta less the gait's own terms is the variant's offset, the same for all
    rows = {(e["gait"], e["course"], e["reset_seed"]): e for e in result["episodes"]}
    ran = {
        "best": {**fake.GAIT_DEFAULT, **gait},
        "default": fake.GAIT_DEFAULT,
        "paper": fake.GAIT_DEFAULT,
    }
    for course in ("slope1", "slope2"):
        for seed in scenarios.held_out_seeds(0, 3):
            offsets = {
                g: rows[g, course, seed]["score"]["S_theta"]
                - fake.fake_score(list(result["gaits"][g].values()))["S_theta"]
                - fake.gait_offset(ran[g])
                for g in ran
            }
            assert offsets["best"] == pytest.approx(offsets["default"], abs=1e-9)
            assert offsets["paper"] == pytest.approx(offsets["default"], abs=1e-9)


@pytest.mark.skipif(
    importlib.util.find_spec("distributed") is None, reason="dask.distributed is not installed"
)
def test_the_dask_backend_gives_the_same_episodes(k2_run, capsys):
    on_process = evaluate_json(capsys, k2_run, "--courses", 2, "--out", k2_run / "p")
    on_dask = evaluate_json(
        capsys, k2_run, "--courses", 2, "--backend", "dask", "--out", k2_run / "d"
    )
    assert "Dask worker process(es) in a LocalCluster" in on_dask["backend"]
    assert without_env_instance(on_dask) == without_env_instance(on_process)
    assert on_dask["summary"] == on_process["summary"]


def without_env_instance(result: dict) -> list[dict]:
    """The episodes without the fake env's ``env_instance`` (it counts a process's envs)."""
    return [
        {**e, "score": {k: v for k, v in e["score"].items() if k != "env_instance"}}
        for e in result["episodes"]
    ]
