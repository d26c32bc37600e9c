"""ga.strategy cma: the config's rules, CMA-ES's first samples by hand, its plain-data state
against a live DEAP strategy, convergence on a quadratic, a run independent of the workers,
resume bit-identical to the uninterrupted run, and checkpoints that do not fit refused.

(DEAP's CMA-ES draws from numpy's legacy global generator, which these tests seed and read.)"""

# ruff: noqa: NPY002

from __future__ import annotations

import copy
import json
import shutil

import numpy as np
import pytest
from deap import cma, creator
from evolve_testutil import FAKE_CONFIG, forge, write_config

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.genome import GeneSpace, derive_seed
from evolve.config.load import validate_config
from evolve.evaluation.fitness import EvalSpec
from evolve.ga import cmaes, run
from evolve.ga.checkpoint import checkpoint_path, load_checkpoint, prepare_resume

from .test_run import snapshot


def cma_config(**ga) -> dict:
    """The fake config with strategy cma (the GA's operator keys removed)."""
    data = copy.deepcopy(FAKE_CONFIG)
    data["ga"] = {"generations": 4, "population": 8, "hall_of_fame": 3, "strategy": "cma", **ga}
    data["env"]["kwargs"] = {"noise": 0.5}
    return data


def space() -> GeneSpace:
    """The fake config's four genes (boxes of different widths)."""
    return EvalSpec.from_config(validate_config(cma_config())).space


def start(tmp_path, name, stop_after=None, **changes):
    config = validate_config({**cma_config(), **changes})
    run_dir = tmp_path / name
    run_dir.mkdir()
    state = run.start(config, run_dir, stop_after=stop_after, progress=lambda line: None)
    return state, run_dir


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted 4-generation CMA-ES run of the fake env, 2 workers."""
    return start(tmp_path_factory.mktemp("cma"), "ref")


# -- the config ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("ga", "message"),
    [
        (
            {"tournament_size": 2},
            "tournament_size (2) is a setting of the genetic algorithm; strategy cma does not "
            "use it (remove it, or set strategy: ga)",
        ),
        ({"elitism": 0}, "elitism (0) is a setting of the genetic algorithm"),
        ({"crossover_prob": 0.5}, "crossover_prob (0.5) is a setting of the genetic algorithm"),
        ({"population": 3}, "strategy cma needs a population >= 4 (3)"),
        ({"cma_sigma": 0.0}, "greater than or equal to 0.000001"),
        ({"cma_sigma": 1e-300}, "greater than or equal to 0.000001"),  # its square underflows
        ({"cma_sigma": 1.5}, "less than or equal to 1"),
        ({"cma_sigma": "0.3"}, "valid number"),
        ({"strategy": "pso"}, "'ga' or 'cma'"),
        ({"strategy": "ga", "cma_sigma": 0.2}, "cma_sigma (0.2) is a setting of strategy cma"),
    ],
)
def test_the_config_refuses_what_the_strategy_does_not_use(ga, message):
    with pytest.raises(ConfigError) as err:
        validate_config(cma_config(**ga))
    assert message in str(err.value)


def test_the_gas_defaults_are_allowed_and_a_ga_runs_fingerprint_is_unchanged():
    # the resolved config.yaml of a cma run holds the GA's defaults: it must load again
    config = validate_config(cma_config(crossover_prob=0.9, elitism=1, tournament_size=3))
    assert validate_config(config.resolved()).fingerprint() == config.fingerprint()
    plain = copy.deepcopy(FAKE_CONFIG)
    explicit = copy.deepcopy(FAKE_CONFIG)
    explicit["ga"].update(strategy="ga", cma_sigma=0.3)
    a, b = validate_config(plain).fingerprint(), validate_config(explicit).fingerprint()
    assert a == b  # the GA's fingerprint as before strategies existed
    assert config.fingerprint() != validate_config(cma_config(cma_sigma=0.2)).fingerprint()


# -- the strategy against DEAP and by hand -------------------------------------------------------
def test_the_first_samples_are_the_centre_plus_sigma_times_normals_clipped_into_the_box():
    box = space()
    state = cmaes.initial_state(box, 6, 0.3, seed=11)
    _, samples, individuals = cmaes.generate(state, box, 6)
    normals = np.random.RandomState(derive_seed(11, "cma")).standard_normal((6, 4))
    assert np.array_equal(np.array(samples), 0.5 + 0.3 * normals)  # identity covariance
    low, high = np.array(box.low), np.array(box.high)
    expected = low + np.clip(0.5 + 0.3 * normals, 0, 1) * (high - low)
    assert np.array_equal(np.array(individuals), expected)
    assert all(isinstance(ind, creator.Gait) for ind in individuals)


def sphere(genes, box):
    """A quadratic in the unit cube's frame, its maximum 0 at x = 0.3 in every coordinate."""
    x = (np.asarray(genes) - np.array(box.low)) / (np.array(box.high) - np.array(box.low))
    return -float(np.sum((x - 0.3) ** 2))


