"""Rare failure paths: a hung worker (the per-evaluation timeout, both backends), the permissions
of the files a run writes, and progress output into a pipe that closes."""

from __future__ import annotations

import csv
import errno
import importlib.util
import json
import logging
import os
import shutil
import signal
import stat
import subprocess
import threading
import time
from functools import partial

import gymnasium as gym
import numpy as np
import pytest
from evolve_testutil import (
    REPO,
    evolve_command,
    fake_config,
    process_worker_pids,
    reference,
    requires_real_env,
    run_evolve,
    run_with_timeout,
    spec_for,
    subprocess_env,
    write_config,
)

from evolve import cli
from evolve.commands.summary import summary
from evolve.config.errors import ConfigError
from evolve.config.load import load_config, validate_config
from evolve.evaluation import backends, pool
from evolve.evaluation.backends import ProcessBackend
from evolve.evaluation.batch import evaluate_batch, warm_up
from evolve.evaluation.fitness import run_episode
from evolve.evaluation.pool import EvalClock
from evolve.ga import checkpoint
from evolve.ga.checkpoint import list_checkpoints
from evolve.ga.outputs import write_run_files
from evolve.ga.run_dir import run_lock
from evolve.ga.toolbox import TIMING_COLUMNS
from evolve.records.atomicio import atomic_write, new_file_mode, write_json
from hunter_env.interface.actions import default_action
from hunter_env.names import ACTION_HIGH, ACTION_LOW

HAVE_DASK = importlib.util.find_spec("distributed") is not None
GENOMES = [
    [0.065 + 0.0015 * i, 0.03 + 0.002 * i, 0.44 + 0.0007 * i, 0.11 + 0.002 * i] for i in range(8)
]


def nap(seconds: float) -> float:
    """A call that takes ``seconds`` (the fork start method finds it in the child)."""
    time.sleep(seconds)
    return seconds


def lost(item, reason: str) -> str:
    return f"lost: {reason}"


# -- the timeout ----------------------------------------------------------------------------------
def test_the_automatic_timeout_is_20_medians_at_least_60_s_and_300_s_before_the_first():
    clock = EvalClock()
    assert clock.limit_s() == 300.0 and "no evaluation finished yet" in clock.rule()
    for seconds in (0.5, 0.7, 0.6):
        clock.record(seconds)
    assert clock.median_s() == 0.6 and clock.limit_s() == 60.0
    for seconds in (10.0, 11.0, 12.0, 13.0):
        clock.record(seconds)
    assert clock.median_s() == 10.0 and clock.limit_s() == 200.0
    assert clock.rule() == "eval_timeout_s: null, 20x the median 10 s, at least 60 s"
    assert clock.verdict(99.0, warned=False) is None
    assert clock.verdict(100.0, warned=False) == "warn"
    assert clock.verdict(100.0, warned=True) is None
    assert clock.verdict(200.0, warned=True) == "stop"
    assert clock.due_s(30.0, warned=False) == 70.0 and clock.due_s(30.0, warned=True) == 170.0
    fixed = EvalClock(2.5)
    fixed.record(100.0)
    assert fixed.limit_s() == 2.5 and fixed.rule() == "eval_timeout_s"
    with pytest.raises(ValueError, match="eval_timeout_s must be > 0"):
        EvalClock(0)


def test_eval_timeout_s_is_a_runtime_field_null_or_positive_seconds():
    config = validate_config(fake_config())
    assert config.eval_timeout_s is None and config.resolved()["eval_timeout_s"] is None
    timed = validate_config(fake_config(eval_timeout_s=90))
    assert timed.eval_timeout_s == 90.0
    assert timed.fingerprint() == config.fingerprint()  # it never changes a result that ends
    for bad in (0, -1, "10"):
        with pytest.raises(ConfigError) as info:
            validate_config(fake_config(eval_timeout_s=bad))
        assert [i.path for i in info.value.issues] == ["eval_timeout_s"]
    backend = backends.backend_for(timed, spec_for())
    assert backend.clock.limit_s() == 90.0


