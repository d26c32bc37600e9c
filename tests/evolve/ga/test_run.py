"""The GA run, in process on the fake env: same results whatever the workers, resume identical to
an uninterrupted run, checkpoints, refusals, failed individuals, the files written."""

from __future__ import annotations

import csv
import json
import re

import pytest
from evolve_testutil import fake_config, write_config

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config
from evolve.evaluation.backends import MAX_ATTEMPTS
from evolve.evaluation.fitness import EvalSpec
from evolve.ga import run
from evolve.ga.checkpoint import checkpoint_path, list_checkpoints, load_checkpoint, prepare_resume
from evolve.ga.run import RunError
from evolve.ga.toolbox import TIMING_COLUMNS
from evolve.records import provenance


def snapshot(state) -> dict:
    """Everything of a finished run that must be reproducible (not the wall-clock columns)."""
    return {
        "generation": state.generation,
        "population": [(list(i), i.fitness.values, i.generation) for i in state.population],
        "hall_of_fame": [(list(i), i.fitness.values) for i in state.hall_of_fame],
        "logbook": [
            {k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in state.logbook
        ],
        "random_state": state.random_state,
        "evaluations": state.evaluations,
    }


def start(tmp_path, name: str, lines: list | None = None, stop_after=None, **changes):
    config = validate_config(fake_config(**changes))
    run_dir = tmp_path / name
    run_dir.mkdir()
    sink = lines.append if lines is not None else (lambda line: None)
    state = run.start(config, run_dir, stop_after=stop_after, progress=sink)
    return state, run_dir


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted 4-generation run with 2 workers (noise: the reset seed matters)."""
    lines: list[str] = []
    state, run_dir = start(
        tmp_path_factory.mktemp("ref"), "ref", lines, env={"kwargs": {"noise": 0.5}}
    )
    return state, run_dir, lines


def test_one_and_two_workers_give_identical_runs(tmp_path, reference):
    state2, _, _ = reference
    state1, _ = start(tmp_path, "one", workers=1, env={"kwargs": {"noise": 0.5}})
    assert snapshot(state1) == snapshot(state2)


def test_resume_after_generation_k_equals_the_uninterrupted_run(tmp_path, reference):
    full, _, _ = reference
    for k in (1, 2, 3):
        part, run_dir = start(tmp_path, f"cut{k}", stop_after=k, env={"kwargs": {"noise": 0.5}})
        assert part.generation == k
        assert [n for n, _ in list_checkpoints(run_dir)] == list(range(1, k + 1))
        lines: list[str] = []
        resumed = run.resume(prepare_resume(run_dir), progress=lines.append)
        assert lines[0] == f"resuming {run_dir} after generation {k}/4"
        # no generation run twice: one progress line per remaining generation
        assert [line.split()[1] for line in lines[1:]] == [f"{g}/4" for g in range(k + 1, 5)]
        assert snapshot(resumed) == snapshot(full)
        assert [row["gen"] for row in resumed.logbook] == [1, 2, 3, 4]


def test_checkpoint_holds_the_state_after_its_generation(reference):
    state, run_dir, _ = reference
    payload = load_checkpoint(checkpoint_path(run_dir, 4))
    assert (
        payload["fingerprint"]
        == validate_config(fake_config(env={"kwargs": {"noise": 0.5}})).fingerprint()
    )
    assert snapshot(payload["state"]) == snapshot(state)
    two = load_checkpoint(checkpoint_path(run_dir, 2))["state"]
    assert two.generation == 2 and len(two.logbook) == 2
    assert not list(run_dir.rglob("*.tmp"))  # atomic writes leave no temporary files


def test_files_of_a_run(reference):
    state, run_dir, lines = reference
    names = {p.name for p in run_dir.iterdir()}
    assert {
        "config.yaml",
        "versions.json",
        "logbook.csv",
        "hall_of_fame.json",
        "best.json",
        "run.log",
        "checkpoints",
    } <= names
    assert "fitness.png" not in names  # the GA core draws no figure (the CLI does)
    rows = list(csv.DictReader((run_dir / "logbook.csv").open()))
    assert [int(r["gen"]) for r in rows] == [1, 2, 3, 4]
    assert int(rows[0]["evals"]) == 8  # the whole initial population
    assert sum(int(r["evals"]) for r in rows) == state.evaluations
    # elitism 1: at most 7 new individuals, each simulated or (an identical genome) reused
    assert all(int(r["evals"]) + int(r["reused"]) <= 7 for r in rows[1:])
    maxima = [float(r["max"]) for r in rows]
    assert maxima == sorted(maxima)  # elitism: the best never gets worse
    for r in rows:  # where each generation's time went, on the reference's 2 workers
        t = {k: float(r[k]) for k in TIMING_COLUMNS}
        assert t["simulate_s"] > 0 and t["bookkeeping_s"] >= 0
        parts = t["simulate_s"] / 2 + t["wait_s"] + t["bookkeeping_s"]
        assert parts == pytest.approx(t["wall_s"], rel=1e-9)
    # each row holds the writing of the checkpoint before it; the first had none before it
    assert float(rows[0]["checkpoint_s"]) < 0.05
    assert all(0 < float(r["checkpoint_s"]) < 5.0 for r in rows[1:])
    best = json.loads((run_dir / "best.json").read_text())
    assert best["fitness"] == pytest.approx(maxima[-1], rel=1e-12)
    assert best["fitness"] == state.hall_of_fame[0].fitness.values[0]
    assert list(best["action"]) == [
        "stride_m",
        "foot_height_m",
        "initial_position_m",
        "bending_m",
        "mass_kg",
        "stiffness_n_per_m",
    ]
    assert (
        best["action"]["mass_kg"] == 18.0
        and best["genes"]["stride_m"] == best["action"]["stride_m"]
    )
    assert best["score"]["S_t"] == pytest.approx(best["fitness"], rel=1e-12)
    assert float(rows[-1]["best_stride_m"]) == best["genes"]["stride_m"]
    hof = json.loads((run_dir / "hall_of_fame.json").read_text())["entries"]
    assert [e["rank"] for e in hof] == [1, 2, 3]
    assert [e["fitness"] for e in hof] == sorted((e["fitness"] for e in hof), reverse=True)
    versions = json.loads((run_dir / "versions.json").read_text())
    assert {
        "python",
        "mujoco",
        "gymnasium",
        "deap",
        "hunter",
        "config_fingerprint",
        "hunter_env_source",
        "evolve_source",
    } <= set(versions)
    assert versions["hunter_env_source"] == provenance.source_hash("hunter_env") != "not installed"
    assert len(lines) == 4 and lines[0].startswith("gen 1/4  best ")
    assert "evals/s" in lines[0] and "left ~" in lines[0]
    assert "run complete: 4 generations" in (run_dir / "run.log").read_text()


def test_resume_refuses_another_config(tmp_path):
    _, run_dir = start(tmp_path, "r", stop_after=1)
    cfg = run_dir / "config.yaml"
    cfg.write_text(cfg.read_text().replace("seed: 3", "seed: 4"))
    with pytest.raises(ConfigError, match="written by another config"):
        prepare_resume(run_dir)


def test_resume_may_change_the_workers_and_logs_the_ones_it_uses(tmp_path, reference):
    full, _, _ = reference
    _, run_dir = start(tmp_path, "w", stop_after=2, env={"kwargs": {"noise": 0.5}})
    point = prepare_resume(run_dir, workers=1)
    assert point.config.workers == 1 and point.state.generation == 2
    resumed = run.resume(point, progress=lambda line: None)
    assert snapshot(resumed) == snapshot(full)
    log = (run_dir / "run.log").read_text().splitlines()
    starts = [line for line in log if "individuals" in line]
    assert len(starts) == 2
    assert "8 individuals, 2 process worker(s), seed 3" in starts[0]
    assert "8 individuals, 1 process worker(s), seed 3" in starts[1]  # what ran, not config.yaml


def test_evolve_resume_workers_1_runs_and_logs_one_worker(tmp_path, reference, capsys):
    full, _, _ = reference
    _, run_dir = start(tmp_path, "cli", stop_after=1, env={"kwargs": {"noise": 0.5}})
    assert cli.main(["resume", str(run_dir), "--workers", "1"]) == 0
    assert "evaluating on 1 process worker(s)" in capsys.readouterr().out
    starts = [line for line in (run_dir / "run.log").read_text().splitlines() if "x 8 ind" in line]
    assert [s.split("individuals, ")[1] for s in starts] == [
        "2 process worker(s), seed 3",
        "1 process worker(s), seed 3",
    ]
    assert "workers: 2" in (run_dir / "config.yaml").read_text()  # the run's setting is kept
    assert snapshot(load_checkpoint(checkpoint_path(run_dir, 4))["state"]) == snapshot(full)
    assert (run_dir / "fitness.png").read_bytes()[:4] == b"\x89PNG"  # drawn by the CLI


def test_evolve_run_and_resume_build_the_eval_spec_once(tmp_path, monkeypatch, capsys):
    built = []
    real = EvalSpec.from_config.__func__

    def counted(cls, config):
        built.append(config.name)
        return real(cls, config)

    monkeypatch.setattr(EvalSpec, "from_config", classmethod(counted))
    path = write_config(tmp_path / "c.yaml", fake_config(ga={"generations": 2}))
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    assert built == ["fake"]  # one spec: the backend's and the loop's
    assert cli.main(["resume", str(tmp_path / "out")]) == 0  # already complete
    assert built == ["fake", "fake"]
    assert "already complete (2/2 generations)" in capsys.readouterr().out


def test_resume_refuses_other_package_versions_unless_forced(tmp_path, monkeypatch):
    _, run_dir = start(tmp_path, "v", stop_after=1)
    real = provenance.versions()
    monkeypatch.setattr(provenance, "versions", lambda: {**real, "deap": "0.9"})
    with pytest.raises(ConfigError, match=r"other package versions \(deap .* -> now 0.9\)"):
        prepare_resume(run_dir)
    state = run.resume(prepare_resume(run_dir, force=True), progress=lambda line: None)
    assert state.generation == 4


def test_resume_of_a_finished_run_runs_nothing(reference):
    state, run_dir, _ = reference
    lines: list[str] = []
    again = run.resume(prepare_resume(run_dir), progress=lines.append)
    assert lines == [f"{run_dir}: already complete (4/4 generations)"]
    assert snapshot(again) == snapshot(state)


def test_resume_without_a_checkpoint_is_bad_input(tmp_path):
    (tmp_path / "config.yaml").write_text(validate_config(fake_config()).to_yaml())
    with pytest.raises(ConfigError, match="no checkpoint yet"):
        prepare_resume(tmp_path)
    with pytest.raises(ConfigError, match="not a run directory"):
        prepare_resume(tmp_path / "nope")


def test_diverging_individuals_get_the_failure_fitness_and_the_run_finishes(tmp_path):
    state, run_dir = start(
        tmp_path,
        "div",
        failure_fitness=-5.0,
        env={"kwargs": {"unstable_above": {"stride_m": 0.075}}},
    )
    assert state.generation == 4
    assert state.failures > 0
    everyone = [ind for row in [state.population, list(state.hall_of_fame)] for ind in row]
    for ind in everyone:
        if ind[0] > 0.075:
            assert ind.fitness.values == (-5.0,) and ind.status == "unstable"
        else:
            assert ind.fitness.values[0] > 0 and ind.status == "ok"
    assert state.hall_of_fame[0][0] <= 0.075  # a failure is never the best
    rows = list(csv.DictReader((run_dir / "logbook.csv").open()))
    assert sum(int(r["failed"]) for r in rows) == state.failures
    log = (run_dir / "run.log").read_text()
    assert log.count("failed (unstable): info['sim_unstable'] after 1 env steps") == state.failures


def test_an_env_that_always_raises_stops_the_run(tmp_path):
    with pytest.raises(RunError, match="every evaluation failed, e.g. RuntimeError: injected"):
        start(tmp_path, "err", env={"kwargs": {"raise_above": {"stride_m": 0.0}}})


def test_checkpoint_is_json_of_plain_state(reference):
    _, run_dir, _ = reference
    raw = json.loads(checkpoint_path(run_dir, 1).read_text())
    assert set(raw) == {"format", "version", "checksum", "content"}
    assert set(raw["content"]["versions"]) == set(provenance.RESULT_PACKAGES)


def test_reusing_the_fitness_of_identical_genomes_changes_nothing_but_the_cost(tmp_path):
    # no mutation, always crossover: the population collapses and clones appear
    ga = {"generations": 6, "crossover_prob": 1.0, "mutation_prob": 0.0, "tournament_size": 3}
    on, _ = start(tmp_path, "on", ga={**ga, "reuse_fitness": True})
    off, _ = start(tmp_path, "off", ga={**ga, "reuse_fitness": False})

    def trajectory(state):
        return (
            [(list(i), i.fitness.values) for i in state.population],
            [(list(i), i.fitness.values) for i in state.hall_of_fame],
            [(r["min"], r["mean"], r["max"], r["std"]) for r in state.logbook],
        )

    assert trajectory(on) == trajectory(off)
    reused = sum(r["reused"] for r in on.logbook)
    assert reused > 0 and sum(r["reused"] for r in off.logbook) == 0
    assert on.evaluations + reused == off.evaluations
    assert len(on.known) == on.evaluations  # one entry per distinct genome simulated


def test_workers_that_die_building_the_env_stop_the_run_with_a_clear_error(tmp_path):
    with pytest.raises(RunError, match="every evaluation failed") as error:
        start(tmp_path, "crash", env={"kwargs": {"crash_on_init": True}})
    # The pool gives up once MAX_ATTEMPTS start deaths in a row are counted; the 2 workers can
    # die within one wait, so the count it reports is MAX_ATTEMPTS or one more, never fewer.
    deaths = re.search(
        r"the worker process died (\d+) times in a row as it started", str(error.value)
    )
    assert deaths is not None, str(error.value)
    assert MAX_ATTEMPTS <= int(deaths.group(1)) <= MAX_ATTEMPTS + 1
