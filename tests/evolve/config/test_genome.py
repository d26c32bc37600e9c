"""The genome and the DEAP toolbox: action mapping, bounded operators, seeds, picklability."""

from __future__ import annotations

import pickle
import random

import numpy as np
import pytest
from deap import algorithms
from evolve_fake_env import GAIT_QUALIFIED_ID
from evolve_testutil import fake_config

from evolve.config.genome import GeneSpace, derive_seed, random_genes
from evolve.config.load import validate_config
from evolve.evaluation import fitness
from evolve.ga import toolbox

NAMES = (
    "stride_m",
    "foot_height_m",
    "initial_position_m",
    "bending_m",
    "mass_kg",
    "stiffness_n_per_m",
)


def space() -> GeneSpace:
    return GeneSpace(
        names=("foot_height_m", "stride_m"),
        low=(0.03, 0.065),
        high=(0.06, 0.085),
        action_names=NAMES,
        fixed=(
            ("mass_kg", 18.0),
            ("stiffness_n_per_m", 3000.0),
            ("initial_position_m", 0.445),
            ("bending_m", 0.134),
        ),
    )


def test_action_places_genes_and_fixed_values_in_the_env_order():
    action = space().action([0.05, 0.07])  # genes in config order: foot height, stride
    np.testing.assert_array_equal(action, [0.07, 0.05, 0.445, 0.134, 18.0, 3000.0])
    assert space().gene_dict([0.05, 0.07]) == {"foot_height_m": 0.05, "stride_m": 0.07}
    with pytest.raises(ValueError, match="expected 2 genes"):
        space().action([0.05])


def test_a_component_must_be_gene_or_fixed_exactly_once():
    with pytest.raises(ValueError, match="exactly once"):
        GeneSpace(("stride_m",), (0.0,), (1.0,), NAMES, (("stride_m", 0.07),))


def test_random_genes_are_uniform_within_bounds_and_seeded():
    random.seed(5)
    a = [random_genes([0.0, 10.0], [1.0, 20.0]) for _ in range(2000)]
    random.seed(5)
    b = [random_genes([0.0, 10.0], [1.0, 20.0]) for _ in range(2000)]
    assert a == b
    arr = np.array(a)
    assert arr[:, 0].min() >= 0.0 and arr[:, 0].max() <= 1.0
    assert arr[:, 1].min() >= 10.0 and arr[:, 1].max() <= 20.0
    assert abs(arr[:, 0].mean() - 0.5) < 0.03 and abs(arr[:, 1].mean() - 15.0) < 0.3


def test_derived_seeds_are_deterministic_and_distinct_per_stream():
    assert derive_seed(1, "ga") == derive_seed(1, "ga")
    seeds = {derive_seed(s, stream) for s in range(20) for stream in ("ga", "evaluation")}
    assert len(seeds) == 40
    assert all(0 <= s < 2**32 for s in seeds)


def _toolbox(**ga):
    config = validate_config(fake_config(ga=ga))
    spec = fitness.EvalSpec.from_config(config)
    return toolbox.build_toolbox(spec.space, config.ga, spec), spec


def test_variation_never_leaves_the_bounds():
    tb, spec = _toolbox(crossover_prob=1.0, mutation_prob=1.0, crossover_eta=1.0, mutation_eta=1.0)
    random.seed(11)
    pop = tb.population(n=40)
    low, high = np.array(spec.space.low), np.array(spec.space.high)
    moved = 0.0
    for _ in range(50):
        before = np.array(pop)
        pop = algorithms.varAnd(pop, tb, 1.0, 1.0)
        arr = np.array(pop)
        assert (arr >= low).all() and (arr <= high).all()
        moved += float(np.abs(arr - before).sum())
    assert moved > 0.0  # the operators did change genes


def test_toolbox_has_deaps_names_and_pickles():
    tb, _ = _toolbox()
    for name in ("evaluate", "mate", "mutate", "select", "map", "individual", "population"):
        assert hasattr(tb, name)
    for name in ("evaluate", "mate", "mutate", "select"):
        restored = pickle.loads(pickle.dumps(getattr(tb, name)))
        assert restored.func is getattr(tb, name).func
    random.seed(2)
    ind = tb.individual()
    ind.fitness.values = (3.5,)
    again = pickle.loads(pickle.dumps(ind))
    assert type(again).__name__ == "Gait" and isinstance(again, list)
    assert list(again) == list(ind) and again.fitness.values == (3.5,)


