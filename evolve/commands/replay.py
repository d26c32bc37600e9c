"""``evolve replay``: a run's best genome stepped again, recorded, and plotted (body angles, foot
trajectories; optionally a video or the live viewer).

The replay runs the same :func:`evolve.evaluation.fitness.run_episode` as the GA on the run's
scenario 0: its course, its randomization (the run's ``evaluation``), its reset seed and the
genome's gait options (:func:`scenario_zero`), so it reproduces scenario 0's stored fitness exactly
(with one plain scenario, the run's fitness); a :class:`Recorder`, a listener of the simulation
(``env.unwrapped.sim``, a :class:`hunter_env.sim.simulation.HunterSim`), reads it after every
control step and changes nothing.
"""

from __future__ import annotations

import importlib.util
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from evolve.commands.plots import plot_body_angles, plot_foot_trajectory
from evolve.config.envs import make_env
from evolve.config.errors import ConfigError
from evolve.evaluation.fitness import EvalResult, recorded_gait, run_episode
from evolve.evaluation.scenarios import Scenario, make_scenarios
from evolve.ga.best import read_best
from evolve.ga.progress import Meter

#: how often a replay shows its progress (s): a short one shows none
PROGRESS_EVERY_S = 2.0
#: the most video frames per simulated second --fps asks for: the frames are held in memory
#: until the video is written (640 x 480: 0.9 MB each, so about 55 MB per simulated second at
#: 60), and the controller's rate (250 Hz) is the most there are
MAX_FPS = 60
#: the video formats --video writes (the file's suffix) and the package each needs
VIDEO_FORMATS = {".mp4": "imageio_ffmpeg", ".gif": "imageio"}


@dataclass
class EpisodeTrace:
    """Per-control-step read-outs of one episode."""

    time_s: list[float] = field(default_factory=list)
    rpy: list[tuple[float, float, float]] = field(default_factory=list)
    #: the controller's foot targets in the body frame (4 x 3, m): the ellipses of Eq (1)-(9)
    foot_target: list[np.ndarray] = field(default_factory=list)
    #: the feet in the world frame (4 x 3, m)
    foot_world: list[np.ndarray] = field(default_factory=list)
    trunk_x: list[float] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.time_s)


class Recorder:
    """Records an :class:`EpisodeTrace` after every control step of ``env.unwrapped.sim``;
    optionally grabs a frame every ``frame_every`` control steps (render_mode "rgb_array")."""

    def __init__(self, frame_every: int = 0) -> None:
        self.trace = EpisodeTrace()
        self.frame_every = frame_every
        self._env = None

    def install(self, env) -> None:
        """``on_reset`` hook of run_episode: the env may build a new sim at reset, so the
        recorder becomes a listener of the sim there."""
        self._env = env.unwrapped
        self._env.sim.add_listener(self)

    def on_control_step(self, sim) -> None:
        """Listener: one sample after each control step (and a frame every frame_every)."""
        trace, every = self.trace, self.frame_every
        trace.time_s.append(sim.time)
        trace.rpy.append(tuple(float(a) for a in sim.rpy()))
        trace.foot_target.append(np.array(sim.controller.state.foot_target, dtype=float))
        trace.foot_world.append(np.array(sim.data.xpos[sim.sensors.foot_bodies], dtype=float))
        trace.trunk_x.append(sim.trunk_x)
        if every and len(trace.time_s) % every == 1 % every:
            trace.frames.append(self._env.render())


class EpisodeProgress:
    """A listener that shows an episode's progress in simulated seconds, every
    :data:`PROGRESS_EVERY_S` (a :class:`~evolve.ga.progress.Meter`): the episode's length is at
    most ``limit_steps`` env steps of one gait cycle each (``render_fps`` steps per second)."""

    def __init__(self, limit_steps: int, sink: Callable[[str], None]) -> None:
        self.limit_steps, self.sink = limit_steps, sink
        self.meter: Meter | None = None

    def install(self, env) -> None:
        """``on_reset`` hook (after the reset: the gait period, hence a step's length, is set)."""
        unwrapped = env.unwrapped
        limit_s = round(self.limit_steps / unwrapped.metadata["render_fps"], 1)
        self.meter = Meter("replay", limit_s, "simulated s (at most)", PROGRESS_EVERY_S, self.sink)
        unwrapped.sim.add_listener(self)

    def on_control_step(self, sim) -> None:
        assert self.meter is not None
        self.meter.update(round(sim.time, 1))


@dataclass
class ReplayOutcome:
    result: EvalResult
    trace: EpisodeTrace
    files: list[Path]
    #: the fitness best.json recorded for the scenario (None when the course was changed)
    stored_fitness: float | None
    #: the scenario replayed (scenario 0 of the run, or its randomization on another course)
    scenario: Scenario | None = None


def load_best(path: Path) -> tuple[dict, Path]:
    """best.json (a run directory or the file itself) -> (data, directory for the plots);
    ConfigError naming the file and what is wrong (:func:`evolve.ga.best.read_best`)."""
    return read_best(path, "replay")


