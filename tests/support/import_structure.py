"""The repository's import graph, read from the source (nothing is imported): which of its modules
each module imports when run, function-local imports included, ``if TYPE_CHECKING:`` imports
left out (names for annotations, never run). The structure tests of hunter_env, evolve and the
whole repository build on it (one home for how an import is read).

(A uniquely named module rather than conftest.py, so that ``import`` finds it whatever other test
folders hold; tests/conftest.py puts its folder on sys.path.)
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Sequence
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: the repository's Python code outside tests: its packages and the examples
CODE = ("hunter_env", "evolve", "configs", "examples")


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(roots: Iterable[str] = CODE) -> dict[str, Path]:
    """module name -> file, for every .py file under the ``roots`` (folders of the repo)."""
    return {module_name(p): p for root in roots for p in sorted((REPO / root).rglob("*.py"))}


def _type_checking_only(tree: ast.Module) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:``."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out |= {id(n) for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))}
    return out


def _imported(name: str, node: ast.Import | ast.ImportFrom, known: dict[str, Path]) -> set[str]:
    """The ``known`` modules an import statement of module ``name`` loads: the module named and
    the packages above it (Python runs their ``__init__``), "from p import m" loads p.m."""
    if isinstance(node, ast.Import):
        targets = {alias.name for alias in node.names}
    else:
        base = node.module or ""
        if node.level:  # relative: from the importing module's package
            here = name.split(".")
            package = here if known[name].name == "__init__.py" else here[:-1]
            base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
        targets = {f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names}
    loaded = set()
    for target in targets:
        parts = target.split(".")
        loaded |= {".".join(parts[:i]) for i in range(1, len(parts) + 1)}
    return {t for t in loaded if t in known}


def import_graph(roots: Iterable[str] = CODE) -> dict[str, set[str]]:
    """module -> the modules under ``roots`` it imports when run (anywhere in it)."""
    known = modules(roots)
    graph = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        typing_only = _type_checking_only(tree)
        deps: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in typing_only:
                deps |= _imported(name, node, known)
        # a package's own __init__ runs before its modules: that is no arrow of theirs
        graph[name] = {d for d in deps if d != name and not name.startswith(d + ".")}
    return graph


def cycle(graph: dict[str, set[str]]) -> list[str]:
    """An import cycle of ``graph`` (its modules in order, the first again at the end), or []."""
    try:
        list(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        return list(exc.args[1])
    return []


def closure(graph: dict[str, set[str]], root: str) -> set[str]:
    """``root`` and every module it imports, directly or not."""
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


class Tiers:
    """A package's tiers, lowest first: each tier is a tuple of module or subpackage names, and a
    module imports only from its own tier or below. Two names of one tier are siblings that do
    not import each other (a module imports within its own name freely)."""

    def __init__(self, package: str, tiers: Sequence[tuple[str, ...]]) -> None:
        self.package = package
        self.tiers = tiers

    def place(self, name: str) -> tuple[int, str]:
        """(tier, the tier's name that holds ``name``); the package itself is below all."""
        if name == self.package:
            return -1, name
        for i, names in enumerate(self.tiers):
            for top in names:
                if name == top or name.startswith(top + "."):
                    return i, top
        raise AssertionError(f"{name} belongs to no tier of {self.package}")

    def violations(self, graph: dict[str, set[str]]) -> list[str]:
        """Every import of a package module that runs up a tier or across to a sibling."""
        out = []
        for name, deps in graph.items():
            if name != self.package and not name.startswith(self.package + "."):
                continue
            tier, top = self.place(name)
            for dep in deps:
                if dep != self.package and not dep.startswith(self.package + "."):
                    continue
                dep_tier, dep_top = self.place(dep)
                if dep_tier > tier or (dep_tier == tier and dep_top != top):
                    out.append(f"{name} -> {dep}")
        return sorted(out)
