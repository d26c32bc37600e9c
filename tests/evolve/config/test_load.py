"""Config validation: every kind of bad config -> its error with the dotted path, exit 2, nothing
written, no worker started; YAML 1.1 traps; --set overrides; the fingerprint."""

from __future__ import annotations

import concurrent.futures.process as cf_process
import math

import pytest
from evolve_fake_env import GAIT_QUALIFIED_ID, QUALIFIED_ID
from evolve_testutil import REPO, fake_config, requires_real_env, run_evolve, write_config

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.load import load_config, validate_config
from evolve.config.overrides import collect_overrides
from evolve.config.schema import RunConfig
from evolve.config.yamlio import load_yaml


def issues_of(raw: dict, probe: bool = False) -> dict[str, str]:
    with pytest.raises(ConfigError) as info:
        validate_config(raw, "test.yaml", probe=probe)
    return {i.path: i.message for i in info.value.issues}


def test_valid_config_round_trips_through_its_resolved_yaml():
    config = validate_config(fake_config())
    again = validate_config(load_yaml(config.to_yaml()))
    assert again.resolved() == config.resolved()
    assert again.fingerprint() == config.fingerprint()
    resolved = load_yaml(config.to_yaml())  # defaults written out explicitly
    assert resolved["ga"]["gene_mutation_prob"] == 0.1 and resolved["ga"]["mutation_prob"] == 0.3
    assert resolved["ga"]["reuse_fitness"] is True and resolved["start_method"] is None


@pytest.mark.parametrize(
    ("changes", "path", "words"),
    [
        (
            {"ga": {"crossover_probb": 0.9}},
            "ga.crossover_probb",
            ["unknown key", "did you mean 'crossover_prob'", "allowed keys: generations"],
        ),
        ({"colour": "red"}, "colour", ["unknown key", "allowed keys: name, env, genes"]),
        ({"ga": {"population": "many"}}, "ga.population", ["valid integer", "'many'"]),
        ({"ga": {"population": True}}, "ga.population", ["valid integer", "(got True)"]),
        ({"ga": {"population": 8.0}}, "ga.population", ["valid integer"]),
        ({"ga": {"population": "4"}}, "ga.population", ["valid integer", "(got '4')"]),
        ({"ga": {"reuse_fitness": "yes"}}, "ga.reuse_fitness", ["valid boolean"]),
        ({"failure_fitness": 1000}, "failure_fitness", ["less than 0", "(got 1000)"]),
        ({"failure_fitness": 0.0}, "failure_fitness", ["less than 0"]),  # every score is >= 0
        ({"failure_fitness": ".nan"}, "failure_fitness", ["valid number"]),
        ({"failure_fitness": float("nan")}, "failure_fitness", ["finite number"]),
        (
            {"fixed": {"mass_kg": True, "stiffness_n_per_m": 3000.0}},
            "fixed.mass_kg",
            ["valid number"],
        ),
        ({"ga": {"crossover_prob": 1.5}}, "ga.crossover_prob", ["less than or equal to 1"]),
        ({"ga": {"mutation_prob": -0.1}}, "ga.mutation_prob", ["greater than or equal to 0"]),
        ({"ga": {"generations": 0}}, "ga.generations", ["greater than or equal to 1"]),
        ({"ga": {"elitism": 8}}, "ga", ["elitism (8) must be < population (8)"]),
        (
            {"genes": {"stride_m": {"low": 0.08, "high": 0.07}}},
            "genes.stride_m",
            ["low (0.08) must be < high (0.07)"],
        ),
        (
            {"genes": {"stride_m": {"low": 0.07}}},
            "genes.stride_m.high",
            ["required key is missing"],
        ),
        (
            {"genes": {"stride_m": {"low": 0.06, "high": 0.08}}},
            "genes.stride_m.low",
            ["outside the env's action bounds for stride_m", "[0.065, 0.085]"],
        ),
        (
            {"genes": {"stride_m": {"low": 0.07, "high": 0.09}}},
            "genes.stride_m.high",
            ["outside the env's action bounds", "[0.065, 0.085]"],
        ),
        (
            {"genes": {"strid_m": {"low": 0.07, "high": 0.08}}},
            "genes.strid_m",
            ["not an action component", "did you mean 'stride_m'", "allowed: stride_m"],
        ),
        (
            {"fixed": {"mass_kg": 18.0, "stiffness_n_per_m": 3000.0, "stride_m": 0.07}},
            "fixed.stride_m",
            ["is also a gene"],
        ),
        (
            {"fixed": {"mass_kg": 100.0, "stiffness_n_per_m": 3000.0}},
            "fixed.mass_kg",
            ["value 100 is outside", "[5, 40]"],
        ),
        ({"fitness": "S_total"}, "fitness", ["'S_t', 'S_theta', 'S_vmin', 'S_vmax' or 'S_finish'"]),
        (
            {"env": {"id": "evolve_fake_env:FakeHunterr-v0"}},
            "env.id",
            ["unknown env id", "did you mean 'FakeHunter-v0'"],
        ),
        ({"env": {"id": "no_such_module:Env-v0"}}, "env.id", ["cannot import 'no_such_module'"]),
        (
            {"env": {"kwargs": {"nosie": 1.0}}},
            "env.kwargs.nosie",
            ["not an argument of", "did you mean 'noise'"],
        ),
        ({"backend": "mpi"}, "backend", ["unknown backend 'mpi'", "allowed: process"]),
        ({"workers": 0}, "workers", ["greater than or equal to 1"]),
        ({"seed": -1}, "seed", ["greater than or equal to 0"]),
        ({"start_method": "thread"}, "start_method", ["'fork', 'spawn' or 'forkserver'"]),
        ({"name": "a b"}, "name", ["should match pattern"]),
    ],
)
def test_each_kind_of_bad_config_names_its_path_and_what_is_allowed(changes, path, words):
    issues = issues_of(fake_config(**changes))
    assert path in issues, issues
    for word in words:
        assert word in issues[path], issues[path]


