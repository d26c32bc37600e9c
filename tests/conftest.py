"""Shared test setup: headless rendering by default, and values recorded per engine version.

MuJoCo picks its OpenGL backend from MUJOCO_GL when it is first imported, so this runs before any
test module imports it. A MUJOCO_GL set by the caller (e.g. ``osmesa`` in CI) is kept.

Bit-for-bit regression values (``engine_regression``) are stored per MuJoCo version: MuJoCo
changes its contact numerics between minor releases, so a value recorded under one release says
nothing about another. Under a release with no recorded values the test skips and says how to
record them (``pytest --force-regen TEST``); the behavioural checks around it still run.
"""

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

# the helpers every package's tests share (import_structure); a folder of its own, because a test
# folder on sys.path would shadow the packages it is named after
SUPPORT = str(Path(__file__).resolve().parent / "support")
if SUPPORT not in sys.path:
    sys.path.insert(0, SUPPORT)

import pytest  # noqa: E402


def engine() -> str:
    """The engine key the recorded values are filed under: ``mujoco-<version>``."""
    from importlib.metadata import version

    return f"mujoco-{version('mujoco')}"


class EngineRegression:
    """``check(data, name)``: ``data`` (YAML-able, floats compared by their repr, i.e. bit for
    bit) equals the values recorded under this MuJoCo version in
    ``<test module>/<name>.<engine>.yml``; skips where none are recorded."""

    def __init__(self, request, data_regression, original_datadir) -> None:
        self._request = request
        self._data_regression = data_regression
        self._dir = original_datadir

    def check(self, data, name: str) -> None:
        basename = f"{name}.{engine()}"
        config = self._request.config
        recording = config.getoption("force_regen") or config.getoption("regen_all")
        if not (self._dir / f"{basename}.yml").exists() and not recording:
            known = sorted(p.name[len(name) + 1 : -4] for p in self._dir.glob(f"{name}.*.yml"))
            pytest.skip(
                f"no {name} values recorded under {engine()} (recorded under: "
                f"{', '.join(known) or 'none'}); record them with "
                f"`pytest --force-regen {self._request.node.nodeid}` and review the diff"
            )
        self._data_regression.check(data, basename=basename)


@pytest.fixture
def engine_regression(request, data_regression, original_datadir) -> EngineRegression:
    return EngineRegression(request, data_regression, original_datadir)
