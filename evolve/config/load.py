"""A run config read, overridden and validated: raw data in, one :class:`RunConfig` out, or one
:class:`~evolve.config.errors.ConfigError` listing every problem with the dotted path of its key
and what is allowed (the CLI prints it and exits 2): the structure
(:mod:`evolve.config.schema`), then the env (:mod:`evolve.config.env_checks`). The YAML is read
by :mod:`evolve.config.yamlio` (YAML 1.2), ``--set`` applied by :mod:`evolve.config.overrides`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from evolve.config.env_checks import check_against_env
from evolve.config.errors import ConfigError, ConfigIssue
from evolve.config.overrides import collect_overrides
from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.config.validation import issues_of
from evolve.config.yamlio import read_config_file


def validate_config(
    raw: Any, source: str = "config", probe: bool = False, earlier: Sequence[ConfigIssue] = ()
) -> RunConfig:
    """Raw data (from YAML) -> RunConfig, or ConfigError listing every problem (``earlier``:
    those found before, e.g. malformed ``--set``, first)."""
    if not isinstance(raw, Mapping):
        raise ConfigError(
            [f"the top level must be a mapping of keys, got {type(raw).__name__}"], source
        )
    issues: list[ConfigIssue] = list(earlier)
    config = None
    try:
        config = RunConfig.model_validate(raw)
    except ValidationError as exc:
        issues.extend(issues_of(exc, RunConfig))
    issues.extend(check_against_env(raw, probe=probe))
    if issues:
        raise ConfigError(list(dict.fromkeys(issues)), source)  # each issue once, in order
    assert config is not None
    return config


def load_config(
    path: str | Path, overrides: Sequence[str] = (), probe: bool = False, **fields: Any
) -> RunConfig:
    """Read, override (``--set``; ``fields`` for top-level keys like seed/workers) and validate.

    A config without a name is named for its file."""
    raw = read_config_file(path)
    if not isinstance(raw, Mapping):
        raise ConfigError(
            [f"the top level must be a mapping of keys, got {type(raw).__name__}"], str(path)
        )
    raw = dict(raw)
    raw.setdefault("name", Path(path).stem)
    raw, issues = collect_overrides(raw, overrides)  # reported with the config's own errors
    raw.update({k: v for k, v in fields.items() if v is not None})
    return validate_config(raw, str(path), probe=probe and not issues, earlier=issues)


def backend_fields(backend: str | None, scheduler: str | None) -> dict[str, str | None]:
    """--backend / --scheduler as config fields: a scheduler address implies the dask backend,
    and --backend process drops a scheduler the config may name ("local")."""
    if scheduler is not None:
        if backend not in (None, "dask"):
            raise ConfigError(
                [f"--scheduler is an option of the dask backend, not of --backend {backend}"],
                "command line",
            )
        backend = "dask"
    elif backend == "process":
        scheduler = "local"
    return {"backend": backend, "scheduler": scheduler}


def load_run_config(run_dir: str | Path, **runtime: Any) -> RunConfig:
    """The resolved config of a run directory; ``runtime`` may change how the run executes
    (workers, backend, scheduler: :data:`RUNTIME_FIELDS`), never what it computes."""
    path = Path(run_dir) / RUN_CONFIG_FILE
    if not path.is_file():
        raise ConfigError(
            [f"{run_dir}: not a run directory (no {RUN_CONFIG_FILE})"], "command line"
        )
    raw = read_config_file(path)
    if isinstance(raw, dict):
        raw.update({k: v for k, v in runtime.items() if v is not None})
    return validate_config(raw, str(path), probe=False)