def test_an_action_component_neither_gene_nor_fixed():
    raw = fake_config()
    del raw["fixed"]["stiffness_n_per_m"], raw["genes"]["bending_m"]
    issues = issues_of(raw)
    assert issues == {
        "fixed": "action components neither genes nor fixed: bending_m, "
        "stiffness_n_per_m; give each a value under fixed or bounds "
        "under genes"
    }


def test_every_error_is_listed_at_once():
    raw = fake_config(
        ga={"crossover_prob": 2.0, "typo": 1},
        genes={"stride_m": {"low": 0.0, "high": 0.08}},
        fitness="nope",
    )
    issues = issues_of(raw)
    assert set(issues) == {"ga.crossover_prob", "ga.typo", "genes.stride_m.low", "fitness"}


def test_probe_reports_a_bad_env_kwarg_value():
    issues = issues_of(fake_config(env={"kwargs": {"course": "moon"}}), probe=True)
    assert "unknown course 'moon'" in issues["env.kwargs"]
    validate_config(fake_config(env={"kwargs": {"course": "flat"}}), probe=True)  # no error


def test_yaml_12_numbers_and_strings():
    data = load_yaml(
        "a: 1e-3\nb: 1E5\nc: on\nd: 017\ne: 1:20\nf: .inf\ng: 0x1F\nh: -2.5e+2\n"
        "i: yes\nj: 2024-01-01\nk: null\nl: True\n"
    )
    assert data["a"] == 0.001 and isinstance(data["a"], float)
    assert data["b"] == 100000.0 and isinstance(data["b"], float)
    assert data["c"] == "on" and data["i"] == "yes"  # not booleans (YAML 1.1 would say True)
    assert data["d"] == 17  # not octal 15
    assert data["e"] == "1:20"  # not sexagesimal 80
    assert data["f"] == math.inf and data["g"] == 31 and data["h"] == -250.0
    assert data["j"] == "2024-01-01" and data["k"] is None and data["l"] is True


def test_yaml_traps_do_not_reach_the_ga_or_the_env_as_strings(tmp_path):
    text = (REPO / "configs" / "smoke.yaml").read_text()
    text = text.replace("crossover_prob: 0.9", "crossover_prob: 9e-1")
    text = text.replace("kwargs: {}", "kwargs: {noise: 1e-3}")
    text = text.replace("HunterSlope-v1", "evolve_fake_env:FakeHunter-v0")
    path = tmp_path / "traps.yaml"
    path.write_text(text)
    config = load_config(path)
    assert config.ga.crossover_prob == 0.9 and isinstance(config.ga.crossover_prob, float)
    assert config.env.kwargs["noise"] == 0.001 and isinstance(config.env.kwargs["noise"], float)


