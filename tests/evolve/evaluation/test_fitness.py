"""One evaluation: the fitness is the info key; failures give the failure fitness and a reason;
the same genes give the same result in any order; a process builds its env once."""

from __future__ import annotations

import math
from dataclasses import replace

import evolve_fake_env as fake
import numpy as np
import pytest
from evolve_testutil import fake_config, requires_real_env, without_sleep

from evolve.config.load import validate_config
from evolve.evaluation import fitness, workers
from evolve.evaluation.fitness import EvalSpec, evaluate

GENES = [0.075, 0.045, 0.445, 0.125]


def spec_for(**changes) -> EvalSpec:
    return EvalSpec.from_config(validate_config(fake_config(**changes)))


def builds() -> int:
    """Envs built by this process so far."""
    return workers.worker_status()[1]


def test_fitness_is_the_info_key_at_the_end_of_the_episode():
    for key in ("S_t", "S_theta", "S_vmax"):
        spec = spec_for(fitness=key)
        result = evaluate(spec, GENES)
        expected = fake.fake_score(spec.space.action(GENES))
        assert result.ok and result.fitness == pytest.approx(expected[key], rel=1e-12)
        assert result.steps == 2  # the fake env's registered time limit
        assert result.score["S_t"] == pytest.approx(expected["S_t"], rel=1e-12)
        assert result.score["stage"] == "flat" and result.score["sim_unstable"] is False


def test_max_episode_steps_is_passed_to_gym_make():
    spec = spec_for(env={"max_episode_steps": 5})
    assert evaluate(spec, GENES).steps == 5


def test_unstable_episode_gets_the_failure_fitness_and_a_reason():
    spec = spec_for(env={"kwargs": {"unstable_above": {"stride_m": 0.07}}}, failure_fitness=-3.0)
    bad = evaluate(spec, [0.08, 0.045, 0.445, 0.125])
    assert (bad.fitness, bad.status, bad.steps) == (-3.0, "unstable", 1)
    assert "sim_unstable" in bad.reason
    good = evaluate(spec, [0.068, 0.045, 0.445, 0.125])
    assert good.ok and good.fitness > 0


def test_an_exception_gets_the_failure_fitness_and_the_env_is_rebuilt():
    spec = spec_for(env={"kwargs": {"raise_above": {"foot_height_m": 0.05}}})
    before = builds()
    bad = evaluate(spec, [0.075, 0.055, 0.445, 0.125])
    assert (bad.fitness, bad.status) == (-1.0, "error")
    assert bad.reason == "RuntimeError: injected fault"
    good = evaluate(spec, GENES)
    assert good.ok
    # built for this spec, thrown away after the exception, built again for the next one
    assert builds() == before + 2


def test_nonfinite_fitness_is_a_failure():
    class NanEnv:
        action_space = type("S", (), {"dtype": np.float64})()

        def reset(self, seed=None):
            return None, {}

        def step(self, action):
            return None, 0.0, True, False, {"S_t": math.nan}

    res = fitness.run_episode(NanEnv(), np.zeros(6), 0, "S_t", -1.0)
    assert (res.fitness, res.status) == (-1.0, "nonfinite")


def test_same_genes_same_fitness_in_any_order_and_reset_seed_is_the_runs():
    spec = spec_for(env={"kwargs": {"noise": 1.0}})
    genes = [[0.07, 0.04, 0.441, 0.12], GENES, [0.084, 0.059, 0.449, 0.139]]
    forward = [evaluate(spec, g).fitness for g in genes]
    backward = [evaluate(spec, g).fitness for g in reversed(genes)][::-1]
    assert forward == backward
    (scenario,) = spec.scenarios
    other_seed = replace(spec, scenarios=(replace(scenario, reset_seed=spec.reset_seed + 1),))
    assert evaluate(other_seed, GENES).fitness != forward[1]  # the noise follows the reset seed
    assert spec_for(seed=3).reset_seed == spec.reset_seed != spec_for(seed=4).reset_seed


def test_the_fake_envs_sleep_slows_an_episode_and_changes_nothing_of_it():
    # what lets the backend tests' in-process reference (evolve_testutil.reference) skip it
    slow = spec_for(env={"kwargs": {"step_sleep_s": 0.01, "noise": 0.3}})
    awake = without_sleep(slow)
    assert "step_sleep_s" not in awake.env_kwargs
    assert all("step_sleep_s" not in sc.env_kwargs for sc in awake.scenarios)
    assert replace(awake, env_kwargs=slow.env_kwargs, scenarios=slow.scenarios) == slow
    for genes in (GENES, [0.07, 0.035, 0.441, 0.115]):
        a, b = evaluate(slow, genes), evaluate(awake, genes)
        assert (a.fitness, a.status, a.steps) == (b.fitness, b.status, b.steps)
        instance = {"env_instance"}  # the fake env's count of the envs built, not a result
        assert {k: v for k, v in a.score.items() if k not in instance} == {
            k: v for k, v in b.score.items() if k not in instance
        }


