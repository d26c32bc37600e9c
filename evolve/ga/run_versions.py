"""versions.json: the code a run ran under, generation range by generation range.

A new run writes the versions it starts with (:func:`~evolve.records.provenance.versions`), the
config's fingerprint and the command. Each resume that runs generations appends to ``resumed``::

    {"after_generation": 2, "checkpoint_versions": {...}, "versions": {...}, "command": [...],
     "changed": {"mujoco": ["3.3.0", "4.1.0"]}}

``checkpoint_versions`` are the result-deciding versions of the checkpoint it continues from
(those that computed generations 1..2), ``versions`` those of generations 3.. (until the next
entry), ``changed`` where the two differ (a resume with ``--force``). Before a run continues,
the versions that versions.json says computed the generations so far are compared with the
checkpoint's: a versions.json that disagrees (edited, or another run's) stops the resume unless
``--force``, and is then recorded as it was, beside the checkpoint's (``disagreed``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from evolve.config.errors import ConfigError
from evolve.config.schema import RunConfig
from evolve.records import provenance
from evolve.records.atomicio import write_json
from evolve.records.safejson import MB, FileTooLarge, TooDeep, parse_json, read_capped

VERSIONS_FILE = "versions.json"
LIMIT_BYTES = 1 * MB


def span(first: int, last: int) -> str:
    """ "generation 1" or "generations 1-2"."""
    return f"generation {first}" if first == last else f"generations {first}-{last}"


def write_start(run_dir: Path, config: RunConfig) -> None:
    """versions.json of a new run: the versions now, the config's fingerprint, the command."""
    write_json(
        Path(run_dir) / VERSIONS_FILE,
        {**provenance.versions(), "config_fingerprint": config.fingerprint(), "command": sys.argv},
    )


def read_record(run_dir: Path, source: str = "resume") -> dict[str, Any] | None:
    """A run's versions.json (None if it has none); ConfigError naming the file if it is not
    one of evolve (too large, not JSON, not an object with a list ``resumed``)."""
    path = Path(run_dir) / VERSIONS_FILE
    if not path.exists():
        return None
    try:
        data = parse_json(read_capped(path, LIMIT_BYTES, f"a {VERSIONS_FILE}"))
    except OSError as exc:
        raise ConfigError([f"{path}: cannot be read ({exc.strerror or exc})"], source) from None
    except (FileTooLarge, TooDeep, ValueError) as exc:
        raise ConfigError([f"{path}: not a {VERSIONS_FILE} of evolve: {exc}"], source) from None
    resumed = data.get("resumed", []) if isinstance(data, dict) else None
    if not isinstance(resumed, list) or not all(
        isinstance(r, dict) and isinstance(r.get("versions"), dict) for r in resumed
    ):
        raise ConfigError(
            [f"{path}: not a {VERSIONS_FILE} of evolve (an object of versions, a list resumed)"],
            source,
        )
    return data


def claimed(record: dict[str, Any]) -> dict[str, Any]:
    """The versions a versions.json says the latest generations ran under."""
    return record["resumed"][-1]["versions"] if record.get("resumed") else record


def disagreement(record: dict[str, Any] | None, checkpoint: dict[str, str]) -> dict:
    """key -> (versions.json's, the checkpoint's) for each result-deciding version on which a
    versions.json and the checkpoint of its latest generations differ ({} without a file)."""
    if record is None:
        return {}
    return provenance.differences(claimed(record), checkpoint, provenance.RESULT_PACKAGES)


def disagreement_issue(path: Path, generation: int, checkpoint: Path, differ: dict) -> str:
    """What to tell a user whose versions.json disagrees with the checkpoint, and what to do
    ("" if it agrees)."""
    if not differ:
        return ""
    said = ", ".join(f"{k} {a}" for k, (a, _) in differ.items())
    real = ", ".join(f"{k} {b}" for k, (_, b) in differ.items())
    return (
        f"{path}: says {span(1, generation)} ran under {said}, but {checkpoint.name} was "
        f"computed with {real} (versions.json was edited, or is another run's)"
    )


def continuation_notes(
    chosen: Path, generation: int, config: RunConfig, changed: dict, record: dict | None
) -> list[str]:
    """What to tell a user whose run continues after ``generation`` from the checkpoint
    ``chosen``: that its generations mix versions (``changed``: key -> (then, now), --force),
    that its versions.json is missing (``record`` None) and is written again."""
    notes = []
    if changed:
        was = ", ".join(f"{k} {a}" for k, (a, _) in changed.items())
        now = ", ".join(f"{k} {b}" for k, (_, b) in changed.items())
        before, after = span(1, generation), span(generation + 1, config.ga.generations)
        notes.append(
            f"--force: {chosen} ({before}) was computed with {was}; {after} are run under "
            f"{now}, so the run's results mix both; {VERSIONS_FILE} records which generations "
            "ran under which"
        )
    if record is None:
        notes.append(f"{VERSIONS_FILE} is missing; it is written again")
    return notes


def record_resume(
    run_dir: Path, generation: int, checkpoint: dict[str, str], disagreed: dict
) -> None:
    """Append to versions.json that the run continues after ``generation`` under the versions
    now, with what changed since the ``checkpoint``'s (a missing versions.json is started with
    this entry)."""
    record = read_record(run_dir) or {}
    now = provenance.versions()
    changed = provenance.differences(checkpoint, now, provenance.RESULT_PACKAGES)
    entry: dict[str, Any] = {
        "after_generation": generation,
        "checkpoint_versions": dict(checkpoint),
        "versions": now,
        "command": sys.argv,
        "changed": {k: list(v) for k, v in changed.items()},
    }
    if disagreed:
        entry["disagreed"] = {
            k: {"versions.json": a, "checkpoint": b} for k, (a, b) in disagreed.items()
        }
    write_json(
        Path(run_dir) / VERSIONS_FILE, {**record, "resumed": [*record.get("resumed", []), entry]}
    )