def test_the_plain_data_state_follows_a_live_deap_strategy_bit_for_bit():
    box, lam = space(), 8
    state = cmaes.initial_state(box, lam, 0.3, seed=5)
    np.random.seed(derive_seed(5, "cma"))
    live = cma.Strategy(centroid=[0.5] * 4, sigma=0.3, lambda_=lam)
    for _ in range(12):
        drawn, samples, individuals = cmaes.generate(state, box, lam)
        for ind in individuals:
            ind.fitness.values = (sphere(ind, box),)
        state = cmaes.update(drawn, samples, individuals)
        points = live.generate(creator.Gait)
        for p, ind in zip(points, individuals, strict=True):
            p.fitness.values = ind.fitness.values
        assert [list(p) for p in points] == samples
        live.update(points)
        for name in (*cmaes.VECTORS, *cmaes.MATRICES):
            assert np.array_equal(np.array(state[name]), getattr(live, name)), name
        assert (state["sigma"], state["cond"]) == (live.sigma, live.cond)
        assert state["update_count"] == live.update_count
    assert json.loads(json.dumps(state)) == state  # plain JSON data, read back exactly


def test_generate_leaves_numpys_global_generator_as_it_was():
    np.random.seed(123)
    before = np.random.get_state()
    box = space()
    cmaes.generate(cmaes.initial_state(box, 8, 0.3, 0), box, 8)
    after = np.random.get_state()
    assert before[0] == after[0] and np.array_equal(before[1], after[1])
    assert before[2:] == after[2:]


def test_cma_es_converges_on_a_quadratic_in_the_box():
    box, lam = space(), 8
    state = cmaes.initial_state(box, lam, 0.3, seed=2)
    for _ in range(80):
        drawn, samples, individuals = cmaes.generate(state, box, lam)
        for ind in individuals:
            ind.fitness.values = (sphere(ind, box),)
        state = cmaes.update(drawn, samples, individuals)
    assert np.max(np.abs(np.array(state["centroid"]) - 0.3)) < 1e-4
    assert state["sigma"] < 1e-3


# -- a run -----------------------------------------------------------------------------------------
def test_one_and_two_workers_give_identical_cma_runs(tmp_path, reference):
    state2, _ = reference
    state1, _ = start(tmp_path, "one", workers=1)
    assert snapshot(state1) == snapshot(state2)
    assert state1.strategy == state2.strategy
    assert state2.strategy["update_count"] == 4


def test_a_resumed_cma_run_equals_the_uninterrupted_one(tmp_path, reference):
    full, _ = reference
    for k in (1, 2, 3):
        part, run_dir = start(tmp_path, f"cut{k}", stop_after=k)
        assert part.generation == k and part.strategy["update_count"] == k
        np.random.seed(999)  # the caller's numpy stream is not the run's
        resumed = run.resume(prepare_resume(run_dir), progress=lambda line: None)
        assert snapshot(resumed) == snapshot(full)
        assert resumed.strategy == full.strategy


