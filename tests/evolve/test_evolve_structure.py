"""The shape of the evolve package: its imports form a DAG, no module imports from a higher tier
(evolve/__init__.py), the GA core imports no plotting and imports at the top of its modules."""

from __future__ import annotations

import ast
import subprocess
import sys
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

from evolve_testutil import REPO, subprocess_env

PACKAGE = REPO / "evolve"


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imported(name: str, node: ast.Import | ast.ImportFrom) -> set[str]:
    """The evolve modules an import statement of module ``name`` loads."""
    if isinstance(node, ast.Import):
        targets = {alias.name for alias in node.names}
    else:
        base = node.module or ""
        if node.level:  # relative: from the importing module's package
            package = (
                name.split(".") if MODULES[name].name == "__init__.py" else name.split(".")[:-1]
            )
            base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
        # "from evolve import fitness" loads the module evolve.evaluation.fitness
        targets = {
            f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names
        }
    return {t for t in targets if t in MODULES}


def _type_checking_only(tree: ast.Module) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:`` (names for annotations, never run)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out |= {id(n) for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))}
    return out


def import_graph() -> dict[str, set[str]]:
    """module -> the evolve modules it imports when run (anywhere in it, functions included)."""
    graph = {}
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(), str(path))
        typing_only = _type_checking_only(tree)
        deps: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in typing_only:
                deps |= imported(name, node)
        graph[name] = deps - {name}
    return graph


def closure(graph: dict[str, set[str]], root: str) -> set[str]:
    seen, todo = set(), [root]
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(graph[name])
    return seen


def local_imports(path: Path) -> list[str]:
    """The modules imported inside functions of a file."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for inner in ast.walk(node):
                if isinstance(inner, ast.Import):
                    out += [a.name for a in inner.names]
                elif isinstance(inner, ast.ImportFrom):
                    out.append(inner.module or "")
    return out


#: evolve's tiers, lowest first (evolve/__init__.py): a module imports from its own tier or below
TIERS = (
    "evolve.records",
    "evolve.config",
    "evolve.evaluation",
    "evolve.ga",
    "evolve.commands",
    "evolve.paper",
    "evolve.cli",
)


def tier(name: str) -> int:
    if name == "evolve":  # the package's docstring, importing nothing
        return -1
    for i, top in enumerate(TIERS):
        if name == top or name.startswith(top + "."):
            return i
    raise AssertionError(f"{name} belongs to no tier of {TIERS}")


def test_the_evolve_modules_import_each_other_without_a_cycle():
    graph = import_graph()
    assert {"evolve.cli", "evolve.ga.run", "evolve.config.schema", "evolve.config.envs"} <= set(
        graph
    )
    try:
        order = list(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        raise AssertionError(f"import cycle: {' -> '.join(exc.args[1])}") from None
    assert set(order) == set(graph)


def test_no_module_imports_from_a_higher_tier():
    graph = import_graph()  # function-local imports included
    upward = sorted(
        f"{name} -> {dep}" for name, deps in graph.items() for dep in deps if tier(dep) > tier(name)
    )
    assert upward == []
    # within the config tier too: the env lookup, the errors and the YAML know nothing of the
    # config schema
    for low in ("evolve.config.envs", "evolve.config.errors", "evolve.config.yamlio"):
        assert "evolve.config.schema" not in closure(graph, low), low


def test_the_ga_core_imports_no_plotting_and_imports_at_the_top():
    graph = import_graph()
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
    # the command line imports bench, evaluate and the reproduction when chosen, nothing else late
    assert sorted(local_imports(MODULES["evolve.cli"])) == [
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
