"""YAML as evolve reads it, hostile input first: aliases (a billion laughs), nesting past the limit
and oversized files are refused before any object is built, naming the file and line."""

from __future__ import annotations

import pytest

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.yamlio import load_yaml

#: nine levels of nine: 9**9 strings from a file of 700 bytes (PyYAML shares the lists, but
#: whatever walks the config, validation first, visits every one)
ALIAS_BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8)
)


@pytest.mark.parametrize(
    ("text", "issue"),
    [
        (
            "name: x\nextra: " + "[" * 20_000 + "]" * 20_000 + "\n",
            "line 2: nested more than 32 levels deep (a file of evolve nests less)",
        ),
        (
            "name: x\n" + "a:\n" + "".join(" " * i + " b:\n" for i in range(1, 33)),
            "line 34: nested",
        ),
        (
            "name: x\n" + ALIAS_BOMB,
            "line 3: an alias (*a); a config may not use YAML anchors and aliases: write the value "
            "out",
        ),
        ("base: &b {x: 1}\nother:\n  <<: *b\n", "line 3: an alias (*b)"),  # a merge key too
    ],
)
def test_deep_or_aliased_yaml_is_refused_before_it_is_built(tmp_path, capsys, text, issue):
    with pytest.raises(ConfigError) as err:
        load_yaml(text, "x.yaml")
    assert err.value.issues[0].message.startswith(issue)
    path = tmp_path / "c.yaml"
    path.write_text(text)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith(f"evolve: {path}: 1 error\n  - {issue}")
    assert not (tmp_path / "out").exists()


def test_nesting_up_to_the_limit_is_read():
    value = load_yaml("a: " + "[" * 31 + "1" + "]" * 31 + "\n", "x.yaml")  # 32 with the root
    for _ in range(31):
        (value,) = value if isinstance(value, list) else value.values()
    assert value == [1]


def test_a_config_over_1_mb_is_not_read(tmp_path, capsys):
    path = tmp_path / "c.yaml"
    path.write_text("name: x\n" + "#" * (1 << 20) + "\n")
    assert cli.main(["run", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"evolve: {path}: 1 error\n  - {path.stat().st_size / (1 << 20):.3g} MB, more than the "
        "1 MB that a config file may be; evolve does not read it\n"
    )


@pytest.mark.parametrize("text", ["? [a]\n: b\n", "? {a: 1}\n: b\n", "x: {? [1, 2] : 3}\n"])
def test_a_complex_key_is_not_valid_yaml_for_a_config(text, tmp_path, capsys):
    path = tmp_path / "c.yaml"
    path.write_text(text)
    assert cli.main(["run", str(path)]) == 2  # not a TypeError (unhashable) from the parser
    err = capsys.readouterr().err
    assert err.startswith(f"evolve: {path}: 1 error\n  - not valid YAML: a key may not be a ")