def test_a_stopped_worker_is_killed_at_the_timeout_and_its_evaluation_run_again(caplog):
    # SIGSTOP a worker in the middle of an evaluation of 0.2 s; eval_timeout_s 1.5
    spec = spec_for(step_sleep_s=0.1)
    stopped: list[int] = []

    def stop_one(backend):
        deadline = time.monotonic() + 20
        while not stopped and time.monotonic() < deadline:
            busy = backend._pool.busy()
            if busy:
                time.sleep(0.05)
                os.kill(busy[0].pid, signal.SIGSTOP)
                stopped.append(busy[0].pid)
            time.sleep(0.01)

    caplog.set_level(logging.WARNING, logger="evolve")
    try:
        with ProcessBackend(spec, workers=2, eval_timeout_s=1.5) as backend:
            warm_up(backend)
            thread = threading.Thread(target=stop_one, args=(backend,))
            thread.start()
            start = time.monotonic()
            batch = run_with_timeout(partial(evaluate_batch, backend, spec, GENOMES), 60)
            elapsed = time.monotonic() - start
            thread.join()
            assert stopped and stopped[0] not in process_worker_pids(backend)
            assert backend.restarts == 1
    finally:
        for pid in stopped:  # in case the backend did not kill it
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert [r.status for r in batch.results] == ["ok"] * len(GENOMES)
    assert batch.fitnesses == reference(spec, GENOMES)
    assert 1.5 < elapsed < 15
    messages = [r.getMessage() for r in caplog.records]
    warned = [m for m in messages if "has run for" in m]
    assert len(warned) == 1 and f"on worker process {stopped[0]}" in warned[0]
    assert "no result after 1.5 s (eval_timeout_s)" in warned[0]
    (hung,) = [m for m in messages if "hung" in m]
    assert hung.startswith("a worker process hung; restarting the pool and re-running 1")
    assert "attempt 1 of 3: no result within 1.5 s (eval_timeout_s), killed by SIGKILL)" in hung


def test_an_evaluation_that_always_hangs_is_given_up_after_3_timeouts_the_others_finish():
    with ProcessBackend(None, workers=2, eval_timeout_s=0.6) as backend:
        start = time.monotonic()
        out = run_with_timeout(partial(backend.map, nap, [0.05, 30.0, 0.05], on_lost=lost), 60)
        elapsed = time.monotonic() - start
        assert backend.restarts == 3
        again = run_with_timeout(partial(backend.map, nap, [0.05, 0.05]), 30)  # workers replaced
    assert out[0] == out[2] == 0.05 and again == [0.05, 0.05]
    assert out[1].startswith(
        "lost: the worker process hung 3 times while this evaluation was running on it "
        "(no result within 0.6 s (eval_timeout_s), killed by SIGKILL; "
    )
    assert 1.8 < elapsed < 15


def test_a_worker_that_dies_while_idle_charges_nothing():
    with ProcessBackend(None, workers=2) as backend:
        assert backend.map(nap, [0.01, 0.01]) == [0.01, 0.01]
        os.kill(process_worker_pids(backend)[0], signal.SIGKILL)
        time.sleep(0.2)
        out = run_with_timeout(partial(backend.map, nap, [0.05] * 4, on_lost=lost), 30)
        assert out == [0.05] * 4 and backend.restarts == 1


