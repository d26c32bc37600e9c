"""Which code computed a result: package versions and hashes of this package's sources.

A run records :func:`versions` in ``versions.json`` and :func:`result_versions` in every
checkpoint and in ``best.json``; resume refuses a checkpoint written by other result-deciding code,
a Dask worker running other code is refused, and a replay names what changed
(:func:`differences`).
"""

from __future__ import annotations

import hashlib
import importlib.util
import platform
from collections.abc import Iterable, Mapping
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

#: versions that must match for a checkpoint to be resumed (they decide the results); with an
#: editable install the version of hunter never changes, so its sources are hashed as well
RESULT_PACKAGES = (
    "hunter",
    "hunter_env_source",
    "evolve_source",
    "deap",
    "mujoco",
    "gymnasium",
    "numpy",
)
#: installed distributions whose versions a run records
PACKAGES = ("hunter", "mujoco", "gymnasium", "deap", "numpy", "numba", "pydantic")
#: this project's packages, whose sources are hashed
SOURCES = ("hunter_env", "evolve")


def versions() -> dict[str, str]:
    """The versions that make a run reproducible."""
    out = {"python": platform.python_version()}
    for package in PACKAGES:
        try:
            out[package] = version(package)
        except PackageNotFoundError:
            out[package] = "not installed"
    for package in SOURCES:
        out[f"{package}_source"] = source_hash(package)
    out["platform"] = platform.platform()
    return out


def result_versions() -> dict[str, str]:
    """The versions that decide results (:data:`RESULT_PACKAGES`), as of now."""
    return {k: v for k, v in versions().items() if k in RESULT_PACKAGES}


def source_hash(package: str) -> str:
    """A short hash of a package's Python sources and model files (what an editable install
    changes without changing the version number)."""
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        return "not installed"
    root = Path(spec.origin).parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.suffix in (".py", ".xml") and "__pycache__" not in path.parts:
            digest.update(path.relative_to(root).as_posix().encode() + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def differences(
    then: Mapping[str, str], now: Mapping[str, str], keys: Iterable[str] | None = None
) -> dict[str, tuple[str | None, str | None]]:
    """key -> (then, now) for each of ``keys`` (default: those of ``then``) that differs."""
    keys = then if keys is None else keys
    return {k: (then.get(k), now.get(k)) for k in keys if then.get(k) != now.get(k)}
