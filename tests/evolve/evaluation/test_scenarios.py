"""Fitness over scenarios: the seed scheme (tuning and held-out disjoint, K = 1 the run's one
seed), the aggregation, the outcomes, the evaluation section's errors, a genome's K episodes in
one task (the aggregate of the K single episodes, one env per distinct env), and runs with K > 1
identical on 1 and 2 workers, resumed, with and without fitness reuse, and on Dask."""

from __future__ import annotations

import csv
import importlib.util
import json
from dataclasses import replace

import evolve_fake_env
import numpy as np
import pytest
from evolve_fake_env import GAIT_QUALIFIED_ID
from evolve_testutil import fake_config, requires_real_env, write_config

from evolve import cli
from evolve.commands.summary import summary
from evolve.config.envs import episode_limit, make_env, own_course
from evolve.config.errors import ConfigError
from evolve.config.evaluation import AGGREGATES
from evolve.config.genome import derive_seed
from evolve.config.load import validate_config
from evolve.evaluation import scenarios, strata, workers
from evolve.evaluation.fitness import EvalSpec, evaluate
from evolve.ga import run
from evolve.ga.checkpoint import prepare_resume
from evolve.ga.toolbox import TIMING_COLUMNS

GENES = [0.075, 0.045, 0.445, 0.125]
RANDOMIZE = {
    "slope_jitter_deg": 5.0,
    "friction_range": [0.5, 0.9],
    "trunk_mass_scale_range": [0.9, 1.1],
    "reset_noise_scale": 0.02,
}
#: K = 3 on the fake env: noise, the randomization, two courses, outcomes
K3 = {
    "env": {"kwargs": {"noise": 5.0, "goal_steps": 2, "fall_below": 40.0}},
    "evaluation": {"scenarios": 3, "courses": ["slope1", "slope2"], "randomize": RANDOMIZE},
}


def spec_for(**changes) -> EvalSpec:
    return EvalSpec.from_config(validate_config(fake_config(**changes)))


# -- seeds -----------------------------------------------------------------------------------------
def test_k_1_is_the_runs_one_reset_seed_and_larger_k_extends_it():
    for seed in (0, 3, 2**40):
        assert scenarios.tuning_seeds(seed, 1) == [derive_seed(seed, "evaluation")]
        eight = scenarios.tuning_seeds(seed, 8)
        assert eight[:3] == scenarios.tuning_seeds(seed, 3)
        assert eight[1] == derive_seed(seed, "evaluation/1") and len(set(eight)) == 8
        assert all(0 <= s < 2**32 for s in eight)
    assert scenarios.TUNING_SEEDS[1] == scenarios.HELD_OUT_SEEDS[0]


def test_held_out_seeds_are_distinct_and_outside_every_tuning_seed():
    for seed in (0, 1, 12345):
        held = scenarios.held_out_seeds(seed, 2000)
        assert len(set(held)) == 2000
        assert all(2**32 <= s < 2**33 for s in held)
        assert held[0] == 2**32 + derive_seed(seed, "held-out")
        assert held == scenarios.held_out_seeds(seed, 2000)  # deterministic
    assert scenarios.held_out_seeds(0, 5) != scenarios.held_out_seeds(1, 5)


def test_held_out_seeds_wrap_inside_their_range(monkeypatch):
    monkeypatch.setattr(scenarios, "derive_seed", lambda seed, stream: 2**32 - 2)
    assert scenarios.held_out_seeds(0, 4) == [2**33 - 2, 2**33 - 1, 2**32, 2**32 + 1]


def test_the_default_spec_is_the_single_episode_of_before():
    spec = spec_for(env={"kwargs": {"noise": 0.5}})
    (sc,) = spec.scenarios
    assert sc.env_kwargs == {"noise": 0.5} and sc.max_episode_steps is None
    assert spec.reset_seed == sc.reset_seed == derive_seed(3, "evaluation")
    # an evaluation section that says the default changes neither the spec nor the fingerprint
    plain = validate_config(fake_config())
    explicit = validate_config(fake_config(evaluation={"scenarios": 1, "aggregate": "mean"}))
    assert plain.fingerprint() == explicit.fingerprint()
    assert EvalSpec.from_config(plain) == EvalSpec.from_config(explicit)
    assert validate_config(fake_config(evaluation={"scenarios": 2})).fingerprint() != (
        plain.fingerprint()
    )


