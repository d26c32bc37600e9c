"""Checkpoints: the GA's state after each generation, saved, listed, loaded; the check before a
run continues.

``checkpoints/gen-NNNN.json`` holds the :class:`GAState` *after* generation NNNN, the config's
fingerprint and the result-deciding code versions, as data (:mod:`evolve.ga.checkpoint_format`:
fields, version, checksum); resume starts at generation NNNN + 1. (DEAP's checkpoint recipe
stores the generation index before it is run and so runs it twice on resume.) Each file is
written atomically. Resume takes the newest checkpoint that loads and says which newer ones it
skipped and why (a damaged file, or one larger than its run can write, which is not read); it
refuses an intact checkpoint that does not fit its run's config (:mod:`evolve.ga.checkpoint_fit`),
and pickle checkpoints (``gen-NNNN.pkl``), which it never loads, and says what to do.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from deap import tools

from evolve.config.errors import ConfigError
from evolve.config.load import load_run_config
from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.ga import run_versions
from evolve.ga.checkpoint_fit import misfit_message, misfits, size_limit
from evolve.ga.checkpoint_format import FORMAT_VERSION, FormatError, decode, encode, verified
from evolve.records.atomicio import atomic_write, remove_temporaries
from evolve.records.provenance import RESULT_PACKAGES, differences, result_versions
from evolve.records.safejson import MB, FileTooLarge, read_capped

CHECKPOINT_DIR = "checkpoints"
#: the size limit of a checkpoint read without its run's config
UNKNOWN_RUN_LIMIT = 256 * MB
PICKLE_SUFFIX = ".pkl"


class CheckpointError(ConfigError):
    """A file that is not a checkpoint this evolve reads: which file, and why (exit 2)."""

    def __init__(self, path: Path, reason: str) -> None:
        self.path, self.reason = Path(path), reason
        super().__init__([f"{path}: {reason}"], "checkpoint")


class CheckpointMisfit(ConfigError):
    """An intact checkpoint of a run's config that its run cannot have written (edited and
    re-signed, or another run's): refused, never skipped (exit 2)."""

    def __init__(self, path: Path, problems: list[str]) -> None:
        self.path = Path(path)
        super().__init__(misfit_message(str(path), str(path.parent.parent), problems), "resume")


@dataclass
class GAState:
    """Everything the GA needs to continue after a finished generation."""

    generation: int
    population: list
    hall_of_fame: tools.HallOfFame
    logbook: tools.Logbook
    random_state: Any
    evaluations: int = 0
    failures: int = 0
    #: genes -> (generation, result) of each evaluation whose outcome is a property of the genes
    #: (``evolve.ga.run.REUSABLE``), for ``ga.reuse_fitness``
    known: dict = field(default_factory=dict)
    #: the search strategy's own state as plain data, None for the GA (whose state is the
    #: population and ``random_state``); strategy cma: :mod:`evolve.ga.cmaes`
    strategy: dict | None = None


# -- files ---------------------------------------------------------------------------------------
def checkpoint_path(run_dir: Path, generation: int, suffix: str = ".json") -> Path:
    return Path(run_dir) / CHECKPOINT_DIR / f"gen-{generation:04d}{suffix}"


def write_checkpoint(path: Path, state: GAState, fingerprint: str, versions: dict) -> None:
    """``state`` as a checkpoint file at ``path``, atomically."""
    path.parent.mkdir(exist_ok=True)
    atomic_write(path, encode(state, fingerprint, versions))


def save_checkpoint(
    run_dir: Path, state: GAState, config: RunConfig, code_versions: dict[str, str]
) -> Path:
    """``code_versions``: :func:`~evolve.records.provenance.result_versions` taken when the run (or
    resume) started, i.e. of the code the workers imported."""
    path = checkpoint_path(run_dir, state.generation)
    write_checkpoint(path, state, config.fingerprint(), code_versions)
    return path