def test_duplicate_keys_are_an_error():
    with pytest.raises(ConfigError, match="duplicate key 'seed'"):
        load_yaml("seed: 1\nseed: 2\n", "x.yaml")


def apply_overrides(raw, overrides):
    """``raw`` with the overrides set; ConfigError listing the malformed ones."""
    out, issues = collect_overrides(raw, overrides)
    if issues:
        raise ConfigError(issues, "--set")
    return out


def test_set_overrides_parse_values_as_yaml():
    raw = apply_overrides(
        fake_config(),
        ["ga.generations=7", "env.kwargs.noise=1e-2", "genes.stride_m.low=0.07", "name=other"],
    )
    config = validate_config(raw)
    assert config.ga.generations == 7
    assert config.env.kwargs["noise"] == 0.01
    assert config.genes["stride_m"].low == 0.07 and config.name == "other"
    with pytest.raises(ConfigError, match="not of the form key.path=value"):
        apply_overrides({}, ["ga.generations"])
    with pytest.raises(ConfigError, match="cannot set 'seed.x'"):
        apply_overrides({"seed": 1}, ["seed.x=2"])


def test_set_reaches_a_gene_whose_name_has_dots():
    raw = {
        "genes": {"gait.period_s": {"low": 0.6, "high": 0.9}, "stride_m": {"low": 1}},
        "fixed": {"gait.beta": 3.0},
    }
    out = apply_overrides(
        raw,
        ["genes.gait.period_s.low=0.5", "genes.stride_m.high=2", "fixed.gait.beta=5"],
    )
    assert out["genes"] == {
        "gait.period_s": {"low": 0.5, "high": 0.9},
        "stride_m": {"low": 1, "high": 2},
    }
    assert out["fixed"] == {"gait.beta": 5}  # a dotted leaf, replaced whole
    # a whole gene, and new gait genes and values: gait.<name> is one key under genes and fixed
    out = apply_overrides(
        raw,
        [
            "genes.gait.period_s={low: 0.55, high: 0.8}",
            "genes.gait.gamma.low=1",
            "fixed.gait.period_s=0.7",
        ],
    )
    assert out["genes"]["gait.period_s"] == {"low": 0.55, "high": 0.8}
    assert out["genes"]["gait.gamma"] == {"low": 1}
    assert out["fixed"] == {"gait.beta": 3.0, "gait.period_s": 0.7}
    # elsewhere a dot is a level, as before
    assert apply_overrides({}, ["env.kwargs.gait.x=1"]) == {"env": {"kwargs": {"gait": {"x": 1}}}}


def test_fingerprint_ignores_how_a_run_executes_but_not_what_it_computes():
    base = validate_config(fake_config())
    assert (
        validate_config(fake_config(workers=1, output_dir="elsewhere")).fingerprint()
        == base.fingerprint()
    )
    assert validate_config(fake_config(seed=4)).fingerprint() != base.fingerprint()
    assert (
        validate_config(fake_config(ga={"mutation_prob": 0.2})).fingerprint() != base.fingerprint()
    )


def test_shipped_configs_are_valid_and_match_table_1():
    yaw = load_config(REPO / "configs" / "yaw.yaml")
    assert yaw.env.id == "HunterSlope-v1" and yaw.fitness == "S_t" and yaw.workers == 2
    assert (yaw.ga.generations, yaw.ga.population) == (30, 16)
    # Table I: crossover 0.9 per pair; mutation 0.1 per gene, every offspring going through it
    assert (yaw.ga.crossover_prob, yaw.ga.mutation_prob, yaw.ga.gene_mutation_prob) == (
        0.9,
        1.0,
        0.1,
    )
    assert {k: (g.low, g.high) for k, g in yaw.genes.items()} == {
        "stride_m": (0.065, 0.085),
        "foot_height_m": (0.03, 0.06),
        "initial_position_m": (0.44, 0.45),
        "bending_m": (0.11, 0.14),
    }
    assert yaw.fixed == {"mass_kg": 18.0, "stiffness_n_per_m": 3000.0}
    imp = load_config(REPO / "configs" / "impedance.yaml")
    assert imp.env.id == "HunterFlat-v1" and imp.fitness == "S_theta"
    assert imp.genes["mass_kg"].low < 18.43 < imp.genes["mass_kg"].high
    assert imp.genes["stiffness_n_per_m"].low < 2857.54 < imp.genes["stiffness_n_per_m"].high
    course = load_config(REPO / "configs" / "course.yaml")
    assert course.env.id == "HunterCourse-v1" and course.genes == yaw.genes
    smoke = load_config(REPO / "configs" / "smoke.yaml")
    assert smoke.ga.population * smoke.ga.generations <= 8 and smoke.env.max_episode_steps <= 3


