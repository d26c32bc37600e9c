"""The dask backend on a LocalCluster of 2 worker processes: the same results as the
process backend (smoke config, fake env, a run resumed on Dask); a worker killed mid-generation
loses no individual; one that kills every worker is given up; an unreachable scheduler fails within
seconds with exit 2; without dask installed, choosing it fails at validation with the install
command; importing evolve never imports dask."""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from functools import partial
from pathlib import Path

import pytest
from evolve_testutil import (
    REPO,
    fake_config,
    real_env_available,
    reference,
    run_evolve,
    run_with_timeout,
    spec_for,
    subprocess_env,
    write_config,
)

from evolve import cli
from evolve.config.engines import missing_requirement
from evolve.config.errors import ConfigError
from evolve.config.load import load_config, validate_config
from evolve.evaluation import backends, fitness, workers
from evolve.evaluation.backends import BackendStartError, ProcessBackend
from evolve.evaluation.batch import evaluate_batch
from evolve.evaluation.fitness import EvalSpec
from evolve.ga import run
from evolve.ga.checkpoint import list_checkpoints, load_checkpoint
from evolve.ga.toolbox import TIMING_COLUMNS

HAVE_DASK = importlib.util.find_spec("distributed") is not None
requires_dask = pytest.mark.skipif(
    not HAVE_DASK, reason='dask.distributed is not installed (pip install -e ".[cluster]")'
)
requires_real_env = pytest.mark.skipif(
    not real_env_available(), reason="hunter_env.env does not import"
)

SMOKE = REPO / "configs" / "smoke.yaml"
GENOMES = [
    [0.065 + 0.0015 * i, 0.03 + 0.002 * i, 0.44 + 0.0007 * i, 0.11 + 0.002 * i] for i in range(12)
]
#: 8 individuals x 4 generations on the fake env, 0.1 s per evaluation: a generation lasts long
#: enough on 2 workers to kill one in the middle of it
SLOW_RUN = {"env": {"kwargs": {"step_sleep_s": 0.05}}}


def results_of(run_dir: Path) -> dict:
    """What must not depend on the backend: the logbook without its wall-clock columns, the hall
    of fame (without the fake env's ``env_instance``, which counts the envs a worker process has
    built), and the final population with its fitnesses."""
    with open(run_dir / "logbook.csv", newline="") as fh:
        rows = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in csv.DictReader(fh)]
    hall_of_fame = json.loads((run_dir / "hall_of_fame.json").read_text())
    for entry in hall_of_fame["entries"]:
        for score in [entry["score"]] + [r["score"] for r in entry["scenarios"]]:
            score.pop("env_instance", None)
    state = load_checkpoint(list_checkpoints(run_dir)[-1][1])["state"]
    return {
        "logbook": rows,
        "hall_of_fame": hall_of_fame,
        "population": [(list(i), i.fitness.values) for i in state.population],
    }


def quiet(_line: str) -> None:
    pass


