"""Fitness: one genome -> its K scenarios' episodes -> one :class:`EvalResult`.

An episode resets the scenario's env with the scenario's reset seed
(:mod:`evolve.evaluation.scenarios`) and, when the genome names gait options, ``options={"gait":
{...}}`` (:mod:`evolve.config.genome`; else the reset is ``reset(seed=s)`` exactly as before gait
genes existed), then steps the same full action until the episode terminates or is truncated; its
fitness is ``info[fitness_key]`` at the end. ``info["sim_unstable"]``, a non-finite fitness or any
exception gives that episode ``failure_fitness`` and the reason, never an exception: one bad
individual does not stop a run. The genome's fitness is the aggregate (mean, min, quantile) of its
K episodes'; with K = 1 it is the one episode's fitness and its result that episode's, exactly.

The same genes give the same result in any process and in any order: the scenarios are part of
the :class:`EvalSpec`, not of a worker's state. Each process evaluates with its own envs
(:mod:`evolve.evaluation.workers`, each built once); :func:`evaluate` (a genome's K episodes, the
GA's task) and :func:`evaluate_action` (one action on one scenario, ``evolve evaluate``'s task) are
the module-level functions the backends send to their workers.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from evolve.config.envs import env_info
from evolve.config.genome import GeneSpace
from evolve.evaluation import workers
from evolve.evaluation.scenarios import (
    Scenario,
    aggregate,
    mean_breakdown,
    outcome,
    tuning_scenarios,
)
from hunter_env.names import FITNESS_KEYS, SCORE_KEYS

#: an episode that has not ended after this many env steps is a failure (no time limit?)
MAX_EPISODE_STEPS_GUARD = 100_000
#: info keys that lead every result's score breakdown when present: the Eq (4) terms (the total
#: first), then their inputs
BREAKDOWN_FIRST = tuple(dict.fromkeys(FITNESS_KEYS + SCORE_KEYS))
#: a genome's status from its episodes': the first of these that any episode has
STATUS_ORDER = ("lost", "error", "nonfinite", "unstable", "ok")


@dataclass(frozen=True)
class EvalSpec:
    """Everything a worker needs to evaluate a genome; small, picklable, identical everywhere."""

    #: the run's env as configured (``env``; each scenario adds its course and randomization)
    env_id: str
    env_kwargs: Mapping[str, Any]
    max_episode_steps: int | None
    space: GeneSpace
    fitness_key: str
    failure_fitness: float
    #: the K episodes of every genome of the run (the same for all: common random numbers)
    scenarios: tuple[Scenario, ...]
    #: how their fitnesses make the genome's (:func:`evolve.evaluation.scenarios.aggregate`)
    aggregate: str = "mean"
    quantile: float = 0.25

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise ValueError("an EvalSpec needs at least one scenario")

    @property
    def reset_seed(self) -> int:
        """Scenario 0's reset seed (with K = 1 the run's one: best.json's ``reset_seed``)."""
        return self.scenarios[0].reset_seed

    @classmethod
    def from_config(cls, config) -> EvalSpec:
        """From a :class:`evolve.config.schema.RunConfig` (the env looked up for its action
        layout)."""
        info = env_info(config.env.id)
        return cls(
            env_id=config.env.id,
            env_kwargs=dict(config.env.kwargs),
            max_episode_steps=config.env.max_episode_steps,
            space=GeneSpace.from_config(
                config.genes, config.fixed, info.action_names, info.gait_names or ()
            ),
            fitness_key=config.fitness,
            failure_fitness=float(config.failure_fitness),
            scenarios=tuning_scenarios(config),
            aggregate=config.evaluation.aggregate,
            quantile=float(config.evaluation.quantile),
        )