def test_scenarios_cycle_the_courses_and_carry_the_randomization():
    spec = spec_for(**K3)
    assert [sc.course for sc in spec.scenarios] == ["slope1", "slope2", "slope1"]
    assert spec.scenarios[1].env_kwargs == {**K3["env"]["kwargs"], **RANDOMIZE, "course": "slope2"}
    assert [sc.reset_seed for sc in spec.scenarios] == scenarios.tuning_seeds(3, 3)


def test_a_course_gets_its_own_time_limit():
    # hunter_env registers no TimeLimit: its env truncates by its course's own limit
    assert episode_limit("HunterSlope-v1", "slope2", None) is None
    env = make_env("HunterSlope-v1", {"course": "slope2"}).unwrapped
    assert env.episode_steps is None and env._args.time_limit_s == 110.0
    # a configured limit holds, longer than the course's too
    assert make_env("HunterSlope-v1", {}, 120).unwrapped.episode_steps == 120
    assert episode_limit("HunterSlope-v1", "slope2", 7) == 7
    assert episode_limit("HunterSlope-v1", None, None) is None
    assert own_course("HunterCourse-v1", {}) == "slope2"


# -- aggregation, outcomes -------------------------------------------------------------------------
def test_aggregates_of_hand_made_values():
    values = [3.0, 1.0, 10.0, 2.0]
    assert scenarios.aggregate(values, "mean") == 4.0
    assert scenarios.aggregate(values, "min") == 1.0
    # sorted 1, 2, 3, 10; position 0.25 * 3 = 0.75 between 1 and 2
    assert scenarios.aggregate(values, "quantile", 0.25) == pytest.approx(1.75, abs=1e-15)
    assert scenarios.aggregate(values, "quantile", 1.0) == 10.0
    x = 0.1 + 0.2
    assert all(scenarios.aggregate([x], how) == x for how in AGGREGATES)
    with pytest.raises(ValueError, match="no values"):
        scenarios.aggregate([])


def test_outcomes_and_the_mean_breakdown():
    assert scenarios.outcome("ok", {"is_success": True, "fell": False}) == "reached_end"
    assert scenarios.outcome("ok", {"is_success": False, "fell": True}) == "fell"
    assert scenarios.outcome("ok", {"S_t": 3.0}) == "time_limit"
    assert scenarios.outcome("unstable", {"is_success": True}) == "unstable"
    assert [scenarios.outcome(s, {}) for s in ("error", "nonfinite", "lost")] == ["failed"] * 3
    records = [{"outcome": o} for o in ("fell", "reached_end", "reached_end", "time_limit")]
    assert scenarios.outcome_counts(records) == (2, 1)
    mean = scenarios.mean_breakdown(
        [
            {"S_t": 1.0, "fell": True, "stage": "flat", "steps": 2},
            {"S_t": 4.0, "fell": False, "stage": "slope", "steps": 3},
            {"S_t": 7.0, "fell": False, "steps": 4, "extra": 1.5},
        ]
    )
    assert mean == {"S_t": 4.0, "fell": pytest.approx(1 / 3), "steps": 3.0, "extra": 1.5}


# -- the config section ----------------------------------------------------------------------------
def test_evaluation_errors_name_their_keys():
    bad = {
        "scenarios": 0,
        "aggregate": "median",
        "quantile": 1.5,
        "courses": [""],
        "randomize": {"friction_range": [0.9, 0.5], "slope_jiter_deg": 2.0},
    }
    with pytest.raises(ConfigError) as info:
        validate_config(fake_config(evaluation=bad))
    paths = {i.path: i.message for i in info.value.issues}
    assert set(paths) == {
        "evaluation.scenarios",
        "evaluation.aggregate",
        "evaluation.quantile",
        "evaluation.courses.0",
        "evaluation.randomize.friction_range",
        "evaluation.randomize.slope_jiter_deg",
    }
    assert paths["evaluation.randomize.friction_range"].startswith("low (0.9) must be <= high")
    assert "did you mean 'slope_jitter_deg'" in paths["evaluation.randomize.slope_jiter_deg"]
    assert "'mean', 'min' or 'quantile'" in paths["evaluation.aggregate"]