def test_an_exception_in_a_worker_is_raised_with_its_traceback_and_the_pool_goes_on():
    with ProcessBackend(None, workers=1) as backend:
        with pytest.raises(ValueError) as info:
            backend.map(nap, [-1.0])  # time.sleep(-1): ValueError in the worker
        assert isinstance(info.value.__cause__, pool.RemoteTraceback)
        assert "time.sleep(seconds)" in str(info.value.__cause__)
        assert backend.map(nap, [0.01]) == [0.01]


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed is not installed")
def test_a_stopped_dask_worker_is_killed_through_its_nanny_and_its_evaluation_run_again(caplog):
    spec = spec_for(step_sleep_s=0.1)
    stopped: list[int] = []
    caplog.set_level(logging.WARNING, logger="evolve")
    try:
        with backends.make_backend("dask", spec, 2, eval_timeout_s=1.5) as backend:
            backend.client.wait_for_workers(2, timeout=60)
            evaluate_batch(backend, spec, GENOMES[:2])  # both workers have built their env

            def stop_one():
                deadline = time.monotonic() + 20
                while not stopped and time.monotonic() < deadline:
                    with backend._running_lock:
                        pids = [task.pid for task in backend._running.values()]
                    if pids:
                        time.sleep(0.05)
                        os.kill(pids[0], signal.SIGSTOP)
                        stopped.append(pids[0])
                    time.sleep(0.01)

            thread = threading.Thread(target=stop_one)
            thread.start()
            batch = run_with_timeout(partial(evaluate_batch, backend, spec, GENOMES), 90)
            thread.join()
            backend.client.wait_for_workers(2, timeout=60)
            pids = set(backend.client.run(os.getpid).values())
    finally:
        for pid in stopped:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert stopped and stopped[0] not in pids
    assert [r.status for r in batch.results] == ["ok"] * len(GENOMES)
    assert batch.fitnesses == reference(spec, GENOMES)
    messages = [r.getMessage() for r in caplog.records]
    assert any("has run for" in m and f"(pid {stopped[0]})" in m for m in messages)
    (killed,) = [m for m in messages if "had no result within" in m]
    assert f"its worker process {stopped[0]} was killed; the scheduler runs" in killed


# -- the permissions of the files written ---------------------------------------------------------
@pytest.fixture(params=[0o022, 0o077, 0o002])
def umask(request):
    old = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(old)


def test_atomic_writes_honour_the_umask(umask, tmp_path):
    assert new_file_mode() == 0o666 & ~umask
    atomic_write(tmp_path / "a.txt", "x")
    write_json(tmp_path / "b.json", {"x": 1})
    (tmp_path / "plain.txt").write_text("x")  # what open() gives: the reference
    modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in tmp_path.iterdir()}
    assert modes == {"a.txt": 0o666 & ~umask, "b.json": 0o666 & ~umask, "plain.txt": modes["a.txt"]}


@pytest.mark.parametrize("mask", [0o022, 0o077])
def test_every_file_of_a_run_has_the_mode_the_umask_gives(tmp_path, mask):
    path = write_config(tmp_path / "c.yaml", fake_config(ga={"generations": 2, "population": 4}))
    out = tmp_path / "run"
    proc = subprocess.run(
        evolve_command() + ["run", str(path), "--out", str(out)],
        cwd=REPO,
        env=subprocess_env(),
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=lambda: os.umask(mask),
    )
    assert proc.returncode == 0, proc.stderr
    files = [p for p in out.rglob("*") if p.is_file()]
    assert {"best.json", "logbook.csv", "fitness.png", "run.log"} <= {p.name for p in files}
    modes = {str(p.relative_to(out)): oct(stat.S_IMODE(p.stat().st_mode)) for p in files}
    assert set(modes.values()) == {oct(0o666 & ~mask)}, modes


