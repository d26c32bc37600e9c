"""A checkpoint against the run it is to continue: what an intact file (right format, valid
checksum) may still hold that this run could not have written.

The checksum shows that a file is whole, not that its content makes sense: anyone can recompute
it. So before a run continues from a checkpoint, its state is checked against the run's own
config.yaml: the generation (1 .. ``ga.generations``), the population (``ga.population``
individuals), every genome (one finite gene per ``genes`` entry, within its bounds), every
fitness (one finite value: the GA has one objective), the scenario records of each evaluation
(``evaluation.scenarios`` of them, or none for one that failed before its episodes), the hall of
fame (at most ``ga.hall_of_fame``, genomes of the run), the logbook (one row per generation, with
the logbook's columns), the random state (Mersenne Twister words, not all zero) and, for
``ga.strategy: cma``, CMA-ES's state (at most one update per generation, vectors and matrices
of the genes' count, a distribution to sample from). It also caps a checkpoint's size by what
the run can write (:func:`size_limit`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from deap import creator

from evolve.config.schema import RUN_CONFIG_FILE, RunConfig
from evolve.ga import cmaes
from evolve.ga.checkpoint_format import Content
from evolve.ga.toolbox import LATER_TIMING_COLUMNS, logbook_header
from evolve.records.safejson import MB

#: the size a checkpoint may have beyond its evaluations
BASE_BYTES = 1 * MB
#: what one evaluation record may take per scenario record it holds (plus one: its own score);
#: an evaluation of the smoke config takes about 0.7 KB per record
RECORD_BYTES = 16 * 1024
#: problems listed before "and N more"
MOST = 8


def size_limit(config: RunConfig) -> int:
    """The largest checkpoint this run can write: its evaluations (at most every individual of
    every generation, the population and the hall of fame), each with its K scenario records,
    at :data:`RECORD_BYTES` each, over :data:`BASE_BYTES`."""
    ga = config.ga
    individuals = ga.population * (ga.generations + 1) + ga.hall_of_fame
    return BASE_BYTES + individuals * (config.evaluation.scenarios + 1) * RECORD_BYTES


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _genes(where: str, genes: Sequence[float], config: RunConfig) -> list[str]:
    names = config.gene_names
    if len(genes) != len(names):
        return [f"{where}: {len(genes)} genes, the run has {len(names)} ({', '.join(names)})"]
    out = []
    for name, value in zip(names, genes, strict=True):
        bounds = config.genes[name]
        if not _finite(value):
            out.append(f"{where}.{name}: {value!r} is not a finite number")
        elif not bounds.low <= value <= bounds.high:
            out.append(
                f"{where}.{name}: {value!r} is outside its bounds [{bounds.low:g}, "
                f"{bounds.high:g}] (genes.{name})"
            )
    return out


def _evaluation(where: str, fitness: Sequence[Any], records: Any, config: RunConfig) -> list[str]:
    """An evaluation's fitness values and scenario records against the run's."""
    arity, k = len(creator.GaitFitness.weights), config.evaluation.scenarios
    out = []
    if len(fitness) != arity or not all(map(_finite, fitness)):
        out.append(
            f"{where}.fitness: {list(fitness)!r}; the run's fitness is {arity} finite number"
        )
    if not isinstance(records, list) or len(records) not in (0, k):
        count = len(records) if isinstance(records, list) else repr(records)
        out.append(
            f"{where}.scenarios: {count} scenario records; the run evaluates each genome on "
            f"evaluation.scenarios = {k} (none for an evaluation that failed before its episodes)"
        )
    elif not all(isinstance(r, dict) for r in records):
        out.append(f"{where}.scenarios: a record that is not an object")
    return out


def _individuals(where: str, individuals: Iterable[Any], config: RunConfig) -> list[str]:
    out = []
    for i, ind in enumerate(individuals):
        out += _genes(f"{where}.{i}.genes", ind.genes, config)
        records = ind.attributes.get("scenarios", [])
        out += _evaluation(f"{where}.{i}", ind.fitness, records, config)
    return out


def _known(content: Content, config: RunConfig) -> list[str]:
    out = []
    for i, entry in enumerate(content.known):
        out += _genes(f"known.{i}.genes", entry.genes, config)
        if not 1 <= entry.generation <= content.generation:
            out.append(
                f"known.{i}.generation: {entry.generation}, not of generations "
                f"1-{content.generation}"
            )
        result = entry.result
        fitness = [result["fitness"]] if "fitness" in result else []
        records = result.get("scenarios", [])
        out += _evaluation(f"known.{i}.result", fitness, records, config)
    return out


def _logbook(content: Content, config: RunConfig) -> list[str]:
    header, logbook = logbook_header(config.gene_names), content.logbook
    older = [c for c in header if c not in LATER_TIMING_COLUMNS]  # an older evolve's logbook
    if logbook.header not in (header, older):
        return [f"logbook.header: {logbook.header!r}; the run's columns are {header}"]
    header = logbook.header
    out = []
    if len(logbook.rows) != content.generation:
        out.append(f"logbook: {len(logbook.rows)} rows for {content.generation} generations")
    for i, row in enumerate(logbook.rows):
        missing = [c for c in header if c not in row]
        if missing:
            out.append(f"logbook.rows.{i}: no column {', '.join(missing)}")
        elif row["gen"] != i + 1 or not all(_finite(row[c]) for c in ("gen", "wall_s")):
            out.append(f"logbook.rows.{i}: gen {row['gen']!r}, wall_s {row['wall_s']!r}")
    return out


def _random(content: Content) -> list[str]:
    words, gauss_next = content.random.internal[:-1], content.random.gauss_next
    if any(w >= 2**32 for w in words) or not any(words):
        return ["random.internal: not a Mersenne Twister state (words of 32 bits, not all zero)"]
    if gauss_next is not None and not _finite(gauss_next):
        return [f"random.gauss_next: {gauss_next!r} is not a finite number"]
    return []


def _strategy(content: Content, config: RunConfig) -> list[str]:
    """The search strategy's state against the run's ``ga.strategy`` and genes."""
    state, name = content.strategy, config.ga.strategy
    if state is None or name != state.name:
        if state is None and name == "ga":
            return []
        held = "no strategy state" if state is None else f"the state of strategy {state.name}"
        return [f"strategy: {held}; the run's strategy is {name} (ga.strategy)"]
    n, out = len(config.gene_names), []
    for key in cmaes.VECTORS:
        vector = getattr(state, key)
        if len(vector) != n or not all(map(_finite, vector)):
            out.append(f"strategy.{key}: not {n} finite numbers (one per gene)")
    for key in cmaes.MATRICES:
        rows = getattr(state, key)
        if len(rows) != n or any(len(r) != n or not all(map(_finite, r)) for r in rows):
            out.append(f"strategy.{key}: not a {n} x {n} matrix of finite numbers")
    if not out:  # the shapes fit: the numbers must make a distribution to sample from
        out += [f"strategy: {p}" for p in cmaes.inconsistencies(state.model_dump())]
    if state.update_count > content.generation:
        out.append(
            f"strategy.update_count: {state.update_count}; at most one update per generation "
            f"({content.generation})"
        )
    if not any(state.numpy_random.key):
        out.append("strategy.numpy_random.key: all zero, not a Mersenne Twister state")
    return out


def _shape(content: Content, config: RunConfig) -> list[str]:
    ga, out = config.ga, []
    if not 1 <= content.generation <= ga.generations:
        out.append(
            f"generation: {content.generation}; the run has generations 1-{ga.generations} "
            "(ga.generations)"
        )
    if len(content.population) != ga.population:
        out.append(
            f"population: {len(content.population)} individuals; the run has {ga.population} "
            "(ga.population)"
        )
    hof = content.hall_of_fame
    if hof.maxsize != ga.hall_of_fame or not 1 <= len(hof.entries) <= hof.maxsize:
        out.append(
            f"hall_of_fame: {len(hof.entries)} entries of at most {hof.maxsize}; the run keeps "
            f"{ga.hall_of_fame} (ga.hall_of_fame), at least 1 after a generation"
        )
    if content.failures > content.evaluations:
        out.append(f"failures: {content.failures}, more than its {content.evaluations} evaluations")
    return out


def misfits(content: Content, config: RunConfig) -> list[str]:
    """What in a checkpoint's ``content`` the run of ``config`` cannot have written: "key: what
    it holds; what the run allows (the config key)", at most :data:`MOST` and a count of the
    rest; [] if it fits."""
    found = (
        _shape(content, config)
        + _individuals("population", content.population, config)
        + _individuals("hall_of_fame.entries", content.hall_of_fame.entries, config)
        + _known(content, config)
        + _logbook(content, config)
        + _random(content)
        + _strategy(content, config)
    )
    if len(found) > MOST:
        found = found[:MOST] + [f"and {len(found) - MOST} more"]
    return found


def misfit_message(checkpoint: str, run_dir: str, problems: Sequence[str]) -> list[str]:
    """The issues of a checkpoint that does not fit its run, and what to do."""
    return [f"{checkpoint}: {p}" for p in problems] + [
        f"{checkpoint} has a valid checksum but does not fit the run's {RUN_CONFIG_FILE} (it "
        "was edited and re-signed, or belongs to another run); nothing was changed: remove it "
        f"to resume from the checkpoint before it, or start again with `evolve run "
        f"{run_dir}/{RUN_CONFIG_FILE} --out NEW_DIR`"
    ]
