"""evolve replay: the recorder is a listener that changes nothing (the replay's fitness is the
plain episode's, bit for bit), one sample per control step, the plots written."""

import pytest
from evolve_testutil import fake_config

from evolve.commands.replay import fitness_matches, load_best, replay
from evolve.config.envs import make_env
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config
from evolve.evaluation.fitness import run_episode
from evolve.ga import run
from hunter_env.interface.actions import default_action
from hunter_env.names import ACTION_NAMES
from hunter_env.sim.simulation import DEFAULT_CONTROL_DT

pytestmark = pytest.mark.slow


def best_json(steps: int = 6) -> dict:
    action = [float(v) for v in default_action()]
    env = make_env("HunterSlope-v1", {}, steps)
    try:
        plain = run_episode(env, action, 3, "S_t", -1.0)
        control_dt = env.unwrapped.sim.config.control_dt
    finally:
        env.close()
    return {
        "env": {"id": "HunterSlope-v1", "max_episode_steps": steps, "kwargs": {}},
        "action": dict(zip(ACTION_NAMES, action, strict=True)),
        "reset_seed": 3,
        "fitness_key": "S_t",
        "failure_fitness": -1.0,
        "fitness": plain.fitness,
        "control_dt": control_dt,
    }


def test_the_replay_reproduces_the_episode_and_records_every_control_step(tmp_path):
    best = best_json()
    outcome = replay(best, tmp_path)
    assert outcome.result.fitness == best["fitness"] and outcome.stored_fitness == best["fitness"]
    assert fitness_matches(outcome.result.fitness, outcome.stored_fitness)
    trace = outcome.trace
    n = len(trace)
    assert n > outcome.result.steps and n % outcome.result.steps == 0  # whole env steps
    dt = best["control_dt"]
    assert trace.time_s == pytest.approx([dt * (i + 1) for i in range(n)])
    assert len(trace.rpy) == len(trace.foot_target) == len(trace.foot_world) == n
    assert trace.foot_world[0].shape == (4, 3) and trace.frames == []
    for path in outcome.files:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_load_best_names_what_is_missing(tmp_path):
    with pytest.raises(ConfigError, match="no best.json there"):
        load_best(tmp_path)


def test_the_replay_of_a_run_over_scenarios_is_its_scenario_0(tmp_path):
    """K = 2 stratified randomized slope1 scenarios and gait genes: the replay runs scenario 0
    (its course, randomization, seed and the gait options) and gets its recorded fitness."""
    config = validate_config(
        fake_config(
            env={"id": "HunterSlope-v1", "max_episode_steps": 3, "kwargs": {}},
            genes={**fake_config()["genes"], "gait.period_s": {"low": 0.6, "high": 0.9}},
            fixed={**fake_config()["fixed"], "gait.gamma": 3.5},
            evaluation={
                "scenarios": 2,
                "stratify": True,
                "courses": ["slope1"],
                "randomize": {"slope_jitter_deg": 5.0, "friction_range": [0.5, 0.9]},
            },
            ga={"generations": 1, "population": 2, "tournament_size": 2, "hall_of_fame": 1},
        )
    )
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    run.start(config, run_dir, progress=lambda line: None)
    best, _ = load_best(run_dir)
    zero = best["scenarios"][0]
    assert zero["gait"] == {"period_s": best["genes"]["gait.period_s"], "gamma": 3.5}
    outcome = replay(best, tmp_path / "plots")
    assert outcome.scenario.reset_seed == zero["reset_seed"] == best["reset_seed"]
    assert outcome.scenario.env_kwargs == {
        "slope_jitter_deg": 5.0,
        "friction_range": [0.5, 0.9],
        "course": "slope1",
    }
    assert outcome.result.fitness == zero["fitness"] == outcome.stored_fitness
    assert zero["fitness"] != best["fitness"]  # the aggregate of the two is not scenario 0's
    # a control step of 10 ms: the rounded period's cycles, 3 of them
    period = round(best["genes"]["gait.period_s"], 2)
    assert len(outcome.trace) == round(3 * period / DEFAULT_CONTROL_DT)
    # on another course: scenario 0's randomization and seed, nothing stored to compare with
    other = replay(best, tmp_path / "plots", course="slope2")
    assert other.stored_fitness is None and other.scenario.env_kwargs["course"] == "slope2"
    assert other.scenario.reset_seed == zero["reset_seed"]
