"""Disks, pipes, displays and long work: a disk that is full before the first write (injected:
a real full tmpfs needs root), output streams that cannot be written, a reader of stdout that
leaves, a display that cannot be opened, counts too large to hold, progress of long work, and the
one table formatter."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import time

import pytest
from evolve_testutil import (
    REPO,
    evolve_command,
    fake_config,
    requires_real_env,
    run_evolve,
    subprocess_env,
    write_config,
)

from evolve import cli
from evolve.commands import evaluate
from evolve.commands import replay as replay_module
from evolve.commands.plots import plot_fitness
from evolve.commands.summary import format_score
from evolve.config.schema import MAX_POPULATION, MAX_WORKERS
from evolve.ga import progress
from evolve.ga.checkpoint import list_checkpoints
from evolve.ga.progress import Meter
from evolve.paper import cli as paper_cli
from evolve.records import streams
from hunter_env.interface.actions import default_action
from hunter_env.interface.display import viewer_unavailable
from hunter_env.names import ACTION_NAMES


def cli_run(capsys, *argv) -> tuple[int, str]:
    """``evolve ARGV`` in this process: (exit code, stderr)."""
    code = cli.main([str(a) for a in argv])
    return code, capsys.readouterr().err


def no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")  # a write names no file


# -- 1. a disk that is full before the first write ------------------------------------------------
def test_a_run_on_a_full_disk_exits_2_naming_its_lock_and_leaves_no_directory(
    tmp_path, capsys, monkeypatch
):
    path = write_config(tmp_path / "c.yaml", fake_config(ga={"generations": 2, "population": 4}))
    monkeypatch.setattr(os, "pwrite", no_space)  # the run's first write: its pid into .lock
    out = tmp_path / "full" / "r"
    code, err = cli_run(capsys, "run", path, "--out", out)
    assert (code, err) == (2, f"evolve: cannot create/write {out}/.lock: No space left on device\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]  # full/ and r/ removed


@pytest.mark.parametrize("command", ["replay", "evaluate"])
def test_replay_and_evaluate_on_a_full_disk_exit_2_before_the_episodes_leaving_nothing(
    fake_run, tmp_path, capsys, monkeypatch, command
):
    monkeypatch.setattr(os, "fsync", no_space)  # every atomic write fails, as on a full disk
    monkeypatch.setattr(evaluate, "evaluate_gaits", pytest.fail)  # no episode may run
    out = tmp_path / "full" / "p"
    code, err = cli_run(capsys, command, fake_run, "--out", out)
    assert (code, err) == (2, f"evolve: cannot create/write {out}: No space left on device\n")
    assert list(tmp_path.iterdir()) == []  # the folders made for it are removed again


def test_a_figure_that_cannot_be_written_leaves_no_file(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "fsync", no_space)
    target = tmp_path / "fitness.png"
    with pytest.raises(OSError) as info:
        plot_fitness([{"gen": 1, "min": 0.0, "mean": 1.0, "max": 2.0}], target)
    assert (info.value.errno, info.value.filename) == (errno.ENOSPC, str(target))
    assert list(tmp_path.iterdir()) == []  # no 0-byte PNG, no temporary file


# -- 17. evaluate into a place it cannot write: before the episodes -------------------------------
def test_evaluate_into_an_unwritable_out_or_run_dir_exits_2_before_the_episodes(
    fake_run, tmp_path, capsys, monkeypatch
):
    monkeypatch.setattr(evaluate, "evaluate_gaits", pytest.fail)  # no episode may run
    (tmp_path / "README.md").write_text("a file")
    code, err = cli_run(capsys, "evaluate", fake_run, "--out", tmp_path / "README.md" / "e")
    assert (code, err) == (
        2,
        f"evolve: cannot create/write {tmp_path / 'README.md' / 'e'}: Not a directory\n",
    )

    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(os, "fsync", read_only)  # a read-only run dir (root ignores chmod)
    code, err = cli_run(capsys, "evaluate", fake_run)
    assert (code, err) == (
        2,
        f"evolve: cannot create/write {fake_run / 'evaluate'}: Read-only file system\n",
    )
    assert not (fake_run / "evaluate").exists()


class ClosedPipe:
    """A stdout whose reader has gone: every write raises EPIPE; its descriptor is a real pipe's
    (that :func:`streams.silence` points at the null device)."""

    def __init__(self) -> None:
        read, self.fd = os.pipe()
        os.close(read)

    def write(self, text: str) -> int:
        raise BrokenPipeError(errno.EPIPE, "Broken pipe")

    def flush(self) -> None:
        pass

    def fileno(self) -> int:
        return self.fd


# -- 2. both output streams closed -----------------------------------------------------------------
def quick_config(tmp_path):
    config = fake_config(ga={"generations": 3, "population": 4})
    return write_config(tmp_path / "c.yaml", config)


def test_a_run_with_stdout_and_stderr_on_a_full_device_finishes_and_logs_to_run_log(tmp_path):
    out = tmp_path / "run"
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            evolve_command() + ["run", str(quick_config(tmp_path)), "--out", str(out)],
            cwd=REPO,
            env=subprocess_env(),
            stdout=full,
            stderr=full,
            timeout=120,
        )
    assert proc.returncode == 0
    assert [n for n, _ in list_checkpoints(out)] == [1, 2, 3]
    assert {"best.json", "logbook.csv", "fitness.png"} <= {p.name for p in out.iterdir()}
    log = (out / "run.log").read_text()
    assert "gen 3/3" in log and "run complete" in log


def test_a_run_piped_with_its_stderr_into_head_1_finishes(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        evolve_command() + ["run", str(quick_config(tmp_path)), "--out", str(out)],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,  # 2>&1 | head -1
    )
    first = proc.stdout.readline()
    proc.stdout.close()
    try:
        rc = proc.wait(timeout=120)
    finally:
        proc.kill()
    assert first.startswith(b"fake: ") and rc == 0
    assert [n for n, _ in list_checkpoints(out)] == [1, 2, 3]
    assert "run complete" in (out / "run.log").read_text()


def test_a_run_directory_holding_only_its_lock_is_explained_and_run_again(tmp_path, capsys):
    half = tmp_path / "p"
    half.mkdir()
    (half / ".lock").write_text("")  # a run killed before it wrote its config.yaml
    why = (
        f"  - {half}: a run that stopped before it wrote its config.yaml (the directory holds only "
        f".lock): there is nothing to continue or show; start it again with: evolve run CONFIG "
        f"--out {half}\n"
    )
    for command in ("resume", "show"):
        code, err = cli_run(capsys, command, half)
        assert (code, err) == (2, f"evolve: {command}: 1 error\n{why}")
    code, _ = cli_run(capsys, "run", quick_config(tmp_path), "--out", half)
    assert code == 0 and [n for n, _ in list_checkpoints(half)] == [1, 2, 3]


def test_a_message_that_stderr_cannot_take_is_dropped_and_stderr_points_at_devnull(
    monkeypatch,
):
    stderr = ClosedPipe()
    monkeypatch.setattr(sys, "stderr", stderr)
    streams.problem("first")  # EPIPE: not raised
    assert os.path.samefile(f"/proc/self/fd/{stderr.fd}", os.devnull)


# -- 3. show, replay, evaluate --json into a closed pipe -------------------------------------------
def test_show_into_a_closed_pipe_exits_141_quietly(fake_run):
    proc = subprocess.Popen(
        evolve_command() + ["show", str(fake_run)],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # `| true`: the reader is gone before the first line
    try:
        rc = proc.wait(timeout=60)
    finally:
        proc.kill()
    assert (rc, proc.stderr.read()) == (streams.EXIT_READER_GONE, b"")


@pytest.mark.parametrize("argv", [["evaluate", "--courses", "1", "--json"], ["show"]])
def test_evaluate_json_and_show_into_a_closed_pipe_exit_141_after_writing_their_files(
    fake_run, tmp_path, capsys, monkeypatch, argv
):
    run_dir = shutil.copytree(fake_run, tmp_path / "run")
    monkeypatch.setattr(sys, "stdout", ClosedPipe())
    code = cli.main([argv[0], str(run_dir), *argv[1:]])
    assert code == 141
    assert "Traceback" not in capsys.readouterr().err
    if argv[0] == "evaluate":  # the results are in their files
        assert json.loads((run_dir / "evaluate" / "evaluate.json").read_text())["episodes"]


def test_reproduce_into_a_closed_pipe_exits_141_quietly(tmp_path, capsys, monkeypatch):
    def study(out, settings):  # the convergence study's results, without its simulations
        verdict = {"converged": True, "min_reached_share": 1.0, "yaw_spread_deg": 2.0}
        return {"meta": {"wall_s": 6.0}, "convergence": {"verdicts": {"slope1": verdict}}}

    monkeypatch.setattr(paper_cli, "reproduce_convergence", study)
    monkeypatch.setattr(sys, "stdout", ClosedPipe())
    code = cli.main(["reproduce", "--only", "convergence", "--out", str(tmp_path / "r")])
    assert code == streams.EXIT_READER_GONE and capsys.readouterr().err == ""


def test_a_result_on_a_full_stdout_exits_2_naming_stdout(fake_run, capsys, monkeypatch):
    class Full(ClosedPipe):
        def write(self, text: str) -> int:
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(sys, "stdout", Full())
    code, err = cli_run(capsys, "show", fake_run)
    assert (code, err) == (2, "evolve: cannot create/write <stdout>: No space left on device\n")


# -- 4. a scheduler address without a port ---------------------------------------------------------
@pytest.mark.parametrize("address", ["127.0.0.1", "tcp://scheduler"])
def test_a_scheduler_without_a_port_is_refused_at_once_without_a_traceback(tmp_path, address):
    start = time.monotonic()
    proc = run_evolve(
        "run", quick_config(tmp_path), "--scheduler", address, "--out", tmp_path / "o", timeout=60
    )
    assert proc.returncode == 2
    assert proc.stderr == (  # the command line's, not the config file's
        "evolve run: error: argument --scheduler: not a scheduler address: allowed "
        "[tcp|tls|ws|wss|ucx://]host:port (the port is required, 1-65535), e.g. "
        "tcp://10.0.0.5:8786, or null / 'local' for a LocalCluster on this machine (got "
        f"'{address}') (see evolve run --help)\n"
    )
    assert "Traceback" not in proc.stderr and not (tmp_path / "o").exists()
    assert time.monotonic() - start < 10  # no connection tried


def test_a_failed_connection_says_how_long_it_took_not_the_limit(monkeypatch):
    pytest.importorskip("distributed")
    from evolve.evaluation import dask_backend
    from evolve.evaluation.backends import BackendStartError

    def refused(*args, **kwargs):
        raise OSError(errno.ECONNREFUSED, "Connection refused")

    monkeypatch.setattr(dask_backend, "Client", refused)
    backend = dask_backend.DaskBackend(None, 1, "tcp://127.0.0.1:1", connect_timeout_s=5.0)
    with pytest.raises(BackendStartError) as info:
        backend._connect()
    assert str(info.value).startswith(
        "cannot reach the Dask scheduler at tcp://127.0.0.1:1 after 0.0 s "
        "(ConnectionRefusedError: [Errno 111] Connection refused); start one there"
    )


def test_an_address_dask_cannot_parse_is_refused_before_a_client_is_made(monkeypatch):
    pytest.importorskip("distributed")
    from evolve.evaluation import dask_backend
    from evolve.evaluation.backends import BackendStartError

    monkeypatch.setattr(dask_backend, "Client", pytest.fail)  # its __del__ prints a traceback
    backend = dask_backend.DaskBackend(None, 1, "127.0.0.1")  # given in code: no validation
    with pytest.raises(BackendStartError) as info:
        backend._connect()
    assert str(info.value) == (
        "cannot connect to the Dask scheduler at 127.0.0.1: missing port number in address "
        "'127.0.0.1'; give [scheme://]host:port, e.g. tcp://10.0.0.5:8786"
    )


# -- 5. a display that is set but cannot be opened -------------------------------------------------
DEAD_DISPLAY = ":9371"  # no X server listens there


def test_a_display_without_an_x_server_is_unavailable():
    environ = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "WAYLAND_DISPLAY")}
    reason = viewer_unavailable({**environ, "DISPLAY": DEAD_DISPLAY}, "linux")
    assert reason.startswith(f"the display (DISPLAY='{DEAD_DISPLAY}') cannot be opened (")
    assert reason.endswith(f"Failed to open display {DEAD_DISPLAY})")


def test_replay_viewer_on_a_dead_display_exits_2_before_the_episode(fake_run, capsys, monkeypatch):
    monkeypatch.setenv("DISPLAY", DEAD_DISPLAY)
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, err = cli_run(capsys, "replay", fake_run, "--viewer")
    assert code == 2
    assert err.startswith(
        f"evolve: replay: 1 error\n  - --viewer opens the MuJoCo viewer, but the display "
        f"(DISPLAY='{DEAD_DISPLAY}') cannot be opened ("
    )
    assert err.endswith(
        "run where a display is (or under xvfb-run), or write a video instead: --video FILE.mp4\n"
    )


# -- 10. counts too large to hold ------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, message",
    [
        (["evaluate", "runs/R", "--courses", "99999999999999999999"], "argument --courses: Input "
         "should be less than or equal to 10000 (got '99999999999999999999')"),
        (["evaluate", "runs/R", "--workers", "10000"], f"argument --workers: Input should be "
         f"less than or equal to {MAX_WORKERS} (got '10000')"),
        (["run", "smoke", "--workers", "513"], "argument --workers: Input should be less than or "
         "equal to 512 (got '513')"),
        (["resume", "runs/R", "--workers", "513"], "argument --workers: Input should be less "
         "than or equal to 512 (got '513')"),
        (["reproduce", "--workers", "513"], "argument --workers: Input should be less than or "
         "equal to 512 (got '513')"),
        (["run", "smoke", "--seed", str(2**64)], "argument --seed: Input should be less than or "
         f"equal to {2**63 - 1} (got '{2**64}')"),  # the command line's, not the config's
        (["replay", "runs/R", "--video", "x.gif", "--fps", "100000000"], f"argument --fps: Input "
         f"should be less than or equal to {replay_module.MAX_FPS} (got '100000000')"),
    ],
)  # fmt: skip
def test_sizes_past_their_bound_are_one_line_before_anything_starts(argv, message, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 2
    command = f"evolve {argv[0]}"
    assert capsys.readouterr().err == f"{command}: error: {message} (see {command} --help)\n"


def test_evaluate_refuses_a_course_given_twice_before_building_its_episodes(
    fake_run, tmp_path, capsys
):
    repeated = ["--course", "slope1"] * 2000  # 2000 x 10 000 x 3 episodes, held in memory
    start = time.monotonic()
    argv = ["evaluate", fake_run, "--courses", 10_000, "--out", tmp_path / "out", *repeated]
    code, err = cli_run(capsys, *argv)
    assert code == 2 and time.monotonic() - start < 5
    assert err == (
        "evolve: evaluate: 1 error\n  - --course slope1: given 2000 times; give each course once\n"
    )


def test_a_population_past_its_bound_is_refused_before_the_run_directory(tmp_path, capsys):
    path = write_config(tmp_path / "c.yaml", fake_config())
    out = tmp_path / "r"
    code, err = cli_run(capsys, "run", path, "--out", out, "--set", "ga.population=1000000000")
    assert code == 2 and not out.exists()
    assert err == (
        f"evolve: {path}: 1 error\n  - ga.population: Input should be less than or equal to "
        f"{MAX_POPULATION} (got 1000000000)\n"
    )


def test_evaluate_refuses_a_run_directory_that_asks_for_too_many_workers(
    fake_run, tmp_path, capsys
):
    run_dir = tmp_path / "run"
    shutil.copytree(fake_run, run_dir)
    config = run_dir / "config.yaml"
    config.write_text(config.read_text().replace("workers: 2", "workers: 100000"))
    code, err = cli_run(capsys, "evaluate", run_dir, "--courses", 1)
    assert code == 2 and not (run_dir / "evaluate" / "evaluate.json").exists()
    assert err == (
        f"evolve: {config}: 1 error\n  - workers: Input should be less than or equal to "
        f"{MAX_WORKERS} (got 100000)\n"
    )


@pytest.mark.parametrize("video", ["out.exe", "out"])
def test_replay_refuses_a_video_it_cannot_write_before_the_episode(
    fake_run, tmp_path, video, capsys
):
    code, err = cli_run(capsys, "replay", fake_run, "--video", tmp_path / video, "--out", tmp_path)
    assert code == 2 and list(tmp_path.iterdir()) == []  # no episode ran, no plot was drawn
    suffix = os.path.splitext(video)[1]
    assert err == (
        f"evolve: replay: 1 error\n  - --video {tmp_path / video}: not a video file evolve "
        f"writes: allowed suffixes .mp4, .gif (got {suffix!r})\n"
    )


# -- 18. progress of long work ---------------------------------------------------------------------
def test_the_meter_shows_done_elapsed_and_left_at_most_every_every_s_and_the_end_once(
    monkeypatch,
):
    clock = iter([0.0, 1.0, 2.5, 3.0, 3.5, 10.0, 11.0])
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    lines: list[str] = []
    meter = Meter("evaluate", 10, "episodes", every_s=2.0, sink=lines.append)  # t = 0
    meter.update(1)  # t = 1: shown less than 2 s ago (at the start)
    meter.update(2)  # t = 2.5: 2.5 s for 2, 8 left
    meter.update(10)  # t = 3: the end
    meter.update(10)  # t = 3.5: the end again: not shown
    assert lines == [
        "evaluate: 2/10 episodes  elapsed 0:00:02  left ~0:00:10",
        "evaluate: 10/10 episodes  elapsed 0:00:03  left ~0:00:00",
    ]
    short = Meter("replay", 2.4, "simulated s", every_s=2.0, sink=lines.append)  # t = 10
    short.update(2.4)  # t = 11: all of it in 1 s, less than every_s: nothing to show
    assert len(lines) == 2


@pytest.mark.slow
@requires_real_env
def test_a_replay_shows_its_progress_in_simulated_seconds_up_to_its_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(replay_module, "PROGRESS_EVERY_S", 0.0)  # every control step
    best = {
        "env": {"id": "HunterSlope-v1", "max_episode_steps": 2, "kwargs": {}},
        "action": dict(zip(ACTION_NAMES, map(float, default_action()), strict=True)),
        "reset_seed": 3,
        "fitness_key": "S_t",
    }
    lines: list[str] = []
    outcome = replay_module.replay(best, tmp_path, progress=lines.append)
    assert outcome.result.steps == 2  # 2 gait cycles of 0.8 s: at most 1.6 simulated s
    assert lines[0].startswith("replay: 0/1.6 simulated s (at most)  elapsed 0:00:0")
    assert lines[-1].startswith("replay: 1.6/1.6 simulated s (at most)  elapsed 0:00:")
    assert lines[-1].endswith("left ~0:00:00")
    done = [float(line.split()[1].split("/")[0]) for line in lines]
    assert done == sorted(done) and done.count(1.6) == 1  # one line per control step to the end


# -- 19. one table formatter -----------------------------------------------------------------------
def test_the_score_breakdown_aligns_long_keys():
    assert format_score({"S_t": 50.75, "min_velocity_m_s": 0.08, "fell": False, "V1": None}) == (
        "  S_t               50.75\n  min_velocity_m_s   0.08\n  fell              False"
    )