# -- progress into a pipe that closes -------------------------------------------------------------
def test_a_run_piped_into_a_reader_that_stops_early_finishes_and_writes_its_outputs(tmp_path):
    config = fake_config(ga={"generations": 6, "population": 4})
    config["env"]["kwargs"] = {"step_sleep_s": 0.02}
    path = write_config(tmp_path / "c.yaml", config)
    out = tmp_path / "run"
    proc = subprocess.Popen(
        evolve_command() + ["run", str(path), "--out", str(out)],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    first = proc.stdout.readline()  # `| head -1`: one line, then the reader is gone
    proc.stdout.close()
    try:
        rc = proc.wait(timeout=120)
    finally:
        proc.kill()
    stderr = proc.stderr.read().decode()
    assert first.startswith(b"fake: ")
    assert rc == 0, stderr
    assert stderr.splitlines() == [  # said once, no traceback
        "warning: stdout cannot be written (BrokenPipeError: [Errno 32] Broken pipe); the run "
        "goes on, its progress is in run.log"
    ]
    assert [n for n, _ in list_checkpoints(out)] == [1, 2, 3, 4, 5, 6]
    assert {"best.json", "logbook.csv", "fitness.png"} <= {p.name for p in out.iterdir()}
    log = (out / "run.log").read_text()
    assert "gen 6/6" in log and "run complete" in log


def test_a_batch_left_by_an_exception_does_not_hold_a_worker_of_the_next():
    with ProcessBackend(None, workers=2) as backend:
        backend.map(nap, [0.01, 0.01])  # both workers ready
        with pytest.raises(ValueError):
            backend.map(nap, [-1.0, 30.0])  # the error comes back while item 1 still runs
        start = time.monotonic()
        assert backend.map(nap, [0.5, 0.5]) == [0.5, 0.5]
        assert time.monotonic() - start < 0.95  # on both workers: item 1's was stopped


# -- output paths that cannot be written ----------------------------------------------------------
def cli_run(capsys, *argv) -> tuple[int, str]:
    """``evolve ARGV`` in this process: (exit code, stderr)."""
    code = cli.main([str(a) for a in argv])
    return code, capsys.readouterr().err


def logbook_rows(run_dir) -> list[dict]:
    with open(run_dir / "logbook.csv", newline="") as fh:
        return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in csv.DictReader(fh)]


@pytest.mark.parametrize("where", ["--out", "--set"])
def test_an_output_path_under_a_regular_file_exits_2_naming_it(
    tmp_path, capsys, monkeypatch, where
):
    monkeypatch.chdir(tmp_path)
    path = write_config(tmp_path / "c.yaml", fake_config(ga={"generations": 2, "population": 4}))
    (tmp_path / "README.md").write_text("a file")
    if where == "--out":
        code, err = cli_run(capsys, "run", path, "--out", "README.md/sub")
        assert err == "evolve: cannot create/write README.md/sub: Not a directory\n"
    else:
        code, err = cli_run(capsys, "run", path, "--set", "output_dir=README.md/x")
        assert err.startswith("evolve: cannot create/write README.md/x/fake-")
        assert err.endswith(": Not a directory\n") and err.count("\n") == 1
    assert code == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "c.yaml"]


def test_a_full_disk_mid_run_exits_2_and_the_run_resumes_to_the_uninterrupted_result(
    tmp_path, capsys, monkeypatch
):
    path = write_config(tmp_path / "c.yaml", fake_config(ga={"generations": 4, "population": 4}))
    whole = tmp_path / "whole"
    assert cli_run(capsys, "run", path, "--out", whole)[0] == 0
    real_write = checkpoint.atomic_write

    def full_at_generation_3(target, data):
        if target.name == "gen-0003.json":
            raise OSError(errno.ENOSPC, "No space left on device")  # a write names no file
        real_write(target, data)

    monkeypatch.setattr(checkpoint, "atomic_write", full_at_generation_3)
    cut = tmp_path / "cut"
    code, err = cli_run(capsys, "run", path, "--out", cut)
    assert code == 2
    assert err.splitlines() == [
        f"evolve: cannot create/write {cut}: No space left on device",
        f"  generations 1-2 are saved; once fixed, continue with: evolve resume {cut}",
    ]
    assert [n for n, _ in list_checkpoints(cut)] == [1, 2]
    monkeypatch.setattr(checkpoint, "atomic_write", real_write)
    assert cli_run(capsys, "resume", cut)[0] == 0
    assert logbook_rows(cut) == logbook_rows(whole) and len(logbook_rows(cut)) == 4
    best, reference_best = (json.loads((d / "best.json").read_text()) for d in (cut, whole))
    assert (best["genes"], best["fitness"]) == (reference_best["genes"], reference_best["fitness"])