def test_the_robust_config_searches_the_widened_space_on_k_4_stratified_slope1_courses():
    robust = load_config(REPO / "configs" / "robust.yaml")
    assert {k: (g.low, g.high) for k, g in robust.genes.items()} == {
        "stride_m": (0.065, 0.085),
        "foot_height_m": (0.02, 0.06),
        "initial_position_m": (0.44, 0.45),
        "bending_m": (0.11, 0.14),
        "mass_kg": (5.0, 40.0),
        "stiffness_n_per_m": (1500.0, 4500.0),
        "gait.period_s": (0.6, 0.9),
        "gait.gamma": (1.0, 8.0),
        "gait.beta": (3.0, 20.0),
    }
    assert robust.fixed == {}
    ev = robust.evaluation
    assert (ev.scenarios, ev.stratify, ev.courses, ev.aggregate) == (4, True, ["slope1"], "mean")
    assert ev.randomize.env_kwargs() == {
        "slope_jitter_deg": 5.0,
        "friction_range": [0.5, 0.9],
        "trunk_mass_scale_range": [0.9, 1.1],
        "reset_noise_scale": 0.02,
    }
    yaw = load_config(REPO / "configs" / "yaw.yaml")
    assert robust.ga == yaw.ga and robust.seed == yaw.seed


# -- gait genes ------------------------------------------------------------------------------------
def gait_config(genes: dict | None = None, fixed: dict | None = None, **changes) -> dict:
    return fake_config(
        env={"id": GAIT_QUALIFIED_ID, "kwargs": {}},
        genes={**fake_config()["genes"], **(genes or {})},
        fixed={**fake_config()["fixed"], **(fixed or {})},
        **changes,
    )


def test_gait_genes_are_checked_against_the_envs_gait_option_contract():
    config = validate_config(
        gait_config({"gait.period_s": {"low": 0.6, "high": 0.9}}, {"gait.beta": 9.0})
    )
    assert config.gene_names[-1] == "gait.period_s" and config.fixed["gait.beta"] == 9.0
    issues = issues_of(
        gait_config(
            {
                "gait.period_s": {"low": 0.6, "high": 1.2},
                "gait.perod_s": {"low": 0.6, "high": 0.9},
                "period_s": {"low": 0.6, "high": 0.9},
                "gait.gamma": {"low": 1.0, "high": 8.0},
            },
            {"gait.beta": 50.0, "gait.gamma": 3.0},
        )
    )
    assert issues == {
        "genes.gait.period_s.high": "high 1.2 is outside the env's gait option bounds for "
        "gait.period_s: allowed [0.5, 1]",
        "genes.gait.perod_s": f"not a gait option of {GAIT_QUALIFIED_ID} (did you mean "
        "'gait.period_s'?); allowed: gait.period_s, gait.beta, gait.gamma",
        "genes.period_s": f"not an action component of {GAIT_QUALIFIED_ID}; allowed: stride_m, "
        "foot_height_m, initial_position_m, bending_m, mass_kg, stiffness_n_per_m, "
        "gait.period_s, gait.beta, gait.gamma (a gait option is written gait.period_s)",
        "fixed.gait.beta": "value 50 is outside the env's gait option bounds for gait.beta: "
        "allowed [1, 30]",
        "fixed.gait.gamma": "is also a gene; a gait option is either a gene or fixed",
    }


