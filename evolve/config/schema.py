"""The run config's schema: one validated, frozen :class:`RunConfig` (pydantic, unknown keys
forbidden, the strict types of :mod:`evolve.config.validation`): types, ranges, ``low < high``.
Checks against the env are :mod:`evolve.config.env_checks`; reading, overriding and validating a
file is :mod:`evolve.config.load`.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
from typing import Annotated, Any, Literal

from pydantic import (
    BeforeValidator,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

from evolve.config.engines import ENGINES, missing_requirement
from evolve.config.evaluation import EvaluationConfig
from evolve.config.validation import Flag, Int, Model, PositiveReal, Probability, Real
from evolve.config.yamlio import dump_yaml
from hunter_env.names import FITNESS_CHOICES, FITNESS_FLOOR

#: config fields that change how a run is executed but never its results
RUNTIME_FIELDS = (
    "workers",
    "backend",
    "scheduler",
    "start_method",
    "eval_timeout_s",
    "output_dir",
)
#: the resolved config in a run directory (every setting explicit)
RUN_CONFIG_FILE = "config.yaml"

# -- the sizes a user can ask for, at most (the config, and the commands' options) -------------
#: worker processes (of a run, evolve evaluate and evolve reproduce): past a few per core they
#: only cost memory and start-up, and a cluster of 512 is beyond what evolve was tried on
MAX_WORKERS = 512
#: individuals per generation, and generations: the population is built before generation 1
#: (a billion took minutes and gigabytes before any evaluation), and 10 000 x 10 000 episodes
#: are years of a core's time
MAX_POPULATION = MAX_GENERATIONS = 10_000
#: a number of worker processes
Workers = Int(1, MAX_WORKERS)
#: a run's seed (a signed 64-bit integer's range, which every random stream derived from it takes)
Seed = Int(0, 2**63 - 1)


class EnvConfig(Model):
    """Which env, and the keyword arguments handed to ``gym.make`` untouched."""

    id: str = Field(min_length=1)
    #: None: the limit the env was registered with
    max_episode_steps: Int(1) | None = None
    kwargs: dict[str, Any] = Field(default_factory=dict)


class GeneBounds(Model):
    """One gene: an action component or a gait option searched in [low, high] (physical
    units)."""

    low: Real
    high: Real

    @model_validator(mode="after")
    def _ordered(self) -> GeneBounds:
        if not self.low < self.high:
            raise ValueError(f"low ({self.low:g}) must be < high ({self.high:g})")
        return self


class GAConfig(Model):
    """The genetic algorithm (DEAP). Defaults: the paper's Table I where it gives a value."""

    #: generations evaluated, the random initial population being generation 1 (Table I: 30)
    generations: Int(1, MAX_GENERATIONS) = 30
    #: individuals per generation (Table I: 16)
    population: Int(2, MAX_POPULATION) = 16
    #: probability that a pair is mated by bounded SBX (Table I: 0.9)
    crossover_prob: Probability = 0.9
    #: probability that an offspring goes through mutation (DEAP's mutpb)
    mutation_prob: Probability = 1.0
    #: probability that each gene of an offspring going through mutation is perturbed by bounded
    #: polynomial mutation (DEAP's indpb): Table I's "mutation probability 0.1", read per gene
    gene_mutation_prob: Probability = 0.1
    #: SBX distribution index (larger: children closer to the parents)
    crossover_eta: PositiveReal = 15.0
    #: polynomial mutation distribution index
    mutation_eta: PositiveReal = 20.0
    tournament_size: Int(1) = 3
    #: the best ``elitism`` individuals pass to the next generation unchanged
    elitism: Int(0) = 1
    #: individuals kept in the hall of fame
    hall_of_fame: Int(1) = 5
    #: an offspring identical to a genome already evaluated in this run takes over its result
    #: instead of running the episode again (the fitness is a deterministic function of the genes:
    #: the reset seed is fixed per run); the logbook counts these as ``reused``, not ``evals``
    reuse_fitness: Flag = True
    #: the search: "ga", the paper's genetic algorithm (the keys above), or "cma", DEAP's CMA-ES
    #: in the gene box scaled to the unit cube, ``population`` samples per generation, beyond the
    #: paper (:mod:`evolve.ga.cmaes`; docs/balance.md compares them on configs/hard.yaml)
    strategy: Literal["ga", "cma"] = "ga"
    #: CMA-ES's initial step size, in units of each gene's range (strategy "cma" only; from
    #: 1e-6: below, its square underflows in the update)
    cma_sigma: Annotated[float, Field(strict=True, ge=1e-6, le=1.0, allow_inf_nan=False)] = 0.3

    @model_validator(mode="after")
    def _fits_population(self) -> GAConfig:
        errors = []
        if self.strategy == "cma":
            errors += [
                f"{name} ({getattr(self, name)!r}) is a setting of the genetic algorithm; "
                f"strategy cma does not use it (remove it, or set strategy: ga)"
                for name in GA_ONLY
                if getattr(self, name) != GAConfig.model_fields[name].default
            ]
            if self.population < 4:
                errors.append(f"strategy cma needs a population >= 4 ({self.population})")
            return _raise_if(errors, self)
        if self.cma_sigma != GAConfig.model_fields["cma_sigma"].default:
            errors.append(f"cma_sigma ({self.cma_sigma!r}) is a setting of strategy cma only")
        if self.elitism >= self.population:
            errors.append(f"elitism ({self.elitism}) must be < population ({self.population})")
        if self.tournament_size > self.population:
            errors.append(
                f"tournament_size ({self.tournament_size}) must be <= population "
                f"({self.population})"
            )
        return _raise_if(errors, self)


