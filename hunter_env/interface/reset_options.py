"""The gait options of a reset (``reset(options={"gait": {...}})``), checked: names and bounds in
:mod:`hunter_env.names`; a bad one raises ValueError naming the key and what is allowed."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from hunter_env import _validate as check
from hunter_env import clock
from hunter_env.control.gait import GaitParams
from hunter_env.names import (
    BALANCE_OPTION_NAMES,
    GAIT_OPTION_HIGH,
    GAIT_OPTION_LOW,
    GAIT_OPTION_NAMES,
)

OPTION = "HunterEnv reset option"
#: the keys ``reset(options=...)`` reads
OPTION_KEYS = ("gait",)


def _unit(name: str) -> str:
    return " s" if name.endswith("_s") else ""


def _bounds(name: str, low: float, high: float) -> str:
    return f"[{low:g}, {high:g}]{_unit(name)}"


#: (name, low, high) of each gait option, and what an error message says is allowed
_GAIT_OPTIONS = tuple(zip(GAIT_OPTION_NAMES, GAIT_OPTION_LOW, GAIT_OPTION_HIGH, strict=True))
_ALLOWED = "the gait options are " + ", ".join(f"{n} {_bounds(n, *b)}" for n, *b in _GAIT_OPTIONS)


def episode_gait(
    base: GaitParams, options: Any, control_dt: float, balance: bool = False
) -> GaitParams:
    """The episode's base gait from ``reset``'s ``options``: ``base`` for
    None or without a "gait" key, else with the GaitParams fields of ``options["gait"]`` set
    (:data:`~hunter_env.names.GAIT_OPTION_NAMES`, each a finite number within its bounds;
    the period then rounded by :func:`hunter_env.clock.whole_period`; the lateral balance's
    gains only with ``balance``, the env's ``lateral_balance``, on). ValueError naming the key
    and what is allowed otherwise."""
    if options is None:
        return base
    if not isinstance(options, Mapping):
        raise ValueError(
            f"HunterEnv reset options must be None or a mapping with the key(s) "
            f"{list(OPTION_KEYS)}, got {type(options).__name__} {options!r}"
        )
    unknown = sorted(map(repr, set(options) - set(OPTION_KEYS)))
    if unknown:
        raise ValueError(
            f"HunterEnv reset options: unknown key(s) {', '.join(unknown)}; "
            f"the keys are {list(OPTION_KEYS)}"
        )
    gait = options.get("gait")
    if gait is None:
        return base
    if not isinstance(gait, Mapping):
        raise ValueError(
            f"{OPTION} gait must be a mapping {{name: number}}; {_ALLOWED}; "
            f"got {type(gait).__name__} {gait!r}"
        )
    unknown = sorted(map(repr, set(gait) - set(GAIT_OPTION_NAMES)))
    if unknown:
        raise ValueError(f"{OPTION} gait: unknown key(s) {', '.join(unknown)}; {_ALLOWED}")
    idle = [name for name in BALANCE_OPTION_NAMES if name in gait] if not balance else []
    if idle:
        raise ValueError(
            f"{OPTION} gait.{idle[0]}: a gain of the lateral balance, which this env runs "
            "without; make it with lateral_balance=True"
        )
    values = {}
    for name, low, high in _GAIT_OPTIONS:
        if name in gait:
            try:
                values[name] = check.number(
                    OPTION, f"gait.{name}", gait[name], low, maximum=high, unit=_unit(name)
                )
            except ValueError as err:
                raise ValueError(f"{err}; {_ALLOWED}") from None
    if "period_s" in values:
        values["period_s"] = clock.whole_period(values["period_s"], control_dt)
    return replace(base, **values)