def test_a_cma_run_samples_new_genomes_every_generation_and_keeps_the_best(reference):
    state, run_dir = reference
    rows = [row for row in state.logbook]
    assert [r["evals"] + r["reused"] for r in rows] == [8, 8, 8, 8]  # no elites
    assert state.hall_of_fame[0].fitness.values[0] == max(r["max"] for r in rows)
    best = json.loads((run_dir / "best.json").read_text())
    assert best["fitness"] == state.hall_of_fame[0].fitness.values[0]
    raw = json.loads(checkpoint_path(run_dir, 4).read_text())["content"]
    assert raw["strategy"]["name"] == "cma" and len(raw["strategy"]["C"]) == 4
    assert load_checkpoint(checkpoint_path(run_dir, 4))["state"].strategy == state.strategy


def test_a_ga_checkpoint_holds_no_strategy(tmp_path):
    run_dir = tmp_path / "ga"
    run_dir.mkdir()
    run.start(validate_config(FAKE_CONFIG), run_dir, stop_after=1, progress=lambda line: None)
    assert "strategy" not in json.loads(checkpoint_path(run_dir, 1).read_text())["content"]


def _drop_strategy(content):
    del content["strategy"]


MISFITS = {
    "no strategy": (_drop_strategy, "strategy: no strategy state; the run's strategy is cma"),
    "update count": (
        lambda c: c["strategy"].update(update_count=7),
        "strategy.update_count: 7; at most one update per generation (2)",
    ),
    "3 x 3 covariance": (
        lambda c: c["strategy"].update(C=[row[:3] for row in c["strategy"]["C"][:3]]),
        "strategy.C: not a 4 x 4 matrix of finite numbers",
    ),
    "NaN centroid": (
        lambda c: c["strategy"].update(centroid=[float("nan")] * 4),
        "strategy.centroid: not 4 finite numbers (one per gene)",
    ),
    "zero sigma": (
        lambda c: c["strategy"].update(sigma=0.0),
        "strategy: sigma 0.0 is not in (0, 1e+06]",
    ),
    "huge sigma": (
        lambda c: c["strategy"].update(sigma=1e308),
        "strategy: sigma 1e+308 is not in (0, 1e+06]",
    ),
    "far centroid": (
        lambda c: c["strategy"].update(centroid=[1e308] * 4),
        "strategy: the centroid is more than 1e+06 from the unit cube",
    ),
    "zero diagD": (
        lambda c: c["strategy"].update(diagD=[0.0] * 4),
        "strategy: diagD is not positive (the root eigenvalues of C)",
    ),
    "zero B": (
        lambda c: c["strategy"].update(B=[[0.0] * 4] * 4),
        "strategy: B is not orthonormal (the eigenvectors of C)",
    ),
    "negative C": (
        lambda c: c["strategy"].update(C=[[-v for v in row] for row in c["strategy"]["C"]]),
        "strategy: C is not B diag(diagD^2) B^T",
    ),
    "negative cond": (
        lambda c: c["strategy"].update(cond=-1.0),
        "strategy: cond -1.0 is not C's condition number",
    ),
    "NaN cached normal": (
        lambda c: c["strategy"]["numpy_random"].update(has_gauss=1, cached_gaussian=float("nan")),
        "strategy: numpy_random.cached_gaussian nan is not finite",
    ),
    "zeroed numpy state": (
        lambda c: c["strategy"]["numpy_random"].update(key=[0] * 624),
        "strategy.numpy_random.key: all zero",
    ),
}


