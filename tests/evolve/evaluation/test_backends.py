"""The process backend: order-preserving parallel map, one env per worker, and a killed worker
that neither hangs the map nor loses an evaluation."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from functools import partial
from pathlib import Path

import pytest
from evolve_testutil import REPO, process_worker_pids, reference, run_with_timeout, spec_for

from evolve.config.engines import ENGINES
from evolve.evaluation import backends, fitness
from evolve.evaluation.backends import ProcessBackend, WorkerCrashError
from evolve.evaluation.batch import evaluate_batch, evaluate_genes, warm_up

GENOMES = [
    [0.065 + 0.0015 * i, 0.03 + 0.002 * i, 0.44 + 0.0007 * i, 0.11 + 0.002 * i] for i in range(12)
]


def test_map_keeps_order_uses_all_workers_and_builds_one_env_each():
    spec = spec_for(noise=0.3, step_sleep_s=0.02)
    with ProcessBackend(spec, workers=2) as backend:
        results = evaluate_batch(backend, spec, GENOMES).results
    assert [r.fitness for r in results] == reference(spec, GENOMES)
    pids = {r.worker for r in results}
    assert len(pids) == 2 and os.getpid() not in pids
    for pid in pids:  # every evaluation of a worker used the same env instance
        instances = {r.score["env_instance"] for r in results if r.worker == pid}
        assert len(instances) == 1


def test_a_worker_killed_mid_map_is_replaced_and_nothing_is_lost():
    spec = spec_for(step_sleep_s=0.1)  # 0.2 s per evaluation, 12 of them on 2 workers
    expected = reference(spec, GENOMES)
    with ProcessBackend(spec, workers=2) as backend:
        warm_up(backend)
        victim = process_worker_pids(backend)[0]
        killer = threading.Timer(0.3, os.kill, (victim, signal.SIGKILL))
        killer.start()
        start = time.monotonic()
        batch = run_with_timeout(partial(evaluate_batch, backend, spec, GENOMES), 60)
        elapsed = time.monotonic() - start
        killer.join()
        assert backend.restarts >= 1
        assert victim not in process_worker_pids(backend)
    assert [r.fitness for r in batch.results] == expected
    assert all(r.ok for r in batch.results)
    assert elapsed < 30


def test_a_worker_killed_while_idle_is_replaced_at_the_next_map():
    spec = spec_for()
    with ProcessBackend(spec, workers=2) as backend:
        first = evaluate_batch(backend, spec, GENOMES[:4]).fitnesses
        victim = process_worker_pids(backend)[0]
        os.kill(victim, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # until the executor has noticed
            try:
                os.waitpid(victim, os.WNOHANG)
            except ChildProcessError:
                break
            time.sleep(0.05)
        second = run_with_timeout(partial(evaluate_batch, backend, spec, GENOMES[:4]), 60)
    assert second.fitnesses == first == reference(spec, GENOMES[:4])


def test_an_individual_that_kills_every_worker_is_given_up_after_max_attempts():
    spec = spec_for(crash_above={"stride_m": 0.0745})  # genomes 7.. kill their worker
    genomes = GENOMES[:8]
    with ProcessBackend(spec, workers=2) as backend:
        batch = run_with_timeout(partial(evaluate_batch, backend, spec, genomes), 90)
        assert backend.restarts >= backends.MAX_ATTEMPTS
        with pytest.raises(WorkerCrashError, match="died 3 times"):
            run_with_timeout(
                partial(backend.map, partial(fitness.evaluate, spec), genomes[6:8]), 90
            )
    status = [r.status for r in batch.results]
    assert status[-1] == "lost" and "died 3 times" in batch.results[-1].reason
    assert batch.results[-1].fitness == spec.failure_fitness
    # the others were evaluated, perhaps after being caught in a crash
    assert status[:6] == ["ok"] * 6
    assert [r.fitness for r in batch.results[:6]] == reference(spec, genomes[:6])


def test_evaluate_genes_reports_timings_and_works_under_spawn():
    spec = spec_for(noise=0.2)
    batch = run_with_timeout(
        partial(evaluate_genes, spec, GENOMES[:6], workers=2, start_method="spawn"), 120
    )
    assert batch.fitnesses == reference(spec, GENOMES[:6])
    assert batch.startup_s > 0 and batch.wall_s > 0
    assert batch.evals_per_s == pytest.approx(6 / batch.wall_s)
    assert all(r.seconds > 0 and r.steps == 2 for r in batch.results)


def test_backend_registry_and_interface():
    assert set(backends.BACKENDS) == {"process", "dask"}
    with pytest.raises(ValueError, match="unknown backend 'mpi'; allowed: process, dask"):
        backends.make_backend("mpi", None, 2)
    backend = backends.make_backend("process", None, 3, start_method="fork")
    assert isinstance(backend, backends.Backend) and backend.workers == 3
    with pytest.raises(ValueError, match="workers must be >= 1"):
        ProcessBackend(None, 0)


# -- only the evaluation a lost worker was running is charged -------------------------------------
def busy_items(backend) -> dict[int, int]:
    """worker pid -> the item of the current batch it runs (the pool's own bookkeeping)."""
    return {w.pid: w.task[1] for w in backend._pool.busy()}


def kill_busy_worker(backend, killed: list, item: int | None = None, timeout_s=20.0) -> None:
    """SIGKILL a worker once it runs ``item`` (any item if None), 0.1 s into it."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        busy = {p: i for p, i in busy_items(backend).items() if p not in killed}
        match = [p for p, i in busy.items() if item is None or i == item]
        if match:
            time.sleep(0.1)
            os.kill(match[0], signal.SIGKILL)
            killed.append(match[0])
            return
        time.sleep(0.01)
    raise AssertionError(f"no worker seen running item {item}")


def test_three_worker_deaths_lose_no_evaluation_that_was_waiting_or_elsewhere():
    # 10 evaluations of 0.6 s on 2 workers, a busy worker killed 3 times 0.35 s apart: each kill
    # costs the one evaluation that worker ran, charged once; nothing is lost (it was 10 of 10)
    spec = spec_for(step_sleep_s=0.3)
    genomes = GENOMES[:10]
    killed: list[int] = []

    def killer():
        for _ in range(3):
            time.sleep(0.25)
            kill_busy_worker(backend, killed)

    with ProcessBackend(spec, workers=2) as backend:
        warm_up(backend)
        thread = threading.Thread(target=killer)
        thread.start()
        batch = run_with_timeout(partial(evaluate_batch, backend, spec, genomes), 60)
        thread.join()
        assert backend.restarts == 3 and len(killed) == 3
    assert [r.status for r in batch.results] == ["ok"] * 10
    assert batch.fitnesses == reference(spec, genomes)


def test_an_evaluation_whose_worker_dies_3_times_is_lost_the_ones_waiting_are_not(caplog):
    # one worker: item 0 is killed 3 times while it runs; items 1 and 2 never started then
    spec = spec_for(step_sleep_s=0.15)
    genomes = GENOMES[:3]
    killed: list[int] = []
    with ProcessBackend(spec, workers=1) as backend:
        killer = threading.Thread(
            target=lambda: [kill_busy_worker(backend, killed, item=0) for _ in range(3)]
        )
        killer.start()
        batch = run_with_timeout(partial(evaluate_batch, backend, spec, genomes), 60)
        killer.join()
    assert [r.status for r in batch.results] == ["lost", "ok", "ok"]
    assert batch.results[0].reason == (
        "the worker process died 3 times while this evaluation was running on it "
        "(killed by SIGKILL; killed by SIGKILL; killed by SIGKILL)"
    )
    assert batch.fitnesses[1:] == reference(spec, genomes[1:])
    charged = [r.getMessage() for r in caplog.records if "attempt" in r.getMessage()]
    assert [m.split("(item ")[1][:17] for m in charged] == [
        "0, attempt 1 of 3",
        "0, attempt 2 of 3",
        "0, attempt 3 of 3",
    ]


def test_an_evaluation_that_survives_two_deaths_keeps_its_result():
    spec = spec_for(step_sleep_s=0.15)
    genomes = GENOMES[:2]
    killed: list[int] = []
    with ProcessBackend(spec, workers=1) as backend:
        killer = threading.Thread(
            target=lambda: [kill_busy_worker(backend, killed, item=1) for _ in range(2)]
        )
        killer.start()
        batch = run_with_timeout(partial(evaluate_batch, backend, spec, genomes), 60)
        killer.join()
        assert backend.restarts == 2
    assert [r.status for r in batch.results] == ["ok", "ok"]
    assert batch.fitnesses == reference(spec, genomes)


def test_the_engines_a_config_may_name_are_the_backends_there_are():
    assert tuple(backends.BACKENDS) == ENGINES


# a main process with two workers of the pool, one busy for a minute, the other idle
ORPHANS = """
import multiprocessing, os, sys, time
from evolve.evaluation.pool import WorkerPool
from evolve.evaluation.workers import init_worker

if __name__ == "__main__":
    context = multiprocessing.get_context(sys.argv[1])
    pool = WorkerPool(2, context, init_worker, (None, os.getpid()))
    pool.fill()
    ready = 0
    while ready < 2:
        ready += sum(event.kind == "ready" for event in pool.wait(30))
    pool.send(pool.workers[0], "busy", time.sleep, 60)
    print(*(w.pid for w in pool.workers), flush=True)
    time.sleep(60)
"""


def _state(pid: int) -> str:
    """The process's state letter in /proc (Z: a zombie; "" if it is gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return ""


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize("method", ["fork", "spawn", "forkserver"])
def test_workers_exit_when_the_main_process_dies_though_it_is_not_reaped(tmp_path, method):
    script = tmp_path / "main.py"
    script.write_text(ORPHANS)
    main = subprocess.Popen(
        [sys.executable, str(script), method], stdout=subprocess.PIPE, text=True, cwd=REPO
    )
    try:
        workers = [int(pid) for pid in main.stdout.readline().split()]
        assert len(workers) == 2 and all(_state(w) in ("R", "S") for w in workers)
        os.kill(main.pid, signal.SIGKILL)  # and not reaped: a zombie, which os.kill(pid, 0) finds
        start = time.monotonic()
        while any(_state(w) not in ("", "Z") for w in workers) and time.monotonic() - start < 10:
            time.sleep(0.02)
        gone_s = time.monotonic() - start
        assert _state(main.pid) == "Z"
        assert gone_s < 3.0, f"workers {workers} still alive after {gone_s:.1f} s"
    finally:
        main.kill()
        main.wait()
