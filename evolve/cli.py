"""``evolve``: run, resume, replay and inspect the GA tuner; benchmark; reproduce the paper.

    evolve run CONFIG [--workers N] [--seed S] [--out DIR] [--set key.path=value ...]
                      [--backend process|dask] [--scheduler ADDRESS]
    evolve resume RUN_DIR [--workers N] [--backend process|dask] [--scheduler ADDRESS] [--force]
    evolve replay RUN_DIR|best.json [--course NAME] [--video FILE [--fps N]] [--viewer]
    evolve show RUN_DIR
    evolve evaluate RUN_DIR|best.json [--courses N] [--seed S] [--course C ...] [--json]
    evolve frontier [GAIT ...] --out DIR [--families A,B] [--episodes N] [--quick] [...]
    evolve bench [...]
    evolve reproduce [...]

CONFIG is a YAML file or the name of a bundled config (:mod:`evolve.config.bundled`). Exit codes: 0
success; 2 bad input (config, arguments, run directory, a Dask scheduler that cannot be reached,
a path that cannot be created or written: "cannot create/write PATH: reason"); 1 an unexpected
error; 130 interrupted (Ctrl-C or SIGTERM; the run can be resumed); 141 the reader of stdout has
gone (``evolve show RUN | head -1``: 128 + SIGPIPE, as the shell reports for ``cat``; the files
were written, the output stops quietly).

Every subcommand is registered here: its name, help and arguments, and the handler
``fn(args) -> int`` that runs it (raising ``ConfigError`` for bad input): run, resume, replay and
show in :mod:`evolve.commands.runs`; ``bench``, ``evaluate`` and ``reproduce`` in
:mod:`evolve.commands.bench`, :mod:`evolve.commands.evaluate` and :mod:`evolve.paper.cli`
(``add_arguments(parser)``, ``main(args)``), imported only when chosen: they import MuJoCo, the
controller and the report's plotting, which ``evolve show`` does not need.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator, Sequence
from types import ModuleType

from evolve.commands import runs
from evolve.commands.replay import MAX_FPS
from evolve.config import bundled
from evolve.config.errors import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_USAGE, ConfigError
from evolve.config.schema import Seed, Workers, scheduler_argument
from evolve.config.validation import Int, argument_type
from evolve.evaluation.backends import BackendStartError, WorkerCrashError
from evolve.ga.run import RunError
from evolve.records import streams
from evolve.records.streams import EXIT_READER_GONE, ReaderGone


# -- bench and reproduce: implemented elsewhere, imported when chosen ----------------------------
def _bench_module() -> ModuleType:
    from evolve.commands import bench  # at dispatch: it imports MuJoCo

    return bench


def _evaluate_module() -> ModuleType:
    from evolve.commands import (
        evaluate,  # at dispatch: it imports the controller (numba) and plotting
    )

    return evaluate


def _frontier_module() -> ModuleType:
    from evolve.commands import frontier  # at dispatch: it imports the controller and plotting

    return frontier


def _reproduce_module() -> ModuleType:
    from evolve.paper import cli as paper_cli  # at dispatch: it imports the report's plotting

    return paper_cli


#: name -> (help, the module with ``add_arguments(parser)`` and ``main(args) -> int``)
DELEGATED: dict[str, tuple[str, Callable[[], ModuleType]]] = {
    "bench": ("measure the speed of the simulation and the tuner", _bench_module),
    "evaluate": ("test a tuned gait on held-out randomized courses", _evaluate_module),
    "frontier": ("find where each gait stops working, family by family", _frontier_module),
    "reproduce": ("re-run the paper's experiments, write a report", _reproduce_module),
}


# -- parser --------------------------------------------------------------------------------------
_positive_int = argument_type(Int(1))
_workers = argument_type(Workers)
_seed = argument_type(Seed)


def _add_backend_arguments(p: argparse.ArgumentParser, note: str = "") -> None:
    p.add_argument(
        "--backend",
        metavar="NAME",
        help=f"where evaluations run: process or dask (config: backend) {note}".strip(),
    )
    p.add_argument(
        "--scheduler",
        type=scheduler_argument,
        metavar="ADDRESS",
        help="a Dask scheduler to evaluate on, e.g. tcp://10.0.0.5:8786 (implies "
        "--backend dask; 'local': a LocalCluster of --workers processes here; "
        "config: scheduler)",
    )


def _add_run(sub) -> None:
    p = sub.add_parser(
        "run",
        help="start a GA run from a config file",
        description="Start a GA run. Outputs go to <output_dir>/<name>-<timestamp>/ "
        "(see the config) unless --out is given.",
    )
    p.add_argument(
        "config",
        help=f"a YAML config file, or the name of a bundled config: {', '.join(bundled.names())}",
    )
    p.add_argument("--workers", type=_workers, help="worker processes (config: workers)")
    p.add_argument("--seed", type=_seed, help="random seed (config: seed)")
    p.add_argument("--out", help="run directory (must not exist or be empty)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a config value, e.g. --set ga.generations=5 "
        "--set env.kwargs.friction=0.8 (repeatable; values are YAML)",
    )
    _add_backend_arguments(p)
    p.set_defaults(handler=runs.run_command)


def _add_resume(sub) -> None:
    p = sub.add_parser(
        "resume",
        help="continue an interrupted run",
        description="Continue a run from its last finished generation; the result "
        "is identical to an uninterrupted run.",
    )
    p.add_argument("run_dir", help="the run directory")
    p.add_argument("--workers", type=_workers, help="worker processes (results unchanged)")
    _add_backend_arguments(p, "(results unchanged)")
    p.add_argument(
        "--force",
        action="store_true",
        help="resume even if package versions changed since the checkpoint",
    )
    p.set_defaults(handler=runs.resume_command)


def _add_replay(sub) -> None:
    p = sub.add_parser(
        "replay",
        help="run the best gait again, print its score, plot it",
        description="Replay the best individual of a run: prints the score "
        "breakdown, saves body_angles.png and foot_trajectory.png.",
    )
    p.add_argument("path", help="a run directory or a best.json")
    p.add_argument("--course", help="another course (e.g. flat, slope1, slope2)")
    p.add_argument("--video", metavar="FILE", help="also write a video (.mp4 or .gif)")
    p.add_argument(
        "--fps",
        type=argument_type(Int(1, MAX_FPS)),
        default=25,
        help=f"video frames per simulated second (default 25, at most {MAX_FPS})",
    )
    p.add_argument("--viewer", action="store_true", help="watch it in the MuJoCo viewer")
    p.add_argument(
        "--max-episode-steps",
        type=_positive_int,
        help="episode length in env steps (default: the run's)",
    )
    p.add_argument("--out", help="directory for the plots (default: next to best.json)")
    p.set_defaults(handler=runs.replay_command)


def _add_show(sub) -> None:
    p = sub.add_parser(
        "show",
        help="print a run's summary table",
        description="Per-generation table and the best genes of a run.",
    )
    p.add_argument("run_dir", help="the run directory")
    p.set_defaults(handler=runs.show_command)


def _add_delegated(sub, name: str, chosen: bool) -> None:
    """A subcommand of another module; its arguments are added (and its module imported) only
    when it is the one on the command line."""
    help_text, load = DELEGATED[name]
    if not chosen:
        sub.add_parser(name, help=help_text)
        return
    module = load()
    p = sub.add_parser(
        name,
        help=help_text,
        description=module.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    module.add_arguments(p)
    p.set_defaults(handler=module.main)


def _command_in(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line (the first word that is not an option)."""
    return next((word for word in argv if not word.startswith("-")), None)


