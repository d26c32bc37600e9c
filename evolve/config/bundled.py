"""The run configs that ship with evolve, found by name from any directory.

The repository's ``configs/*.yaml`` are installed as the data package ``evolve.config.files``
(pyproject.toml maps ``configs/`` onto it), in an editable install and in a wheel alike, so
``evolve run yaw`` works wherever it is typed; a path to a YAML file works as well.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from evolve.config.errors import ConfigError, did_you_mean

#: the package that holds the bundled configs
PACKAGE = "evolve.config.files"
SUFFIX = ".yaml"


def directory() -> Path:
    """The folder of the bundled configs (``configs/`` of a checkout, or of the installed wheel)."""
    return Path(str(files(PACKAGE)))


def names() -> list[str]:
    """The bundled configs' names (their file names without ``.yaml``), sorted."""
    return sorted(path.stem for path in directory().glob(f"*{SUFFIX}"))


def best_path(name_or_path: str | Path) -> Path:
    """The best.json a user means: an existing file or anything with a folder in it, as given;
    else a bundled best by name ("hard_best" or "hard_best.json": ``configs/hard_best.json``,
    a config's shipped best gait); else as given (reported missing when it is read)."""
    given = Path(name_or_path)
    if given.exists() or given.parent != Path("."):
        return given
    bundled = directory() / f"{given.name.removesuffix('.json')}.json"
    return bundled if bundled.is_file() else given


def config_path(name_or_path: str | Path) -> Path:
    """The config file a user means: an existing file or anything with a folder in it, as given
    (a missing file is reported when it is read); else a bundled config by name ("yaw" or
    "yaw.yaml"); else :class:`ConfigError` listing the bundled names."""
    given = Path(name_or_path)
    if given.exists() or given.parent != Path("."):
        return given
    name = given.name.removesuffix(SUFFIX)
    known = names()
    if name in known:
        return directory() / f"{name}{SUFFIX}"
    raise ConfigError(
        [
            f"{str(name_or_path)!r} is neither a config file nor a bundled config"
            f"{did_you_mean(name, known)}; bundled configs: {', '.join(known)} "
            "(or give the path of a YAML file)"
        ],
        "command line",
    )
