"""The evaluation engines a config may name (its ``backend``) and the optional packages each
needs, known without importing them; the engines themselves are
:mod:`evolve.evaluation.backends`."""

from __future__ import annotations

import importlib.util

#: the engines, the default first
ENGINES = ("process", "dask")
#: name -> (the modules an engine needs beyond the base install, how to install them)
REQUIREMENTS: dict[str, tuple[tuple[str, ...], str]] = {
    "dask": (
        ("dask", "distributed"),
        'pip install -e ".[cluster]" in the hunter checkout (or pip install '
        '"dask[distributed]>=2024.1")',
    ),
}


def missing_requirement(name: str) -> str | None:
    """Why backend ``name`` cannot be used here (its optional packages are not installed), or
    None. Looks the modules up without importing them."""
    modules, install = REQUIREMENTS.get(name, ((), ""))
    absent = [m for m in modules if not _importable(m)]
    if not absent:
        return None
    return (
        f"backend {name!r} needs {', '.join(modules)}, and {', '.join(absent)} "
        f"{'is' if len(absent) == 1 else 'are'} not installed; install with: {install}"
    )


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a broken install, or sys.modules[module] without a spec
        return False
