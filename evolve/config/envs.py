"""The env a run tunes: looked up in Gymnasium's registry, described without being built, made.

An env id is a registered id ("HunterSlope-v1", registered by importing hunter_env) or
"module:EnvId" for an env registered by another module. Evolve maps genes onto the env's action
through the env's declared action contract: the registry entry point (the env class) has a
classmethod ``action_contract()`` returning an object with ``.names``, ``.low`` and ``.high`` (the
action's component names and box bounds, physical units), e.g. ``HunterEnv.action_contract()``
returning a ``hunter_env.names.ActionContract``. The gait options of a reset
(``reset(options={"gait": {...}})``, evolve's ``gait.<name>`` genes) are declared the same way by
a classmethod ``gait_option_contract()``; an env without one takes no gait genes.

An env's domain-randomization draw for a reset seed, without building it (what stratified
scenarios are chosen by, :mod:`evolve.evaluation.scenarios`), is the entry point's
``randomization_draw`` (a static or class method taking the seed, the course and the DR keyword
arguments, returning an object with ``.friction`` and ``.first_slope_deg``; HunterEnv declares
:func:`hunter_env.interface.randomization.randomization_draw`).
"""

from __future__ import annotations

import importlib
import inspect
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from evolve.config.errors import did_you_mean

#: the package imported to register a bare env id
DEFAULT_ENV_PACKAGE = "hunter_env"


class EnvLookupError(LookupError):
    """The env id is not registered, or its entry point does not declare its action contract."""


