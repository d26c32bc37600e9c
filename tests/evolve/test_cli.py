"""`evolve` end to end, started the way a user starts it (the console script, in a subprocess), on
the real HunterSlope-v1 with configs/smoke.yaml: every output written; the same results with 1 or
2 workers, under fork or spawn, after a SIGKILLed worker, after a SIGKILLed run and `evolve
resume`; replay reproduces the best fitness; show, --help, exit codes; no command unpickles a
planted checkpoint."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import pickle
import shutil
import signal
import subprocess
import threading
import time
import types
from pathlib import Path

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

from evolve.ga.checkpoint import checkpoint_path, list_checkpoints, load_checkpoint
from evolve.ga.toolbox import TIMING_COLUMNS

pytestmark = requires_real_env

SMOKE = REPO / "configs" / "smoke.yaml"
#: a 4-generation smoke run with 8-cycle episodes: long enough to interrupt
LONGER = ("--set", "ga.generations=4", "--set", "env.max_episode_steps=8")


def results_of(run_dir: Path) -> dict:
    """What must be identical between equivalent runs: logbook without the wall-clock columns,
    hall of fame, best, and the last checkpoint's population and random state."""
    with open(run_dir / "logbook.csv", newline="") as fh:
        rows = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in csv.DictReader(fh)]
    last = list_checkpoints(run_dir)[-1][1]
    state = load_checkpoint(last)["state"]
    return {
        "logbook": rows,
        "hall_of_fame": json.loads((run_dir / "hall_of_fame.json").read_text()),
        "best": json.loads((run_dir / "best.json").read_text()),
        "population": [(list(i), i.fitness.values) for i in state.population],
        "random_state": state.random_state,
    }


@pytest.fixture(scope="module")
def longer_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("longer") / "run"
    proc = run_evolve("run", SMOKE, "--out", out, *LONGER)
    assert proc.returncode == 0, proc.stderr
    return out


