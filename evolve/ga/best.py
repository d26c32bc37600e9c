"""best.json read back, checked: the one reader (replay, evaluate, show, the reproduction), whose
errors name the file and what is wrong with it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from evolve.config.errors import ConfigError
from evolve.config.validation import Int, Real, issues_of
from evolve.ga.outputs import BEST_FILE


class _BestEnv(BaseModel):
    model_config = ConfigDict(extra="allow")

    id: str = Field(min_length=1)
    max_episode_steps: Int(1) | None = None
    kwargs: dict[str, Any] | None = None


class BestSummary(BaseModel):
    """What show reads from a best.json (other keys pass unchecked)."""

    model_config = ConfigDict(extra="allow")

    fitness_key: str
    #: null: a non-finite fitness (written as JSON null)
    fitness: Real | None
    action: dict[str, Real] = Field(min_length=1)
    genes: dict[str, Real]
    score: dict[str, Any] = Field(default_factory=dict)
    scenarios: list[dict[str, Any]] = Field(default_factory=list)


class BestFile(BestSummary):
    """What replay and evaluate read from a best.json: the episode to run again, too."""

    env: _BestEnv
    reset_seed: Int(0)
    failure_fitness: Real = -1.0


def read_best(
    path: str | Path, source: str, model: type[BestSummary] = BestFile
) -> tuple[dict, Path]:
    """best.json (of a run directory, or the file) -> (its data, its directory); ConfigError
    naming the file and what is wrong with it (not JSON, e.g. truncated; a key that ``model``
    needs missing or of the wrong type)."""
    path = Path(path)
    file = path / BEST_FILE if path.is_dir() else path
    if not file.is_file():
        raise ConfigError(
            [f"{file}: no such file (no {BEST_FILE} there: give a run directory or a {BEST_FILE})"],
            source,
        )
    try:
        data = json.loads(file.read_bytes())
    except OSError as exc:
        raise ConfigError([f"{file}: cannot be read ({exc.strerror or exc})"], source) from None
    except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve, not valid JSON (truncated?): {exc}"], source
        ) from None
    if not isinstance(data, dict):
        raise ConfigError(
            [f"{file}: not a {BEST_FILE} of evolve: a JSON {type(data).__name__}, not an object"],
            source,
        )
    try:
        model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError([f"{file}: {issue}" for issue in issues_of(exc, model)], source) from None
    return data, file.parent