# -- damaged or foreign input files ---------------------------------------------------------------
def test_a_config_that_is_not_utf8_exits_2_naming_the_file_line_and_byte(tmp_path, capsys):
    path = tmp_path / "c.yaml"
    path.write_bytes(b"name: x\n# caf\xe9\n")  # Latin-1
    code, err = cli_run(capsys, "run", path)
    assert code == 2
    assert err.splitlines() == [
        f"evolve: {path}: 1 error",
        "  - line 2: not UTF-8 text (byte 0xe9 at offset 13); a config is a YAML file in UTF-8",
    ]


def damage(run_dir, tmp_path, name: str, content: bytes):
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    (copy / name).write_bytes(content)
    return copy


def test_a_truncated_or_foreign_best_json_exits_2_naming_the_file_and_the_key(
    fake_run, tmp_path, capsys
):
    whole = (fake_run / "best.json").read_bytes()
    cut = damage(fake_run, tmp_path, "best.json", whole[:200])
    for command in ("replay", "show", "evaluate"):
        code, err = cli_run(capsys, command, cut)
        assert code == 2 and "Traceback" not in err
        assert (
            f"  - {cut / 'best.json'}: not a best.json of evolve, not valid JSON (truncated?): "
            in err
        )
    foreign = json.loads(whole)
    del foreign["env"]
    foreign["reset_seed"] = "7"
    (cut / "best.json").write_text(json.dumps(foreign))
    code, err = cli_run(capsys, "replay", cut)
    assert code == 2
    assert err.splitlines() == [
        "evolve: replay: 2 errors",
        f"  - {cut / 'best.json'}: env: required key is missing",
        f"  - {cut / 'best.json'}: reset_seed: Input should be a valid integer (got '7')",
    ]
    (cut / "best.json").write_text("[1, 2]")
    assert cli_run(capsys, "replay", cut) == (
        2,
        f"evolve: replay: 1 error\n  - {cut / 'best.json'}: not a best.json of evolve: a JSON "
        "list, not an object\n",
    )


@pytest.mark.parametrize(
    ("cut_to", "problem"),
    [
        (-10, "ends in the middle of line 3 (truncated)"),
        (None, "line 2: 3 fields, the header has 20 (truncated, or not a logbook.csv of evolve)"),
    ],
)
def test_a_truncated_logbook_exits_2_naming_the_file_and_line(
    fake_run, tmp_path, capsys, cut_to, problem
):
    text = (fake_run / "logbook.csv").read_bytes()
    content = text[:cut_to] if cut_to else text.splitlines(keepends=True)[0] + b"1,2,3\n"
    run_dir = damage(fake_run, tmp_path, "logbook.csv", content)
    assert cli_run(capsys, "show", run_dir) == (
        2,
        f"evolve: show: 1 error\n  - {run_dir / 'logbook.csv'}: {problem}\n",
    )


# -- a backend that cannot start, an --out that is a file -----------------------------------------
def unreachable(config, spec):
    raise backends.BackendStartError("cannot reach the Dask scheduler at tcp://10.0.0.5:8786")


@pytest.mark.parametrize(
    ("args", "left"),
    [
        ((), []),  # <output_dir>/<name>-<timestamp>: runs/ goes too
        (("--set", "output_dir=a/b"), []),
        (("--out", "new/run"), []),
        (("--out", "empty"), ["empty"]),  # the user's empty directory stays
    ],
)
def test_a_backend_that_cannot_start_leaves_no_directory(tmp_path, capsys, monkeypatch, args, left):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    write_config(tmp_path / "c.yaml", fake_config())
    monkeypatch.setattr(backends, "backend_for", unreachable)
    code, err = cli_run(capsys, "run", "c.yaml", *args)
    assert (code, err) == (2, "evolve: cannot reach the Dask scheduler at tcp://10.0.0.5:8786\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml", "empty"]
    assert not any((tmp_path / "empty").iterdir())