@pytest.mark.parametrize("case", MISFITS)
def test_a_resigned_cma_checkpoint_that_does_not_fit_is_refused(tmp_path, capsys, case):
    _, run_dir = start(tmp_path, "r", stop_after=2)
    edit, issue = MISFITS[case]
    path = checkpoint_path(run_dir, 2)
    forge(path, edit)
    assert cli.main(["resume", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert f"  - {path}: {issue}" in err, err
    assert "Traceback" not in err


def test_a_cma_checkpoint_is_refused_by_a_ga_run(tmp_path, capsys):
    _, run_dir = start(tmp_path, "r", stop_after=2)
    ga_dir = tmp_path / "ga"
    ga_dir.mkdir()
    config = validate_config(cma_config())
    # the same checkpoint under a GA run's config: another fingerprint, refused as such
    shutil.copytree(run_dir / "checkpoints", ga_dir / "checkpoints")
    plain = copy.deepcopy(FAKE_CONFIG)
    plain["env"]["kwargs"] = {"noise": 0.5}
    (ga_dir / "config.yaml").write_text(validate_config(plain).to_yaml())
    assert cli.main(["resume", str(ga_dir)]) == 2
    err = capsys.readouterr().err
    assert "was written by another config" in err and config.fingerprint() in err


def test_run_and_show_name_the_strategy(tmp_path, capsys):
    path = write_config(tmp_path / "cma.yaml", cma_config(generations=2))
    assert cli.main(["run", str(path), "--out", str(tmp_path / "r")]) == 0
    assert ", 2 generations x 8 individuals (CMA-ES, sigma 0.3), fitness S_t," in (
        capsys.readouterr().out
    )
    assert cli.main(["show", str(tmp_path / "r")]) == 0
    assert ", 2/2 generations (CMA-ES), complete" in capsys.readouterr().out


def test_a_forged_numpy_word_is_a_damaged_checkpoint_skipped_not_a_crash(tmp_path, capsys):
    _, run_dir = start(tmp_path, "r", stop_after=2)
    forge(
        checkpoint_path(run_dir, 2),
        lambda c: c["strategy"]["numpy_random"]["key"].__setitem__(0, 2**32),
    )
    assert cli.main(["resume", str(run_dir)]) == 0
    err = capsys.readouterr().err
    assert (
        "skipped checkpoints/gen-0002.json: unexpected content: content.strategy.numpy_random."
        "key.0: Input should be less than 4294967296"
    ) in err
    assert "resuming from checkpoints/gen-0001.json" in err and "Traceback" not in err


def box_config(**ga) -> dict:
    """cma_config with a mass gene of a box whose top x 1 rounds one ulp past it."""
    data = cma_config(**ga)
    data["genes"]["mass_kg"] = {"low": 5.1, "high": 21.2}
    del data["fixed"]["mass_kg"]
    return data


def test_samples_at_the_boxs_top_are_its_top_not_one_ulp_past_it(tmp_path):
    assert 5.1 + 1.0 * (21.2 - 5.1) > 21.2  # what scaling alone gives
    config = validate_config(box_config(cma_sigma=1.0))
    box = EvalSpec.from_config(config).space
    genes = np.array(cmaes.generate(cmaes.initial_state(box, 64, 1.0, 4), box, 64)[2])
    assert (genes >= np.array(box.low)).all() and (genes <= np.array(box.high)).all()
    assert (genes[:, box.names.index("mass_kg")] == 21.2).any()  # clipped samples sit on it
    run_dir = tmp_path / "r"
    run_dir.mkdir()
    run.start(config, run_dir, stop_after=1, progress=lambda line: None)
    assert run.resume(prepare_resume(run_dir), progress=lambda line: None).generation == 4


def test_a_converged_strategy_keeps_its_last_distribution_instead_of_nan():
    box, lam = space(), 8
    state, frozen = cmaes.initial_state(box, lam, 0.3, seed=2), None
    for gen in range(2500):  # DEAP's update alone: NaN, then LinAlgError, near generation 1350
        drawn, samples, individuals = cmaes.generate(state, box, lam)
        for ind in individuals:
            ind.fitness.values = (sphere(ind, box),)
        state = cmaes.update(drawn, samples, individuals)
        if state is drawn and frozen is None:
            frozen = gen
    assert frozen is not None and state["update_count"] == frozen < 2500
    assert cmaes.inconsistencies(state) == []
    assert np.max(np.abs(np.array(state["centroid"]) - 0.3)) < 1e-12
    assert np.isfinite(np.array(cmaes.generate(state, box, lam)[1])).all()


def test_a_run_whose_strategy_has_converged_says_so_and_completes(tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(cmaes, "update", lambda drawn, samples, evaluated: drawn)
    state, run_dir = start(tmp_path, "r")
    assert state.generation == 4 and state.strategy["update_count"] == 0
    assert "gen 2: CMA-ES has converged" in caplog.text
    assert load_checkpoint(checkpoint_path(run_dir, 4))["state"].strategy == state.strategy
