"""What ``evolve run``, ``resume``, ``replay`` and ``show`` do and print (registered in
:mod:`evolve.cli`); each takes the parsed arguments and returns the exit code.

``run`` and ``resume`` build the run's :class:`~evolve.evaluation.fitness.EvalSpec` once, start the
backend with it, hand both to the GA (:mod:`evolve.ga.run`) and draw ``fitness.png`` when it ends
(the GA core draws no figure).
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import logging
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

from evolve.commands.plots import plot_fitness
from evolve.commands.replay import fitness_matches, load_best, replay, video_problem
from evolve.commands.summary import format_score, summary
from evolve.config import bundled
from evolve.config.envs import probe_env
from evolve.config.errors import EXIT_INTERRUPTED, EXIT_OK, ConfigError
from evolve.config.load import backend_fields, load_config, load_run_config
from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.evaluation import backends
from evolve.evaluation.fitness import EvalSpec
from evolve.evaluation.scenarios import outcome_counts
from evolve.ga import run
from evolve.ga.checkpoint import (
    GAState,
    NoCheckpointYet,
    list_checkpoints,
    prepare_resume,
    remove_interrupted_writes,
)
from evolve.ga.outputs import FITNESS_FIGURE
from evolve.ga.progress import print_progress
from evolve.ga.run_dir import (
    LOCK_FILE,
    check_started,
    check_unlocked,
    never_started,
    new_run_dir,
    run_lock,
    run_log,
)
from evolve.records import streams
from evolve.records.atomicio import check_writable, first_missing, remove_empty_dirs
from evolve.records.provenance import differences, result_versions
from evolve.records.streams import output
from hunter_env.interface.display import viewer_unavailable


def _interrupted(run_dir: Path) -> int:
    if not (run_dir / RUN_CONFIG_FILE).is_file():  # the run directory is removed again
        streams.problem("\ninterrupted before the run wrote its first file; nothing was saved")
        return EXIT_INTERRUPTED
    found = list_checkpoints(run_dir)
    where = f"after generation {found[-1][0]}" if found else "before the first generation ended"
    streams.problem(f"\ninterrupted {where}; continue with: evolve resume {run_dir}")
    return EXIT_INTERRUPTED


def _finished(run_dir: Path, state: GAState, config: RunConfig) -> int:
    """Draw the fitness figure (the GA core draws none) and print the best individual; an
    interrupt meanwhile (the last generation done and checkpointed) says how to finish: resume
    draws and prints again."""
    try:
        _report_best(run_dir, state, config)
    except KeyboardInterrupt:
        return _interrupted(run_dir)
    return EXIT_OK


def _report_best(run_dir: Path, state: GAState, config: RunConfig) -> None:
    """The fitness figure and the best individual, printed."""
    plot_fitness(list(state.logbook), Path(run_dir) / FITNESS_FIGURE, config.fitness)
    best = state.hall_of_fame[0]
    genes = ", ".join(f"{n} {v:.6g}" for n, v in zip(config.gene_names, best, strict=True))
    print_progress(
        f"\nbest {config.fitness} = {best.fitness.values[0]:.6g} (generation "
        f"{getattr(best, 'generation', '?')}): {genes}"
    )
    print_progress(format_score(getattr(best, "score", {})))
    records = getattr(best, "scenarios", ())
    if len(records) > 1:
        reached, fell = outcome_counts(records)
        print_progress(
            f"  (the breakdown is the mean over its {len(records)} scenarios; it reached the end "
            f"on {reached}, fell on {fell}: evolve show {run_dir})"
        )
    print_progress(
        f"\nresults in {run_dir}: config.yaml, versions.json, logbook.csv, hall_of_fame.json, "
        f"best.json, fitness.png, run.log, checkpoints/\n"
        f"replay the best gait: evolve replay {run_dir}"
    )


def _over_scenarios(config: RunConfig) -> str:
    """ " (the mean of 8 scenarios)" for a run over several scenarios, else ""."""
    ev = config.evaluation
    if ev.scenarios == 1:
        return ""
    how = f"{ev.quantile:g} quantile" if ev.aggregate == "quantile" else ev.aggregate
    return f" (the {how} of {ev.scenarios} scenarios)"


#: errors of a write that name no file (a write to an open file): the run directory is named
_DISK_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EIO, errno.EFBIG)


def cannot_write(exc: OSError) -> str:
    """The message of an OSError that names a file: "cannot create/write PATH: reason", and its
    notes (e.g. how to continue the run)."""
    notes = "".join(f"\n  {note}" for note in getattr(exc, "__notes__", ()))
    return f"cannot create/write {exc.filename}: {exc.strerror or exc}{notes}"


@contextlib.contextmanager
def _writing_run(run_dir: Path) -> Iterator[None]:
    """A run's files that cannot be written (disk full, read-only): the error names the run
    directory if it names no file, and says how to continue; what was written stays resumable
    (each file is replaced whole, the last checkpoint is intact)."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None and exc.errno in _DISK_ERRNOS:
            exc.filename = str(run_dir)
        if exc.filename is not None:
            exc.add_note(_what_is_saved(run_dir))
        raise