def list_checkpoints(run_dir: Path, suffix: str = ".json") -> list[tuple[int, Path]]:
    """(generation, path) of every checkpoint of a run, oldest first; ``suffix`` ".pkl": pickle
    checkpoints (refused, never loaded)."""
    folder = Path(run_dir) / CHECKPOINT_DIR
    found = []
    for p in folder.iterdir() if folder.is_dir() else ():
        m = re.fullmatch(r"gen-(\d+)" + re.escape(suffix), p.name)
        if m and p.is_file():
            found.append((int(m.group(1)), p))
    return sorted(found)


def load_checkpoint(
    path: Path, limit_bytes: int = UNKNOWN_RUN_LIMIT, config: RunConfig | None = None
) -> dict:
    """A checkpoint's payload: format, fingerprint, versions, state; CheckpointError for a file
    that is not an intact checkpoint of this format, or larger than ``limit_bytes`` (not read;
    its run's: :func:`evolve.ga.checkpoint_fit.size_limit`). Nothing in it is executed. With
    the ``config`` of its run, CheckpointMisfit if the checkpoint is of that config but holds
    what its run cannot have written (:func:`evolve.ga.checkpoint_fit.misfits`)."""
    path = Path(path)
    try:
        content = verified(read_capped(path, limit_bytes, "a checkpoint"))
        if config is not None and content.config_fingerprint == config.fingerprint():
            wrong = misfits(content, config)
            if wrong:
                raise CheckpointMisfit(path, wrong)
        fields, fingerprint, versions = decode(content)
    except OSError as exc:
        raise CheckpointError(path, f"cannot be read ({exc.strerror or exc})") from None
    except (FormatError, FileTooLarge) as exc:
        raise CheckpointError(path, str(exc)) from None
    named = re.fullmatch(r"gen-(\d+)\.json", path.name)
    if named and int(named.group(1)) != fields["generation"]:
        raise CheckpointError(path, f"holds generation {fields['generation']}, not its name's")
    return {
        "format": FORMAT_VERSION,
        "fingerprint": fingerprint,
        "versions": versions,
        "state": GAState(**fields),
    }


# -- resume --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Resume:
    """A run to continue: its config (with the runtime settings given now), the state of the
    newest checkpoint that loads, the code versions it was computed with, and what the user
    should be told (checkpoints skipped, temporary files removed)."""

    run_dir: Path
    config: RunConfig
    state: GAState
    versions: dict[str, str]
    checkpoint: Path
    notes: tuple[str, ...] = ()
    #: key -> (versions.json's, the checkpoint's) where they disagree (resumed with force)
    disagreed: dict = field(default_factory=dict)


class NoCheckpointYet(ConfigError):
    """A run stopped before its first generation finished: ``evolve resume`` starts it from
    generation 1 with its config.yaml (``config``: with the runtime settings given now)."""

    def __init__(self, run_dir: Path, config: RunConfig) -> None:
        self.run_dir, self.config = Path(run_dir), config
        super().__init__(
            [
                f"{run_dir}: no checkpoint yet (the run stopped before its first generation "
                f"finished); `evolve resume {run_dir}` starts it from generation 1 with its "
                f"{RUN_CONFIG_FILE}"
            ],
            "resume",
        )


def remove_interrupted_writes(run_dir: Path) -> list[str]:
    """Remove the temporary files of writes that a kill interrupted (only while no process
    writes the run: under its lock); what to tell the user, if any."""
    removed = remove_temporaries(run_dir) + remove_temporaries(Path(run_dir) / CHECKPOINT_DIR)
    if not removed:
        return []
    return [
        f"removed {len(removed)} temporary file(s) of writes a kill interrupted: "
        + ", ".join(str(p.relative_to(run_dir)) for p in removed)
    ]