@dataclass(frozen=True)
class EnvInfo:
    """What evolve needs to know about an env without building it."""

    id: str
    action_names: tuple[str, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    #: keyword arguments the env's constructor accepts; None: it takes **kwargs
    kwarg_names: frozenset[str] | None
    max_episode_steps: int | None
    #: the gait options' names and bounds (``gait_option_contract()``); None: none declared
    gait_names: tuple[str, ...] | None = None
    gait_low: tuple[float, ...] = ()
    gait_high: tuple[float, ...] = ()
    #: seed, course, **DR kwargs -> the reset's draw (module docstring); None: not known
    randomization_draw: Callable[..., Any] | None = None


def _import_for(env_id: str) -> tuple[str, str | None]:
    """Import what registers ``env_id``; returns (registry id, import problem or None)."""
    module, sep, name = env_id.rpartition(":")
    target = module if sep else DEFAULT_ENV_PACKAGE
    try:
        importlib.import_module(target)
    except Exception as exc:  # noqa: BLE001 - reported to the user as the reason
        if sep:
            raise EnvLookupError(
                f"cannot import {target!r} for env id {env_id!r}: {type(exc).__name__}: {exc}"
            ) from None
        return name, f"{type(exc).__name__}: {exc}"
    return name, None


def check_file_env_id(env_id: str) -> None:
    """An env id read from a file (a run's best.json) may name a module ("module:EnvId") only if
    this process has imported that module already (hunter_env is imported here) and EnvId is
    registered: a file must not make evolve import a module (the workers then import the same
    module). EnvLookupError otherwise."""
    module, sep, name = env_id.rpartition(":")
    _import_for(name)  # the bare id: imports hunter_env only
    if sep and (module not in sys.modules or name not in gym.registry):
        known = ", ".join(sorted(k for k in gym.registry if k.startswith("Hunter")))
        raise EnvLookupError(
            f"{env_id!r} names the module {module!r}, which evolve does not import for a file "
            f"(only a module already imported may register an env named in a file); registered "
            f"Hunter envs: {known}"
        )


def env_info(env_id: str) -> EnvInfo:
    """Look ``env_id`` up in Gymnasium's registry and read the action layout from the entry
    point's ``action_contract()``. Cheap: nothing is built."""
    name, problem = _import_for(env_id)
    spec = gym.registry.get(name)
    if spec is None:
        known = sorted(k for k in gym.registry if k.startswith("Hunter"))
        hint = (
            f"registered Hunter envs: {', '.join(known)}"
            if known
            else "no Hunter env is registered"
            + (f" (import {DEFAULT_ENV_PACKAGE} failed: {problem})" if problem else "")
        )
        raise EnvLookupError(
            f"unknown env id {env_id!r}{did_you_mean(name, gym.registry)}; {hint}; "
            "or give 'module:EnvId' for an env registered by another module"
        )
    entry = spec.entry_point
    try:
        if isinstance(entry, str):
            mod_name, _, attr = entry.partition(":")
            creator = getattr(importlib.import_module(mod_name), attr)
        else:
            creator = entry
    except Exception as exc:  # noqa: BLE001
        raise EnvLookupError(
            f"cannot load the entry point {entry!r} of {env_id!r}: {exc}"
        ) from None
    names, low, high = _contract(creator, env_id, "action_contract")
    gait = _contract(creator, env_id, "gait_option_contract")
    return EnvInfo(
        env_id,
        names,
        low,
        high,
        _kwarg_names(creator),
        spec.max_episode_steps,
        *(gait or (None, (), ())),
        _draw_function(creator),
    )


def _contract(creator: Any, env_id: str, method: str) -> tuple[tuple, tuple, tuple] | None:
    """(names, low, high) from the entry point's ``action_contract()`` (required) or
    ``gait_option_contract()`` (None if it has none)."""
    where = f"{getattr(creator, '__module__', '?')}.{getattr(creator, '__qualname__', creator)}"
    declare = getattr(creator, method, None)
    if not callable(declare):
        if method != "action_contract":
            return None
        raise EnvLookupError(
            f"{env_id!r}: its entry point {where} declares no action contract, so the genes "
            "cannot be mapped onto its action; give the env class a classmethod "
            "action_contract() returning an object with .names, .low and .high (the action's "
            "component names and bounds)"
        )
    try:
        contract = declare()
        names = tuple(str(n) for n in contract.names)
        low = tuple(float(v) for v in contract.low)
        high = tuple(float(v) for v in contract.high)
    except Exception as exc:  # noqa: BLE001 - reported to the user as the reason
        raise EnvLookupError(
            f"{env_id!r}: {where}.{method}() must return an object with .names, .low "
            f"and .high; it gave {type(exc).__name__}: {exc}"
        ) from None
    if not len(names) == len(low) == len(high):
        raise EnvLookupError(
            f"{env_id!r}: {where}.{method}() has {len(names)} names, {len(low)} lower "
            f"and {len(high)} upper bounds"
        )
    return names, low, high


def _draw_function(creator: Any) -> Callable[..., Any] | None:
    """The entry point's declared ``randomization_draw`` (HunterEnv declares one), else None."""
    declared = getattr(creator, "randomization_draw", None)
    return declared if callable(declared) else None


def _kwarg_names(creator: Callable) -> frozenset[str] | None:
    target = creator.__init__ if inspect.isclass(creator) else creator
    try:
        params = inspect.signature(target).parameters.values()
    except (TypeError, ValueError):
        return None
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        return None
    keyword = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return frozenset(p.name for p in params if p.name != "self" and p.kind in keyword)


def make_env(env_id: str, kwargs: Mapping[str, Any], max_episode_steps: int | None = None):
    """``gym.make(env_id, **kwargs)`` (plus the time limit, when given: an env that truncates
    itself, HunterEnv's ``episode_steps``, is given it too, so that a limit longer than the
    env's own holds); a bare id is looked up after importing hunter_env (which registers the
    Hunter ids), in any process."""
    if ":" not in env_id:
        _import_for(env_id)
    if max_episode_steps is None:
        return gym.make(env_id, **dict(kwargs))
    env = gym.make(env_id, max_episode_steps=max_episode_steps, **dict(kwargs))
    if hasattr(env.unwrapped, "episode_steps"):
        env.unwrapped.episode_steps = max_episode_steps
    return env


def probe_env(
    env_id: str, kwargs: Mapping[str, Any], max_episode_steps: int | None = None
) -> str | None:
    """Build the env once and close it; the error text if that fails, else None."""
    try:
        env = make_env(env_id, kwargs, max_episode_steps)
    except Exception as exc:  # noqa: BLE001 - reported as a config error
        return f"{type(exc).__name__}: {exc}"
    env.close()
    return None


def probe_each(
    env_id: str, kwargs: Mapping[str, Any], max_episode_steps: int | None = None
) -> list[tuple[str | None, str]]:
    """Build the env once (:func:`probe_env`); if that fails with several kwargs, once with each
    alone, so that every bad one is named: [(kwarg, error), ...], or [(None, error)] when no
    single kwarg is to blame; [] if the env builds."""
    error = probe_env(env_id, kwargs, max_episode_steps)
    if error is None:
        return []
    if len(kwargs) > 1:
        alone = [(k, probe_env(env_id, {k: v}, max_episode_steps)) for k, v in kwargs.items()]
        blamed = [(k, e) for k, e in alone if e is not None]
        if blamed:
            return blamed
    return [(None, error)]


# -- the registry: a course's time limit and an env's own course -----------------------------
def episode_limit(env_id: str, course: str | None, configured: int | None) -> int | None:
    """A scenario's time limit: ``configured`` (the config's ``env.max_episode_steps``) if set;
    else, for a course, that of the registered id with the same entry point and that course
    (for envs registered with a TimeLimit per course); else None (the id's own: hunter_env
    registers none, its env truncates by its course's own limit)."""
    if configured is not None or course is None:
        return configured
    spec = gym.registry.get(env_id.rpartition(":")[2])
    if spec is None:
        return None
    for name in sorted(gym.registry):
        other = gym.registry[name]
        if other.entry_point == spec.entry_point and (other.kwargs or {}).get("course") == course:
            return other.max_episode_steps
    return None


def configured_course(env_id: str, env_kwargs: Mapping[str, Any]) -> Any:
    """The course argument an env runs with (``env_kwargs``', else its registration's; a name
    or a segment list), or None (the env class's default)."""
    course = env_kwargs.get("course")
    if course is None:
        spec = gym.registry.get(env_id.rpartition(":")[2])
        course = (spec.kwargs or {}).get("course") if spec is not None else None
    return course


def own_course(env_id: str, env_kwargs: Mapping[str, Any]) -> str | None:
    """The name of the course an env runs without a course argument given (None: unknown)."""
    course = configured_course(env_id, env_kwargs)
    return course if isinstance(course, str) else None