def test_an_env_without_a_gait_option_contract_takes_no_gait_genes():
    raw = gait_config({"gait.period_s": {"low": 0.6, "high": 0.9}}, {"gait.beta": 9.0})
    raw["env"]["id"] = QUALIFIED_ID
    message = (
        f"{QUALIFIED_ID} declares no gait options (its entry point has no classmethod "
        "gait_option_contract()), so it takes no gait.* genes or fixed values"
    )
    assert issues_of(raw) == {"genes.gait.period_s": message, "fixed.gait.beta": message}


@requires_real_env
def test_hunter_env_gait_genes_use_its_bounds():
    raw = fake_config(
        env={"id": "HunterSlope-v1"}, genes={"gait.period_s": {"low": 0.4, "high": 0.9}}
    )
    raw["genes"] = {**fake_config()["genes"], **raw["genes"]}
    assert issues_of(raw) == {
        "genes.gait.period_s.low": "low 0.4 is outside the env's gait option bounds for "
        "gait.period_s: allowed [0.5, 1]"
    }


def test_the_fingerprint_of_an_unstratified_evaluation_is_that_of_before():
    evaluation = {"scenarios": 2, "randomize": {"friction_range": [0.5, 0.9]}}
    plain = validate_config(gait_config(evaluation=evaluation))
    explicit = validate_config(gait_config(evaluation={**evaluation, "stratify": False}))
    stratified = validate_config(gait_config(evaluation={**evaluation, "stratify": True}))
    assert plain.fingerprint() == explicit.fingerprint() != stratified.fingerprint()
    data = plain.resolved()
    del data["evaluation"]["stratify"]  # what the config of a run before stratification resolves to
    assert validate_config(data).fingerprint() == plain.fingerprint()


# -- through the command line ----------------------------------------------------------------------
@pytest.fixture
def no_workers(monkeypatch):
    """Fail the test if a process pool is created."""

    def refuse(*args, **kwargs):
        raise AssertionError("a worker pool was started for a bad config")

    monkeypatch.setattr(cf_process.ProcessPoolExecutor, "__init__", refuse)


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"ga": {"typo": 1}}, "ga.typo: unknown key"),
        ({"genes": {"stride_m": {"low": 0.01, "high": 0.08}}}, "genes.stride_m.low"),
        ({"env": {"kwargs": {"course": "moon"}}}, "env.kwargs: gym.make"),
        ({"backend": "mpi"}, "backend: unknown backend 'mpi'"),
    ],
)
def test_cli_bad_config_exits_2_writes_nothing_starts_no_worker(
    tmp_path, capsys, no_workers, changes, expected
):
    path = write_config(tmp_path / "bad.yaml", fake_config(**changes, output_dir=str(tmp_path)))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert expected in err and "bad.yaml" in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_cli_bad_arguments_exit_2(tmp_path, capsys, no_workers):
    path = write_config(tmp_path / "ok.yaml", fake_config())
    with pytest.raises(SystemExit) as info:
        cli.main(["run", str(path), "--workers", "0"])
    assert info.value.code == 2
    assert cli.main(["run", str(tmp_path / "missing.yaml")]) == 2
    assert "cannot read the config file" in capsys.readouterr().err
    assert cli.main(["run", str(path), "--set", "ga.population=1"]) == 2
    assert "ga.population" in capsys.readouterr().err
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "x").write_text("")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "busy")]) == 2
    assert "exists and is not empty" in capsys.readouterr().err


@requires_real_env
def test_console_script_bad_real_config_exits_2(tmp_path):
    text = (REPO / "configs" / "yaw.yaml").read_text().replace("low: 0.065", "low: 0.05")
    path = tmp_path / "yaw-bad.yaml"
    path.write_text(text)
    proc = run_evolve("run", path, "--out", tmp_path / "out", "--set", "env.kwargs.frction=1")
    assert proc.returncode == 2, proc.stderr
    assert "genes.stride_m.low: low 0.05 is outside the env's action bounds" in proc.stderr
    assert "frction" in proc.stderr and "friction" in proc.stderr  # the typo, and the fix
    assert not (tmp_path / "out").exists()


def test_runconfig_is_frozen():
    config = validate_config(fake_config())
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        config.seed = 5  # type: ignore[misc]
    assert isinstance(config, RunConfig)
