"""The manual cannot drift: HunterEnv's docstring tables (Action Space, Arguments, Reset options)
say what the code does, default for default and bound for bound."""

import inspect
import re

import pytest

from hunter_env.control.gait import GaitParams
from hunter_env.env import HunterEnv
from hunter_env.interface.actions import default_action, paper_action
from hunter_env.names import (
    ACTION_HIGH,
    ACTION_LOW,
    ACTION_NAMES,
    GAIT_OPTION_HIGH,
    GAIT_OPTION_LOW,
    GAIT_OPTION_NAMES,
)

DOC = inspect.getdoc(HunterEnv)


def section(title: str) -> str:
    return DOC.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def table(title: str) -> list[list[str]]:
    """The rows of the first markdown table of a section, cells stripped (header and rule
    dropped)."""
    rows = [line for line in section(title).splitlines() if line.startswith("|")]
    return [[c.strip() for c in row.strip("|").split("|")] for row in rows[2:]]


def names_in(cell: str) -> list[str]:
    return re.findall(r"``(\w+)``", cell)


def as_text(value) -> str:
    return f'"{value}"' if isinstance(value, str) else repr(value)


def test_the_arguments_table_is_the_signature_defaults():
    signature = inspect.signature(HunterEnv.__init__).parameters
    documented = {}
    for name_cell, default, _ in table("Arguments"):
        names = names_in(name_cell)
        defaults = [d.strip() for d in default.split(",")]
        for i, name in enumerate(names):
            documented[name] = defaults[i] if len(defaults) == len(names) else default
    assert sorted(documented) == sorted(p for p in signature if p != "self")
    for name, text in documented.items():
        if name == "course":  # each registered id gives its own (test_docs checks the ids)
            continue
        assert text == as_text(signature[name].default), name


def test_the_action_table_is_the_action_contract():
    rows = table("Action Space")
    assert [names_in(r[1])[0] for r in rows] == list(ACTION_NAMES)
    assert [float(r[3]) for r in rows] == list(ACTION_LOW)
    assert [float(r[4]) for r in rows] == list(ACTION_HIGH)
    # the two gaits named below the table
    text = " ".join(section("Action Space").split())
    for name, action in (
        ("default_action()", default_action()),
        ("paper_action()", paper_action()),
    ):
        listed = re.search(re.escape(f"``{name}``") + r"[^:]*: ([0-9., ]+[0-9])", text)
        assert listed is not None, name
        assert [float(v) for v in listed[1].split(",")] == pytest.approx(list(action), abs=0), name


def test_the_reset_options_are_the_gait_option_contract():
    text = " ".join(section("Reset options").split())
    defaults = GaitParams()
    for name, low, high in zip(GAIT_OPTION_NAMES, GAIT_OPTION_LOW, GAIT_OPTION_HIGH, strict=True):
        found = re.search(rf"``{name}``: [^,]*, default ([0-9.]+), ([0-9.]+)-([0-9.]+)", text)
        assert found is not None, name
        assert float(found[1]) == getattr(defaults, name), name
        assert (float(found[2]), float(found[3])) == (low, high), name


def test_a_version_history_closes_the_manual():
    assert DOC.rstrip().split("\n## ")[-1].startswith("Version History")
