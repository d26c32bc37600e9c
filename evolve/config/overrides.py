"""``--set key.path=value``: command-line overrides of a raw config, before validation."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence

from evolve.config.errors import ConfigError, ConfigIssue
from evolve.config.yamlio import load_yaml


def _key(node: Mapping, parts: Sequence[str], path: Sequence[str]) -> tuple[str, Sequence[str]]:
    """The key of ``node`` (at ``path``) that ``parts`` start with, and the parts after it: the
    longest existing key made of several parts first (a gene named ``gait.period_s``: ``--set
    genes.gait.period_s.low=0.5``); under ``genes`` and ``fixed``, ``gait.<name>`` is one key
    also when it is new (a gait option: ``--set fixed.gait.beta=5``); else the first part."""
    for n in range(len(parts), 1, -1):
        joined = ".".join(parts[:n])
        if joined in node:
            return joined, parts[n:]
    if list(path) in (["genes"], ["fixed"]) and parts[0] == "gait" and len(parts) > 1:
        return ".".join(parts[:2]), parts[2:]
    return parts[0], parts[1:]


def collect_overrides(
    raw: Mapping, overrides: Sequence[str], source: str = "--set"
) -> tuple[dict, list[ConfigIssue]]:
    """A copy of ``raw`` with the well-formed overrides set, and an issue for each malformed one
    (so that they are reported together with the config's own errors).

    Values are parsed as YAML 1.2 scalars/flow collections, so ``5`` is an int and ``[1, 2]`` a
    list. A key with dots in its name (a gait gene, ``genes.gait.period_s``) is found when it
    exists. Unknown keys are not rejected here; validation does that with the full path."""
    out = json.loads(json.dumps(raw)) if raw else {}  # a deep copy of plain data
    issues: list[ConfigIssue] = []
    for item in overrides:
        key, sep, value = item.partition("=")
        parts = key.strip().split(".")
        if not sep or not all(parts):
            issues.append(ConfigIssue(source, f"{item!r} is not of the form key.path=value"))
            continue
        try:
            parsed = load_yaml(value, f"{source} {key}")
        except ConfigError as exc:
            issues.extend(ConfigIssue(f"{source} {key}", i.message) for i in exc.issues)
            continue
        node, path, rest = out, [], parts
        while True:
            part, rest = _key(node, rest, path)
            if not rest:
                node[part] = parsed
                break
            path.append(part)
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                issues.append(
                    ConfigIssue(
                        ".".join(path),
                        f"is a {type(child).__name__}, cannot set {key!r} in it",
                    )
                )
                break
            node = child
    return out, issues