def test_evaluation_against_the_env():
    with pytest.raises(ConfigError) as info:
        validate_config(
            fake_config(
                env={"kwargs": {"course": "flat", "friction_range": [0.5, 0.6]}},
                evaluation={"courses": ["slope1"], "randomize": {"friction_range": [0.5, 0.9]}},
            )
        )
    assert [str(i) for i in info.value.issues] == [
        "evaluation.courses: env.kwargs.course is set too; give the course in one place",
        "evaluation.randomize.friction_range: env.kwargs.friction_range is set too; set it in "
        "one place",
    ]
    with pytest.raises(ConfigError, match=r"evaluation\.courses\.1: gym\.make.*unknown course"):
        validate_config(fake_config(evaluation={"courses": ["slope1", "slope9"]}), probe=True)
    # HunterEnv refuses a jitter that passes its steepest-angle limit: found before any worker
    with pytest.raises(ConfigError, match=r"evaluation\.randomize: gym\.make.*slope_jitter_deg"):
        validate_config(
            fake_config(
                env={"id": "HunterSlope-v1", "max_episode_steps": 1},
                evaluation={"randomize": {"slope_jitter_deg": 80.0}},
            ),
            probe=True,
        )


# -- a genome's K episodes -------------------------------------------------------------------------
def single(spec: EvalSpec, i: int) -> EvalSpec:
    """Scenario i of ``spec`` as a spec of its own (K = 1)."""
    return replace(spec, scenarios=(spec.scenarios[i],))


def test_the_fitness_of_k_scenarios_is_the_aggregate_of_their_single_episodes():
    for how in ("mean", "min", "quantile"):
        spec = spec_for(
            env=K3["env"], evaluation={**K3["evaluation"], "aggregate": how, "quantile": 0.4}
        )
        result = evaluate(spec, GENES)
        alone = [evaluate(single(spec, i), GENES) for i in range(3)]
        fitnesses = [r.fitness for r in alone]
        assert len(set(fitnesses)) == 3  # the scenarios differ
        assert result.fitness == scenarios.aggregate(fitnesses, how, 0.4)
        assert [r["fitness"] for r in result.scenarios] == fitnesses
        assert [r["reset_seed"] for r in result.scenarios] == [s.reset_seed for s in spec.scenarios]
        assert [r["course"] for r in result.scenarios] == ["slope1", "slope2", "slope1"]
        assert [r["score"] for r in result.scenarios] == [r.score for r in alone]
        assert result.score["S_t"] == pytest.approx(np.mean([r.score["S_t"] for r in alone]))
        assert result.steps == sum(r.steps for r in alone)
        assert result.status == "ok" and result.reason == ""
    one = single(spec, 0)
    assert evaluate(one, GENES).score == evaluate(one, GENES).scenarios[0]["score"]


def test_a_failing_scenario_counts_the_failure_fitness_and_says_why():
    spec = spec_for(
        env={"kwargs": {"noise": 1.0}},
        evaluation={"scenarios": 4, "courses": ["slope1", "nowhere"]},
        failure_fitness=-7.0,
    )
    result = evaluate(spec, GENES)
    assert [r["status"] for r in result.scenarios] == ["ok", "error"] * 2
    assert [r["outcome"] for r in result.scenarios] == ["time_limit", "failed"] * 2
    good = [r["fitness"] for r in result.scenarios[::2]]
    assert result.fitness == pytest.approx((sum(good) - 14.0) / 4, rel=1e-15)
    assert result.status == "error"
    assert f"scenario 1 (nowhere, reset seed {spec.scenarios[1].reset_seed}): ValueError" in (
        result.reason
    )


def test_a_process_builds_one_env_per_distinct_env_of_its_scenarios():
    spec = spec_for(
        env={"kwargs": {"noise": 0.125}},
        evaluation={"scenarios": 6, "courses": ["slope1", "slope2"], "randomize": RANDOMIZE},
    )
    before = workers.worker_status()[1]
    evaluate(spec, GENES)
    assert workers.worker_status()[1] == before + 2
    for _ in range(3):
        evaluate(spec, GENES)
    assert workers.worker_status()[1] == before + 2