class _Parser(argparse.ArgumentParser):
    """argparse's parser whose bad input is one line (what, and where help is; argparse prints
    the usage first), exit 2; each subcommand's parser is one too."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; ``argv`` tells which delegated subcommand, if any, needs its arguments."""
    parser = _Parser(
        prog="evolve",
        description="Tune HUNTER's gait with a genetic algorithm (DEAP) on the "
        "Gymnasium env, in parallel, resumably.",
        epilog="exit codes: 0 success, 2 bad input, 1 unexpected error, 130 interrupted, "
        "141 stdout's reader has gone",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_run(sub)
    _add_resume(sub)
    _add_replay(sub)
    _add_show(sub)
    chosen = _command_in(argv)
    for name in DELEGATED:
        _add_delegated(sub, name, chosen == name)
    return parser


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM stops a command as Ctrl-C does (workers stopped; a run keeps its last checkpoint
    and says how to continue), exit 130; in another thread than the main one (``main`` called
    from a thread), where Python takes no signal handler, nothing changes."""

    def handler(signum, frame):  # noqa: ARG001
        raise KeyboardInterrupt

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    try:
        with _sigterm_as_interrupt():
            return int(args.handler(args))
    except ReaderGone:  # `evolve show RUN | head -1`: the Unix way, quietly
        return EXIT_READER_GONE
    except ConfigError as exc:
        streams.problem(f"evolve: {exc}")
        return EXIT_USAGE
    except KeyboardInterrupt:
        streams.problem("\ninterrupted")
        return EXIT_INTERRUPTED
    except BackendStartError as exc:  # e.g. an unreachable scheduler: bad input
        streams.problem(f"evolve: {exc}")
        return EXIT_USAGE
    except (RunError, WorkerCrashError) as exc:
        streams.problem(f"evolve: {exc}")
        return EXIT_ERROR
    except OSError as exc:
        if exc.filename is None:  # not about a file: unexpected
            return _unexpected(exc)
        # a path that cannot be created or written (under a regular file, read-only, disk full)
        streams.problem(f"evolve: {runs.cannot_write(exc)}")
        return EXIT_USAGE
    except Exception as exc:  # noqa: BLE001 - the last line of defence: say what, exit 1
        return _unexpected(exc)


def _unexpected(exc: BaseException) -> int:
    streams.problem("".join(traceback.format_exception(exc)).rstrip("\n"))
    streams.problem(f"evolve: unexpected error: {type(exc).__name__}: {exc}")
    return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