def _what_is_saved(run_dir: Path) -> str:
    """What a run that stops now leaves, and how to go on once the cause is fixed."""
    found = list_checkpoints(run_dir)
    if not (run_dir / RUN_CONFIG_FILE).is_file():  # removed again (run_command)
        return "nothing of the run was saved; once fixed, start it again"
    done = f"generations 1-{found[-1][0]} are saved" if found else "nothing is saved yet"
    return f"{done}; once fixed, continue with: evolve resume {run_dir}"


# -- the commands ----------------------------------------------------------------------------------
def run_command(args: argparse.Namespace) -> int:
    config = load_config(
        bundled.config_path(args.config),
        args.set,
        probe=True,
        seed=args.seed,
        workers=args.workers,
        **backend_fields(args.backend, args.scheduler),
    )
    spec = EvalSpec.from_config(config)  # the run's one spec: the workers' and the loop's
    # --out is checked and the directory made before any worker starts; what was made for the
    # run is removed again if the run stops before its first file is written (a backend that
    # cannot start, e.g. an unreachable scheduler; a disk that is full)
    if args.out is not None and Path(args.out).is_dir():
        check_unlocked(args.out, "command line")  # another process runs there: say so
    created = first_missing(Path(args.out) if args.out is not None else Path(config.output_dir))
    run_dir = new_run_dir(config, args.out)
    if args.out is None and created is None:
        created = run_dir
    try:
        return _run(config, spec, run_dir)
    finally:
        if never_started(run_dir):  # the run dir was empty: leave it as it was
            (run_dir / LOCK_FILE).unlink(missing_ok=True)
            if created is not None:
                remove_empty_dirs(run_dir, created)


def _strategy(config: RunConfig) -> str:
    return f" (CMA-ES, sigma {config.ga.cma_sigma:g})" if config.ga.strategy == "cma" else ""


def _run(config: RunConfig, spec: EvalSpec, run_dir: Path) -> int:
    """A new run in ``run_dir`` (made for it): lock it, start the backend, evolve, report."""
    started = False
    with run_lock(run_dir, "run"), _writing_run(run_dir):
        try:
            with backends.backend_for(config, spec) as engine:
                started = True
                print_progress(
                    f"{config.name}: {config.env.id}, {config.ga.generations} generations x "
                    f"{config.ga.population} individuals{_strategy(config)}, fitness "
                    f"{config.fitness}"
                    f"{_over_scenarios(config)}, seed {config.seed}, {engine.description}\n"
                    f"run directory: {run_dir}"
                )
                state = run.start(config, run_dir, spec, backend=engine)
        except KeyboardInterrupt:
            if not started:
                raise
            return _interrupted(run_dir)
        return _finished(run_dir, state, config)


def resume_command(args: argparse.Namespace) -> int:
    run_dir = Path(args.run_dir)
    check_started(run_dir, "resume")
    with contextlib.ExitStack() as stack:
        if run_dir.is_dir():  # else prepare_resume says what it is not
            # before anything reads the run or removes its temporary files
            stack.enter_context(run_lock(run_dir, "resume"))
        return _resume_locked(args)


def _resume_locked(args: argparse.Namespace) -> int:
    runtime = {"workers": args.workers, **backend_fields(args.backend, args.scheduler)}
    try:
        point = prepare_resume(args.run_dir, args.force, **runtime)
    except NoCheckpointYet as none_yet:  # killed before generation 1 ended: start it again
        return _start_again(none_yet)
    _warn(point.run_dir, point.notes)  # checkpoints skipped, temporary files removed
    config = point.config
    spec = EvalSpec.from_config(config)
    with _writing_run(point.run_dir):
        try:
            if point.state.generation >= config.ga.generations:  # nothing left to evaluate
                state = run.resume(point, spec)
            else:
                with backends.backend_for(config, spec) as engine:
                    print_progress(f"evaluating on {engine.description}")
                    state = run.resume(point, spec, backend=engine)
        except KeyboardInterrupt:
            return _interrupted(point.run_dir)
    return _finished(point.run_dir, state, config)


