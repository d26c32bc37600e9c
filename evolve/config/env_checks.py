"""The run config against its env: the env id is registered, the genes and fixed components name
the env's action components and lie inside its action bounds (its declared action contract,
:mod:`evolve.config.envs`; no MuJoCo model built), every component is either a gene or fixed, a
``gait.<name>`` gene or fixed value names one of the env's gait options and lies inside its bounds
(its gait option contract; an env without one takes none), the env kwargs are arguments the env
accepts, and so are the ``evaluation`` section's course and randomization; optionally a probe
``gym.make`` that catches bad kwarg *values* before any worker starts.

Each check runs on every part of the raw config that is itself well-formed, so that its issues are
reported together with the structural ones (:mod:`evolve.config.schema`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from evolve.config.envs import (
    EnvInfo,
    EnvLookupError,
    env_info,
    episode_limit,
    probe_each,
    probe_env,
)
from evolve.config.errors import ConfigIssue, did_you_mean
from evolve.config.evaluation import MAX_STRATIFIED, EvaluationConfig, scenario_kwargs
from evolve.config.genome import GAIT_PREFIX, gait_option
from evolve.config.schema import EnvConfig, GeneBounds
from evolve.config.validation import Real, validated


def check_against_env(raw: Mapping, probe: bool = False) -> list[ConfigIssue]:
    """Every env-level issue of the raw config, in the order: genes, fixed values, components
    neither, env kwargs, the probe, the ``evaluation`` section."""
    found = _env_section(raw)
    if found is None:
        return []
    env, whole = found
    try:
        info = env_info(env.id)
    except EnvLookupError as exc:
        return [ConfigIssue("env.id", str(exc))]
    contract = _Contract(env.id, info)
    genes = raw.get("genes") if isinstance(raw.get("genes"), Mapping) else {}
    fixed = raw.get("fixed") if isinstance(raw.get("fixed"), Mapping) else {}
    issues = _check_genes(genes, contract)
    issues += _check_fixed(fixed, genes, contract)
    issues += _check_complete(genes, fixed, info)
    issues += _check_kwargs(env, info)
    env_ok = whole and not any(i.path.startswith("env.") for i in issues)
    if probe and env_ok:
        issues += _probe(env)
        env_ok = not any(i.path.startswith("env.") for i in issues)
    issues += check_evaluation(raw, env.id, env.kwargs, info, probe=probe and env_ok)
    return issues


def _env_section(raw: Mapping) -> tuple[EnvConfig, bool] | None:
    """The ``env`` section, and whether it is whole. A malformed section is reported by the
    structural check; the genes and kwargs are still checked against its id (and kwargs) when
    those are well-formed. None: not even the id is."""
    section = raw.get("env") if isinstance(raw.get("env"), Mapping) else {}
    env = validated(EnvConfig, section)
    if env is not None:
        return env, True
    known = {k: section[k] for k in ("id", "kwargs") if k in section}
    env = validated(EnvConfig, known) or validated(EnvConfig, {"id": section.get("id")})
    return None if env is None else (env, False)


class _Contract:
    """An env's action components and gait options with their bounds, and the issues a name or
    a value outside them makes."""

    def __init__(self, env_id: str, info: EnvInfo) -> None:
        self.env_id, self.info = env_id, info
        self.names = info.action_names
        self.gait_names = info.gait_names or ()
        self.bounds = dict(zip(self.names, zip(info.low, info.high, strict=True), strict=True))
        self.gait = [GAIT_PREFIX + n for n in self.gait_names]
        gait_bounds = zip(info.gait_low, info.gait_high, strict=True)
        self.bounds.update(zip(self.gait, gait_bounds, strict=True))

    def unknown(self, path: str, name: str) -> ConfigIssue | None:
        """None if ``name`` is an action component or a gait option of the env, else the issue."""
        if name in self.bounds:
            return None
        allowed, allowed_gait = ", ".join(self.names), ", ".join(self.gait)
        if gait_option(name) is None:
            message = f"not an action component of {self.env_id}{did_you_mean(name, self.names)}; "
            message += f"allowed: {allowed}" + (f", {allowed_gait}" if self.gait_names else "")
            if name in self.gait_names:
                message += f" (a gait option is written {GAIT_PREFIX}{name})"
        elif self.info.gait_names is None:
            message = (
                f"{self.env_id} declares no gait options (its entry point has no classmethod "
                "gait_option_contract()), so it takes no gait.* genes or fixed values"
            )
        else:
            message = (
                f"not a gait option of {self.env_id}{did_you_mean(name, self.gait)}; "
                f"allowed: {allowed_gait}"
            )
        return ConfigIssue(path, message)

    def outside(self, path: str, name: str, value: float, what: str) -> list[ConfigIssue]:
        """[] if ``value`` lies in ``name``'s bounds, else the issue."""
        (lo, hi), kind = self.bounds[name], "gait option" if gait_option(name) else "action"
        if lo <= value <= hi:
            return []
        return [
            ConfigIssue(
                path,
                f"{what} {value:g} is outside the env's {kind} bounds for {name}: "
                f"allowed [{lo:g}, {hi:g}]",
            )
        ]