@dataclass(frozen=True)
class EvalResult:
    """The outcome of one evaluation: a genome's K episodes, or one episode.

    ``status``: "ok"; "unstable" (info["sim_unstable"]); "nonfinite" (the fitness was NaN/inf);
    "error" (an exception: ``reason`` has it); "lost" (the worker process died every time). Of
    K episodes: the first of :data:`STATUS_ORDER` that one of them has, with their reasons."""

    fitness: float
    status: str = "ok"
    reason: str = ""
    #: Eq (4) terms and the other scalar entries of the final info
    score: dict[str, Any] = field(default_factory=dict)
    #: env steps taken, wall seconds of the episode (reset to end) in the worker, the worker's pid
    steps: int = 0
    seconds: float = 0.0
    worker: int = 0
    #: one record per scenario (:func:`scenario_record`), in the spec's order
    scenarios: tuple[dict[str, Any], ...] = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _scalar(value: Any) -> Any:
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, np.ndarray) and value.shape == ():
        return _scalar(value.item())
    return None


def score_breakdown(info: Mapping[str, Any]) -> dict[str, Any]:
    """The scalar entries of an info dict (numbers, flags, names), the Eq (4) terms first."""
    out = {k: _scalar(info[k]) for k in BREAKDOWN_FIRST if k in info}
    for key, value in info.items():
        if key not in out and isinstance(key, str):
            scalar = _scalar(value)
            if scalar is not None:
                out[key] = scalar
    return out


def run_episode(
    env,
    action: np.ndarray,
    reset_seed: int,
    fitness_key: str,
    failure_fitness: float,
    on_reset: Callable[[Any], None] | None = None,
    options: Mapping[str, Any] | None = None,
) -> EvalResult:
    """Reset with ``reset_seed`` (and ``options``, if given), hold ``action`` until the episode
    ends (or, for a callable ``action``, a policy, step ``action(obs)``), read the fitness
    ``info[fitness_key]`` (``failure_fitness`` if the episode diverged or it is not finite)."""
    start = time.perf_counter()
    if options is None:
        obs, _ = env.reset(seed=reset_seed)
    else:
        obs, _ = env.reset(seed=reset_seed, options=dict(options))
    if on_reset is not None:
        on_reset(env)
    policy = action if callable(action) else None
    if policy is None:
        action = np.asarray(action, dtype=np.float64)  # unrounded: the space is float32
    steps, info = 0, {}
    status, reason = "ok", ""
    while True:
        if policy is not None:
            action = policy(obs)
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        if info.get("sim_unstable"):
            status, reason = "unstable", f"info['sim_unstable'] after {steps} env steps"
            break
        if terminated or truncated:
            break
        if steps >= MAX_EPISODE_STEPS_GUARD:
            status, reason = "error", f"the episode did not end within {steps} env steps"
            break
    score = score_breakdown(info)
    fitness = failure_fitness
    if status == "ok":
        if fitness_key not in info:
            status, reason = "error", f"info has no {fitness_key!r} (keys: {sorted(info)})"
        else:
            value = float(info[fitness_key])
            if math.isfinite(value):
                fitness = value
            else:
                status, reason = "nonfinite", f"{fitness_key} = {value}"
    return EvalResult(
        fitness, status, reason, score, steps, time.perf_counter() - start, os.getpid()
    )


def episode(
    scenario: Scenario,
    action: np.ndarray,
    fitness_key: str,
    failure_fitness: float,
    options: Mapping[str, Any] | None = None,
) -> EvalResult:
    """One episode of ``action`` (reset with ``options``) on ``scenario`` with this process's env
    for it."""
    start = time.perf_counter()
    try:
        env = workers.env_for(scenario)
        return run_episode(
            env, action, scenario.reset_seed, fitness_key, failure_fitness, options=options
        )
    except Exception as exc:  # noqa: BLE001 - any failure of an individual is a result
        workers.discard_env(scenario)  # its state is unknown now: rebuild for the next one
        return _failed(failure_fitness, exc, time.perf_counter() - start)


def _failed(failure_fitness: float, exc: Exception, seconds: float) -> EvalResult:
    return EvalResult(
        failure_fitness, "error", f"{type(exc).__name__}: {exc}", {}, 0, seconds, os.getpid()
    )


