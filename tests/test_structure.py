"""The repository's imports as a whole: no cycle across its packages and examples, and the
packages stacked: evolve (the tuner) stands on hunter_env (the env), never the reverse; the
examples stand on both and nothing stands on them."""

from __future__ import annotations

from import_structure import cycle, import_graph


def test_the_repository_imports_without_a_cycle_and_hunter_env_never_imports_evolve():
    graph = import_graph()
    assert any(m.startswith("examples") for m in graph)
    assert cycle(graph) == []
    arrows = {(a.split(".")[0], b.split(".")[0]) for a, deps in graph.items() for b in deps}
    assert ("evolve", "hunter_env") in arrows
    assert not {(a, b) for a, b in arrows if a != b} - {
        ("evolve", "hunter_env"),
        ("examples", "evolve"),
        ("examples", "hunter_env"),
    }