def test_smoke_run_writes_every_output(smoke_run):  # conftest.py's
    out = smoke_run
    for name in (
        "config.yaml",
        "versions.json",
        "logbook.csv",
        "hall_of_fame.json",
        "best.json",
        "fitness.png",
        "run.log",
        "checkpoints/gen-0001.json",
        "checkpoints/gen-0002.json",
    ):
        assert (out / name).is_file(), name
    assert not list(out.rglob("*.pkl"))  # checkpoints are data (JSON), not pickles
    stdout = (out / "stdout.txt").read_text()
    progress = [line for line in stdout.splitlines() if line.startswith("gen ")]
    assert [line.split()[1] for line in progress] == ["1/2", "2/2"]
    assert all("evals/s" in line and "left ~" in line for line in progress)
    rows = list(csv.DictReader((out / "logbook.csv").open()))
    assert [int(r["gen"]) for r in rows] == [1, 2] and int(rows[0]["evals"]) == 4
    assert all(float(r["wall_s"]) > 0 for r in rows)
    best = json.loads((out / "best.json").read_text())
    assert best["fitness"] == pytest.approx(float(rows[-1]["max"]), rel=1e-12)
    assert best["score"]["S_t"] == pytest.approx(best["fitness"], rel=1e-12)
    assert best["score"]["S_t"] == pytest.approx(
        best["score"]["S_theta"] + best["score"]["S_vmin"] + best["score"]["S_vmax"], rel=1e-12
    )
    assert best["action"]["mass_kg"] == 18.0 and best["action"]["stiffness_n_per_m"] == 3000.0
    assert 0.065 <= best["genes"]["stride_m"] <= 0.085
    versions = json.loads((out / "versions.json").read_text())
    from importlib.metadata import version

    for package in ("mujoco", "gymnasium", "deap", "numpy", "hunter"):
        assert versions[package] == version(package)
    assert (out / "fitness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_same_results_with_one_worker_and_under_spawn(smoke_run, tmp_path):
    expected = results_of(smoke_run)
    one = tmp_path / "one"
    proc = run_evolve("run", SMOKE, "--out", one, "--workers", "1")
    assert proc.returncode == 0, proc.stderr
    assert results_of(one) == expected
    spawn = tmp_path / "spawn"
    proc = run_evolve("run", SMOKE, "--out", spawn, "--set", "start_method=spawn")
    assert proc.returncode == 0, proc.stderr
    assert "start_method: spawn" in (spawn / "config.yaml").read_text()
    assert results_of(spawn) == expected


def _children(pid: int) -> list[int]:
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                cmdline = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid == pid and b"resource_tracker" not in cmdline:
                kids.append(int(entry.name))
    return kids


def _state(pid: int) -> str:
    """The process's state letter in /proc (R running, S sleeping, Z zombie; "" if gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return ""


def _a_busy_worker(pid: int, within_s: float = 5.0) -> int | None:
    """A worker of ``pid`` that is running (computing an evaluation, not waiting for one)."""
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        for worker in _children(pid):
            if _state(worker) == "R":
                return worker
        time.sleep(0.001)
    return None


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def test_a_worker_killed_mid_generation_does_not_hang_or_change_the_run(longer_run, tmp_path):
    out = tmp_path / "killed-worker"
    proc = subprocess.Popen(
        evolve_command() + ["run", str(SMOKE), "--out", str(out), *LONGER],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    killed: list[int] = []

    def watch() -> None:
        for line in proc.stdout:
            if line.startswith("gen 1/4") and not killed:
                # a worker busy with one of generation 2's evaluations (an idle one's death
                # costs no evaluation, and the pool says so)
                worker = _a_busy_worker(proc.pid)
                if worker is not None:
                    os.kill(worker, signal.SIGKILL)
                    killed.append(worker)

    reader = threading.Thread(target=watch, daemon=True)
    reader.start()
    try:
        rc = proc.wait(timeout=120)
    finally:
        proc.kill()
    reader.join(5)
    stderr = proc.stderr.read()
    assert killed, "no worker process found to kill"
    assert rc == 0, stderr
    assert "a worker process died; restarting the pool and re-running" in stderr
    assert results_of(out) == results_of(longer_run)


def test_a_killed_run_resumes_to_the_uninterrupted_result(longer_run, tmp_path):
    out = tmp_path / "killed-run"
    proc = subprocess.Popen(
        evolve_command() + ["run", str(SMOKE), "--out", str(out), *LONGER],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not checkpoint_path(out, 2).exists():
            assert proc.poll() is None, "the run ended before it could be interrupted"
            assert time.monotonic() < deadline
            time.sleep(0.02)
        workers = _children(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)  # the main process only: its workers must follow
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert workers and not any(_alive(w) for w in workers), "orphaned workers"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    done = [n for n, _ in list_checkpoints(out)]
    assert done[-1] in (2, 3)  # killed during generation 3 or 4
    resumed = run_evolve("resume", out)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resuming {out} after generation {done[-1]}/4" in resumed.stdout
    ran = [line.split()[1] for line in resumed.stdout.splitlines() if line.startswith("gen ")]
    assert ran == [f"{g}/4" for g in range(done[-1] + 1, 5)]  # none twice
    assert results_of(out) == results_of(longer_run)


def test_resume_refuses_an_edited_config(smoke_run, tmp_path):
    import shutil

    copy = tmp_path / "edited"
    shutil.copytree(smoke_run, copy)
    cfg = copy / "config.yaml"
    cfg.write_text(cfg.read_text().replace("crossover_prob: 0.9", "crossover_prob: 0.8"))
    proc = run_evolve("resume", copy)
    assert proc.returncode == 2
    assert "was written by another config" in proc.stderr


def test_replay_reproduces_the_best_fitness_and_plots(smoke_run, tmp_path):
    best = json.loads((smoke_run / "best.json").read_text())
    proc = run_evolve("replay", smoke_run, "--out", tmp_path / "plots")
    assert proc.returncode == 0, proc.stderr
    assert f"S_t = {best['fitness']:.6g} (ok)" in proc.stdout
    assert "identical" in proc.stdout
    from hunter_env.control.gait import GaitParams
    from hunter_env.sim.simulation import DEFAULT_CONTROL_DT

    per_cycle = round(GaitParams().period_s / DEFAULT_CONTROL_DT)  # one env step = one cycle
    assert f"3 env steps, {3 * per_cycle} control steps" in proc.stdout
    for name in ("body_angles.png", "foot_trajectory.png"):
        assert (tmp_path / "plots" / name).read_bytes()[:4] == b"\x89PNG"


def test_replay_names_the_code_that_changed_since_the_run(smoke_run, tmp_path):
    best = json.loads((smoke_run / "best.json").read_text())
    now = best["versions"]["hunter_env_source"]
    best["fitness"] += 1.0
    best["versions"]["hunter_env_source"] = "0123456789ab"
    path = tmp_path / "best.json"
    path.write_text(json.dumps(best))
    proc = run_evolve("replay", path)
    assert proc.returncode == 0, proc.stderr
    assert "DIFFERENT" in proc.stdout
    assert (
        f"the code has changed since the run: hunter_env_source 0123456789ab -> now {now}"
        in proc.stdout
    )


def test_replay_of_frames_that_cannot_be_rendered_exits_2_naming_their_size(smoke_run, tmp_path):
    best = json.loads((smoke_run / "best.json").read_text())
    best["env"]["kwargs"] = {**best["env"].get("kwargs", {}), "width": 100_000, "height": 100_000}
    path = tmp_path / "best.json"
    path.write_text(json.dumps(best))
    proc = run_evolve("replay", path, "--video", tmp_path / "v.gif", "--max-episode-steps", "1")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines()[-1].startswith(
        f"  - --video {tmp_path / 'v.gif'}: HunterSlope-v1 cannot render its frames "
        "(100000 x 100000 pixels) here: "
    )
    assert "Traceback" not in proc.stderr and not (tmp_path / "v.gif").exists()


def test_replay_on_another_course_with_a_video(smoke_run, tmp_path):
    video = tmp_path / "best.mp4"
    proc = run_evolve(
        "replay",
        smoke_run / "best.json",
        "--course",
        "flat",
        "--video",
        video,
        "--out",
        tmp_path,
        "--max-episode-steps",
        "2",
        "--fps",
        "2",
    )
    if proc.returncode != 0 and ("gl" in proc.stderr.lower() or "egl" in proc.stderr.lower()):
        pytest.skip(f"no OpenGL for rendering here: {proc.stderr.splitlines()[-1]}")
    assert proc.returncode == 0, proc.stderr
    assert "on flat" in proc.stdout and "2 env steps" in proc.stdout
    assert (tmp_path / "body_angles-flat.png").is_file()
    assert video.stat().st_size > 1000
    import imageio.v2 as imageio

    frames = imageio.mimread(video)
    from hunter_env.control.gait import GaitParams
    from hunter_env.sim.simulation import DEFAULT_CONTROL_DT

    control_steps = 2 * round(GaitParams().period_s / DEFAULT_CONTROL_DT)  # 2 gait cycles
    every = round(1.0 / (2 * DEFAULT_CONTROL_DT))  # a frame every 0.5 s of simulated time
    assert len(frames) == -(-control_steps // every)  # frames at steps 1, 1 + every, ...
    assert frames[0].shape == (480, 640, 3)
    bad = run_evolve("replay", smoke_run, "--course", "moon")
    assert bad.returncode == 2 and "unknown course 'moon'" in bad.stderr


def test_show_prints_the_summary(smoke_run):
    proc = run_evolve("show", smoke_run)
    assert proc.returncode == 0, proc.stderr
    best = json.loads((smoke_run / "best.json").read_text())
    assert "2/2 generations, complete" in proc.stdout
    assert f"best: S_t = {best['fitness']:.6g}" in proc.stdout
    assert "best_stride_m" in proc.stdout and "stiffness_n_per_m" in proc.stdout
    assert run_evolve("show", smoke_run / "nothing").returncode == 2


def test_help_for_each_command():
    expected = {
        (): "continue an interrupted run",
        ("run",): "--set KEY.PATH=VALUE",
        ("resume",): "--force",
        ("replay",): "--video FILE",
        ("show",): "run_dir",
    }
    for args, text in expected.items():
        proc = run_evolve(*args, "--help")
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.startswith("usage: evolve") and text in proc.stdout
    assert run_evolve().returncode == 2  # no command


def test_an_env_that_always_raises_exits_1(tmp_path):
    path = write_config(
        tmp_path / "raise.yaml",
        fake_config(env={"kwargs": {"raise_above": {"stride_m": 0.0}}}, ga={"generations": 2}),
    )
    proc = run_evolve("run", path, "--out", tmp_path / "out")
    assert proc.returncode == 1
    assert "every evaluation failed, e.g. RuntimeError: injected fault" in proc.stderr


def test_sigterm_stops_any_command_as_ctrl_c_does(smoke_run, tmp_path):
    # every command, not only run and resume: here evaluate, in the middle of its episodes
    argv = ["evaluate", str(smoke_run), "--courses", "50", "--out", str(tmp_path / "e")]
    proc = subprocess.Popen(
        evolve_command() + argv,
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while len(_children(proc.pid)) < 2:  # its workers are up: the episodes have begun
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    workers = _children(proc.pid)
    proc.send_signal(signal.SIGTERM)
    try:
        _, stderr = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert workers and not any(_alive(w) for w in workers)
    assert not (tmp_path / "e" / "evaluate.json").exists()


def test_sigterm_stops_the_run_cleanly_and_it_resumes(tmp_path):
    out = tmp_path / "run"
    # 12 generations: a fast machine finishes 4 within the 0.2 s below, and the signal then
    # finds the run done
    longest = (*LONGER, "--set", "ga.generations=12")
    proc = subprocess.Popen(
        evolve_command() + ["run", str(SMOKE), "--out", str(out), *longest],
        cwd=REPO,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not checkpoint_path(out, 1).exists():
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    time.sleep(0.2)
    workers = _children(proc.pid)
    proc.send_signal(signal.SIGTERM)
    try:
        _, stderr = proc.communicate(timeout=15)
    finally:
        proc.kill()
    assert proc.returncode == 130
    assert f"continue with: evolve resume {out}" in stderr
    assert "Traceback" not in stderr  # workers die quietly (not by the CLI's SIGTERM handler)
    assert workers and not any(_alive(w) for w in workers)
    resumed = run_evolve("resume", out)
    assert resumed.returncode == 0, resumed.stderr
    assert len(list(csv.DictReader((out / "logbook.csv").open()))) == 12


class Touch:
    """A pickle that creates a file when it is loaded."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self):
        return (Path.touch, (self.path,))


def test_show_replay_and_resume_never_unpickle_a_planted_checkpoint(smoke_run, tmp_path):
    marker = tmp_path / "pwned"
    bomb = pickle.dumps(Touch(marker))
    pickle.loads(bomb)  # the control: loading it does create the file
    assert marker.exists()
    marker.unlink()
    run_dir = tmp_path / "run"
    shutil.copytree(smoke_run, run_dir)
    for name in ("gen-0003.json", "gen-0003.pkl", "gen-0002.pkl"):
        (run_dir / "checkpoints" / name).write_bytes(bomb)
    assert run_evolve("show", run_dir).returncode == 0
    replayed = run_evolve("replay", run_dir, "--out", tmp_path / "plots")
    assert replayed.returncode == 0, replayed.stderr
    refused = run_evolve("resume", run_dir)
    assert refused.returncode == 2 and "the run's checkpoints are pickles" in refused.stderr
    assert "evolve does not read them" in refused.stderr
    assert not marker.exists()
    (run_dir / "checkpoints" / "gen-0003.pkl").unlink()
    (run_dir / "checkpoints" / "gen-0002.pkl").unlink()
    resumed = run_evolve("resume", run_dir)  # gen-0003.json skipped: gen-0002.json, complete
    assert resumed.returncode == 0, resumed.stderr
    assert "warning: skipped checkpoints/gen-0003.json: a pickle, not a JSON checkpoint" in (
        resumed.stderr
    )
    assert "already complete (2/2 generations)" in resumed.stdout
    assert not marker.exists()


def test_replay_and_evaluate_into_a_path_under_a_file_exit_2_naming_it(smoke_run, tmp_path):
    (tmp_path / "README.md").write_text("a file")
    for command in (["replay", smoke_run], ["evaluate", smoke_run, "--courses", "1"]):
        proc = run_evolve(*command, "--out", tmp_path / "README.md" / "x")
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.splitlines()[-1] == (
            f"evolve: cannot create/write {tmp_path / 'README.md' / 'x'}: Not a directory"
        )
        assert "Traceback" not in proc.stderr


def test_replay_in_the_viewer_without_a_display_exits_2_with_advice(smoke_run):
    env = {k: v for k, v in subprocess_env().items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run(
        evolve_command() + ["replay", str(smoke_run), "--viewer"],
        env={**env, "MUJOCO_GL": ""},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "evolve: replay: 1 error",
        "  - --viewer opens the MuJoCo viewer, but there is no display (neither DISPLAY nor "
        "WAYLAND_DISPLAY is set); run where a display is (or under xvfb-run), or write a video "
        "instead: --video FILE.mp4",
    ]


def test_an_interrupt_while_the_finished_run_reports_says_how_to_finish(
    smoke_run, monkeypatch, capsys
):
    """The last generation done and checkpointed, Ctrl-C or SIGTERM while the figure is drawn:
    exit 130 and the resume command (which draws and prints again), not a bare "interrupted"."""
    from evolve.commands import runs

    def interrupted(*_args):
        raise KeyboardInterrupt

    monkeypatch.setattr(runs, "_report_best", interrupted)
    state = types.SimpleNamespace()
    assert runs._finished(smoke_run, state, None) == 130
    assert f"continue with: evolve resume {smoke_run}" in capsys.readouterr().err