# -- runs ------------------------------------------------------------------------------------------
def records(ind) -> list[dict]:
    """An individual's scenario records without the fake env's ``env_instance`` (which counts the
    envs built in a process, forked ones included)."""
    return [
        {**r, "score": {k: v for k, v in r["score"].items() if k != "env_instance"}}
        for r in ind.scenarios
    ]


def snapshot(state) -> dict:
    return {
        "population": [(list(i), i.fitness.values, records(i)) for i in state.population],
        "hall_of_fame": [(list(i), i.fitness.values, records(i)) for i in state.hall_of_fame],
        "logbook": [
            {k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in state.logbook
        ],
        "random_state": state.random_state,
    }


def start(tmp_path, name, stop_after=None, backend=None, **changes):
    config = validate_config(fake_config(**{**K3, **changes}))
    run_dir = tmp_path / name
    run_dir.mkdir()
    state = run.start(config, run_dir, backend=backend, stop_after=stop_after, progress=print)
    return state, run_dir


@pytest.fixture(scope="module")
def k3_run(tmp_path_factory):
    return start(tmp_path_factory.mktemp("k3"), "ref")


def test_a_k_3_run_is_the_same_on_one_and_two_workers_and_resumed(tmp_path, k3_run):
    state, _ = k3_run
    one, _ = start(tmp_path, "one", workers=1)
    assert snapshot(one) == snapshot(state)
    _, cut = start(tmp_path, "cut", stop_after=2)
    resumed = run.resume(prepare_resume(cut), progress=lambda line: None)
    assert snapshot(resumed) == snapshot(state)


def test_fitness_reuse_with_k_3_changes_only_the_cost(tmp_path):
    ga = {"generations": 5, "crossover_prob": 1.0, "mutation_prob": 0.0, "tournament_size": 3}
    on, _ = start(tmp_path, "on", ga={**fake_config()["ga"], **ga, "reuse_fitness": True})
    off, _ = start(tmp_path, "off", ga={**fake_config()["ga"], **ga, "reuse_fitness": False})
    assert snapshot(on)["population"] == snapshot(off)["population"]
    assert sum(r["reused"] for r in on.logbook) > 0


def test_a_k_3_run_reports_each_scenario(k3_run):
    state, run_dir = k3_run
    best = json.loads((run_dir / "best.json").read_text())
    assert [r["reset_seed"] for r in best["scenarios"]] == scenarios.tuning_seeds(3, 3)
    assert best["fitness"] == pytest.approx(np.mean([r["fitness"] for r in best["scenarios"]]))
    assert best["evaluation"]["scenarios"] == 3 and best["reset_seed"] == derive_seed(
        3, "evaluation"
    )
    rows = list(csv.DictReader((run_dir / "logbook.csv").open()))
    reached, fell = scenarios.outcome_counts(best["scenarios"])
    assert (int(rows[-1]["best_reached"]), int(rows[-1]["best_fell"])) == (reached, fell)
    for row in rows:
        assert 0 <= int(row["best_reached"]) + int(row["best_fell"]) <= 3
    outcomes = {r["outcome"] for _, res in state.known.values() for r in res.scenarios}
    assert outcomes == {"reached_end", "fell"}  # the fake env's 40-point fall line splits them
    hof = json.loads((run_dir / "hall_of_fame.json").read_text())["entries"]
    assert all(len(e["scenarios"]) == 3 for e in hof)
    text = summary(run_dir)
    assert f"on its 3 scenario(s): reached the end {reached}/3, fell {fell}/3" in text
    assert "score breakdown (mean over its 3 scenarios):" in text
    table = text.split("on its 3 scenario(s)")[1].splitlines()[1:]
    assert table[0].split() == ["scenario", "course", "seed", "reached", "fell", "S_t", "outcome"]
    assert table[2].split()[:3] == ["0", "slope1", str(best["scenarios"][0]["reset_seed"])]


@pytest.mark.skipif(
    importlib.util.find_spec("distributed") is None, reason="dask.distributed is not installed"
)
def test_a_k_3_run_on_dask_is_the_same(tmp_path, k3_run):
    from evolve.evaluation.dask_backend import DaskBackend

    state, _ = k3_run
    config = validate_config(fake_config(**K3))
    with DaskBackend(EvalSpec.from_config(config), workers=2) as backend:
        on_dask, _ = start(tmp_path, "dask", backend=backend)
    assert snapshot(on_dask) == snapshot(state)


@requires_real_env
def test_real_env_k_2_randomized_episodes_are_deterministic():
    spec = spec_for(
        env={"id": "HunterSlope-v1", "max_episode_steps": 2, "kwargs": {}},
        evaluation={"scenarios": 2, "randomize": RANDOMIZE},
    )
    a, b = evaluate(spec, GENES), evaluate(spec, GENES)
    assert a.ok and a.fitness == b.fitness and a.scenarios == b.scenarios
    first, second = (r["fitness"] for r in a.scenarios)
    assert first != second  # two different randomized draws
    assert a.fitness == pytest.approx((first + second) / 2, rel=1e-15)
    assert evaluate(single(spec, 1), GENES).fitness == second


def test_evolve_run_says_what_the_fitness_is_over(tmp_path, capsys):
    quantile = {**K3["evaluation"], "aggregate": "quantile", "quantile": 0.3}
    path = write_config(
        tmp_path / "k3.yaml", fake_config(**{**K3, "evaluation": quantile}, ga={"generations": 1})
    )
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "fitness S_t (the 0.3 quantile of 3 scenarios), seed 3" in out
    best = json.loads((tmp_path / "out" / "best.json").read_text())
    reached, fell = scenarios.outcome_counts(best["scenarios"])
    assert (
        f"(the breakdown is the mean over its 3 scenarios; it reached the end on {reached}, "
        f"fell on {fell}: evolve show {tmp_path / 'out'})"
    ) in out


# -- stratified scenarios --------------------------------------------------------------------------
def test_the_grid_targets_of_the_rule():
    assert strata.grid_targets(4, True, True) == [
        (0.25, 0.25),
        (0.25, 0.75),
        (0.75, 0.25),
        (0.75, 0.75),
    ]
    # odd K: the steepest level keeps its slippery target
    assert strata.grid_targets(3, True, True) == [(0.25, 0.25), (0.25, 0.75), (0.75, 0.25)]
    assert strata.grid_targets(3, True, False) == [(1 / 6, 0.5), (0.5, 0.5), (5 / 6, 0.5)]
    assert strata.grid_targets(2, False, True) == [(0.5, 0.25), (0.5, 0.75)]
    assert strata.grid_targets(1, True, True) == [(0.5, 0.5)]


def test_ranks_scale_to_0_1_and_a_constant_coordinate_is_one_half():
    np.testing.assert_array_equal(strata.ranks([3.0, 1.0, 2.0]), [1.0, 0.0, 0.5])
    np.testing.assert_array_equal(strata.ranks([2.0, 2.0, 2.0]), [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(strata.ranks([None, None]), [0.5, 0.5])


def test_choose_takes_the_nearest_candidate_to_each_target_once():
    # ranks (angle, friction): p0 (0, 0), p1 (0.25, 1), p2 (0.5, 0.5), p3 (0.75, 0.25), p4 (1, 0.75)
    points = [(10.0, 0.5), (12.0, 0.9), (14.0, 0.7), (16.0, 0.6), (18.0, 0.8)]
    # target (0.25, 0.25): p0 and p2 at 0.125 (the earlier wins); (0.25, 0.75): p1 at 0.0625;
    # (0.75, 0.25): p3 at 0; (0.75, 0.75): p4 at 0.0625 (p2 at 0.125)
    assert strata.choose(points, 4) == [0, 1, 3, 4]
    assert strata.choose(points, 4, exclude=[0]) == [2, 1, 3, 4]
    # a constant friction (no friction range): K angle levels
    assert strata.choose([(a, None) for a, _ in points], 2) == [1, 3]
    with pytest.raises(ValueError, match="cannot choose 5 of 4"):
        strata.choose(points, 5, exclude=[2])


def stratified(k: int, seed: int = 1, **evaluation):
    return validate_config(
        fake_config(
            env={"id": "HunterSlope-v1"},
            seed=seed,
            evaluation={
                "scenarios": k,
                "stratify": True,
                "courses": ["slope1"],
                "randomize": RANDOMIZE,
                **evaluation,
            },
        )
    )


@requires_real_env
def test_the_draw_function_is_what_a_real_reset_draws():
    from hunter_env.interface.randomization import (
        randomization_draw,  # the env: only where it imports
    )

    dr = {k: v for k, v in RANDOMIZE.items() if k != "reset_noise_scale"}
    for course in ("slope1", "slope2"):
        env = workers.env_for(
            scenarios.make_scenarios("HunterSlope-v1", {}, 1, RANDOMIZE, [course], [0])[0]
        )
        for seed in (0, 17, 3384515731, 2**32 + 5):
            env.reset(seed=seed)
            config = env.unwrapped.sim.config
            draw = randomization_draw(seed, course, **dr)
            assert draw.friction == config.contact.friction
            assert draw.trunk_mass_scale == config.trunk_mass_scale
            assert draw.slope_angles_deg == tuple(s.angle_deg for s in config.course.segments)
            assert draw.first_slope_deg == config.course.segments[1].angle_deg
    # and without randomization: nothing drawn, the course's own angles
    plain = randomization_draw(3, "slope1")
    assert (plain.friction, plain.trunk_mass_scale, plain.first_slope_deg) == (None, None, 15.0)


@requires_real_env
def test_stratified_scenarios_cover_the_first_slope_angle_and_the_friction():
    from hunter_env.interface.randomization import randomization_draw

    dr = {k: v for k, v in RANDOMIZE.items() if k != "reset_noise_scale"}
    for k in (4, 8):
        chosen = scenarios.tuning_scenarios(stratified(k))
        assert chosen == scenarios.tuning_scenarios(stratified(k))  # deterministic
        pool = scenarios.tuning_seeds(1, strata.POOL_PER_SCENARIO * k)
        seeds = [sc.reset_seed for sc in chosen]
        assert len(set(seeds)) == k and set(seeds) <= set(pool)
        draws = [randomization_draw(s, "slope1", **dr) for s in pool]
        angles = np.array([d.first_slope_deg for d in draws])
        frictions = np.array([d.friction for d in draws])
        for sc in chosen:  # each record's draw is the seed's
            d = randomization_draw(sc.reset_seed, "slope1", **dr)
            assert dict(sc.draw) == {"first_slope_deg": d.first_slope_deg, "friction": d.friction}
        got = np.array([dict(sc.draw)["first_slope_deg"] for sc in chosen])
        mu = np.array([dict(sc.draw)["friction"] for sc in chosen])
        # the angle levels sit at the quantiles (i + 0.5) / (K / 2) of the pool
        levels = np.quantile(angles, (np.arange(k // 2) + 0.5) / (k // 2))
        assert np.abs(got - np.repeat(levels, 2)).max() < 0.5  # deg
        assert got.min() < np.quantile(angles, 0.3) and got.max() > np.quantile(angles, 0.7)
        # slippery and grippy alike at every level: friction near the pool's 25 % and 75 %
        low, high = np.quantile(frictions, [0.25, 0.75])
        assert np.abs(mu[0::2] - low).max() < 0.02 and np.abs(mu[1::2] - high).max() < 0.02
        # the steep and slippery corner is among them
        assert any(a > 17.0 and f < 0.62 for a, f in zip(got, mu, strict=True))
    # another run seed: other seeds, the same strata
    other = scenarios.tuning_scenarios(stratified(4, seed=2))
    assert {sc.reset_seed for sc in other}.isdisjoint(s.reset_seed for s in chosen[:4])


def test_stratify_errors_name_the_key():
    with pytest.raises(ConfigError) as info:
        validate_config(
            fake_config(evaluation={"scenarios": 2, "stratify": True, "randomize": RANDOMIZE})
        )
    assert [str(i) for i in info.value.issues] == [
        "evaluation.stratify: evolve_fake_env:FakeHunter-v0 gives no randomization draw for a "
        "seed (evolve/config/envs.py)"
    ]
    gait_env = {"id": GAIT_QUALIFIED_ID, "kwargs": {}}
    with pytest.raises(ConfigError, match="set evaluation.randomize.slope_jitter_deg > 0 or"):
        validate_config(fake_config(env=gait_env, evaluation={"scenarios": 2, "stratify": True}))
    with pytest.raises(ConfigError, match="evaluation.stratify: at most 256 scenarios, got 300"):
        validate_config(
            fake_config(
                env=gait_env,
                evaluation={"scenarios": 300, "stratify": True, "randomize": RANDOMIZE},
            )
        )


#: K = 4 stratified on the fake env with gait options: gait genes, a fixed gait option
STRAT = {
    "env": {"id": GAIT_QUALIFIED_ID, "kwargs": {"noise": 5.0, "goal_steps": 2, "fall_below": 40.0}},
    "genes": {**fake_config()["genes"], "gait.period_s": {"low": 0.6, "high": 0.9}},
    "fixed": {**fake_config()["fixed"], "gait.beta": 9.0},
    "evaluation": {"scenarios": 4, "stratify": True, "randomize": RANDOMIZE},
}


def test_a_stratified_run_with_gait_genes_is_the_same_on_one_and_two_workers(tmp_path):
    ref, run_dir = start(tmp_path, "ref", **STRAT)
    one, _ = start(tmp_path, "one", workers=1, **STRAT)
    assert snapshot(one) == snapshot(ref)
    best = json.loads((run_dir / "best.json").read_text())
    draw = evolve_fake_env.FakeGaitHunterEnv.randomization_draw
    dr = {k: v for k, v in RANDOMIZE.items() if k != "reset_noise_scale"}
    pool = scenarios.tuning_seeds(3, 4 * strata.POOL_PER_SCENARIO)
    points = [tuple(draw(s, **dr)) for s in pool]
    assert [r["reset_seed"] for r in best["scenarios"]] == [
        pool[i] for i in strata.choose(points, 4)
    ]
    gait = {"period_s": best["genes"]["gait.period_s"], "beta": 9.0}
    for r in best["scenarios"]:
        assert r["gait"] == gait
        d = draw(r["reset_seed"], **dr)
        assert r["draw"] == {"first_slope_deg": d.first_slope_deg, "friction": d.friction}


# -- variants: a scenario's own env arguments ------------------------------------------------------
VARIANTS = [
    {"course": "slope1", "friction": 0.4},
    {"course": {"kind": "cross_slope", "lateral_deg": 10.0, "base": "flat"}},
    {"course": "flat", "pushes": [{"impulse_n_s": 20.0, "direction_deg": 90.0, "time_s": 3.0}]},
]


def test_variants_cycle_over_the_scenarios_with_the_tuning_seeds():
    config = validate_config(
        fake_config(
            env={"id": "HunterSlope-v1", "kwargs": {"lateral_balance": True}},
            seed=5,
            evaluation={
                "scenarios": 4,
                "variants": VARIANTS,
                "randomize": {"reset_noise_scale": 0.02},
            },
        )
    )
    got = scenarios.tuning_scenarios(config)
    base = {"lateral_balance": True, "reset_noise_scale": 0.02}
    assert [sc.env_kwargs for sc in got] == [{**base, **VARIANTS[i % 3]} for i in range(4)]
    assert [sc.reset_seed for sc in got] == scenarios.tuning_seeds(5, 4)
    assert [sc.course for sc in got] == ["slope1", "variant 1", "flat", "slope1"]


def test_variant_errors_name_their_keys():
    def issues(**evaluation):
        with pytest.raises(ConfigError) as info:
            validate_config(
                fake_config(
                    env={"id": "HunterSlope-v1", "kwargs": {"friction": 0.5}},
                    evaluation=evaluation,
                ),
                probe=True,
            )
        return [str(i) for i in info.value.issues]

    assert issues(variants=[{"course": "flat"}], courses=["slope1"]) == [
        "evaluation.variants: not with evaluation.courses: give each scenario's course in its "
        "variant"
    ]
    got = issues(
        variants=[{"frictoin": 0.4}, {"friction": 0.3}, {"reset_noise_scale": 0.1}],
        randomize={"reset_noise_scale": 0.02},
    )
    assert got[0].startswith("evaluation.variants.0.frictoin: not an argument of HunterSlope-v1")
    assert "did you mean 'friction'" in got[0]
    assert got[1:] == [
        "evaluation.variants.1.friction: env.kwargs.friction is set too; set it in one place",
        "evaluation.variants.2.reset_noise_scale: evaluation.randomize.reset_noise_scale is set "
        "too; set it in one place",
    ]
    got = issues(variants=[{"course": "flat"}, {"course": {"kind": "stairs", "rise_m": 9.0}}])
    assert len(got) == 1 and got[0].startswith("evaluation.variants.1: gym.make(")
    assert issues(variants=[]) and issues(variants=[{"course": "flat"}] * 1001)