def test_a_process_builds_its_env_once_per_spec():
    spec = spec_for(env={"kwargs": {"noise": 0.5}})
    evaluate(spec, GENES)
    built = builds()
    for _ in range(5):
        evaluate(spec, GENES)
    assert builds() == built
    evaluate(spec_for(env={"kwargs": {"noise": 0.25}}), GENES)
    assert builds() == built + 1


@requires_real_env
def test_real_env_a_deterministic_episode():
    config = validate_config(
        fake_config(env={"id": "HunterSlope-v1", "max_episode_steps": 2, "kwargs": {}})
    )
    spec = EvalSpec.from_config(config)
    a = evaluate(spec, GENES)
    b = evaluate(spec, [0.07, 0.05, 0.442, 0.13])
    c = evaluate(spec, GENES)
    assert b.ok and b.fitness != a.fitness
    assert a.ok and a.steps == 2 and a.fitness > 0
    assert a.fitness == c.fitness and a.score == c.score  # same genes, after another individual
    assert a.fitness == pytest.approx(
        a.score["S_theta"] + a.score["S_vmin"] + a.score["S_vmax"], rel=1e-12
    )


def test_the_score_breakdown_leads_with_eq_4_then_its_inputs():
    """The key order of best.json's score (the Eq (4) total, its terms, their inputs, the rest)."""
    info = {
        "stage": "flat",
        "V2": 0.2,
        "S_vmax": 3.0,
        "P": 1.0,
        "S_t": 5.0,
        "R": 2.0,
        "S_theta": 2.0,
        "Y": 3.0,
        "V1": 0.1,
        "S_vmin": 0.0,
        "array": np.zeros(3),
    }
    breakdown = fitness.score_breakdown(info)
    assert list(breakdown) == [
        "S_t",
        "S_theta",
        "S_vmin",
        "S_vmax",
        "P",
        "R",
        "Y",
        "V1",
        "V2",
        "stage",
    ]


# -- gait options ----------------------------------------------------------------------------------
class ResetRecorder:
    """An env that records how it was reset and ends at once."""

    def __init__(self) -> None:
        self.resets: list[dict] = []
        self.action_space = fake.FakeHunterEnv().action_space

    def reset(self, **kwargs):
        self.resets.append(kwargs)
        return None, {}

    def step(self, action):
        return None, 0.0, True, False, {"S_t": 1.0}


def test_a_reset_gets_options_only_when_there_are_gait_options():
    env = ResetRecorder()
    fitness.run_episode(env, np.zeros(6), 3, "S_t", -1.0)
    fitness.run_episode(env, np.zeros(6), 4, "S_t", -1.0, options={"gait": {"beta": 9.0}})
    assert env.resets == [{"seed": 3}, {"seed": 4, "options": {"gait": {"beta": 9.0}}}]


def gait_spec(**changes) -> EvalSpec:
    return spec_for(
        env={"id": fake.GAIT_QUALIFIED_ID, "kwargs": {}},
        genes={**fake_config()["genes"], "gait.period_s": {"low": 0.6, "high": 0.9}},
        fixed={**fake_config()["fixed"], "gait.gamma": 3.0},
        **changes,
    )


def test_gait_genes_reach_the_env_and_the_scenario_records():
    spec = gait_spec()
    genes = [*GENES, 0.7]
    result = evaluate(spec, genes)
    gait = {**fake.GAIT_DEFAULT, "period_s": 0.7, "gamma": 3.0}
    expected = fake.fake_score(spec.space.action(genes), fake.gait_offset(gait))["S_t"]
    assert result.ok and result.fitness == pytest.approx(expected, rel=1e-12)
    assert result.scenarios[0]["gait"] == {"period_s": 0.7, "gamma": 3.0}
    assert fitness.recorded_gait({"scenarios": list(result.scenarios)}) == {
        "period_s": 0.7,
        "gamma": 3.0,
    }
    # another period, another fitness; the same genes, the same result
    assert evaluate(spec, [*GENES, 0.64]).fitness > result.fitness
    again = evaluate(spec, genes)
    assert (again.fitness, again.scenarios[0]["gait"]) == (
        result.fitness,
        {"period_s": 0.7, "gamma": 3.0},
    )
    # without gait genes the records carry no gait and the env runs its defaults
    plain = evaluate(spec_for(env={"id": fake.GAIT_QUALIFIED_ID, "kwargs": {}}), GENES)
    assert "gait" not in plain.scenarios[0]
    assert fitness.recorded_gait({"scenarios": list(plain.scenarios)}) is None
    default = fake.fake_score(spec.space.action(genes), fake.gait_offset(fake.GAIT_DEFAULT))
    assert plain.fitness == pytest.approx(default["S_t"], rel=1e-12)