def scenario_record(
    index: int, scenario: Scenario, result: EvalResult, gait: Mapping[str, float] | None = None
) -> dict[str, Any]:
    """What a run reports of one scenario's episode (best.json, hall_of_fame.json); ``gait``:
    the reset's gait options (recorded only when there are some), ``draw``: a stratified
    scenario's (first_slope_deg, friction)."""
    record: dict[str, Any] = {"scenario": index, "course": scenario.course}
    if scenario.draw:
        record["draw"] = dict(scenario.draw)
    record["reset_seed"] = scenario.reset_seed
    if gait is not None:
        record["gait"] = dict(gait)
    record["fitness"] = result.fitness
    record["status"] = result.status
    record["outcome"] = outcome(result.status, result.score)
    record["steps"] = result.steps
    if result.reason:
        record["reason"] = result.reason
    record["score"] = result.score
    return record


def recorded_gait(best: Mapping[str, Any]) -> dict[str, float] | None:
    """The gait options a best.json or hall-of-fame entry ran with: its ``gait``, else its
    first scenario record's (:func:`scenario_record`); None: the env's defaults (no options)."""
    gait = best.get("gait")
    if gait is None:
        records = best.get("scenarios") or [{}]
        gait = records[0].get("gait")
    return None if gait is None else {str(k): float(v) for k, v in gait.items()}


def combine(
    spec: EvalSpec, results: Sequence[EvalResult], gait: Mapping[str, float] | None = None
) -> EvalResult:
    """A genome's result from its K episodes' (in the spec's scenario order): the aggregate
    fitness, the worst status, the mean score breakdown (K = 1: the episode's own result)."""
    records = tuple(
        scenario_record(i, sc, r, gait)
        for i, (sc, r) in enumerate(zip(spec.scenarios, results, strict=True))
    )
    if len(results) == 1:
        return replace(results[0], scenarios=records)
    status = next(s for s in STATUS_ORDER if any(r.status == s for r in results))
    reason = "; ".join(
        f"scenario {i} ({sc.course or spec.env_id}, reset seed {sc.reset_seed}): {r.reason}"
        for i, (sc, r) in enumerate(zip(spec.scenarios, results, strict=True))
        if not r.ok
    )
    return EvalResult(
        aggregate([r.fitness for r in results], spec.aggregate, spec.quantile),
        status,
        reason,
        mean_breakdown([r.score for r in results]),
        sum(r.steps for r in results),
        sum(r.seconds for r in results),
        os.getpid(),
        records,
    )


def evaluate(spec: EvalSpec, genes: Sequence[float]) -> EvalResult:
    """Evaluate one genome on the spec's K scenarios in this process, with this process's envs.
    Never raises for a problem of the individual or the env: the result says what went wrong."""
    start = time.perf_counter()
    try:
        action = spec.space.action(genes)
        options = spec.space.reset_options(genes)
    except Exception as exc:  # noqa: BLE001 - any failure of an individual is a result
        return _failed(spec.failure_fitness, exc, time.perf_counter() - start)
    results = [
        episode(sc, action, spec.fitness_key, spec.failure_fitness, options)
        for sc in spec.scenarios
    ]
    return combine(spec, results, None if options is None else options["gait"])


def evaluate_action(spec, item: tuple) -> EvalResult:
    """One episode of a full action (env order), or of a policy (a callable obs -> action), on
    one scenario: ``item`` is (action, scenario) or (action, scenario, reset options or None);
    ``spec`` anything with ``fitness_key`` and ``failure_fitness`` (``evolve evaluate``'s)."""
    action, scenario, *rest = item
    return episode(
        scenario,
        action if callable(action) else np.asarray(action, dtype=np.float64),
        spec.fitness_key,
        spec.failure_fitness,
        rest[0] if rest else None,
    )


def lost_result(spec, item: Any, reason: str) -> EvalResult:
    """The result of an evaluation (a genome, or an episode) that kept killing its worker
    process."""
    return EvalResult(spec.failure_fitness, "lost", reason, {}, 0, 0.0, 0)