def test_tournament_prefers_the_fitter():
    tb, _ = _toolbox(tournament_size=3)
    random.seed(0)
    pop = tb.population(n=10)
    for i, ind in enumerate(pop):
        ind.fitness.values = (float(i),)
    chosen = tb.select(pop, 1000)
    mean = np.mean([ind.fitness.values[0] for ind in chosen])
    # E[max of 3 uniform draws from 0..9] = 9 - sum_k (k/10)^3 = 6.975; a random pick gives 4.5
    assert 6.8 < mean < 7.15


# -- gait options ----------------------------------------------------------------------------------
GAIT = ("period_s", "beta", "gamma")


def gait_space(**changes) -> GeneSpace:
    fields = {
        "names": ("gait.period_s", "stride_m"),
        "low": (0.6, 0.065),
        "high": (0.9, 0.085),
        "action_names": NAMES,
        "fixed": (
            ("foot_height_m", 0.03),
            ("initial_position_m", 0.445),
            ("bending_m", 0.134),
            ("mass_kg", 18.0),
            ("stiffness_n_per_m", 3000.0),
            ("gait.beta", 9.0),
        ),
        "gait_names": GAIT,
    }
    return GeneSpace(**{**fields, **changes})


def test_gait_genes_and_fixed_values_make_the_reset_options_not_the_action():
    s = gait_space()
    np.testing.assert_array_equal(s.action([0.64, 0.07]), [0.07, 0.03, 0.445, 0.134, 18.0, 3000.0])
    assert s.gait([0.64, 0.07]) == {"period_s": 0.64, "beta": 9.0}
    assert list(s.gait([0.64, 0.07])) == ["period_s", "beta"]  # the env's order
    assert s.reset_options([0.64, 0.07]) == {"gait": {"period_s": 0.64, "beta": 9.0}}
    assert s.gene_dict([0.64, 0.07]) == {"gait.period_s": 0.64, "stride_m": 0.07}
    assert list(s.action_dict([0.64, 0.07])) == list(NAMES)
    # no gait option named: no options, the reset of before
    assert not space().has_gait and space().reset_options([0.05, 0.07]) is None
    assert space().gait([0.05, 0.07]) == {}
    # only a fixed one: options all the same
    fixed_only = gait_space(names=("stride_m",), low=(0.065,), high=(0.085,))
    assert fixed_only.reset_options([0.07]) == {"gait": {"beta": 9.0}}


def test_a_gait_option_is_the_envs_and_named_at_most_once():
    fixed = gait_space().fixed
    with pytest.raises(ValueError, match="at most once"):
        gait_space(fixed=(*fixed, ("gait.period_s", 0.7)))
    with pytest.raises(ValueError, match="at most once"):
        gait_space(fixed=(*fixed[:-1], ("gait.alpha", 1.0)))
    with pytest.raises(ValueError, match="at most once"):
        gait_space(gait_names=())  # an env without gait options
    with pytest.raises(ValueError, match="exactly once"):
        gait_space(fixed=fixed[1:])  # foot_height_m missing


def test_a_gait_space_pickles_and_builds_from_a_config():
    config = validate_config(
        fake_config(
            env={"id": GAIT_QUALIFIED_ID, "kwargs": {}},
            genes={**fake_config()["genes"], "gait.gamma": {"low": 1.0, "high": 8.0}},
            fixed={**fake_config()["fixed"], "gait.period_s": 0.7},
        )
    )
    spec = fitness.EvalSpec.from_config(config)
    assert spec.space.gait_names == GAIT
    genes = [0.07, 0.04, 0.445, 0.12, 3.5]
    assert spec.space.reset_options(genes) == {"gait": {"period_s": 0.7, "gamma": 3.5}}
    assert pickle.loads(pickle.dumps(spec.space)) == spec.space
