"""YAML in and out, with the YAML 1.2 core schema.

``1e-3`` is a float, ``on`` / ``yes`` are strings, ``017`` is 17, ``1:20`` is a string, duplicate
keys are an error. (PyYAML's YAML 1.1 rules would hand ``1e-3`` to the env as the string
``"1e-3"`` and read ``on`` as True.) Anchors and aliases are refused, and so is nesting deeper
than 32 levels or a file over 1 MB, before any object is built: a run directory's config.yaml
may come from anyone.
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

import yaml

from evolve.config.errors import ConfigError
from evolve.records.safejson import MAX_DEPTH, MB, FileTooLarge, TooDeep, read_capped

#: the largest config file evolve reads (configs/robust.yaml, the largest shipped, is 4.4 KB)
LIMIT_BYTES = 1 * MB
_INT_RE = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT_RE = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)


class _Yaml12Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema's implicit types and no duplicate keys."""

    yaml_implicit_resolvers: dict = {}


for _tag, _regexp, _first in (
    ("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), "tTfF"),
    ("tag:yaml.org,2002:null", re.compile(r"^(?:~|null|Null|NULL|)$"), ["~", "n", "N", ""]),
    ("tag:yaml.org,2002:int", _INT_RE, list("-+0123456789")),
    ("tag:yaml.org,2002:float", _FLOAT_RE, list("-+.0123456789")),
):
    _Yaml12Loader.add_implicit_resolver(_tag, _regexp, list(_first))


def _construct_int(loader: yaml.SafeLoader, node: yaml.Node) -> int:
    text = loader.construct_scalar(node)
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text, 10)


def _construct_float(loader: yaml.SafeLoader, node: yaml.Node) -> float:
    text = loader.construct_scalar(node).lower()
    if text.endswith(".inf"):
        return -math.inf if text.startswith("-") else math.inf
    if text == ".nan":
        return math.nan
    return float(text)


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)
    out: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, (list, dict)):  # YAML's complex keys ("? [a]"): no config has one
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"a key may not be a {type(key).__name__} ({key!r})",
                key_node.start_mark,
            )
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
    return out


_Yaml12Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Yaml12Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)
_Yaml12Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _stream(text: str, source: str) -> io.StringIO:
    stream = io.StringIO(text)
    stream.name = source  # PyYAML names the file in its error marks
    return stream


def _refuse_aliases_and_depth(text: str, source: str) -> None:
    """ConfigError for an alias (``*name``: a config writes its values out; aliases can make a
    small file expand without bound) or nesting deeper than
    :data:`~evolve.records.safejson.MAX_DEPTH`, found in the parser's events before any object
    is built (the parser keeps its own stack; building the objects recurses)."""
    depth = 0
    for event in yaml.parse(_stream(text, source), Loader=_Yaml12Loader):
        line = event.start_mark.line + 1
        if isinstance(event, yaml.AliasEvent):
            raise ConfigError(
                [
                    f"line {line}: an alias (*{event.anchor}); a config may not use YAML anchors "
                    "and aliases: write the value out"
                ],
                source,
            )
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise ConfigError([f"line {line}: {TooDeep()}"], source)
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1


def load_yaml(text: str, source: str = "config") -> Any:
    """Parse YAML text with the YAML 1.2 core schema; ConfigError on a syntax error, an alias
    or nesting deeper than :data:`~evolve.records.safejson.MAX_DEPTH`."""
    try:
        _refuse_aliases_and_depth(text, source)
        return yaml.load(_stream(text, source), Loader=_Yaml12Loader)  # noqa: S506 - SafeLoader
    except yaml.YAMLError as exc:
        raise ConfigError([f"not valid YAML: {exc}"], source) from None


def dump_yaml(data: Any) -> str:
    """Plain data as block YAML, keys in their given order (what a run's config.yaml holds)."""
    return yaml.safe_dump(data, sort_keys=False)


def read_config_file(path: str | Path) -> Any:
    """The raw data of a YAML config file ({} for an empty one; ConfigError if unreadable or not
    YAML)."""
    path = Path(path)
    try:
        data = read_capped(path, LIMIT_BYTES, "a config file")
    except OSError as exc:
        raise ConfigError([f"cannot read the config file: {exc.strerror}"], str(path)) from None
    except FileTooLarge as exc:
        raise ConfigError([str(exc)], str(path)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ConfigError(
            [
                f"line {line}: not UTF-8 text (byte "
                f"0x{data[exc.start]:02x} at offset {exc.start}); a config is a YAML file in UTF-8"
            ],
            str(path),
        ) from None
    raw = load_yaml(text, str(path))
    return {} if raw is None else raw
