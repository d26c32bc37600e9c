"""The shape of the evolve package: its imports form a DAG, no module imports from a higher tier
(evolve/__init__.py), the GA core imports no plotting and imports at the top of its modules."""

from __future__ import annotations

import subprocess
import sys

from evolve_testutil import subprocess_env
from import_structure import Tiers, closure, cycle, import_graph, local_imports, modules

MODULES = modules(["evolve"])


#: evolve's tiers, lowest first (evolve/__init__.py): a module imports from its own tier or below
TIERS = Tiers(
    "evolve",
    [
        ("evolve.records",),
        ("evolve.config",),
        ("evolve.evaluation",),
        ("evolve.ga",),
        ("evolve.commands",),
        ("evolve.paper",),
        ("evolve.cli",),
    ],
)


def test_the_evolve_modules_import_each_other_without_a_cycle():
    graph = import_graph(["evolve"])
    assert {"evolve.cli", "evolve.ga.run", "evolve.config.schema", "evolve.config.envs"} <= set(
        graph
    )
    assert cycle(graph) == []


def test_no_module_imports_from_a_higher_tier():
    graph = import_graph(["evolve"])  # function-local imports included
    assert TIERS.violations(graph) == []
    # within the config tier too: the env lookup, the errors and the YAML know nothing of the
    # config schema
    for low in ("evolve.config.envs", "evolve.config.errors", "evolve.config.yamlio"):
        assert "evolve.config.schema" not in closure(graph, low), low


def test_the_ga_core_imports_no_plotting_and_imports_at_the_top():
    graph = import_graph(["evolve"])
    core = closure(graph, "evolve.ga.run")
    assert {
        "evolve.ga.run",
        "evolve.ga.checkpoint",
        "evolve.ga.outputs",
        "evolve.evaluation.fitness",
    } <= core
    assert not core & {
        "evolve.commands.plots",
        "evolve.commands.replay",
        "evolve.commands.summary",
        "evolve.cli",
    }
    for name in sorted(core):
        assert local_imports(MODULES[name]) == [], name
    # the command line imports bench, evaluate, the frontier and the reproduction when chosen,
    # nothing else late
    assert sorted(local_imports(MODULES["evolve.cli"])) == [
        "evolve.commands",
        "evolve.commands",
        "evolve.commands",
        "evolve.paper",
    ]
    code = (
        "import sys, evolve.ga.run; print(sorted(m for m in sys.modules if m.startswith("
        "('matplotlib', 'evolve.commands.plots'))))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=subprocess_env(),
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_the_command_line_does_not_load_mujoco_before_replay_chooses_its_gl():
    # MuJoCo reads MUJOCO_GL once, as it loads: replay sets it (headless, for --video) first
    code = "import sys, evolve.cli; print('mujoco' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=subprocess_env()
    )
    assert (out.returncode, out.stdout.strip()) == (0, "False"), out.stderr