def scenario_zero(best: Mapping[str, Any], course: str | None = None) -> tuple[Scenario, Any]:
    """The run's scenario 0 from best.json (its env, the ``evaluation`` section's first course
    and randomization, the first scenario record's reset seed; a best.json without scenarios:
    the env as configured with ``reset_seed``) and the fitness recorded for it (K = 1: the
    run's). ``course``
    replaces the course (the fitness recorded is then None unless it is the same course)."""
    env_cfg, evaluation = best["env"], best.get("evaluation") or {}
    randomize = {k: v for k, v in (evaluation.get("randomize") or {}).items() if v is not None}
    records = best.get("scenarios") or []
    seed = records[0]["reset_seed"] if records else best["reset_seed"]
    stored = records[0]["fitness"] if len(records) > 1 else best.get("fitness")  # K = 1: the same
    own = (evaluation.get("courses") or [None])[0]
    kwargs = dict(env_cfg.get("kwargs") or {})
    if course is not None and course != (own or kwargs.get("course")):
        stored = None
    scenario = make_scenarios(
        env_cfg["id"],
        kwargs,
        env_cfg.get("max_episode_steps"),
        randomize,
        [course if course is not None else own],
        [int(seed)],
    )[0]
    return scenario, stored


def replay(
    best: Mapping[str, Any],
    out_dir: Path,
    course: str | None = None,
    video: Path | None = None,
    viewer: bool = False,
    max_episode_steps: int | None = None,
    fps: float = 25.0,
    progress: Callable[[str], None] | None = None,
) -> ReplayOutcome:
    """Run the genome of ``best`` (best.json data) again on scenario 0 (or its randomization on
    ``course``), record it, write the plots; ``progress``: where to show its progress
    (:class:`EpisodeProgress`), None for nowhere."""
    env_cfg = best["env"]
    scenario, stored = scenario_zero(best, course)
    kwargs = dict(scenario.env_kwargs)
    if video is not None:
        kwargs["render_mode"] = "rgb_array"
    elif viewer:
        kwargs["render_mode"] = "human"
    steps = max_episode_steps or scenario.max_episode_steps
    env = make_env(env_cfg["id"], kwargs, steps)
    control_dt = float(env.unwrapped.sim.config.control_dt)  # the recorder's sample period
    frame_every = 0 if video is None else max(1, round(1.0 / (fps * control_dt)))
    recorder = Recorder(frame_every)
    action = np.array(list(best["action"].values()), dtype=np.float64)
    limit = env.spec.max_episode_steps if env.spec is not None else None
    shown = EpisodeProgress(limit, progress) if progress is not None and limit else None

    def on_reset(env) -> None:
        recorder.install(env)
        if shown is not None:
            shown.install(env)

    try:
        result = run_episode(
            env,
            action,
            scenario.reset_seed,
            best["fitness_key"],
            float(best.get("failure_fitness", -1.0)),
            on_reset=on_reset,
            options=None if (gait := recorded_gait(best)) is None else {"gait": gait},
        )
    except Exception as exc:
        import mujoco  # here, not at the top: it reads MUJOCO_GL as it loads (replay sets it)

        if video is None or not isinstance(exc, mujoco.FatalError):
            raise
        # at the first frame: no OpenGL here, or frames larger than it allows
        size = f"{env.unwrapped.width} x {env.unwrapped.height} pixels"
        raise ConfigError(
            [f"--video {video}: {env_cfg['id']} cannot render its frames ({size}) here: {exc}"],
            "replay",
        ) from None
    finally:
        env.close()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    where = course or kwargs.get("course")
    title = (
        f"{env_cfg['id']}{f' on {where}' if where else ''}: "
        f"{best['fitness_key']} = {result.fitness:.4g}"
    )
    suffix = f"-{course}" if course else ""
    files = [out_dir / f"body_angles{suffix}.png", out_dir / f"foot_trajectory{suffix}.png"]
    plot_body_angles(recorder.trace, files[0], title)
    plot_foot_trajectory(recorder.trace, files[1], title)
    if video is not None:
        if progress is not None:
            progress(f"replay: writing {video} ({len(recorder.trace.frames)} frames)")
        write_video(Path(video), recorder.trace.frames, fps=1.0 / (frame_every * control_dt))
        files.append(Path(video))
    return ReplayOutcome(result, recorder.trace, files, stored, scenario)


def video_problem(path: Path) -> str | None:
    """Why a video cannot be written to ``path`` (its suffix is not a format of
    :data:`VIDEO_FORMATS`, or the package that writes it is missing), or None."""
    suffix = path.suffix.lower()
    if suffix not in VIDEO_FORMATS:
        return (
            f"--video {path}: not a video file evolve writes: allowed suffixes "
            f"{', '.join(VIDEO_FORMATS)} (got {suffix!r})"
        )
    for package in dict.fromkeys(("imageio", VIDEO_FORMATS[suffix])):
        if importlib.util.find_spec(package) is None:
            name = package.replace("_", "-")
            return f"--video {path}: writing {suffix} needs {name}: pip install {name}"
    return None


def write_video(path: Path, frames: Sequence[np.ndarray], fps: float) -> None:
    """``frames`` as a video (its format from the suffix, .mp4 or .gif), whole or not at all: into
    a temporary file beside ``path``, renamed over it once complete."""
    import imageio.v2 as imageio  # optional, and only for a video

    partial = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        imageio.mimwrite(partial, frames, fps=fps)
        os.replace(partial, path)
    except BaseException as exc:
        partial.unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename is None:
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
        raise


def fitness_matches(a: float | None, b: float | None) -> bool:
    """The replayed fitness is the stored one (to 1e-9 relative)."""
    return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