def _warn(run_dir: Path, notes: Sequence[str]) -> None:
    """Notes for the user: on stderr and in run.log."""
    if notes:
        with run_log(run_dir):
            for note in notes:
                logging.getLogger("evolve").warning(note)


def _start_again(none_yet: NoCheckpointYet) -> int:
    """A run without a checkpoint, started from generation 1 with its config.yaml (rewritten
    as it was: the runtime settings given now only run it) on the backend asked for now."""
    run_dir, config = none_yet.run_dir, none_yet.config
    _warn(
        run_dir,
        [
            f"{run_dir}: no checkpoint yet (it stopped before its first generation finished); "
            f"starting it from generation 1 with its {RUN_CONFIG_FILE}",
            *remove_interrupted_writes(run_dir),
        ],
    )
    spec = EvalSpec.from_config(config)
    with _writing_run(run_dir):
        try:
            with backends.backend_for(config, spec) as engine:
                print_progress(f"evaluating on {engine.description}")
                state = run.start(load_run_config(run_dir), run_dir, spec, backend=engine)
        except KeyboardInterrupt:
            return _interrupted(run_dir)
    return _finished(run_dir, state, config)


def replay_command(args: argparse.Namespace) -> int:
    # before MuJoCo loads (it reads MUJOCO_GL once): can a window be opened here?
    window = viewer_unavailable() if args.video or args.viewer else None
    if args.video and window is not None:
        if not os.environ.get("MUJOCO_GL", "").strip():  # unset or empty: MuJoCo's GLFW
            os.environ["MUJOCO_GL"] = "egl"  # no usable display: headless rendering
    if args.video and (problem := video_problem(Path(args.video))):
        raise ConfigError([problem], "replay")
    best, folder = load_best(Path(args.path))
    if args.viewer and window is not None:
        raise ConfigError(
            [
                f"--viewer opens the MuJoCo viewer, but {window}; run where a display is "
                "(or under xvfb-run), or write a video instead: --video FILE.mp4"
            ],
            "replay",
        )
    out_dir = Path(args.out) if args.out else folder
    check_writable(out_dir)  # before the episode: an unwritable --out fails now
    if args.video:
        check_writable(Path(args.video).parent)
    kwargs = dict(best["env"].get("kwargs") or {})
    if args.course is not None:
        kwargs["course"] = args.course
    error = probe_env(best["env"]["id"], kwargs)
    if error:
        raise ConfigError([f"--course {args.course}: {error}" if args.course else error], "replay")
    outcome = replay(
        best,
        out_dir,
        course=args.course,
        video=Path(args.video) if args.video else None,
        viewer=args.viewer,
        max_episode_steps=args.max_episode_steps,
        fps=args.fps,
        progress=streams.problem,
    )
    res = outcome.result
    where = args.course or kwargs.get("course") or best["env"]["id"]
    output(
        f"replay of {best.get('run', '?')} best on {where}: {best['fitness_key']} = "
        f"{res.fitness:.6g} ({res.status}{': ' + res.reason if res.reason else ''}), "
        f"{res.steps} env steps, {len(outcome.trace)} control steps"
    )
    output(format_score(res.score))
    if outcome.stored_fitness is not None:
        same = fitness_matches(res.fitness, outcome.stored_fitness)
        output(
            f"best.json says {outcome.stored_fitness:.6g}: "
            + ("identical" if same else "DIFFERENT")
        )
        if not same:
            changed = differences(best.get("versions", {}), result_versions())
            output(
                "  the code has changed since the run: "
                + "; ".join(f"{k} {a} -> now {b}" for k, (a, b) in changed.items())
                if changed
                else "  with the same code versions as the run: please report this (determinism)"
            )
    for path in outcome.files:
        output(f"wrote {path}")
    return EXIT_OK


def show_command(args: argparse.Namespace) -> int:
    run_dir = Path(args.run_dir)
    check_started(run_dir, "show")
    if not (run_dir / RUN_CONFIG_FILE).is_file():
        raise ConfigError([f"{run_dir}: not a run directory (no {RUN_CONFIG_FILE})"], "show")
    output(summary(run_dir))
    return EXIT_OK