def pickle_refusal(run_dir: Path, newest: Path) -> str:
    """What to tell a user whose run has pickle checkpoints (what file, why, what to do)."""
    return (
        f"{newest}: the run's checkpoints are pickles (checkpoints/gen-NNNN.pkl); loading a "
        "pickle runs whatever code it holds, so evolve does not read them (its checkpoints are "
        f"JSON data). Start the run again: `evolve run {run_dir / RUN_CONFIG_FILE} --out "
        "NEW_DIR` (the same config and seed give the same generations)"
    )


def _newest_loadable(
    found: list[tuple[int, Path]], config: RunConfig
) -> tuple[dict | None, Path | None, list]:
    """The payload and path of the newest checkpoint that loads (None, None if none does), and
    the errors of the newer ones that did not; CheckpointMisfit for one that does not fit
    ``config``'s run."""
    skipped: list[CheckpointError] = []
    for _, path in reversed(found):
        try:
            return load_checkpoint(path, size_limit(config), config), path, skipped
        except CheckpointError as exc:
            skipped.append(exc)
    return None, None, skipped


def prepare_resume(run_dir: str | Path, force: bool = False, **runtime: Any) -> Resume:
    """Read a run's config and the newest of its checkpoints that loads (once), or ConfigError
    if none does, if that checkpoint belongs to another config or (unless ``force``) to other
    result-deciding code, or if the run's checkpoints are pickles. Removes the temporary files
    of writes that a kill interrupted.

    ``runtime``: workers, backend, scheduler to continue with (results unchanged)."""
    run_dir = Path(run_dir)
    config = load_run_config(run_dir, **runtime)
    found = list_checkpoints(run_dir)
    payload, path, skipped = _newest_loadable(found, config)
    pickles = list_checkpoints(run_dir, PICKLE_SUFFIX)
    if pickles and (payload is None or pickles[-1][0] > payload["state"].generation):
        raise ConfigError([pickle_refusal(run_dir, pickles[-1][1])], "resume")
    if not found:
        raise NoCheckpointYet(run_dir, config)
    if payload is None:
        raise ConfigError(
            [f"{e.path.relative_to(run_dir)}: {e.reason}" for e in skipped]
            + [
                f"{run_dir}: none of its {len(found)} checkpoint(s) can be read; start the run "
                f"again with `evolve run {run_dir / RUN_CONFIG_FILE}`"
            ],
            "resume",
        )
    problems = []
    if payload["fingerprint"] != config.fingerprint():
        problems.append(
            f"{path.name} was written by another config (fingerprint {payload['fingerprint']}, "
            f"but {run_dir}/{RUN_CONFIG_FILE} gives {config.fingerprint()}); a run can only be "
            "resumed with the config it started with (workers and backend may change)"
        )
    changed = differences(payload["versions"], result_versions(), RESULT_PACKAGES)
    if changed and not force:
        problems.append(
            f"{path.name} was written with other package versions ("
            + ", ".join(f"{k} {a} -> now {b}" for k, (a, b) in changed.items())
            + "); its results would not continue identically (--force resumes anyway)"
        )
    generation = payload["state"].generation
    record = run_versions.read_record(run_dir)
    disagreed = run_versions.disagreement(record, payload["versions"])
    issue = run_versions.disagreement_issue(
        run_dir / run_versions.VERSIONS_FILE, generation, path, disagreed
    )
    if disagreed and not force:
        problems.append(f"{issue}; restore it, or resume with --force to record both")
    if problems:
        raise ConfigError(problems, "resume")
    chosen = path.relative_to(run_dir)
    notes = [
        f"skipped {e.path.relative_to(run_dir)}: {e.reason}; resuming from {chosen}"
        for e in skipped
    ]
    notes += [f"{issue}; --force: it keeps what it says, beside the checkpoint's"] if issue else []
    if generation < config.ga.generations:  # generations to run: versions.json gets an entry
        notes += run_versions.continuation_notes(chosen, generation, config, changed, record)
    notes += remove_interrupted_writes(run_dir)
    return Resume(
        run_dir,
        config,
        payload["state"],
        dict(payload["versions"]),
        path,
        tuple(notes),
        disagreed,
    )