def _check_genes(genes: Mapping, contract: _Contract) -> list[ConfigIssue]:
    """Each gene names a component of the env, its bounds inside the env's."""
    issues: list[ConfigIssue] = []
    for name, spec in genes.items():
        unknown = contract.unknown(f"genes.{name}", name)
        if unknown is not None:
            issues.append(unknown)
            continue
        gene = validated(GeneBounds, spec)
        if gene is not None:
            issues += contract.outside(f"genes.{name}.low", name, gene.low, "low")
            issues += contract.outside(f"genes.{name}.high", name, gene.high, "high")
    return issues


def _check_fixed(fixed: Mapping, genes: Mapping, contract: _Contract) -> list[ConfigIssue]:
    """Each fixed value names a component of the env that is no gene, inside the env's bounds."""
    issues: list[ConfigIssue] = []
    for name, value in fixed.items():
        unknown = contract.unknown(f"fixed.{name}", name)
        if unknown is not None:
            issues.append(unknown)
            continue
        if name in genes:
            what = "a gait option" if gait_option(name) else "an action component"
            issues.append(
                ConfigIssue(f"fixed.{name}", f"is also a gene; {what} is either a gene or fixed")
            )
            continue
        number = validated(Real, value)  # not a finite number: reported by the structural check
        if number is not None:
            issues += contract.outside(f"fixed.{name}", name, number, "value")
    return issues


def _check_complete(genes: Mapping, fixed: Mapping, info: EnvInfo) -> list[ConfigIssue]:
    """Every action component is a gene or fixed."""
    missing = [n for n in info.action_names if n not in genes and n not in fixed]
    if not missing:
        return []
    return [
        ConfigIssue(
            "fixed",
            f"action components neither genes nor fixed: {', '.join(missing)}; give each a "
            "value under fixed or bounds under genes",
        )
    ]


def _check_kwargs(env: EnvConfig, info: EnvInfo) -> list[ConfigIssue]:
    """The env kwargs are arguments the env accepts (unknown for an env taking **kwargs)."""
    accepted = info.kwarg_names
    if accepted is None:
        return []
    return [
        ConfigIssue(
            f"env.kwargs.{key}",
            f"not an argument of {env.id}{did_you_mean(key, accepted)}; "
            f"allowed: {', '.join(sorted(accepted))}",
        )
        for key in env.kwargs
        if key not in accepted
    ]


def _probe(env: EnvConfig) -> list[ConfigIssue]:
    """One ``gym.make``: catches bad kwarg values (and names, for an env taking **kwargs) before
    any worker starts."""
    return [
        ConfigIssue(
            "env.kwargs" if key is None else f"env.kwargs.{key}",
            f"gym.make({env.id!r}, ...) failed: {error}",
        )
        for key, error in probe_each(env.id, env.kwargs, env.max_episode_steps)
    ]