def test_an_out_that_is_a_file_is_not_offered_to_resume(tmp_path, capsys):
    path = write_config(tmp_path / "c.yaml", fake_config())
    code, err = cli_run(capsys, "run", path, "--out", path)
    assert (code, err) == (
        2,
        f"evolve: command line: 1 error\n  - --out {path}: exists and is not a directory; "
        "choose a new directory\n",
    )


# -- a run killed before its first checkpoint -----------------------------------------------------
def test_a_run_killed_before_its_first_checkpoint_is_resumed_from_generation_1(
    fake_run, tmp_path, capsys
):
    config = validate_config(fake_config(ga={"generations": 2, "population": 4}))  # fake_run's
    cut = tmp_path / "cut"
    cut.mkdir()
    write_run_files(cut, config)  # what a run has written when it is killed in generation 1
    (cut / ".logbook.csv.abcd1234.tmp").write_text("half")
    # every command gives the same advice, and it works
    assert f"0/2 generations, incomplete (resume with: evolve resume {cut})" in summary(cut)
    code, err = cli_run(capsys, "run", cut / "config.yaml", "--out", cut)
    assert code == 2 and f"continue that run with `evolve resume {cut}`" in err
    code, err = cli_run(capsys, "resume", cut, "--workers", "1")
    assert code == 0, err
    assert err.splitlines()[:2] == [
        f"warning: {cut}: no checkpoint yet (it stopped before its first generation finished); "
        "starting it from generation 1 with its config.yaml",
        "warning: removed 1 temporary file(s) of writes a kill interrupted: "
        ".logbook.csv.abcd1234.tmp",
    ]
    assert logbook_rows(cut) == logbook_rows(fake_run)
    assert (cut / "config.yaml").read_text() == config.to_yaml()  # --workers 1 ran it only
    assert [n for n, _ in list_checkpoints(cut)] == [1, 2]


# -- one process at a time runs a run -------------------------------------------------------------
def test_resume_and_run_out_of_a_locked_run_exit_2_naming_the_holder_and_touch_nothing(
    fake_run, tmp_path
):
    run_dir = tmp_path / "run"
    shutil.copytree(fake_run, run_dir)
    (run_dir / "checkpoints" / ".gen-0003.json.abcd1234.tmp").write_text("a write in progress")
    before = sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*"))
    with run_lock(run_dir, "test"):  # this process runs it
        resumed = run_evolve("resume", run_dir)
        again = run_evolve("run", run_dir / "config.yaml", "--out", run_dir)
    assert resumed.returncode == 2 and again.returncode == 2
    held = (
        f"{run_dir}: another process (pid {os.getpid()}) is running this run (it holds "
        f"{run_dir / '.lock'}); wait for it to end or stop it, then resume: evolve resume {run_dir}"
    )
    assert resumed.stderr.splitlines() == ["evolve: resume: 1 error", f"  - {held}"]
    assert again.stderr.splitlines() == ["evolve: command line: 1 error", f"  - {held}"]
    assert sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*")) == before


