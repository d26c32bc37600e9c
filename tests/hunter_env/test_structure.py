"""The shape of the hunter_env package: its imports form a DAG, no module imports from a higher
tier or from a sibling of its tier (the module map in hunter_env/__init__.py), and the controller
is pure math."""

from __future__ import annotations

import ast

from import_structure import Tiers, closure, cycle, import_graph, modules

import hunter_env

MODULES = modules(["hunter_env"])
#: hunter_env's tiers, lowest first, as its module map lists them
TIERS = Tiers(
    "hunter_env",
    [
        ("hunter_env.names", "hunter_env._validate", "hunter_env.clock", "hunter_env.compiled"),
        ("hunter_env.control", "hunter_env.world"),
        ("hunter_env.sim",),
        ("hunter_env.task",),
        ("hunter_env.loop",),
        ("hunter_env.interface",),
        ("hunter_env.env",),
        ("hunter_env.tools",),
    ],
)


def imports_of(name: str) -> set[str]:
    """Every top-level module name an import statement of module ``name`` names."""
    out = set()
    for node in ast.walk(ast.parse(MODULES[name].read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level:
            out.add((node.module or "").split(".")[0])
    return out


def test_the_hunter_env_modules_import_each_other_without_a_cycle():
    graph = import_graph(["hunter_env"])
    assert {"hunter_env.env", "hunter_env.loop", "hunter_env.control.kernel"} <= set(graph)
    assert cycle(graph) == []


def test_no_module_imports_from_a_higher_tier_or_a_sibling():
    graph = import_graph(["hunter_env"])  # function-local imports included
    assert TIERS.violations(graph) == []
    # the simulation knows no task and no loop; the task no loop; the world no controller
    assert not closure(graph, "hunter_env.sim.simulation") & {
        "hunter_env.task.trot",
        "hunter_env.loop",
    }
    assert "hunter_env.loop" not in closure(graph, "hunter_env.task.trot")
    assert not {m for m in closure(graph, "hunter_env.world.model") if ".control" in m}


def test_every_module_has_a_tier_and_the_map_names_every_tier():
    for name in MODULES:
        TIERS.place(name)  # raises for a module of no tier
    doc = hunter_env.__doc__
    for names in TIERS.tiers:
        for name in names:
            short = name.removeprefix("hunter_env.")
            assert short in doc, f"the module map of hunter_env/__init__.py lacks {short}"


def test_the_controller_is_pure_math():
    graph = import_graph(["hunter_env"])
    control = sorted(m for m in MODULES if m.startswith("hunter_env.control"))
    assert "hunter_env.control.kernel" in control
    for name in control:
        for dep in closure(graph, name):
            assert "mujoco" not in imports_of(dep), f"{name} imports MuJoCo through {dep}"