# -- the evaluation section -----------------------------------------------------------------------
def check_evaluation(
    raw: Mapping, env_id: str, env_kwargs: Mapping[str, Any], info: EnvInfo, probe: bool
) -> list[ConfigIssue]:
    """The ``evaluation`` section against the env: it takes a course argument if courses are
    given, the randomize keys are its arguments and not also set in ``env.kwargs``; with
    ``probe``, each distinct scenario env is built once (bad course names and values)."""
    evaluation = validated(EvaluationConfig, raw.get("evaluation") or {})
    if evaluation is None:
        return []  # reported by the structural check
    issues: list[ConfigIssue] = []
    accepted = info.kwarg_names
    if evaluation.courses is not None:
        if accepted is not None and "course" not in accepted:
            issues.append(ConfigIssue("evaluation.courses", f"{env_id} takes no course argument"))
        if "course" in env_kwargs:
            issues.append(
                ConfigIssue(
                    "evaluation.courses",
                    "env.kwargs.course is set too; give the course in one place",
                )
            )
    for key in evaluation.randomize.env_kwargs():
        issue = _own_argument(
            f"evaluation.randomize.{key}", key, env_id, accepted, {"env.kwargs": env_kwargs}
        )
        if issue is not None:
            issues.append(issue)
    if evaluation.stratify:
        issues += _check_stratify(evaluation, env_id, info)
    if evaluation.variants is not None:
        issues += _check_variants(evaluation, env_kwargs, accepted, env_id, probe and not issues)
    if probe and not issues and evaluation.variants is None:
        courses = evaluation.courses or [None]
        for i, course in enumerate(courses):
            kwargs = scenario_kwargs(env_kwargs, evaluation.randomize.env_kwargs(), course)
            if kwargs == dict(env_kwargs):
                continue  # the env itself, probed with env.kwargs
            error = probe_env(env_id, kwargs, episode_limit(env_id, course, None))
            if error:
                where = f"evaluation.courses.{i}" if course else "evaluation.randomize"
                issues.append(ConfigIssue(where, f"gym.make({env_id!r}, ...) failed: {error}"))
    return issues


def _own_argument(
    path: str,
    key: str,
    env_id: str,
    accepted: Sequence[str] | None,
    elsewhere: Mapping[str, Mapping[str, Any]],
) -> ConfigIssue | None:
    """The issue with ``key`` given at ``path``: not an argument of the env, or set too in one of
    ``elsewhere`` (section name -> its arguments, in the order to name them); None if neither."""
    if accepted is not None and key not in accepted:
        return ConfigIssue(
            path,
            f"not an argument of {env_id}{did_you_mean(key, accepted)}; "
            f"allowed: {', '.join(sorted(accepted))}",
        )
    where = next((name for name, given in elsewhere.items() if key in given), None)
    if where is not None:
        return ConfigIssue(path, f"{where}.{key} is set too; set it in one place")
    return None


def _check_variants(
    evaluation: EvaluationConfig,
    env_kwargs: Mapping[str, Any],
    accepted: Sequence[str] | None,
    env_id: str,
    probe: bool,
) -> list[ConfigIssue]:
    """``evaluation.variants``: not with courses or stratify (each gives the scenarios' courses
    or seeds its own way), each variant's keys env arguments set nowhere else; with ``probe``,
    each variant's env built once."""
    if evaluation.courses is not None or evaluation.stratify:
        other = "courses" if evaluation.courses is not None else "stratify"
        return [
            ConfigIssue(
                "evaluation.variants",
                f"not with evaluation.{other}: give each scenario's course in its variant",
            )
        ]
    issues = []
    randomize = evaluation.randomize.env_kwargs()
    elsewhere = {"env.kwargs": env_kwargs, "evaluation.randomize": randomize}
    for j, variant in enumerate(evaluation.variants):
        for key in variant:
            path = f"evaluation.variants.{j}.{key}"
            issue = _own_argument(path, key, env_id, accepted, elsewhere)
            if issue is not None:
                issues.append(issue)
    if probe and not issues:
        for j, variant in enumerate(evaluation.variants):
            kwargs = {**scenario_kwargs(env_kwargs, randomize, None), **variant}
            limit = episode_limit(env_id, variant.get("course"), None)
            error = probe_env(env_id, kwargs, limit)
            if error:
                path = f"evaluation.variants.{j}"
                issues.append(ConfigIssue(path, f"gym.make({env_id!r}, ...) failed: {error}"))
    return issues


def _check_stratify(evaluation: EvaluationConfig, env_id: str, info: EnvInfo) -> list[ConfigIssue]:
    randomize, problem = evaluation.randomize, None
    if info.randomization_draw is None:
        problem = f"{env_id} gives no randomization draw for a seed (evolve/config/envs.py)"
    elif not (randomize.slope_jitter_deg or randomize.friction_range):
        problem = (
            "stratifies over the first sloped segment's angle and the friction: set "
            "evaluation.randomize.slope_jitter_deg > 0 or evaluation.randomize.friction_range"
        )
    elif evaluation.scenarios > MAX_STRATIFIED:
        problem = f"at most {MAX_STRATIFIED} scenarios, got {evaluation.scenarios}"
    return [] if problem is None else [ConfigIssue("evaluation.stratify", problem)]
