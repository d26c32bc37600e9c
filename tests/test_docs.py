"""The documentation against the code: step limits, cross-references, links, the README's length.

A cross-reference is written as PATH "Heading", PATH a repo-relative Markdown file; it must name
a file that exists and a heading in it (case-insensitive, backticks ignored).
"""

import importlib
import re
from pathlib import Path

import gymnasium as gym
import pytest

import hunter_env
from hunter_env.interface.arguments import course_time_limit_s
from hunter_env.world.courses import make_course

ROOT = Path(__file__).resolve().parent.parent
MODEL_CARD = ROOT / "hunter_env" / "assets" / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
MARKDOWN = [ROOT / "README.md", MODEL_CARD, *DOCS]
SOURCES = sorted(p for d in ("hunter_env", "evolve", "tests") for p in (ROOT / d).rglob("*.py"))
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))  # their comments cite the docs too

# PATH "Heading" or PATH, "Heading", the path perhaps in backticks, the quotes perhaps escaped
# inside a Python string. A bare README (no .md) counts as README.md: the old form of the same.
CROSS_REF = re.compile(
    r"(?<![\w/.-])`?((?:[\w.-]+/)*[\w.-]+\.md|README)`?,?[ \t]+\\?\"([^\"\n\\]+)\\?\""
)
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
DOCSTRING_LIMIT = re.compile(r"``([\w-]+)``\s*:\s*course\s+``(\w+)``\s*,\s*(\d+)\s+s\b")


def _normalise(heading: str) -> str:
    return " ".join(heading.replace("`", "").split()).casefold()


def headings(path: Path) -> set[str]:
    """The headings of a Markdown file: lines starting with #, outside fenced code blocks."""
    found, fenced = set(), False
    for line in path.read_text().splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        elif not fenced and line.startswith("#"):
            found.add(_normalise(line.lstrip("#")))
    return found


def cross_references(paths: list[Path]) -> list[tuple[str, str, str]]:
    """(file:line, target path, heading) for every cross-reference in these files."""
    refs = []
    for path in paths:
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            for match in CROSS_REF.finditer(line):
                where = f"{path.relative_to(ROOT)}:{number}"
                refs.append((where, match.group(1), match.group(2)))
    return refs


def test_docstring_step_limits_match_the_registry():
    documented = {}
    for env_id in hunter_env.ENV_IDS:
        module, _, name = gym.spec(env_id).entry_point.partition(":")
        doc = getattr(importlib.import_module(module), name).__doc__ or ""
        for found_id, course, seconds in DOCSTRING_LIMIT.findall(doc):
            documented[found_id] = (course, float(seconds))
    assert documented == hunter_env.ENV_IDS, (
        "the env docstring's lines '- ``ID``: course ``NAME``, N s' must list exactly "
        f"hunter_env.ENV_IDS; docstring {documented}, registry {hunter_env.ENV_IDS}"
    )


@pytest.mark.parametrize("env_id", sorted(hunter_env.ENV_IDS))
def test_registry_matches_env_ids(env_id):
    # the env truncates by its course's own time limit (no TimeLimit is registered), by the rule
    course, seconds = hunter_env.ENV_IDS[env_id]
    spec = gym.spec(env_id)
    assert (spec.kwargs["course"], spec.max_episode_steps) == (course, None)
    assert course_time_limit_s(make_course(course)) == seconds


def test_cross_reference_pattern_reads_the_forms_in_use():
    md = ".md"  # spelled apart, so that this file holds no dangling reference itself
    line = f'a `docs/x{md}` "One", docs/y{md}, "Two" and README \\"Three\\"; [z](z{md}) "Four"'
    found = [(m.group(1), m.group(2)) for m in CROSS_REF.finditer(line)]
    assert found == [("docs/x.md", "One"), ("docs/y.md", "Two"), ("README", "Three")]


def test_every_cross_reference_names_a_real_file_and_heading():
    refs = cross_references(SOURCES + CONFIGS + MARKDOWN)
    assert len(refs) >= 10  # the docs cite each other: a pattern that finds nothing is broken
    dangling = []
    for where, written, heading in refs:
        target = "README.md" if written == "README" else written
        path = ROOT / target
        if not path.is_file():
            dangling.append(f'{where}: {written} "{heading}": no file {target}')
        elif _normalise(heading) not in headings(path):
            dangling.append(f'{where}: {written} "{heading}": no such heading in {target}')
    assert not dangling, "dangling cross-references:\n" + "\n".join(dangling)


def test_every_relative_link_points_to_a_file_in_the_repo():
    broken = []
    for path in MARKDOWN:
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            for target in LINK.findall(line):
                if re.match(r"[a-z]+:", target) or target.startswith("#"):
                    continue  # a URL or an anchor in the same page
                resolved = (path.parent / target.split("#", 1)[0]).resolve()
                if not resolved.exists() or ROOT not in resolved.parents:
                    broken.append(f"{path.relative_to(ROOT)}:{number}: {target}")
    assert not broken, "links to nothing, or outside the repo:\n" + "\n".join(broken)


def test_readme_is_at_most_200_lines():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 200, f"README.md has {len(lines)} lines; move detail to docs/"


def test_deviations_table_lives_only_in_the_model_card():
    header = re.compile(r"^\|\s*what\s*\|\s*paper\s*\|\s*here\s*\|", re.M)
    assert header.search(MODEL_CARD.read_text())
    copies = [
        p.relative_to(ROOT) for p in MARKDOWN if p != MODEL_CARD and header.search(p.read_text())
    ]
    assert not copies, f"a copy of the deviations table in {copies}: link the model card instead"


PACKAGES = sorted(
    p.parent.relative_to(ROOT).as_posix()
    for top in ("evolve", "hunter_env")
    for p in (ROOT / top).rglob("__init__.py")
)


@pytest.mark.parametrize("package", PACKAGES)
def test_module_map_lists_every_module(package):
    """Each package docstring's map names each of its modules (``name`` or
    :mod:`~evolve.paper.name`) and subpackages (``name/``), so none can go unmapped."""
    doc = importlib.import_module(package.replace("/", ".")).__doc__ or ""
    modules = sorted(p.stem for p in (ROOT / package).glob("*.py") if p.stem != "__init__")
    missing = [m for m in modules if f"``{m}``" not in doc and f".{m}`" not in doc]
    missing += [
        f"{p.parent.name}/"
        for p in (ROOT / package).glob("*/__init__.py")
        if f"{p.parent.name}/" not in doc
    ]
    assert modules or package in ("evolve", "hunter_env")
    assert not missing, f"{package}/__init__.py's module map does not name {missing}"


def test_the_model_card_requires_the_mujoco_that_pyproject_allows():
    pyproject = (ROOT / "pyproject.toml").read_text()
    lowest = re.search(r'"mujoco>=([\d.]+)"', pyproject).group(1)
    assert f"Requires MuJoCo >= {lowest} " in MODEL_CARD.read_text().replace("\n", " ")