# -- without dask ---------------------------------------------------------------------------------
def test_importing_evolve_does_not_import_dask():
    code = (
        "import sys, evolve.cli, evolve.ga.run, evolve.evaluation.backends, evolve.config.load; "
        "evolve.cli.build_parser(); evolve.config.engines.missing_requirement('dask'); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=subprocess_env(),
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_without_dask_choosing_it_fails_at_validation_with_the_install_command(
    monkeypatch, tmp_path, capsys
):
    for name in ("dask", "distributed"):  # what an environment without the extra looks like
        monkeypatch.setitem(sys.modules, name, None)
    assert missing_requirement("process") is None
    with pytest.raises(ConfigError) as info:
        validate_config(fake_config(backend="dask"))
    (issue,) = [i for i in info.value.issues if i.path == "backend"]
    assert "dask, distributed" in issue.message and "not installed" in issue.message
    assert 'pip install -e ".[cluster]"' in issue.message
    with pytest.raises(BackendStartError, match=r"pip install -e \"\.\[cluster\]\""):
        backends.make_backend("dask", None, 2)

    path = write_config(tmp_path / "c.yaml", fake_config())
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--backend", "dask", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "backend: backend 'dask' needs dask, distributed" in err
    assert 'pip install -e ".[cluster]"' in err
    assert not out.exists()


def test_a_scheduler_needs_the_dask_backend(tmp_path, capsys):
    with pytest.raises(
        ConfigError,
        match="scheduler: a scheduler address is an option of the "
        "dask backend, but backend is 'process'",
    ):
        validate_config(fake_config(scheduler="tcp://10.0.0.5:8786"))
    path = write_config(tmp_path / "c.yaml", fake_config())
    assert (
        cli.main(
            [
                "run",
                str(path),
                "--backend",
                "process",
                "--scheduler",
                "h:8786",
                "--out",
                str(tmp_path / "out"),
            ]
        )
        == 2
    )
    assert "--scheduler is an option of the dask backend" in capsys.readouterr().err


# -- config ---------------------------------------------------------------------------------------
@requires_dask
@pytest.mark.parametrize(
    ("given", "stored"),
    [
        ("tcp://10.0.0.5:8786", "tcp://10.0.0.5:8786"),
        ("node7:8786", "node7:8786"),
        ("tls://[::1]:8786", "tls://[::1]:8786"),
        ("local", None),
        (None, None),
    ],
)
def test_scheduler_addresses_accepted(given, stored):
    config = validate_config(fake_config(backend="dask", scheduler=given))
    assert config.scheduler == stored
    # backend and scheduler are runtime settings: a run may resume on another one
    assert config.fingerprint() == validate_config(fake_config()).fingerprint()


@requires_dask
@pytest.mark.parametrize(
    "address",
    ["tcp:/host:8786", "http://host:8786", "host:99999", "two words:1", 8786, "tcp://scheduler"],
)
def test_bad_scheduler_addresses_are_refused_with_what_is_allowed(address):
    with pytest.raises(ConfigError) as info:
        validate_config(fake_config(backend="dask", scheduler=address))
    (issue,) = info.value.issues
    assert issue.path == "scheduler"
    assert "tcp://10.0.0.5:8786" in issue.message and "'local'" in issue.message


# -- an unreachable scheduler ---------------------------------------------------------------------
def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@requires_dask
def test_an_unreachable_scheduler_fails_within_seconds_with_exit_2_and_writes_nothing(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    write_config(tmp_path / "c.yaml", fake_config())
    start = time.monotonic()
    proc = run_evolve("run", "c.yaml", "--scheduler", address, cwd=tmp_path, timeout=60)
    elapsed = time.monotonic() - start
    assert proc.returncode == 2, proc.stderr
    assert f"cannot reach the Dask scheduler at {address} within 5 s" in proc.stderr
    assert "Traceback" not in proc.stderr
    # nothing written: no run directory, not even the config's runs/ (output_dir)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]
    assert elapsed < 20  # 5 s of connection attempts, plus starting Python


# -- a LocalCluster of 2 workers ------------------------------------------------------------------
@pytest.fixture(scope="module")
def cluster():
    if not HAVE_DASK:
        pytest.skip('dask.distributed is not installed (pip install -e ".[cluster]")')
    from evolve.evaluation.dask_backend import DaskBackend

    with DaskBackend(spec_for(noise=0.3), workers=2) as backend:
        yield backend


def test_map_keeps_order_builds_one_env_per_worker_and_merges_no_duplicates(cluster):
    spec = cluster.spec
    # each worker built its env as it joined, once
    assert sorted(builds for _, builds in cluster.client.run(workers.worker_status).values()) == [
        1,
        1,
    ]
    random.seed(11)
    ga_stream = random.getstate()
    results = evaluate_batch(cluster, spec, GENOMES).results
    assert random.getstate() == ga_stream  # dask drew nothing from the GA's random stream
    assert [r.fitness for r in results] == reference(spec, GENOMES)
    pids = {r.worker for r in results}
    assert len(pids) == 2 and os.getpid() not in pids
    assert pids == set(cluster.client.run(os.getpid).values())
    for pid in pids:  # every evaluation of a worker used the env built when it joined
        assert {r.score["env_instance"] for r in results if r.worker == pid} == {1}
    # identical inputs are separate tasks (the GA evaluates twins on purpose without reuse)
    tokens = cluster.map(os.urandom, [16] * 6)
    assert len(set(tokens)) == 6
    twins = cluster.map(partial(fitness.evaluate, spec), [GENOMES[0]] * 4)
    assert len({(r.worker, r.seconds) for r in twins}) == 4
    assert [r.fitness for r in twins] == reference(spec, GENOMES[:1]) * 4


@pytest.fixture(scope="module")
def slow_reference(tmp_path_factory):
    """The fake-env run of SLOW_RUN on the process backend, uninterrupted."""
    config = validate_config(fake_config(**SLOW_RUN))
    out = tmp_path_factory.mktemp("reference")
    with ProcessBackend(EvalSpec.from_config(config), workers=2) as backend:
        run.start(config, out, backend=backend, progress=quiet)
    return config, results_of(out)


def kill_a_busy_worker(backend, killed: list, timeout_s: float = 30) -> None:
    """SIGKILL the process of the first worker seen running an evaluation, mid-evaluation."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        busy = [w for w, keys in backend.client.processing().items() if keys]
        if busy:
            pid = backend.client.run(os.getpid)[busy[0]]
            time.sleep(0.03)  # into its 0.1 s evaluation
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
            return
        time.sleep(0.01)


def test_a_worker_killed_mid_generation_loses_no_individual(cluster, slow_reference, tmp_path):
    config, expected = slow_reference
    restarts = cluster.restarts
    killed: list[int] = []
    killer = threading.Thread(target=kill_a_busy_worker, args=(cluster, killed))
    killer.start()
    lines: list[str] = []
    start = time.monotonic()
    run_with_timeout(
        partial(run.start, config, tmp_path, backend=cluster, progress=lines.append), 90
    )
    elapsed = time.monotonic() - start
    killer.join()
    assert len(killed) == 1, "no worker was seen busy"
    assert [line.split()[1] for line in lines] == ["1/4", "2/4", "3/4", "4/4"]
    got = results_of(tmp_path)
    assert got == expected  # the same individuals, fitnesses, hall of fame as without a kill
    assert all(row["failed"] == "0" for row in got["logbook"])
    assert cluster.restarts == restarts + 1
    # the nanny replaced the killed process
    cluster.client.wait_for_workers(2, timeout=30)
    pids = set(cluster.client.run(os.getpid).values())
    assert len(pids) == 2 and killed[0] not in pids
    assert elapsed < 60


def test_an_individual_that_kills_every_worker_is_given_up_as_lost(cluster):
    spec = spec_for(crash_above={"stride_m": 0.0745})  # genome 7 kills its worker
    genomes = GENOMES[:8]
    batch = run_with_timeout(partial(evaluate_batch, cluster, spec, genomes), 120)
    status = [r.status for r in batch.results]
    assert status == ["ok"] * 7 + ["lost"]
    assert batch.results[-1].reason.startswith("3 Dask workers died")
    assert batch.results[-1].fitness == spec.failure_fitness
    assert [r.fitness for r in batch.results[:7]] == reference(spec, genomes[:7])
    cluster.client.wait_for_workers(2, timeout=30)


def test_a_process_run_resumed_on_a_running_scheduler_ends_identically(
    cluster, slow_reference, tmp_path, capsys
):
    config, expected = slow_reference
    with ProcessBackend(EvalSpec.from_config(config), workers=2) as backend:
        run.start(config, tmp_path, backend=backend, stop_after=2, progress=quiet)
    address = cluster.cluster.scheduler_address
    assert cli.main(["resume", str(tmp_path), "--scheduler", address]) == 0
    stdout = capsys.readouterr().out
    assert f"evaluating on 2 Dask worker(s) of the scheduler at {address}" in stdout
    assert [line.split()[1] for line in stdout.splitlines() if line.startswith("gen ")] == [
        "3/4",
        "4/4",
    ]
    assert results_of(tmp_path) == expected


# -- the smoke config on the real env -------------------------------------------------------------
@requires_real_env
@requires_dask
def test_smoke_config_gives_the_same_run_on_process_and_dask(smoke_run, tmp_path):
    # smoke_run (conftest.py): the same command on the config's backend, process
    assert "backend: process" in (smoke_run / "config.yaml").read_text()
    out = tmp_path / "dask"
    proc = run_evolve("run", SMOKE, "--backend", "dask", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "backend: dask" in (out / "config.yaml").read_text()
    assert results_of(out) == results_of(smoke_run)
    assert [row["gen"] for row in results_of(out)["logbook"]] == ["1", "2"]


@requires_real_env
def test_smoke_config_without_fitness_reuse_same_run_on_process_and_dask(cluster, tmp_path):
    config = load_config(SMOKE, ["ga.reuse_fitness=false", "ga.generations=3"])
    spec = EvalSpec.from_config(config)
    for name in ("process", "dask"):
        (tmp_path / name).mkdir()
    with ProcessBackend(spec, workers=2) as backend:
        run.start(config, tmp_path / "process", backend=backend, progress=quiet)
    run.start(config, tmp_path / "dask", backend=cluster, progress=quiet)
    got, expected = results_of(tmp_path / "dask"), results_of(tmp_path / "process")
    assert got == expected
    # without reuse every offspring is simulated, twins included
    assert [row["reused"] for row in got["logbook"]] == ["0"] * 3