#: the GA's operator settings, which strategy cma refuses unless they keep their defaults
GA_ONLY = (
    "crossover_prob",
    "mutation_prob",
    "gene_mutation_prob",
    "crossover_eta",
    "mutation_eta",
    "tournament_size",
    "elitism",
)


def _raise_if(errors: list[str], model: Any) -> Any:
    if errors:
        raise ValueError("; ".join(errors))
    return model


def _check_backend(name: str) -> str:
    if name not in ENGINES:
        raise ValueError(f"unknown backend {name!r}; allowed: {', '.join(ENGINES)}")
    missing = missing_requirement(name)
    if missing:
        raise ValueError(missing)
    return name


#: the schemes of dask.distributed addresses
SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
_ADDRESS_RE = re.compile(
    r"(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+)"
    r":(?P<port>[0-9]{1,5})"
)


def _check_scheduler(value: Any) -> str | None:
    """A dask.distributed scheduler address ("tcp://host:8786", "host:8786": the port is needed,
    dask's client has no default one); "local" and None mean a LocalCluster on this machine."""
    if value is None or value == "local":
        return None
    match = _ADDRESS_RE.fullmatch(value) if isinstance(value, str) else None
    if (
        match is None
        or (match["scheme"] or "tcp") not in SCHEDULER_SCHEMES
        or not 0 < int(match["port"]) < 65536
    ):
        raise ValueError(
            f"not a scheduler address: allowed [{'|'.join(SCHEDULER_SCHEMES)}://]"
            "host:port (the port is required, 1-65535), e.g. tcp://10.0.0.5:8786, or null / "
            "'local' for a LocalCluster on this machine"
        )
    return value


#: an execution backend's name (:data:`~evolve.config.engines.ENGINES`), its packages installed
Backend = Annotated[str, BeforeValidator(_check_backend)]
#: a Dask scheduler's address; "local" and None: a LocalCluster (validated as None)
Scheduler = Annotated[str | None, BeforeValidator(_check_scheduler)]


def scheduler_argument(text: str) -> str:
    """argparse ``type=`` of ``--scheduler``: the address as given (``local`` too), if it is one
    the config's ``scheduler`` takes (:func:`_check_scheduler`)."""
    try:
        _check_scheduler(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{exc} (got {text!r})") from None
    return text


class RunConfig(Model):
    """A whole run: what to evaluate, how to search, how to execute."""

    #: run name; outputs go to ``<output_dir>/<name>-<timestamp>/``
    name: str = Field(default="run", min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    env: EnvConfig
    #: action component (``stride_m``) or gait option (``gait.period_s``: the env's
    #: ``gait_option_contract()``) -> search bounds; the GA's genome, in this order
    genes: dict[str, GeneBounds] = Field(min_length=1)
    #: action component or gait option -> value held fixed (a gait option neither a gene nor
    #: fixed keeps the env's default)
    fixed: dict[str, Real] = Field(default_factory=dict)
    #: the Eq (4) term the GA maximises (the env reports each in ``info``)
    fitness: Literal[FITNESS_CHOICES] = "S_t"
    #: the fitness of an individual whose episode diverged or raised: below any Eq (4) score
    #: (< FITNESS_FLOOR, 0: every fitness key is >= 0, each term of Eq (4) is)
    failure_fitness: Annotated[Real, Field(lt=FITNESS_FLOOR)] = -1.0
    ga: GAConfig = Field(default_factory=GAConfig)
    #: the scenarios each genome is scored on and their aggregation (default: one episode)
    evaluation: EvaluationConfig = Field(default_factory=EvaluationConfig)
    seed: Seed = 0
    workers: Workers = 2
    backend: Backend = "process"
    #: the dask backend's scheduler address (tcp://host:8786); None: a LocalCluster of
    #: ``workers`` processes on this machine
    scheduler: Scheduler = None
    #: multiprocessing start method for the process backend; None: the platform default
    start_method: Literal["fork", "spawn", "forkserver"] | None = None
    #: seconds an evaluation may run before its worker is taken for hung (killed, the evaluation
    #: run again); None: automatic (evolve.evaluation.pool.EvalClock: 20x the median evaluation, >=
    #: 60 s)
    eval_timeout_s: PositiveReal | None = None
    output_dir: str = "runs"

    @field_validator("scheduler")
    @classmethod
    def _scheduler_needs_dask(cls, value: str | None, info: ValidationInfo) -> str | None:
        backend = info.data.get("backend")
        if value is not None and backend is not None and backend != "dask":
            raise ValueError(
                f"a scheduler address is an option of the dask backend, but backend "
                f"is {backend!r}; set backend: dask, or remove scheduler"
            )
        return value

    @property
    def gene_names(self) -> tuple[str, ...]:
        return tuple(self.genes)

    def resolved(self) -> dict:
        """Every setting explicit, as plain data (what ``config.yaml`` in a run holds)."""
        return self.model_dump(mode="json")

    def to_yaml(self) -> str:
        return dump_yaml(self.resolved())

    def fingerprint(self) -> str:
        """Hash of everything that determines the results (not workers, backend, output dir)."""
        data = self.resolved()
        for name in RUNTIME_FIELDS:
            data.pop(name, None)
        if data["evaluation"] == EvaluationConfig().model_dump(mode="json"):
            del data["evaluation"]  # one episode: the fingerprint of a run before scenarios
        elif not data["evaluation"].get("stratify"):
            del data["evaluation"]["stratify"]  # the fingerprint of a run before stratification
        if data["ga"]["strategy"] == "ga":
            del data["ga"]["strategy"], data["ga"]["cma_sigma"]  # a GA run's, as before CMA-ES
        blob = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]