def test_two_resumes_side_by_side_the_second_exits_2_and_a_killed_holder_frees_the_run(tmp_path):
    config = fake_config(ga={"generations": 30, "population": 4})
    config["env"]["kwargs"] = {"step_sleep_s": 0.01}
    path = write_config(tmp_path / "c.yaml", config)
    run_dir, second = tmp_path / "run", None
    first = subprocess.Popen(
        evolve_command() + ["run", str(path), "--out", str(run_dir)],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while not list_checkpoints(run_dir) and time.monotonic() < deadline:
            time.sleep(0.05)
        first.send_signal(signal.SIGKILL)  # its workers may outlive it for a moment
        first.wait(30)
        second = subprocess.Popen(
            evolve_command() + ["resume", str(run_dir)],
            cwd=REPO,
            env=subprocess_env(),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        while (run_dir / ".lock").read_text().strip() != str(second.pid):
            assert second.poll() is None and time.monotonic() < deadline
            time.sleep(0.02)
        third = run_evolve("resume", run_dir)
        assert third.returncode == 2
        assert f"another process (pid {second.pid}) is running this run" in third.stderr
        assert second.wait(120) == 0, second.stderr.read()
    finally:
        for proc in (first, second):
            if proc is not None:
                proc.kill()
    assert [n for n, _ in list_checkpoints(run_dir)][-1] == 30


# -- the env's float32 action space ---------------------------------------------------------------
@requires_real_env
def test_the_float32_action_space_changes_no_result_of_a_run(tmp_path, capsys, monkeypatch):
    import hunter_env.env

    float64_box = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float64)  # the space before
    runs = {}
    for name, space in (("float32", None), ("float64", float64_box)):
        if space is not None:
            monkeypatch.setattr(hunter_env.env, "action_space", lambda space=space: space)
        out = tmp_path / name
        assert cli_run(capsys, "run", REPO / "configs" / "smoke.yaml", "--out", out)[0] == 0
        runs[name] = (logbook_rows(out), json.loads((out / "best.json").read_text())["fitness"])
    assert hunter_env.env.HunterEnv("flat").action_space.dtype == np.float64  # patched: it ran
    assert runs["float32"] == runs["float64"] and len(runs["float32"][0]) == 2


@requires_real_env
def test_run_episode_steps_the_env_with_the_float64_action(monkeypatch):
    import hunter_env.env

    env = gym.make("HunterSlope-v1", max_episode_steps=2)
    assert env.action_space.dtype == np.float32
    seen = []
    step = hunter_env.env.HunterEnv.step
    monkeypatch.setattr(
        hunter_env.env.HunterEnv, "step", lambda self, a: seen.append(a.copy()) or step(self, a)
    )
    action = default_action()
    action[0] = 0.0812345678901234  # not a float32
    run_episode(env, action, 1, "S_t", -1.0)
    assert [a.dtype for a in seen] == [np.float64] * 2
    assert all(a.tobytes() == action.tobytes() for a in seen)


# -- every error listed ---------------------------------------------------------------------------
def config_issues(*overrides, probe=False, path=REPO / "configs" / "smoke.yaml") -> list[str]:
    with pytest.raises(ConfigError) as info:
        load_config(path, overrides, probe=probe)
    return [str(i) for i in info.value.issues]


@requires_real_env
def test_a_malformed_env_section_does_not_hide_the_genes_fixed_and_kwargs_errors():
    issues = config_issues(
        "env.idd=x", "genes.stride_m.low=0.01", "fixed.mass_kg=99", "env.kwargs.frction=1"
    )
    assert [i.split(":")[0] for i in issues] == [
        "env.idd",
        "genes.stride_m.low",
        "fixed.mass_kg",
        "env.kwargs.frction",
    ]
    assert "did you mean 'friction'?" in issues[3]


@requires_real_env
def test_the_env_probe_names_every_bad_kwarg():
    issues = config_issues("env.kwargs.friction=-1", "env.kwargs.course=nowhere", probe=True)
    assert [i.split(":")[0] for i in issues] == ["env.kwargs.friction", "env.kwargs.course"]
    assert "friction must be a finite number > 0, got -1" in issues[0]
    assert "unknown course 'nowhere'" in issues[1]


def test_every_malformed_set_is_listed_with_the_configs_own_errors(tmp_path):
    path = write_config(tmp_path / "c.yaml", fake_config())
    issues = config_issues("a", "=c", "ga.population=[", "seed.x=1", "failure_fitness=3", path=path)
    assert [i.split(":")[0] for i in issues] == [
        "--set",
        "--set",
        "--set ga.population",
        "seed",
        "failure_fitness",
    ]
    assert issues[2].startswith("--set ga.population: not valid YAML")
